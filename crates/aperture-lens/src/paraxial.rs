//! First-order (paraxial) optics by the y–nu trace.
//!
//! A paraxial ray is a height `y` at each surface and a slope `u` in each
//! space. At surface j (curvature c, index n before and n′ after) it refracts
//! as `n′u′ = nu − y·c·(n′ − n)` and transfers to the next surface as
//! `y₊ = y + t·u′` (Smith, *Modern Optical Engineering*, §3.5; Brady §10.4.1
//! uses the same matrices). The marginal ray starts at the edge of the
//! entrance pupil from the axial object point; the chief ray starts at the
//! largest field angle and crosses the centre of the stop. Their Lagrange
//! invariant is `H = n(ū·y − u·ȳ)`, the same in every space.

use crate::error::{LensError, LensWarning, Result};
use crate::prescription::{Lens, Object};

/// A paraxial ray: `y_mm[j]` at surface j, `u[0]` the slope in object
/// space and `u[j + 1]` the slope after surface j.
#[derive(Debug, Clone, PartialEq)]
pub struct ParaxialRay {
    /// Heights at the surfaces, mm.
    pub y_mm: Vec<f64>,
    /// Slopes (tangents), object space first.
    pub u: Vec<f64>,
}

/// The first-order properties of a lens at one wavelength.
#[derive(Debug, Clone, PartialEq)]
pub struct FirstOrder {
    /// Effective focal length `f = −y₁/(n′u′)` of a ray from infinity, mm.
    pub efl_mm: f64,
    /// Back focal length: last vertex to the rear focal point, mm.
    pub bfl_mm: f64,
    /// Working f-number `1/(2n′|u′|)` of the marginal ray (= EFL/EPD for an
    /// object at infinity).
    pub f_number: f64,
    /// Paraxial image of the object, from the last vertex, mm.
    pub image_distance_mm: f64,
    /// Entrance pupil position from the first vertex (+ towards the image), mm.
    pub entrance_pupil_position_mm: f64,
    /// Entrance pupil diameter, mm.
    pub entrance_pupil_diameter_mm: f64,
    /// Exit pupil position from the last vertex, mm (`None`: telecentric in
    /// image space, the exit pupil is at infinity).
    pub exit_pupil_position_mm: Option<f64>,
    /// Exit pupil diameter, mm (`None` when at infinity).
    pub exit_pupil_diameter_mm: Option<f64>,
    /// The marginal ray.
    pub marginal: ParaxialRay,
    /// The chief ray of the largest field angle (all zero with on-axis fields only).
    pub chief: ParaxialRay,
    /// Lagrange invariant `H = n(ū·y − u·ȳ)`, mm.
    pub lagrange_mm: f64,
    /// Indices: object space first, then after each surface.
    pub indices: Vec<f64>,
}

/// Traces a paraxial ray that meets the first surface at height `y1` with
/// object-space slope `u0`.
pub fn trace(lens: &Lens, n: &[f64], y1: f64, u0: f64) -> ParaxialRay {
    let k = lens.surfaces.len();
    let mut ray = ParaxialRay {
        y_mm: Vec::with_capacity(k),
        u: Vec::with_capacity(k + 1),
    };
    let (mut y, mut u) = (y1, u0);
    ray.u.push(u);
    for (j, s) in lens.surfaces.iter().enumerate() {
        ray.y_mm.push(y);
        u = (n[j] * u - y * s.curvature_per_mm * (n[j + 1] - n[j])) / n[j + 1];
        ray.u.push(u);
        y += s.thickness_mm * u;
    }
    ray
}

fn paraxial_error(what: &str, fix: &str) -> LensError {
    LensError::Paraxial {
        what: what.into(),
        fix: fix.into(),
    }
}

