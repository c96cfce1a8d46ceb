//! Registration and superresolution.
//!
//! Shift convention of the Python API (scikit-image's): a shift `(dy, dx)`
//! is the translation that registers `moving` onto `reference`, so a frame
//! whose content moved by (+a, +b) pixels gives (−a, −b). The library
//! reports the content motion itself (`aperture::superres::registration`);
//! the sign is flipped here, at the boundary, and nowhere else.

use crate::arrays::{image, out2, stack, AnyArray};
use crate::errors::{compute, invalid, Failure};
use aperture::superres::registration::{phase_correlation, PhaseCorrelation};
use aperture::superres::Shift;
use aperture_workflows::superres::{
    run as superres_run, ForwardModel, LambdaRule, Method, Register, Shifts, SuperresSpec,
};
use numpy::PyArray2;
use pyo3::prelude::*;

/// register(reference, moving, upsample_factor=100, window=True, band_limit=0.6) -> (dy, dx)
///
/// Sub-pixel translation between two images by phase correlation, refined
/// by a matrix-multiply DFT on a 1/upsample_factor pixel grid
/// (Guizar-Sicairos, Thurman & Fienup, Opt. Lett. 33, 156 (2008)). Both
/// images have their mean removed and, with window=True, a separable Hann
/// window applied; band_limit keeps the cross-power spectrum inside that
/// fraction of Nyquist (1 = full band; 0.6 resists the aliasing of
/// undersampled frames). Shifts are circular, in (−n/2, n/2].
///
/// Returns (dy, dx) in scikit-image's convention: the shift that registers
/// `moving` onto `reference`; `moving` = `reference` shifted by (+a, +b)
/// gives (−a, −b), as skimage.registration.phase_cross_correlation. An
/// estimate that fails the reliability checks (a featureless frame, a low
/// or ambiguous correlation peak) emits a RuntimeWarning saying why.
///
/// Example:
///     >>> dy, dx = aperture.register(frame0, frame1)
#[pyfunction]
#[pyo3(signature = (reference, moving, upsample_factor=100, window=true, band_limit=0.6))]
pub fn register(
    py: Python<'_>,
    reference: AnyArray<'_>,
    moving: AnyArray<'_>,
    upsample_factor: usize,
    window: bool,
    band_limit: f64,
) -> PyResult<(f64, f64)> {
    let r = image("reference", &reference)?;
    let m = image("moving", &moving)?;
    if r.dim() != m.dim() {
        return Err(invalid(
            "moving",
            format!("shape {:?}", m.dim()),
            &format!("must have the reference's shape {:?}", r.dim()),
        )
        .into());
    }
    let opts = PhaseCorrelation {
        upsample: upsample_factor,
        hann_window: window,
        band_limit,
        ..Default::default()
    };
    let reg = compute(py, move || Ok(phase_correlation(&r, &m, opts)?))?;
    if !reg.reliable {
        let why = reg
            .issue
            .map(|i| format!("{i:?}"))
            .unwrap_or_else(|| "unknown".into());
        let msg = format!(
            "aperture.register: the estimate is unreliable ({why}; peak-to-noise {:.3}, second-peak ratio {:.3})",
            reg.peak_to_noise, reg.second_peak_ratio
        );
        let category = py.get_type::<pyo3::exceptions::PyRuntimeWarning>();
        PyErr::warn(
            py,
            &category,
            &std::ffi::CString::new(msg).unwrap_or_default(),
            1,
        )?;
    }
    Ok((-reg.shift_y_px, -reg.shift_x_px))
}

fn method(name: &str) -> Result<Method, Failure> {
    // Python spellings may use an underscore (`shift_add`)
    Method::from_name(&name.replace('_', "-")).ok_or_else(|| {
        let names: Vec<String> = Method::ALL
            .iter()
            .map(|m| format!("'{}'", m.name()))
            .collect();
        invalid(
            "method",
            format!("'{name}'"),
            &format!("use one of {}", names.join(", ")),
        )
    })
}

fn lambda_rule(name: &str) -> Result<LambdaRule, Failure> {
    match name {
        "gradient-prior" | "gradient_prior" => Ok(LambdaRule::GradientPrior),
        "discrepancy" => Ok(LambdaRule::Discrepancy),
        other => Err(invalid(
            "lambda_rule",
            format!("'{other}'"),
            "use 'gradient-prior' or 'discrepancy'",
        )),
    }
}

fn register_method(name: &str) -> Result<Register, Failure> {
    match name {
        "phase" => Ok(Register::Phase),
        "com" | "centre-of-mass" => Ok(Register::CentreOfMass),
        other => Err(invalid(
            "register",
            format!("'{other}'"),
            "use 'phase' or 'com' (centre of mass)",
        )),
    }
}

/// Known shifts `(k, 2)` in the Python convention, as the library's content motion.
fn known_shifts(a: &AnyArray<'_>, frames: usize) -> Result<Vec<Shift>, Failure> {
    let s = image("shifts", a)?;
    if s.dim() != (frames, 2) {
        return Err(invalid(
            "shifts",
            format!("shape {:?}", s.dim()),
            &format!("give one (dy, dx) row per frame: shape ({frames}, 2)"),
        ));
    }
    Ok(s.outer_iter()
        .map(|row| Shift::new(-row[1], -row[0]))
        .collect())
}

/// Summary JSON, image, shifts.
type Reconstruction = (String, Py<PyArray2<f64>>, Py<PyArray2<f64>>);

/// The native part of `aperture.superres`: returns the summary JSON, the
/// image and the shifts `(k, 2)` in the Python convention.
#[pyfunction]
#[pyo3(signature = (frames, scale, shifts=None, method="tikhonov", cutoff=None, fill_factor=1.0,
    sigma=None, lambda_=None, lambda_rule="gradient-prior", iterations=None, register="phase", truth=None))]
#[allow(clippy::too_many_arguments)]
pub fn superres_native(
    py: Python<'_>,
    frames: AnyArray<'_>,
    scale: usize,
    shifts: Option<AnyArray<'_>>,
    method: &str,
    cutoff: Option<f64>,
    fill_factor: f64,
    sigma: Option<f64>,
    lambda_: Option<f64>,
    lambda_rule: &str,
    iterations: Option<usize>,
    register: &str,
    truth: Option<AnyArray<'_>>,
) -> PyResult<Reconstruction> {
    let frames = stack("frames", &frames)?;
    let shifts = match &shifts {
        Some(a) => Shifts::Known(known_shifts(a, frames.len())?),
        None => Shifts::Register(register_method(register)?),
    };
    let truth = truth.map(|t| image("truth", &t)).transpose()?;
    if let Some(c) = cutoff {
        if !(c.is_finite() && c > 0.0) {
            return Err(invalid("cutoff", c, "the optical cutoff is in cycles per low-resolution pixel, > 0 (None: no optical blur)").into());
        }
    }
    let spec = SuperresSpec {
        frames,
        channels: None,
        scale,
        method: self::method(method)?,
        shifts,
        forward: ForwardModel {
            cutoff_cyc_per_lowres_px: cutoff,
            fill_factor,
        },
        sigma,
        lambda: lambda_,
        lambda_rule: self::lambda_rule(lambda_rule)?,
        iterations,
        flat_field: None,
        truth,
    };
    let r = compute(py, move || Ok(superres_run(&spec)?))?;
    let json = serde_json::to_string(&r).map_err(|e| Failure::Runtime(e.to_string()))?;
    let s = ndarray::Array2::from_shape_fn((r.shifts.len(), 2), |(i, c)| -r.shifts[i][1 - c]);
    Ok((json, out2(py, r.image), out2(py, s)))
}
