//! `aperture edof`: the digital-EDOF study of a design file (issue 3 §6).
//!
//! Over an object-distance range it compares the clear lens at the design
//! f-number, the same lens stopped down until its geometric depth of field
//! covers the range, a logarithmic asphere and a cubic mask (and the
//! design's own pupil when asked), each restored with ONE Wiener filter
//! built for its PSF at mid-range (the harmonic-mean focus). The coded
//! designs' parameters are searched to maximise the worst-case restored PSNR
//! at the nominal noise, then every design is scored over a sweep of light
//! level and read noise (the regime map). Model: [`aperture::edof::study`].

use crate::cli::EdofArgs;
use crate::output::{ensure_dir, sig, write_json, write_text};
use anyhow::{bail, Context, Result};
use aperture::dof::object_distance_for_w20_m;
use aperture::edof::log_asphere_for_range;
use aperture::edof::study::{
    fft_exact_f_number, harmonic_focus_m, range_above, square_cubic_pupil, stopped_down_f_number,
    worst_case, DepthScore, DetectorPixel, PsfBank, QualityRow, ScoredDistance, StudyCamera,
    StudyPrior,
};
use aperture::imaging::formation::FocusedLens;
use aperture::noise::NoiseModel;
use aperture::pupil::Pupil;
use aperture::Error;
use aperture_io::design::Design;
use aperture_io::edof::{EdofRange, EdofSettings};
use ndarray::Array2;
use serde_json::{json, Value};
use std::path::Path;

/// Largest pupil sampling the study raises to when a strong mask needs it.
const MAX_PUPIL_SAMPLES: usize = 1024;

/// One compared design after its parameter search.
pub struct Candidate {
    /// Name (contains its kind: clear, stopped, cubic, log_asphere).
    pub name: String,
    /// Kind.
    pub kind: String,
    /// Its PSFs over the range.
    pub bank: PsfBank,
    /// Searched or fixed parameters, as JSON.
    pub parameters: Value,
    /// Pupil samples used.
    pub pupil_samples: usize,
    /// The searched parameter's grid candidates with their banks (empty for
    /// fixed designs): the regime sweep re-optimises over them.
    pub alternatives: Vec<(f64, PsfBank)>,
}

/// The study's fixed frame: lens, range, scene and noise.
pub struct Frame {
    /// Camera at the design f-number.
    pub camera: StudyCamera,
    /// Object distances, near to far (uniform in 1/z).
    pub distances_m: Vec<f64>,
    /// Range ends (m).
    pub near_m: f64,
    /// Far end (m), may be infinite.
    pub far_m: f64,
    /// The scene (full-well fractions).
    pub scene: Array2<f64>,
    /// Prior.
    pub prior: StudyPrior,
    /// Settings.
    pub settings: EdofSettings,
}

fn prior_of(name: &str) -> StudyPrior {
    if name == "power_law" {
        StudyPrior::FitPowerLaw
    } else {
        StudyPrior::SceneSpectrum
    }
}

/// Object distances uniform in 1/z (diopters) from `near` to `far`
/// (inclusive): uniform steps of defocus W20, which is linear in 1/z.
pub fn distances_uniform_in_diopters(near_m: f64, far_m: f64, count: usize) -> Vec<f64> {
    let (a, b) = (1.0 / near_m, 1.0 / far_m);
    (0..count)
        .map(|k| {
            let t = k as f64 / (count - 1) as f64;
            let inv = a + (b - a) * t;
            if inv <= 0.0 {
                f64::INFINITY
            } else {
                1.0 / inv
            }
        })
        .collect()
}

/// Builds the frame from the design and the settings (scene already loaded).
pub fn frame(
    d: &Design,
    settings: &EdofSettings,
    scene: Array2<f64>,
    depth: Option<&Array2<f64>>,
) -> Result<Frame> {
    let sys = &d.system;
    if !sys.spectrum.is_mono() {
        bail!(
            "{}: the EDOF study is monochromatic; give optics.wavelength_nm (one wavelength)",
            d.name
        );
    }
    let (f, n0, lam) = (sys.focal_length_m, sys.f_number, sys.spectrum.reference_m);
    let depth_range = match depth {
        Some(z) => {
            if let Some(((i, j), v)) = z.indexed_iter().find(|(_, v)| v.is_nan() || **v <= 0.0) {
                bail!("--depth: pixel ({i}, {j}) is {v}; depths are object distances in metres, positive (inf for the sky)");
            }
            let lo = z.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = z.iter().cloned().fold(0.0, f64::max);
            Some((lo, hi))
        }
        None => None,
    };
    let range = match depth_range {
        Some((lo, hi)) if hi > lo => EdofRange::Distances { near_m: lo, far_m: hi },
        Some((lo, _)) => bail!("--depth: every pixel is at {lo} m; a depth map needs at least two distances (use the planar study instead)"),
        None => settings.range,
    };
    let (focus, near, far) = match range {
        EdofRange::Distances { near_m, far_m } => {
            let focus = settings
                .focus_m
                .unwrap_or_else(|| harmonic_focus_m(near_m, far_m));
            (focus, near_m, far_m)
        }
        EdofRange::W20 { waves } => {
            let focus = settings.focus_m.unwrap_or(2.0);
            let near = object_distance_for_w20_m(f, n0, focus, waves * lam).with_context(|| {
                format!("edof.w20_range_waves = {waves}: no object distance has that defocus")
            })?;
            let far = object_distance_for_w20_m(f, n0, focus, -waves * lam).ok_or_else(|| {
                anyhow::anyhow!(
                    "edof.w20_range_waves = {waves}: at a {focus} m focus a defocus of −{waves} waves lies beyond infinity; lower w20_range_waves or move edof.focus_m nearer"
                )
            })?;
            (focus, near, far)
        }
    };
    if near <= f * 1.01 {
        bail!(
            "edof: the near end {near} m is not beyond the focal length {f} m; move the range farther"
        );
    }
    let lens = FocusedLens::new(f, n0, focus, lam);
    let noise = NoiseModel::new(
        settings.full_well_e,
        settings.read_noise_e,
        settings.bits,
        settings.seed,
    )?;
    let (padding, pixel) = study_pixels(sys)?;
    let camera =
        StudyCamera::new(lens, sys.sampling.pupil_samples, padding, noise).with_pixel(pixel);
    camera.validate()?;
    let distances_m = match depth {
        // the layers of the map: evenly spaced in 1/z over its range (near to far)
        Some(z) => {
            let spec = aperture::imaging::formation::LayerSpec::EvenDiopters {
                count: settings.distances,
            };
            let mut d = aperture::imaging::formation::assign_layers(z, &spec)?.distances_m;
            d.reverse();
            d
        }
        None => distances_uniform_in_diopters(near, far, settings.distances),
    };
    Ok(Frame {
        camera,
        distances_m,
        near_m: near,
        far_m: far,
        scene,
        prior: prior_of(&settings.prior),
        settings: settings.clone(),
    })
}

