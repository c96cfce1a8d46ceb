//! `dof`: thin-lens depth of field in air (Brady §10.2, eq. 10.3 with the
//! exact + F term): the hyperfocal distance H = F²/(N·C) + F, the near and
//! far limits when focused at a distance s, and the image-side depth of
//! focus ±N·C.

use crate::{WorkflowError, WorkflowResult};
use aperture::dof::{depth_of_focus_m, dof_limits, hyperfocal_m};
use serde::Serialize;

/// A lens and a circle of confusion; focus at `focus_m` (`None`: at the
/// hyperfocal distance; `f64::INFINITY` allowed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DofSpec {
    /// Focal length F, mm.
    pub focal_length_mm: f64,
    /// f-number N.
    pub f_number: f64,
    /// Circle of confusion C, µm.
    pub coc_um: f64,
    /// Focus distance, m.
    pub focus_m: Option<f64>,
}

/// The depth of field (the keys of `aperture dof --json`).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct DofResult {
    /// Focal length F, mm.
    pub focal_length_mm: f64,
    /// f-number N.
    pub f_number: f64,
    /// Circle of confusion C, µm.
    pub coc_um: f64,
    /// Focus distance s, m.
    pub focus_m: f64,
    /// Exact hyperfocal distance F²/(N·C) + F, m.
    pub hyperfocal_m: f64,
    /// The usual approximation F²/(N·C), m.
    pub hyperfocal_approx_m: f64,
    /// Near limit, m.
    pub near_m: f64,
    /// Far limit, m (`None`: infinity).
    pub far_m: Option<f64>,
    /// Far minus near, m (`None`: infinite).
    pub depth_of_field_m: Option<f64>,
    /// Image-side depth of focus 2·N·C, µm.
    pub depth_of_focus_um: f64,
}

/// The depth of field of a thin lens.
///
/// # Errors
/// A non-positive or non-finite F, N or C, or a focus distance not beyond F
/// (each naming the flag of `aperture dof`).
pub fn dof(spec: &DofSpec) -> WorkflowResult<DofResult> {
    for (name, v) in [
        ("--focal-length-mm", spec.focal_length_mm),
        ("--f-number", spec.f_number),
        ("--coc-um", spec.coc_um),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(WorkflowError::invalid(
                name,
                v,
                "must be a positive finite number",
            ));
        }
    }
    let f = spec.focal_length_mm * 1e-3;
    let c = spec.coc_um * 1e-6;
    let h = hyperfocal_m(f, spec.f_number, c);
    let s = spec.focus_m.unwrap_or(h);
    if s.is_nan() || s <= f {
        return Err(WorkflowError::invalid(
            "--focus-m",
            s,
            format!("the focus distance must lie beyond the focal length ({f} m), or be inf"),
        ));
    }
    let lim = dof_limits(f, spec.f_number, c, s);
    Ok(DofResult {
        focal_length_mm: spec.focal_length_mm,
        f_number: spec.f_number,
        coc_um: spec.coc_um,
        focus_m: s,
        hyperfocal_m: h,
        hyperfocal_approx_m: f * f / (spec.f_number * c),
        near_m: lim.near_m,
        far_m: lim.far_m,
        depth_of_field_m: lim.far_m.map(|x| x - lim.near_m),
        depth_of_focus_um: depth_of_focus_m(spec.f_number, c) * 1e6,
    })
}
