//! `lens`: a traced lens prescription — first order, Seidel sums, real-ray
//! spots per field and wavelength, ray fans, the layout's rays, and the
//! wavefront at the exit pupil fed to the core's FFT PSF and MTF (the OPD
//! map becomes a user phase map of a clear circular pupil, so the lens is a
//! design like any other from there on).
//!
//! Spots are traced with the uniform or hexapolar sampling of
//! [`aperture_lens::sampling`]; `rays` is the number of samples across the
//! pupil diameter (hexapolar: `rays/2` rings). The OPD, PSF and MTF are those
//! of the first field angle at the primary wavelength, referred to the chief
//! ray at the prescription's image plane (piston removed, tilt kept).

use crate::psf::MtfRow;
use crate::table::{header, sig};
use crate::{WorkflowError, WorkflowResult};
use aperture::otf::mtf_of_psf;
use aperture::psf::{check_system_sampling, system_psf, Psf};
use aperture::pupil::{PhaseTerm, Pupil};
use aperture::system::System;
use aperture_io::lens::LensDesign;
use aperture_lens::opd::{marechal_strehl, opd_map};
use aperture_lens::paraxial::{aperture_warnings, first_order, FirstOrder};
use aperture_lens::sampling::Sampling;
use aperture_lens::scale::airy_radius_um;
use aperture_lens::seidel::{seidel, wavefront_coefficients, SeidelSums};
use aperture_lens::spot::{ray_fan, Bundle, RayFan};
use aperture_lens::trace::Tracer;
use ndarray::Array2;
use serde::Serialize;

/// How the entrance pupil is sampled for the spots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum PupilSampling {
    /// A square grid of `rays` × `rays` cut to the unit circle.
    Uniform,
    /// The centre and `rays/2` rings of 6i points.
    Hexapolar,
}

/// What to compute.
#[derive(Debug, Clone)]
pub struct LensSpec {
    /// The validated design.
    pub design: LensDesign,
    /// Samples across the pupil diameter (≥ 3).
    pub rays: usize,
    /// Sampling of the spots.
    pub sampling: PupilSampling,
    /// Samples across the OPD map and the FFT pupil (8..=2048); `None`:
    /// chosen ([`crate::lens_imaging::resolve_opd_samples`]).
    pub opd_samples: Option<usize>,
    /// Zero-padding Q of the PSF (image sample λN/Q).
    pub padding: f64,
}

/// A pupil's position and size.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct PupilSummary {
    /// From the first vertex (entrance) or the last vertex (exit), mm.
    pub position_mm: f64,
    /// Diameter, mm.
    pub diameter_mm: f64,
}

/// Seidel sums in mm, as the JSON names them.
#[derive(Debug, Clone, Copy, Serialize)]
#[allow(non_snake_case)]
pub struct SeidelRow {
    /// Spherical.
    pub S1: f64,
    /// Coma.
    pub S2: f64,
    /// Astigmatism.
    pub S3: f64,
    /// Petzval.
    pub S4: f64,
    /// Distortion.
    pub S5: f64,
}

impl From<SeidelSums> for SeidelRow {
    fn from(s: SeidelSums) -> Self {
        SeidelRow {
            S1: sig(s.s1),
            S2: sig(s.s2),
            S3: sig(s.s3),
            S4: sig(s.s4),
            S5: sig(s.s5),
        }
    }
}

/// Totals and per-surface Seidel sums.
#[derive(Debug, Clone, Serialize)]
pub struct SeidelSummary {
    /// The totals.
    #[serde(flatten)]
    pub total: SeidelRow,
    /// One row per surface.
    pub per_surface: Vec<SeidelRow>,
}

/// W040 … W311 in waves at the primary wavelength.
#[derive(Debug, Clone, Copy, Serialize)]
#[allow(non_snake_case)]
pub struct WavefrontWaves {
    /// S-I/8λ.
    pub W040: f64,
    /// S-II/2λ.
    pub W131: f64,
    /// S-III/2λ.
    pub W222: f64,
    /// (S-III + S-IV)/4λ.
    pub W220: f64,
    /// S-V/2λ.
    pub W311: f64,
}