/// The study's pixels: with a `[detector]`, box pixels of its pitch and
/// fill factor, i.e. `λ·N0/pitch` pixels per `λ·N0` (the `[sampling]`
/// padding then only matters to the other commands); without one, point
/// samples of `λ·N0/Q`. Returns (pixels per `λ·N0`, pixel model).
pub(crate) fn study_pixels(sys: &aperture::system::System) -> Result<(f64, DetectorPixel)> {
    match &sys.detector {
        Some(d) => {
            let lambda_n = sys.spectrum.reference_m * sys.f_number;
            let q = lambda_n / d.pixel_pitch_m;
            if !(aperture::edof::study::MIN_BOX_PADDING..=16.0).contains(&q) {
                bail!(
                    "detector.pixel_pitch_um = {}: the EDOF study takes pixels from λ·N/16 = {:.4} µm to 10·λ·N = {:.3} µm at this lens; change the pitch or remove [detector] to point-sample at λ·N/Q",
                    crate::output::sig(d.pixel_pitch_m * 1e6),
                    lambda_n / 16.0 * 1e6,
                    lambda_n / aperture::edof::study::MIN_BOX_PADDING * 1e6
                );
            }
            Ok((
                q,
                DetectorPixel::Box {
                    fill_factor: d.fill_factor,
                },
            ))
        }
        None => Ok((sys.sampling.padding, DetectorPixel::Point)),
    }
}

/// A bank of `pupil` at `f_number`, raising the pupil sampling when the
/// phase needs it.
fn bank(frame: &Frame, pupil: &Pupil, f_number: f64) -> Result<(PsfBank, usize)> {
    bank_with(frame, pupil, f_number, frame.camera.pupil_samples)
}

/// Pupil samples of a stopped-down clear lens: its defocus shrinks as
/// `(N0/N)²`, so few samples resolve it, and its FFT grid `n·Q·N/N0` stays
/// moderate.
const STOPPED_PUPIL_SAMPLES: usize = 128;

/// A stopped-down clear lens at (about) `f_number`: snapped to the nearest
/// f-number whose FFT grid is the scene grid (a change below `N0/(n·Q)`).
fn stopped_bank(frame: &Frame, f_number: f64) -> Result<(PsfBank, usize)> {
    let n = STOPPED_PUPIL_SAMPLES.min(frame.camera.pupil_samples);
    let exact = fft_exact_f_number(&frame.camera, n, f_number);
    bank_with(frame, &Pupil::circle(), exact, n)
}

fn bank_with(
    frame: &Frame,
    pupil: &Pupil,
    f_number: f64,
    samples: usize,
) -> Result<(PsfBank, usize)> {
    let mut cam = frame.camera;
    cam.pupil_samples = samples;
    loop {
        match PsfBank::new(
            &cam,
            pupil,
            f_number,
            frame.scene.dim(),
            &frame.distances_m,
            frame.camera.lens.focus_m,
        ) {
            Ok(b) => {
                let n = b.pupil_samples;
                return Ok((b, n));
            }
            Err(Error::Undersampled { needed_samples, .. })
                if needed_samples > cam.pupil_samples && needed_samples <= MAX_PUPIL_SAMPLES =>
            {
                cam.pupil_samples = needed_samples.next_multiple_of(8);
            }
            Err(e) => return Err(e.into()),
        }
    }
}

/// Worst-case PSNR of a bank at the nominal noise.
fn worst_psnr(frame: &Frame, b: &PsfBank) -> Result<f64> {
    let rows = b.score(&frame.scene, &frame.camera.noise, frame.prior)?;
    Ok(worst_case(&rows).map_or(f64::NEG_INFINITY, |w| w.0))
}

/// Candidate values of a searched parameter: `steps` uniform values over the
/// interval (one value when it is fixed).
fn grid(lo: f64, hi: f64, steps: usize) -> Vec<f64> {
    if hi <= lo || steps <= 1 {
        return vec![lo];
    }
    (0..steps)
        .map(|k| lo + (hi - lo) * k as f64 / (steps - 1) as f64)
        .collect()
}

/// One row of the parameter search.
pub struct SearchRow {
    /// Design kind.
    pub kind: String,
    /// Parameter name.
    pub parameter: String,
    /// Value.
    pub value: f64,
    /// Worst-case PSNR over the range (dB), NaN when not computable.
    pub worst_psnr_db: f64,
}