/// Entrance pupil position (from the first vertex): the object-space axis
/// crossing of the ray that passes through the centre of the stop. With the
/// rays A (y₁ = 0, u = 1) and B (y₁ = 1, u = 0) meeting the stop at `a`, `b`,
/// the stop-centred ray has `ȳ₁ = −ū·a/b`, so it crosses the axis at `a/b`.
fn entrance_pupil_position(lens: &Lens, n: &[f64]) -> Result<f64> {
    let a = trace(lens, n, 0.0, 1.0).y_mm[lens.stop];
    let b = trace(lens, n, 1.0, 0.0).y_mm[lens.stop];
    if b.abs() < 1e-12 {
        return Err(paraxial_error(
            "entrance pupil",
            "the stop is imaged to infinity in object space; move the stop",
        ));
    }
    Ok(a / b)
}

/// The first-order properties of `lens` at `wavelength_nm`.
///
/// # Errors
/// [`LensError::Paraxial`] for an afocal lens or a stop imaged to infinity.
pub fn first_order(lens: &Lens, wavelength_nm: f64) -> Result<FirstOrder> {
    let (n, _) = lens.indices(wavelength_nm);
    let k = lens.surfaces.len();
    let n_img = n[k];
    let inf_ray = trace(lens, &n, 1.0, 0.0);
    let u_inf = inf_ray.u[k];
    if u_inf.abs() < 1e-15 {
        return Err(paraxial_error(
            "focal length",
            "the lens is afocal (zero power); it has no focus",
        ));
    }
    let efl_mm = -1.0 / (n_img * u_inf);
    // height at the last vertex = y after transfer minus the last transfer
    let y_last = |r: &ParaxialRay| r.y_mm[k - 1];
    let bfl_mm = -y_last(&inf_ray) / u_inf;
    let z_ep = entrance_pupil_position(lens, &n)?;
    let h = lens.entrance_pupil_diameter_mm / 2.0;
    let (y1, u0) = match lens.object {
        Object::Infinite => (h, 0.0),
        Object::Finite(d) => {
            if (d + z_ep).abs() < 1e-12 {
                return Err(paraxial_error(
                    "marginal ray",
                    "the object lies in the entrance pupil",
                ));
            }
            let u = h / (d + z_ep);
            (u * d, u)
        }
    };
    let marginal = trace(lens, &n, y1, u0);
    let um = marginal.u[k];
    if um.abs() < 1e-15 {
        return Err(paraxial_error("image", "the object is imaged to infinity"));
    }
    let image_distance_mm = -y_last(&marginal) / um;
    let f_number = 1.0 / (2.0 * n_img * um.abs());
    let ub = lens.max_field_deg().to_radians().tan();
    let chief = trace(lens, &n, -ub * z_ep, ub);
    // unit chief ray for the exit pupil (defined even with on-axis fields only)
    let unit = trace(lens, &n, -z_ep, 1.0);
    let (exit_pupil_position_mm, exit_pupil_diameter_mm) = if unit.u[k].abs() < 1e-15 {
        (None, None)
    } else {
        let z = -y_last(&unit) / unit.u[k];
        (Some(z), Some(2.0 * (y_last(&marginal) + um * z).abs()))
    };
    let lagrange_mm = n[0] * (chief.u[0] * marginal.y_mm[0] - marginal.u[0] * chief.y_mm[0]);
    Ok(FirstOrder {
        efl_mm,
        bfl_mm,
        f_number,
        image_distance_mm,
        entrance_pupil_position_mm: z_ep,
        entrance_pupil_diameter_mm: lens.entrance_pupil_diameter_mm,
        exit_pupil_position_mm,
        exit_pupil_diameter_mm,
        marginal,
        chief,
        lagrange_mm,
        indices: n,
    })
}

/// Surfaces whose aperture the paraxial beam (|y| + |ȳ|) exceeds: the given
/// semi-diameter, or |R| (the edge of a hemisphere) when none is given.
pub fn aperture_warnings(lens: &Lens, fo: &FirstOrder) -> Vec<LensWarning> {
    let mut out = Vec::new();
    for (j, s) in lens.surfaces.iter().enumerate() {
        let height_mm = fo.marginal.y_mm[j].abs() + fo.chief.y_mm[j].abs();
        let limit = s.semi_diameter_mm.unwrap_or(s.radius_mm().abs());
        if height_mm > limit {
            out.push(LensWarning::ApertureExceeded {
                surface: j + 1,
                height_mm,
                semi_diameter_mm: limit,
            });
        }
    }
    out
}