/// One spot: RMS and GEO radii (µm) about the centroid at the prescription's
/// image plane, about the chief ray, and at the RMS best focus.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SpotRow {
    /// Field angle, degrees.
    pub field_deg: f64,
    /// Wavelength, nm.
    pub wavelength_nm: f64,
    /// RMS radius about the centroid.
    pub rms_um: f64,
    /// GEO radius about the centroid.
    pub geo_um: f64,
    /// RMS radius about the chief ray.
    pub rms_chief_um: f64,
    /// GEO radius about the chief ray.
    pub geo_chief_um: f64,
    /// RMS radius about the centroid at the best focus.
    pub rms_best_um: f64,
    /// Best focus from the image plane, mm.
    pub best_focus_shift_mm: f64,
    /// Chief ray height at the image plane, mm.
    pub chief_height_mm: f64,
    /// Rays that reached the image.
    pub rays: usize,
    /// Rays lost (missed, TIR, clipped).
    pub lost: usize,
}

/// The wavefront and its Strehl ratios.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct OpdSummary {
    /// Field of the map, degrees.
    pub field_deg: f64,
    /// Wavelength, nm.
    pub wavelength_nm: f64,
    /// Samples across.
    pub samples: usize,
    /// RMS OPD, waves.
    pub rms_waves: f64,
    /// Peak to valley, waves.
    pub pv_waves: f64,
    /// `|⟨exp(i2πW)⟩|²` over the pupil samples.
    pub strehl: f64,
    /// Maréchal's `exp(−(2πσ)²)`.
    pub marechal_strehl: f64,
    /// Strehl ratio of the FFT PSF (the core's); `None` when the wavefront
    /// is too strong for a PSF (see [`LensResult::psf`]).
    pub psf_strehl: Option<f64>,
    /// Always false: tilt is kept (the chief ray is the reference).
    pub tilt_removed: bool,
}

/// One plane of the through-focus scan.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct FocusRow {
    /// Focus shift from the image plane, mm (+ away from the lens).
    pub shift_mm: f64,
    /// RMS spot radius about the centroid, µm.
    pub rms_um: f64,
    /// Strehl ratio from the OPD referred to the chief ray at that plane.
    pub strehl: f64,
}

/// `summary.json` of `aperture lens`.
#[derive(Debug, Clone, Serialize)]
pub struct LensSummary {
    /// Design name.
    pub name: String,
    /// Effective focal length, mm.
    pub efl_mm: f64,
    /// Back focal length, mm.
    pub bfl_mm: f64,
    /// Working f-number.
    pub f_number: f64,
    /// Distance from the last vertex to the image plane used, mm.
    pub image_distance_mm: f64,
    /// Primary wavelength, nm.
    pub primary_wavelength_nm: f64,
    /// Entrance pupil.
    pub entrance_pupil: PupilSummary,
    /// Exit pupil (none when at infinity).
    pub exit_pupil: Option<PupilSummary>,
    /// Seidel sums, mm.
    pub seidel: SeidelSummary,
    /// Wavefront coefficients, waves.
    pub wavefront_waves: WavefrontWaves,
    /// Sampling of the spots.
    pub sampling: PupilSampling,
    /// Samples across the pupil.
    pub rays_across: usize,
    /// Spots per field and wavelength.
    pub spots: Vec<SpotRow>,
    /// Airy radius 1.21967·λN at the primary wavelength, µm.
    pub airy_radius_um: f64,
    /// The wavefront.
    pub opd: OpdSummary,
    /// Through focus, first field at the primary wavelength: 21 planes over
    /// the best focus ± 4λN².
    pub through_focus: Vec<FocusRow>,
    /// Warnings (wavelength ranges, apertures, lost rays).
    pub warnings: Vec<String>,
}

/// Spot points relative to the chief ray, µm, for the figure.
#[derive(Debug, Clone)]
pub struct SpotPoints {
    /// Field angle, degrees.
    pub field_deg: f64,
    /// Wavelength, nm.
    pub wavelength_nm: f64,
    /// `(x, y)` of each valid ray minus the chief ray, µm.
    pub points_um: Vec<[f64; 2]>,
}