/// Golden-section steps after the grid search (one evaluation each, two
/// for the first): the best grid cell pair shrinks to 0.618^6 ≈ 6 % of
/// its width.
const GOLDEN_STEPS: usize = 6;

/// The result of a search.
pub struct Searched {
    /// The best value.
    value: f64,
    /// Its bank.
    bank: PsfBank,
    /// Its pupil samples.
    pupil_samples: usize,
    /// The grid candidates' banks.
    alternatives: Vec<(f64, PsfBank)>,
    /// `lower` or `upper` when the best value is an end of the searched
    /// interval (the optimum may lie beyond it).
    edge: Option<&'static str>,
}

/// Grid search over `values`, then a golden-section refinement inside the
/// best grid cell; returns the best value, its bank and every row scored.
fn search(
    frame: &Frame,
    kind: &str,
    parameter: &str,
    values: &[f64],
    make: &dyn Fn(f64) -> Result<Option<Pupil>>,
    tick: &dyn Fn(),
    rows: &mut Vec<SearchRow>,
) -> Result<Searched> {
    let n0 = frame.camera.lens.f_number;
    let make_bank = |v: f64| -> Result<Option<(PsfBank, usize)>> {
        match make(v)? {
            Some(p) => Ok(Some(bank(frame, &p, n0)?)),
            None => Ok(None),
        }
    };
    search_with(frame, kind, parameter, values, &make_bank, tick, rows)
}

/// [`search`] over any bank-making function (`None`: not a valid candidate).
fn search_with(
    frame: &Frame,
    kind: &str,
    parameter: &str,
    values: &[f64],
    make: &dyn Fn(f64) -> Result<Option<(PsfBank, usize)>>,
    tick: &dyn Fn(),
    rows: &mut Vec<SearchRow>,
) -> Result<Searched> {
    let eval = |v: f64, rows: &mut Vec<SearchRow>| -> Result<Option<(f64, PsfBank, usize)>> {
        let out = match make(v)? {
            Some((b, n)) => {
                let w = worst_psnr(frame, &b)?;
                Some((w, b, n))
            }
            None => None,
        };
        rows.push(SearchRow {
            kind: kind.into(),
            parameter: parameter.into(),
            value: v,
            worst_psnr_db: out.as_ref().map_or(f64::NAN, |o| o.0),
        });
        tick();
        Ok(out)
    };
    let mut best: Option<(f64, f64, PsfBank, usize)> = None;
    let mut best_k = 0;
    let mut grid_banks = Vec::new();
    for (k, &v) in values.iter().enumerate() {
        if let Some((w, b, n)) = eval(v, rows)? {
            if values.len() > 1 {
                grid_banks.push((v, b.clone()));
            }
            if best.as_ref().is_none_or(|x| w > x.1) {
                best = Some((v, w, b, n));
                best_k = k;
            }
        }
    }
    let Some(mut best) = best else {
        bail!("edof: no {kind} candidate could be evaluated over the range; widen its parameter interval");
    };
    if values.len() >= 3 {
        // golden-section refinement in the bracket around the best grid
        // value: each step keeps one interior point and its score, so the
        // steps after the first cost one evaluation each
        let lo = values[best_k.saturating_sub(1)];
        let hi = values[(best_k + 1).min(values.len() - 1)];
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = (lo, hi);
        let score =
            |r: &Option<(f64, PsfBank, usize)>| r.as_ref().map_or(f64::NEG_INFINITY, |x| x.0);
        let keep =
            |v: f64, r: Option<(f64, PsfBank, usize)>, best: &mut (f64, f64, PsfBank, usize)| {
                let s = score(&r);
                if let Some((w, bk, n)) = r {
                    if w > best.1 {
                        *best = (v, w, bk, n);
                    }
                }
                s
            };
        let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
        let r = eval(c, rows)?;
        let mut sc = keep(c, r, &mut best);
        let r = eval(d, rows)?;
        let mut sd = keep(d, r, &mut best);
        for _ in 1..GOLDEN_STEPS {
            if sc >= sd {
                (b, d, sd) = (d, c, sc);
                c = b - g * (b - a);
                let r = eval(c, rows)?;
                sc = keep(c, r, &mut best);
            } else {
                (a, c, sc) = (c, d, sd);
                d = a + g * (b - a);
                let r = eval(d, rows)?;
                sd = keep(d, r, &mut best);
            }
        }
    }
    // an optimum on the end of the searched interval may lie beyond it
    let edge = if values.len() >= 3 {
        let (first, last) = (values[0], values[values.len() - 1]);
        let tol = 1e-9 * (last - first).abs();
        if (best.0 - first).abs() <= tol {
            Some("lower")
        } else if (best.0 - last).abs() <= tol {
            Some("upper")
        } else {
            None
        }
    } else {
        None
    };
    Ok(Searched {
        value: best.0,
        bank: best.2,
        pupil_samples: best.3,
        alternatives: grid_banks,
        edge,
    })
}

/// Search iterations of one searched parameter (for the progress bar).
pub fn search_steps(grid_len: usize) -> usize {
    if grid_len >= 3 {
        grid_len + GOLDEN_STEPS + 1
    } else {
        grid_len
    }
}

