//! The study's fixed frame: the lens focused in the range, the object
//! distances, the pixels, the noise and the scene.

use super::ser::sig;
use super::EdofSpec;
use crate::{WorkflowError, WorkflowResult};
use aperture::dof::object_distance_for_w20_m;
use aperture::edof::study::{
    harmonic_focus_m, DetectorPixel, StudyCamera, StudyPrior, MIN_BOX_PADDING,
};
use aperture::imaging::formation::{assign_layers, FocusedLens, LayerSpec};
use aperture::noise::NoiseModel;
use aperture::system::System;
use aperture_io::edof::{EdofRange, EdofSettings};
use ndarray::Array2;

/// The study's fixed frame: lens, range, scene and noise.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Camera at the design f-number, focused in the range.
    pub camera: StudyCamera,
    /// Object distances, near to far (uniform in 1/z; with a depth map, the
    /// centres of its layers).
    pub distances_m: Vec<f64>,
    /// Near end of the range (m).
    pub near_m: f64,
    /// Far end (m), may be infinite.
    pub far_m: f64,
    /// The scene (full-well fractions).
    pub scene: Array2<f64>,
    /// The Wiener prior.
    pub prior: StudyPrior,
    /// The settings.
    pub settings: EdofSettings,
    /// The optics the designs share (ideal or a traced lens).
    pub optics: super::StudyOptics,
}

/// Object distances uniform in 1/z (diopters) from `near` to `far`
/// (inclusive): uniform steps of defocus, as `W20 = (D²/8)·(1/z − 1/s)` is
/// linear in 1/z ([`aperture::dof`]).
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

/// The pitch of the study's pixels on the image plane (m): `λ·N0/q`, with
/// `q` the pixels per `λ·N0` of [`study_pixels`] (the grid a generated
/// target is drawn on).
///
/// # Errors
/// As [`study_pixels`].
pub fn study_sample_m(sys: &System) -> WorkflowResult<f64> {
    Ok(sys.spectrum.reference_m * sys.f_number / study_pixels(sys)?.0)
}

/// The study's pixels: with a `[detector]`, box pixels of its pitch and
/// fill factor, i.e. `λ·N0/pitch` pixels per `λ·N0` (the `[sampling]`
/// padding then only matters to the other commands); without one, point
/// samples of `λ·N0/Q`. Returns (pixels per `λ·N0`, pixel model).
///
/// # Errors
/// [`WorkflowError::InvalidSpec`] naming `detector.pixel_pitch_um` for a
/// pitch outside `λ·N/16 … 10·λ·N`.
pub fn study_pixels(sys: &System) -> WorkflowResult<(f64, DetectorPixel)> {
    match &sys.detector {
        Some(d) => {
            let lambda_n = sys.spectrum.reference_m * sys.f_number;
            let q = lambda_n / d.pixel_pitch_m;
            if !(MIN_BOX_PADDING..=16.0).contains(&q) {
                return Err(WorkflowError::invalid(
                    "detector.pixel_pitch_um",
                    sig(d.pixel_pitch_m * 1e6),
                    format!(
                        "the EDOF study takes pixels from λ·N/16 = {:.4} µm to 10·λ·N = {:.3} µm at this lens; change the pitch or remove [detector] to point-sample at λ·N/Q",
                        lambda_n / 16.0 * 1e6,
                        lambda_n / MIN_BOX_PADDING * 1e6
                    ),
                ));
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

/// The range `(focus, near, far)` of the settings (or of the depth map's
/// extent), in metres.
fn range_of(spec: &EdofSpec) -> WorkflowResult<(f64, f64, f64)> {
    let sys = &spec.design.system;
    let settings = &spec.settings;
    let (f, n0, lam) = (sys.focal_length_m, sys.f_number, sys.spectrum.reference_m);
    let range = match &spec.depth {
        Some(z) if z.far_m() > z.near_m() => EdofRange::Distances {
            near_m: z.near_m(),
            far_m: z.far_m(),
        },
        Some(z) => {
            return Err(WorkflowError::invalid(
                "--depth",
                format!("every pixel at {} m", z.near_m()),
                "a depth map needs at least two distances (use the planar study instead)",
            ))
        }
        None => settings.range,
    };
    match range {
        EdofRange::Distances { near_m, far_m } => {
            let focus = settings
                .focus_m
                .unwrap_or_else(|| harmonic_focus_m(near_m, far_m));
            Ok((focus, near_m, far_m))
        }
        EdofRange::W20 { waves } => {
            let focus = settings.focus_m.unwrap_or(2.0);
            let near = object_distance_for_w20_m(f, n0, focus, waves * lam).ok_or_else(|| {
                WorkflowError::invalid(
                    "edof.w20_range_waves",
                    waves,
                    "no object distance has that defocus",
                )
            })?;
            let far = object_distance_for_w20_m(f, n0, focus, -waves * lam).ok_or_else(|| {
                WorkflowError::invalid(
                    "edof.w20_range_waves",
                    waves,
                    format!("at a {focus} m focus a defocus of −{waves} waves lies beyond infinity; lower w20_range_waves or move edof.focus_m nearer"),
                )
            })?;
            Ok((focus, near, far))
        }
    }
}

impl Frame {
    /// The frame of `spec`.
    ///
    /// # Errors
    /// [`WorkflowError::InvalidSpec`] for a polychromatic design, a range
    /// that no distance reaches or whose near end is not beyond the focal
    /// length, a depth map at one distance, or a detector pitch the study
    /// cannot take; the core's errors for a bad noise model or camera.
    pub fn new(spec: &EdofSpec) -> WorkflowResult<Frame> {
        let sys = &spec.design.system;
        let settings = &spec.settings;
        if !sys.spectrum.is_mono() {
            return Err(WorkflowError::invalid(
                "optics",
                format!("{} (a spectrum)", spec.design.name),
                "the EDOF study is monochromatic; give optics.wavelength_nm (one wavelength)",
            ));
        }
        let (f, n0, lam) = (sys.focal_length_m, sys.f_number, sys.spectrum.reference_m);
        let (focus, near, far) = range_of(spec)?;
        if near <= f * 1.01 {
            return Err(WorkflowError::invalid(
                "edof near end",
                format!("{near} m"),
                format!("not beyond the focal length {f} m; move the range farther"),
            ));
        }
        let lens = FocusedLens::new(f, n0, focus, lam);
        let noise = NoiseModel::new(
            settings.full_well_e,
            settings.read_noise_e,
            settings.bits,
            settings.seed,
        )?;
        let (padding, pixel) = study_pixels(sys)?;
        let camera = StudyCamera::new(lens, sys.sampling.pupil_samples, padding, noise)
            .with_pixel(pixel)
            .with_precision(sys.sampling.precision);
        camera.validate()?;
        let distances_m = match &spec.depth {
            // the layers of the map: evenly spaced in 1/z over its range (near to far)
            Some(z) => {
                let layers = LayerSpec::EvenDiopters {
                    count: settings.distances,
                };
                let mut d = assign_layers(z.distances_m(), &layers)?.distances_m;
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
            scene: spec.scene.clone(),
            prior: spec.prior,
            settings: settings.clone(),
            optics: spec.optics.clone(),
        })
    }
}