/// Everything `aperture lens` shows and writes.
#[derive(Debug, Clone)]
pub struct LensResult {
    /// `summary.json`.
    pub summary: LensSummary,
    /// The spots, for `spots.svg`.
    pub spot_points: Vec<SpotPoints>,
    /// The ray fans at the primary wavelength, one per field.
    pub fans: Vec<RayFan>,
    /// Meridional rays per field, `(z, y)` points from the object side to the
    /// image, mm, for `layout.svg`; with the field angle.
    pub layout_rays: Vec<(f64, Vec<[f64; 2]>)>,
    /// The OPD map, waves, `[y][x]` (0 outside the pupil).
    pub opd_waves: Array2<f64>,
    /// The PSF of the first field at the primary wavelength; `None` (with a
    /// warning) when the automatic OPD sampling cannot resolve the wavefront
    /// within [`crate::lens_imaging::MAX_OPD_SAMPLES`] (an image plane far
    /// from focus, a lens far from diffraction-limited): the rays' results
    /// stand without it.
    pub psf: Option<Psf>,
    /// Rows of `mtf.csv` (none without a PSF).
    pub mtf_rows: Vec<MtfRow>,
}

impl LensResult {
    /// The text of `mtf.csv`.
    pub fn mtf_csv(&self) -> String {
        let h = header(&[
            "freq_cyc_per_mm",
            "freq_norm",
            "mtf_x",
            "mtf_y",
            "mtf_radial",
        ]);
        crate::table::csv(&h, &self.mtf_rows)
    }
}

fn check_spec(spec: &LensSpec) -> WorkflowResult<()> {
    if !(3..=4096).contains(&spec.rays) {
        return Err(WorkflowError::invalid(
            "--rays",
            spec.rays,
            "use 3..=4096 samples across the pupil",
        ));
    }
    crate::lens_imaging::check_opd_samples(spec.opd_samples)
}

fn sampling_of(spec: &LensSpec) -> Sampling {
    match spec.sampling {
        PupilSampling::Uniform => Sampling::Uniform(spec.rays),
        PupilSampling::Hexapolar => Sampling::Hexapolar((spec.rays / 2).max(1)),
    }
}

/// The warnings of a prescription before any ray is traced: those of its
/// aperture at first order `fo` ([`aperture_warnings`]), then the glass
/// index warnings of each wavelength, in the lens's wavelength order (not
/// deduplicated; `aperture validate` lists them as they come).
pub fn prescription_warnings(
    lens: &aperture_lens::prescription::Lens,
    fo: &FirstOrder,
) -> Vec<String> {
    let mut warnings: Vec<String> = aperture_warnings(lens, fo)
        .iter()
        .map(ToString::to_string)
        .collect();
    for w in &lens.wavelengths_nm {
        warnings.extend(lens.indices(*w).1.iter().map(ToString::to_string));
    }
    warnings
}