/// Builds every design of the study (with parameter search).
pub fn candidates(
    frame: &Frame,
    design: &Design,
    tick: &dyn Fn(),
    rows: &mut Vec<SearchRow>,
) -> Result<(Vec<Candidate>, Option<f64>)> {
    let cam = &frame.camera;
    let lens = cam.lens;
    let (n0, lam, f) = (lens.f_number, lens.wavelength_m, lens.focal_length_m);
    let st = &frame.settings;
    let mut out = Vec::new();
    let mut stopped_n = None;
    for kind in &st.designs {
        match kind.as_str() {
            "clear" => {
                let (b, n) = bank(frame, &Pupil::circle(), n0)?;
                tick();
                out.push(Candidate {
                    name: "clear".into(),
                    kind: kind.clone(),
                    bank: b,
                    parameters: json!({ "f_number": n0 }),
                    pupil_samples: n,
                    alternatives: Vec::new(),
                });
            }
            "stopped" => {
                let coc = st.coc_m.unwrap_or(
                    2.0 * aperture::analytic::J1_FIRST_ZERO / std::f64::consts::PI * lam * n0,
                );
                let n_geo = stopped_down_f_number(cam, frame.near_m, frame.far_m, coc)?.max(n0);
                let (b, n) = stopped_bank(frame, n_geo)?;
                let n_stop = b.f_number;
                stopped_n = Some(n_stop);
                tick();
                out.push(Candidate {
                    name: "stopped".into(),
                    kind: kind.clone(),
                    bank: b,
                    parameters: json!({ "f_number": sig(n_stop), "coc_um": sig(coc * 1e6), "light_fraction": sig((n0 / n_stop).powi(2)) }),
                    pupil_samples: n,
                    alternatives: Vec::new(),
                });
            }
            "stopped_optimal" => {
                // f-numbers log-spaced from N0 to twice the geometric rule's, the best worst case kept
                let coc = st.coc_m.unwrap_or(
                    2.0 * aperture::analytic::J1_FIRST_ZERO / std::f64::consts::PI * lam * n0,
                );
                let n_geo = stopped_down_f_number(cam, frame.near_m, frame.far_m, coc)?.max(n0);
                let values: Vec<f64> = grid(0.0, (2.0 * n_geo / n0).ln(), st.optimise_steps)
                    .into_iter()
                    .map(|t| n0 * t.exp())
                    .collect();
                let sr = search_with(
                    frame,
                    "stopped_optimal",
                    "f_number",
                    &values,
                    &|v| stopped_bank(frame, v).map(Some),
                    tick,
                    rows,
                )?;
                let n_best = sr.bank.f_number;
                out.push(Candidate {
                    name: "stopped_optimal".into(),
                    kind: kind.clone(),
                    parameters: json!({ "f_number": sig(n_best), "light_fraction": sig((n0 / n_best).powi(2)), "searched": values.len() > 1, "search_edge": sr.edge }),
                    bank: sr.bank,
                    pupil_samples: sr.pupil_samples,
                    alternatives: sr.alternatives,
                });
            }
            "cubic" => {
                let (lo, hi) = st.cubic_alpha_waves;
                let values = grid(lo, hi, st.optimise_steps);
                let sr = search(
                    frame,
                    "cubic",
                    "alpha_waves",
                    &values,
                    &|a| Ok(Some(square_cubic_pupil(a))),
                    tick,
                    rows,
                )?;
                let alpha = sr.value;
                out.push(Candidate {
                    name: "cubic".into(),
                    kind: kind.clone(),
                    bank: sr.bank,
                    parameters: json!({ "alpha_waves": sig(alpha), "alpha_rad": sig(2.0 * std::f64::consts::PI * alpha), "aperture": "square", "searched": values.len() > 1, "search_edge": sr.edge }),
                    pupil_samples: sr.pupil_samples,
                    alternatives: sr.alternatives,
                });
            }
            "log_asphere" => {
                let (lo, hi) = st.log_asphere_span_waves;
                // a designed far end at W20 = −span must stay before
                // infinity, where W20(∞) = −(D²/8)/s
                let cap = -lens.w20_waves(f64::INFINITY) * (1.0 - 1e-6);
                let capped = hi > cap;
                let values = grid(lo.min(cap), hi.min(cap), st.optimise_steps);
                let focus = lens.focus_m;
                let make = |span: f64| -> Result<Option<Pupil>> {
                    let near = object_distance_for_w20_m(f, n0, focus, span * lam);
                    let far = object_distance_for_w20_m(f, n0, focus, -span * lam);
                    match (near, far) {
                        (Some(zn), Some(zf)) if zn > f * 1.01 => {
                            let terms = log_asphere_for_range(f, n0, lam, focus, zn, zf)?;
                            Ok(Some(
                                terms.iter().fold(Pupil::circle(), |p, t| p.with(t.clone())),
                            ))
                        }
                        _ => Ok(None),
                    }
                };
                let sr = search(
                    frame,
                    "log_asphere",
                    "span_waves",
                    &values,
                    &make,
                    tick,
                    rows,
                )?;
                let span = sr.value;
                let zn = object_distance_for_w20_m(f, n0, focus, span * lam).unwrap_or(f64::NAN);
                let zf = object_distance_for_w20_m(f, n0, focus, -span * lam).unwrap_or(f64::NAN);
                out.push(Candidate {
                    name: "log_asphere".into(),
                    kind: kind.clone(),
                    bank: sr.bank,
                    parameters: json!({ "span_waves": sig(span), "designed_near_m": distance_json(zn), "designed_far_m": distance_json(zf), "searched": values.len() > 1, "search_edge": sr.edge, "span_cap_waves": capped.then_some(sig(cap)) }),
                    pupil_samples: sr.pupil_samples,
                    alternatives: sr.alternatives,
                });
            }
            "design" => {
                let (b, n) = bank(frame, &design.system.pupil, n0)?;
                tick();
                out.push(Candidate {
                    name: format!("design_{}", crate::output::file_safe(&design.name)),
                    kind: kind.clone(),
                    bank: b,
                    parameters: json!({ "pupil": format!("{:?}", design.system.pupil).chars().take(300).collect::<String>() }),
                    pupil_samples: n,
                    alternatives: Vec::new(),
                });
            }
            other => bail!("edof.designs: unknown design kind \"{other}\""),
        }
    }
    Ok((out, stopped_n))
}