/// Traces a lens design: see the module docs.
///
/// # Errors
/// Paraxial or tracing errors of the lens, an undersampled OPD at the
/// requested `opd_samples` (raise it, or leave it out), out-of-range spec
/// values.
pub fn run(spec: &LensSpec) -> WorkflowResult<LensResult> {
    check_spec(spec)?;
    let lens = &spec.design.lens;
    let lam = lens.primary_wavelength_nm;
    let fo = first_order(lens, lam)?;
    let mut warnings = prescription_warnings(lens, &fo);
    warnings.dedup();
    let pupil = sampling_of(spec).points();
    let mut spots = Vec::new();
    let mut spot_points = Vec::new();
    for &field in &lens.field_angles_deg {
        for &w in &lens.wavelengths_nm {
            let b = Bundle::trace_with(lens, &fo, field, w, &pupil)?;
            warnings.extend(b.warning().map(|x| x.to_string()));
            spots.push(spot_row(&b));
            let c = b.chief.p;
            spot_points.push(SpotPoints {
                field_deg: field,
                wavelength_nm: w,
                points_um: b
                    .rays
                    .iter()
                    .filter(|r| r.status.is_valid())
                    .map(|r| [(r.ray.p[0] - c[0]) * 1e3, (r.ray.p[1] - c[1]) * 1e3])
                    .collect(),
            });
        }
    }
    let fans = lens
        .field_angles_deg
        .iter()
        .map(|&f| ray_fan(lens, &fo, f, lam, 41))
        .collect::<Result<Vec<_>, _>>()?;
    let layout_rays = layout_rays(lens, &fo)?;
    let through_focus = focus_scan(lens, &fo, &pupil)?;
    let best_focus_mm = spots
        .iter()
        .find(|s| s.field_deg == lens.field_angles_deg[0] && s.wavelength_nm == lam)
        .map(|s| s.best_focus_shift_mm);
    let (opd, opd_waves, psf) = wavefront(spec, &fo, best_focus_mm, &mut warnings)?;
    let mtf_rows = psf.as_ref().map(mtf_rows).unwrap_or_default();
    let st = seidel(lens, &fo);
    let w = wavefront_coefficients(&st.total, lam);
    let summary = LensSummary {
        name: spec.design.name.clone(),
        efl_mm: sig(fo.efl_mm),
        bfl_mm: sig(fo.bfl_mm),
        f_number: sig(fo.f_number),
        image_distance_mm: sig(lens.surfaces[lens.surfaces.len() - 1].thickness_mm),
        primary_wavelength_nm: lam,
        entrance_pupil: PupilSummary {
            position_mm: sig(fo.entrance_pupil_position_mm),
            diameter_mm: sig(fo.entrance_pupil_diameter_mm),
        },
        exit_pupil: fo
            .exit_pupil_position_mm
            .zip(fo.exit_pupil_diameter_mm)
            .map(|(p, d)| PupilSummary {
                position_mm: sig(p),
                diameter_mm: sig(d),
            }),
        seidel: SeidelSummary {
            total: st.total.into(),
            per_surface: st.per_surface.iter().map(|s| (*s).into()).collect(),
        },
        wavefront_waves: WavefrontWaves {
            W040: sig(w.w040),
            W131: sig(w.w131),
            W222: sig(w.w222),
            W220: sig(w.w220),
            W311: sig(w.w311),
        },
        sampling: spec.sampling,
        rays_across: spec.rays,
        spots,
        airy_radius_um: sig(airy_radius_um(lam, fo.f_number)),
        opd: OpdSummary {
            psf_strehl: psf.as_ref().map(|p| sig(p.strehl)),
            ..opd
        },
        through_focus,
        warnings,
    };
    Ok(LensResult {
        summary,
        spot_points,
        fans,
        layout_rays,
        opd_waves,
        psf,
        mtf_rows,
    })
}

/// The rows of `mtf.csv` of `psf`.
fn mtf_rows(psf: &Psf) -> Vec<MtfRow> {
    let mtf = mtf_of_psf(psf);
    let sl = mtf.slices();
    (0..sl.freq_cyc_per_m.len())
        .map(|k| MtfRow {
            freq_cyc_per_mm: sl.freq_cyc_per_m[k] * 1e-3,
            freq_norm: sl.freq_norm[k],
            mtf_x: sl.x[k],
            mtf_y: sl.y[k],
            mtf_radial: sl.radial[k],
            pixel: None,
        })
        .collect()
}

fn spot_row(b: &Bundle) -> SpotRow {
    let s = b.spot();
    SpotRow {
        field_deg: b.field_deg,
        wavelength_nm: b.wavelength_nm,
        rms_um: sig(s.rms_um),
        geo_um: sig(s.geo_um),
        rms_chief_um: sig(s.rms_chief_um),
        geo_chief_um: sig(s.geo_chief_um),
        rms_best_um: sig(s.rms_best_um),
        best_focus_shift_mm: sig(s.best_focus_shift_mm),
        chief_height_mm: sig(s.chief_mm[1]),
        rays: s.rays,
        lost: b.counts.traced - b.counts.valid,
    }
}

/// Five meridional rays per field (pupil y = −1, −0.5, 0, 0.5, 1) at the
/// primary wavelength, from one entrance-pupil radius before the first
/// vertex to the image.
fn layout_rays(
    lens: &aperture_lens::prescription::Lens,
    fo: &FirstOrder,
) -> WorkflowResult<Vec<(f64, Vec<[f64; 2]>)>> {
    let lam = lens.primary_wavelength_nm;
    let tracer = Tracer::new(lens, lam);
    let mut out = Vec::new();
    for &field in &lens.field_angles_deg {
        let l = aperture_lens::launch::Launcher::for_lens(lens, fo, &tracer, field)?;
        for py in [-1.0, -0.5, 0.0, 0.5, 1.0] {
            let mut r = l.ray(0.0, py);
            // start the drawing a little before the first vertex
            let back = (r.p[2] + 0.25 * lens.entrance_pupil_diameter_mm) / r.d[2];
            for i in 0..3 {
                r.p[i] -= back * r.d[i];
            }
            let (pts, _) = tracer.path(r);
            out.push((field, pts.iter().map(|p| [p[2], p[1]]).collect()));
        }
    }
    Ok(out)
}

/// RMS spot and OPD Strehl over the RMS best focus ± 4λN² (21 planes).
fn focus_scan(
    lens: &aperture_lens::prescription::Lens,
    fo: &FirstOrder,
    pupil: &[[f64; 2]],
) -> WorkflowResult<Vec<FocusRow>> {
    let (field, lam) = (lens.field_angles_deg[0], lens.primary_wavelength_nm);
    let b = Bundle::trace_with(lens, fo, field, lam, pupil)?;
    let best = b.spot().best_focus_shift_mm;
    let half = 4.0 * lam * 1e-6 * fo.f_number * fo.f_number;
    let shifts: Vec<f64> = (0..21)
        .map(|k| best - half + 2.0 * half * k as f64 / 20.0)
        .collect();
    let rms = b.through_focus_rms_um(&shifts);
    shifts
        .iter()
        .zip(rms)
        .map(|(&dz, r)| {
            let m = opd_map(lens, fo, field, lam, 64, dz)?;
            Ok(FocusRow {
                shift_mm: sig(dz),
                rms_um: sig(r),
                strehl: sig(m.strehl()),
            })
        })
        .collect()
}

/// The OPD of the first field at the primary wavelength, and its FFT PSF,
/// on the OPD sampling of `spec` or the one chosen to resolve it; when the
/// chosen one cannot (more than the maximum), the map at the last sampling
/// tried, no PSF and a warning (naming the spots' best focus, mm from the
/// image plane).
fn wavefront(
    spec: &LensSpec,
    fo: &FirstOrder,
    best_focus_mm: Option<f64>,
    warnings: &mut Vec<String>,
) -> WorkflowResult<(OpdSummary, Array2<f64>, Option<Psf>)> {
    let lens = &spec.design.lens;
    let (field, lam) = (lens.field_angles_deg[0], lens.primary_wavelength_nm);
    let what = format!("{} at {field}° and {lam} nm", spec.design.name);
    let resolved = crate::lens_imaging::resolve_or_give_up(spec.opd_samples, &what, |n| {
        let map = opd_map(lens, fo, field, lam, n, 0.0)?;
        let pupil = Pupil::circle().with(PhaseTerm::Map(crate::lens_imaging::phase_map(&map)));
        let sys = System::new(
            lam * 1e-9,
            fo.efl_mm.abs() * 1e-3,
            fo.f_number,
            pupil,
            n,
            spec.padding,
        );
        Ok(check_system_sampling(&sys, 0.0).map(|()| (map, sys)))
    })?;
    let (map, n, psf) = match resolved {
        Ok(((map, sys), n)) => (map, n, Some(system_psf(&sys, 0.0)?)),
        Err(u) => {
            warnings.push(format!(
                "no PSF or MTF: {}: check that the image plane is near focus{}; the spots, \
                 fans, Seidel sums and the OPD map at {} samples stand",
                u.explain(&what),
                best_focus_mm.map_or(String::new(), |b| format!(
                    " (the RMS best focus is {b:+.4} mm from it, + away from the lens)"
                )),
                u.samples
            ));
            (
                opd_map(lens, fo, field, lam, u.samples, 0.0)?,
                u.samples,
                None,
            )
        }
    };
    let data = Array2::from_shape_vec((n, n), map.waves.clone()).expect("n × n samples");
    let opd = OpdSummary {
        field_deg: field,
        wavelength_nm: lam,
        samples: n,
        rms_waves: sig(map.rms_waves),
        pv_waves: sig(map.pv_waves),
        strehl: sig(map.strehl()),
        marechal_strehl: sig(marechal_strehl(map.rms_waves)),
        psf_strehl: None,
        tilt_removed: false,
    };
    Ok((opd, data, psf))
}