/// The scene: an image (centre-cropped to `scene_size`) or a generated target.
pub fn load_scene(
    settings: &EdofSettings,
    sample_m: f64,
    color: aperture_io::images::ColorMode,
) -> Result<Array2<f64>> {
    if let Some(path) = &settings.scene {
        let img = crate::color::read_one(path, color, "edof")?;
        let (r, c) = img.dim();
        let side = settings.scene_size.unwrap_or(r.min(c));
        if side > r || side > c {
            bail!(
                "edof.scene_size = {side} is larger than the scene {} ({r}×{c}); use at most {}",
                path.display(),
                r.min(c)
            );
        }
        let (crop, _) = super::scenes::centre_crop(&img, side, side);
        check_scene(&crop, &path.display().to_string())?;
        return Ok(crop);
    }
    let n = settings.scene_size.unwrap_or(256);
    use aperture::imaging::targets::*;
    let t = match settings.target.as_str() {
        "siemens_star" => siemens_star(n, sample_m, 32, 0.45 * n as f64 * sample_m, 4)?.data,
        "slanted_edge" => slanted_edge(n, sample_m, 5.0, 0.2, 0.8)?.data,
        "bars" => {
            // the USAF element whose bar width is 4 samples
            let lp_per_mm = 1.0 / (8.0 * sample_m) * 1e-3;
            let g = (lp_per_mm.log2()).floor() as i32;
            let e = (((lp_per_mm.log2() - g as f64) * 6.0).floor() as u32 + 1).min(6);
            usaf_bars(g, e, sample_m, n)?.data
        }
        "points" => point_grid(n, sample_m, 16, PointShape::Pixel)?.data,
        other => bail!("unknown target \"{other}\""),
    };
    Ok(t.mapv(|v| v.clamp(0.0, 1.0)))
}

fn check_scene(a: &Array2<f64>, what: &str) -> Result<()> {
    if let Some(((i, j), v)) = a.indexed_iter().find(|(_, v)| !v.is_finite()) {
        bail!("scene {what}: pixel ({i}, {j}) is {v}; the scene must be finite");
    }
    if let Some(((i, j), v)) = a.indexed_iter().find(|(_, v)| !(0.0..=1.0).contains(*v)) {
        bail!("scene {what}: pixel ({i}, {j}) = {v} is outside [0, 1]; scale the scene to full-well fractions");
    }
    Ok(())
}

/// Everything the study computed.
pub struct StudyResult {
    /// Frame.
    pub frame: Frame,
    /// Designs.
    pub candidates: Vec<Candidate>,
    /// Nominal rows per design, with images.
    pub scored: Vec<Vec<ScoredDistance>>,
    /// Parameter search.
    pub search: Vec<SearchRow>,
    /// `(design index, full well, read noise, worst psnr)`.
    pub regimes: Vec<(usize, f64, f64, f64)>,
    /// Per row of `regimes`: the searched parameter re-chosen for that regime
    /// (`None`: the nominal one stayed best, or the design is fixed).
    pub regime_parameters: Vec<Option<f64>>,
    /// Stopped-down f-number.
    pub stopped_f_number: Option<f64>,
    /// The depth-map scene's scores per design (with `--depth`).
    pub depth_scores: Option<Vec<DepthScore>>,
}

/// Runs the whole study; `progress` ticks once per unit of work.
pub fn study(
    design: &Design,
    settings: &EdofSettings,
    scene: Array2<f64>,
    depth: Option<Array2<f64>>,
    progress: &indicatif::ProgressBar,
) -> Result<StudyResult> {
    let frame = frame(design, settings, scene, depth.as_ref())?;
    let steps: usize = settings
        .designs
        .iter()
        .map(|k| match k.as_str() {
            "cubic" | "log_asphere" => search_steps(
                grid(
                    if k == "cubic" {
                        settings.cubic_alpha_waves.0
                    } else {
                        settings.log_asphere_span_waves.0
                    },
                    if k == "cubic" {
                        settings.cubic_alpha_waves.1
                    } else {
                        settings.log_asphere_span_waves.1
                    },
                    settings.optimise_steps,
                )
                .len(),
            ),
            "stopped_optimal" => search_steps(settings.optimise_steps),
            _ => 1,
        })
        .sum::<usize>()
        + settings.designs.len()
            * (1 + settings.regimes_full_well_e.len() * settings.regimes_read_noise_e.len());
    progress.set_length(steps as u64);
    let regime_count = settings.regimes_full_well_e.len() * settings.regimes_read_noise_e.len();
    progress.set_message("designs and mask search");
    let tick = || progress.inc(1);
    let mut search_rows = Vec::new();
    let (cands, stopped) = candidates(&frame, design, &tick, &mut search_rows)?;
    progress.set_message("scoring");
    let mut scored = Vec::new();
    for c in &cands {
        scored.push(
            c.bank
                .score_images(&frame.scene, &frame.camera.noise, frame.prior)?,
        );
        tick();
    }
    progress.set_message("noise regimes");
    if settings.regimes_reoptimise {
        let extra: usize = cands.iter().map(|c| c.alternatives.len()).sum();
        progress.inc_length((extra * regime_count) as u64);
    }
    let mut regimes = Vec::new();
    let mut regime_parameters = Vec::new();
    for (i, c) in cands.iter().enumerate() {
        for &fw in &settings.regimes_full_well_e {
            for &rn in &settings.regimes_read_noise_e {
                let noise = NoiseModel::new(fw, rn, settings.bits, settings.seed)?;
                let worst_of = |b: &PsfBank| -> Result<f64> {
                    let rows = b.score(&frame.scene, &noise, frame.prior)?;
                    Ok(worst_case(&rows).map_or(f64::NAN, |w| w.0))
                };
                let mut w = worst_of(&c.bank)?;
                let mut param = None;
                tick();
                if settings.regimes_reoptimise {
                    // the searched parameter re-chosen for this regime among its grid candidates
                    for (v, b) in &c.alternatives {
                        let wv = worst_of(b)?;
                        if wv > w {
                            w = wv;
                            param = Some(*v);
                        }
                        tick();
                    }
                }
                regimes.push((i, fw, rn, w));
                regime_parameters.push(param);
            }
        }
    }
    let depth_scores = match &depth {
        Some(z) => Some(
            cands
                .iter()
                .map(|c| {
                    c.bank.score_depth_map(
                        &frame.camera,
                        &frame.scene,
                        z,
                        &frame.camera.noise,
                        frame.prior,
                    )
                })
                .collect::<Result<Vec<_>, _>>()?,
        ),
        None => None,
    };
    Ok(StudyResult {
        frame,
        candidates: cands,
        scored,
        search: search_rows,
        regimes,
        regime_parameters,
        stopped_f_number: stopped,
        depth_scores,
    })
}

/// The summary JSON of a study.
pub fn summary(design: &Design, r: &StudyResult) -> Value {
    let f = &r.frame;
    let lens = f.camera.lens;
    let mut designs = Vec::new();
    for (c, sc) in r.candidates.iter().zip(&r.scored) {
        let rows: Vec<QualityRow> = sc.iter().map(|s| s.row).collect();
        let (wp, ws) = worst_case(&rows).unwrap_or((f64::NAN, f64::NAN));
        let range = range_above(&rows, lens.focus_m, f.settings.threshold_db);
        designs.push(json!({
            "name": c.name,
            "kind": c.kind,
            "f_number": sig(c.bank.f_number),
            "light_fraction": sig(c.bank.light),
            "pupil_samples": c.pupil_samples,
            "parameters": c.parameters,
            "worst_psnr_db": sig(wp),
            "worst_ssim": sig(ws),
            "psnr_at_focus_db": sig(rows.iter().min_by(|a, b| (a.distance_m - lens.focus_m).abs().total_cmp(&(b.distance_m - lens.focus_m).abs())).map_or(f64::NAN, |r| r.psnr_db)),
            "range_above_threshold_m": range.map(|(a, b)| json!([distance_json(a), distance_json(b)])),
        }));
    }
    let warnings: Vec<String> = r
        .candidates
        .iter()
        .filter_map(search_edge_warning)
        .collect();
    let worst_of = |kind: &str| {
        r.candidates
            .iter()
            .zip(&r.scored)
            .find(|(c, _)| c.kind == kind)
            .and_then(|(_, s)| worst_case(&s.iter().map(|x| x.row).collect::<Vec<_>>()))
            .map(|w| w.0)
    };
    let gain = |a: &str, b: &str| match (worst_of(a), worst_of(b)) {
        (Some(x), Some(y)) => json!(sig(x - y)),
        _ => Value::Null,
    };
    // regime map: per (full well, read noise), the best design and whether each coded design beats the stopped-down lens
    let mut map = Vec::new();
    for &fw in &f.settings.regimes_full_well_e {
        for &rn in &f.settings.regimes_read_noise_e {
            let cell: Vec<(usize, f64)> = r
                .regimes
                .iter()
                .filter(|x| x.1 == fw && x.2 == rn)
                .map(|x| (x.0, x.3))
                .collect();
            let best = cell
                .iter()
                .filter(|x| x.1.is_finite())
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|x| r.candidates[x.0].name.clone());
            // the stronger of the stopped-down baselines
            let stopped = cell
                .iter()
                .filter(|x| r.candidates[x.0].kind.starts_with("stopped"))
                .map(|x| x.1)
                .fold(None, |a: Option<f64>, v| Some(a.map_or(v, |a| a.max(v))));
            let beats: Vec<String> = cell
                .iter()
                .filter(|x| {
                    let k = &r.candidates[x.0].kind;
                    !k.starts_with("stopped") && k != "clear" && stopped.is_some_and(|s| x.1 > s)
                })
                .map(|x| r.candidates[x.0].name.clone())
                .collect();
            let params: serde_json::Map<String, Value> = r
                .regimes
                .iter()
                .zip(&r.regime_parameters)
                .filter(|(x, p)| x.1 == fw && x.2 == rn && p.is_some())
                .map(|(x, p)| (r.candidates[x.0].name.clone(), json!(p.map(sig))))
                .collect();
            map.push(json!({ "full_well_e": fw, "read_noise_e": rn, "best": best, "coded_designs_beating_stopped": beats, "reoptimised_parameters": params }));
        }
    }
    json!({
        "design": design.name,
        "lens": { "focal_length_mm": sig(lens.focal_length_m * 1e3), "f_number": lens.f_number, "wavelength_nm": sig(lens.wavelength_m * 1e9), "focus_m": sig(lens.focus_m) },
        "range_m": [distance_json(f.near_m), distance_json(f.far_m)],
        "w20_at_ends_waves": [sig(lens.w20_waves(f.near_m)), sig(lens.w20_waves(f.far_m))],
        "distances_m": f.distances_m.iter().map(|z| distance_json(*z)).collect::<Vec<_>>(),
        "scene": { "source": f.settings.scene.as_ref().map(|p| p.display().to_string()).unwrap_or_else(|| format!("target:{}", f.settings.target)), "shape": [f.scene.nrows(), f.scene.ncols()], "sample_um": sig(f.camera.sample_m() * 1e6) },
        "detector": pixel_json(&f.camera),
        "noise": { "full_well_e": f.settings.full_well_e, "read_noise_e": f.settings.read_noise_e, "bits": f.settings.bits, "seed": f.settings.seed },
        "restoration": { "method": "wiener", "prior": f.settings.prior, "filter_distance_m": sig(lens.focus_m), "note": "one filter per design, built for its PSF at the focus distance and applied at every distance" },
        "threshold_db": f.settings.threshold_db,
        "stopped_f_number": r.stopped_f_number.map(sig),
        "designs": designs,
        "gain_db": { "cubic_over_clear": gain("cubic", "clear"), "log_asphere_over_clear": gain("log_asphere", "clear"), "cubic_over_stopped": gain("cubic", "stopped"), "log_asphere_over_stopped": gain("log_asphere", "stopped"), "cubic_over_stopped_optimal": gain("cubic", "stopped_optimal"), "stopped_optimal_over_stopped": gain("stopped_optimal", "stopped") },
        "regime_map": map,
        "warnings": warnings,
        "depth_map": r.depth_scores.as_ref().map(|ds| {
            r.candidates.iter().zip(ds).map(|(c, d)| json!({
                "name": c.name,
                "psnr_db": sig(d.psnr_db),
                "ssim": sig(d.ssim),
                "worst_layer_psnr_db": sig(d.layers.iter().map(|l| l.row.psnr_db).fold(f64::INFINITY, f64::min)),
                "layers": d.layers.iter().map(|l| json!({"distance_m": distance_json(l.row.distance_m), "pixels": l.pixels, "psnr_db": sig(l.row.psnr_db), "ssim": sig(l.row.ssim)})).collect::<Vec<_>>(),
            })).collect::<Vec<_>>()
        }),
    })
}

/// Writes the study's files into `out`.
pub fn write_outputs(out: &Path, r: &StudyResult, summary: &Value) -> Result<()> {
    ensure_dir(out)?;
    let header = "design,distance_m,w20_waves,psnr_db,ssim\n";
    let line = |name: &str, q: &QualityRow| {
        format!(
            "{},{:.8e},{:.6},{:.4},{:.6}\n",
            name, q.distance_m, q.w20_waves, q.psnr_db, q.ssim
        )
    };
    let mut planar = String::from(header);
    for (c, sc) in r.candidates.iter().zip(&r.scored) {
        for s in sc {
            planar.push_str(&line(&c.name, &s.row));
        }
    }
    // with a depth map, edof.csv scores each layer of the scene over its own pixels
    let edof = match &r.depth_scores {
        Some(ds) => {
            write_text(&out.join("edof_planar.csv"), &planar)?;
            let mut t = String::from(header);
            for (c, d) in r.candidates.iter().zip(ds) {
                for l in &d.layers {
                    t.push_str(&line(&c.name, &l.row));
                }
            }
            t
        }
        None => planar,
    };
    let mut reg = String::from("design,full_well_e,read_noise_e,worst_psnr_db\n");
    for (i, fw, rn, w) in &r.regimes {
        reg.push_str(&format!("{},{fw},{rn},{w:.4}\n", r.candidates[*i].name));
    }
    let mut search = String::from("design,parameter,value,worst_psnr_db\n");
    for s in &r.search {
        search.push_str(&format!(
            "{},{},{:.6},{:.4}\n",
            s.kind, s.parameter, s.value, s.worst_psnr_db
        ));
    }
    write_text(&out.join("edof.csv"), &edof)?;
    write_text(&out.join("regimes.csv"), &reg)?;
    write_text(&out.join("optimisation.csv"), &search)?;
    let img = out.join("images");
    ensure_dir(&img)?;
    aperture_io::images::write_png16(&img.join("scene.png"), &r.frame.scene, 0.0, 1.0)?;
    for (c, sc) in r.candidates.iter().zip(&r.scored) {
        // the worst distance and the two ends of the range
        let worst = sc
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.row.psnr_db.total_cmp(&b.1.row.psnr_db))
            .map_or(0, |x| x.0);
        let mut picks = vec![("near", 0), ("far", sc.len() - 1), ("worst", worst)];
        picks.dedup_by_key(|p| p.1);
        for (tag, k) in picks {
            let base = format!("{}_{tag}", c.name);
            aperture_io::images::write_png16(
                &img.join(format!("{base}_measured.png")),
                &sc[k].measured,
                0.0,
                1.0,
            )?;
            aperture_io::images::write_png16(
                &img.join(format!("{base}_restored.png")),
                &sc[k].restored,
                0.0,
                1.0,
            )?;
        }
    }
    if let Some(ds) = &r.depth_scores {
        for (c, d) in r.candidates.iter().zip(ds) {
            aperture_io::images::write_png16(
                &img.join(format!("{}_depth_scene_measured.png", c.name)),
                &d.measured,
                0.0,
                1.0,
            )?;
            aperture_io::images::write_png16(
                &img.join(format!("{}_depth_scene_restored.png", c.name)),
                &d.restored,
                0.0,
                1.0,
            )?;
        }
    }
    write_json(&out.join("summary.json"), summary)?;
    Ok(())
}

/// `aperture edof`.
pub fn run(a: &EdofArgs, quiet: bool) -> Result<()> {
    let design = aperture_io::design::load(&a.design)?;
    let mut settings = design.edof.clone().unwrap_or_default();
    if let Some(p) = &a.scene {
        settings.scene = Some(p.clone());
    }
    if let Some(t) = &a.target {
        if !aperture_io::edof::TARGETS.contains(&t.as_str()) {
            bail!(
                "--target {t}: not a target; use one of {:?}",
                aperture_io::edof::TARGETS
            );
        }
        settings.scene = None;
        settings.target = t.clone();
    }
    let sys = &design.system;
    let sample_m = sys.spectrum.reference_m * sys.f_number / study_pixels(sys)?.0;
    let color = crate::color::mode(&a.color)?;
    let scene = load_scene(&settings, sample_m, color)?;
    let depth = match &a.depth {
        Some(p) => {
            let z = aperture_io::arrays::read_npy2(p)?;
            let full = match &settings.scene {
                Some(sp) => crate::color::read_one(sp, color, "edof")?.dim(),
                None => scene.dim(),
            };
            if z.dim() != full {
                bail!(
                    "--depth {}: shape {:?} does not match the scene's {:?}; give one depth (m) per scene pixel",
                    p.display(),
                    z.dim(),
                    full
                );
            }
            // the depth map cropped as the scene was
            Some(super::scenes::centre_crop(&z, scene.nrows(), scene.ncols()).0)
        }
        None => None,
    };
    let pb = if quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(1)
    };
    pb.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let r = study(&design, &settings, scene, depth, &pb)?;
    pb.finish_and_clear();
    let sum = summary(&design, &r);
    write_outputs(&a.out, &r, &sum)?;
    if a.json {
        crate::say!("{}", serde_json::to_string_pretty(&sum)?);
    } else {
        crate::say!(
            "EDOF study of {}: range {:.4}–{:.4} m (W20 {:+.2} … {:+.2} waves), focus {} m, {} distances",
            design.name,
            r.frame.near_m,
            r.frame.far_m,
            r.frame.camera.lens.w20_waves(r.frame.near_m),
            r.frame.camera.lens.w20_waves(r.frame.far_m),
            r.frame.camera.lens.focus_m,
            r.frame.distances_m.len()
        );
        for d in sum["designs"].as_array().into_iter().flatten() {
            crate::say!(
                "  {:<12} f/{:<6} worst PSNR {:>6.2} dB  SSIM {:.3}  {}",
                d["name"].as_str().unwrap_or(""),
                d["f_number"].as_f64().unwrap_or(f64::NAN),
                d["worst_psnr_db"].as_f64().unwrap_or(f64::NAN),
                d["worst_ssim"].as_f64().unwrap_or(f64::NAN),
                d["parameters"]
            );
        }
        crate::say!("gains (dB): {}", sum["gain_db"]);
        for w in sum["warnings"].as_array().into_iter().flatten() {
            eprintln!("warning: {}", w.as_str().unwrap_or(""));
        }
        crate::say!("wrote {}", a.out.join("summary.json").display());
    }
    Ok(())
}

/// What a search that ended on an end of its interval means, for the user.
fn search_edge_warning(c: &Candidate) -> Option<String> {
    let edge = c.parameters["search_edge"].as_str()?;
    Some(match (c.kind.as_str(), edge) {
        ("cubic", _) => format!(
            "cubic: the best alpha ({} waves) is the {edge} end of edof.cubic_alpha_waves; the optimum may lie beyond it: widen the interval",
            c.parameters["alpha_waves"]
        ),
        ("log_asphere", "upper") if c.parameters["span_cap_waves"].is_number() => format!(
            "log_asphere: the best designed half-range ({} waves) is the largest whose far end stays before infinity (W20(∞) = −{} waves); a design focusing beyond infinity is not searched",
            c.parameters["span_waves"], c.parameters["span_cap_waves"]
        ),
        ("log_asphere", _) => format!(
            "log_asphere: the best designed half-range ({} waves) is the {edge} end of edof.log_asphere_span_waves; the optimum may lie beyond it: widen the interval",
            c.parameters["span_waves"]
        ),
        ("stopped_optimal", "lower") => format!(
            "stopped_optimal: the open lens (f/{}) restores best; stopping down does not pay at this light level",
            c.parameters["f_number"]
        ),
        (kind, _) => format!(
            "{kind}: the best searched value is the {edge} end of its interval (f/{}); the optimum may lie beyond it",
            c.parameters["f_number"]
        ),
    })
}

/// An object distance for JSON, which has no infinity: the number, or the
/// string `"inf"` (what numpy's `float("inf")` reads).
fn distance_json(z: f64) -> Value {
    if z.is_finite() {
        json!(sig(z))
    } else {
        json!("inf")
    }
}

/// The pixel model of `summary.json`.
fn pixel_json(c: &StudyCamera) -> serde_json::Value {
    match c.pixel {
        DetectorPixel::Point => {
            json!({ "pixel": "point", "pitch_um": sig(c.sample_m() * 1e6), "pixels_per_lambda_n": c.padding, "note": "point samples of the optical image (no [detector] in the design)" })
        }
        DetectorPixel::Box { fill_factor } => {
            json!({ "pixel": "box", "pitch_um": sig(c.sample_m() * 1e6), "fill_factor": fill_factor, "pixels_per_lambda_n": sig(c.padding), "psf_samples_per_pixel": c.oversampling(c.lens.f_number), "note": "the optical image integrated over each pixel's active area (side pitch·√fill_factor), computed alias-free and sampled at the pixel centres" })
        }
    }
}
