//! The image-space ray bundle of a field: how wide it is in direction
//! cosines, and so how much wider its PSF is on the flat image plane than
//! on axis.
//!
//! Near focus the field on the image plane `z = 0` is the Debye integral
//! over the bundle's directions, `U(x, y) ∝ ∬ P·exp(i2πW)·exp(i2π·n'(L·x +
//! M·y)/λ) dL dM` (Born & Wolf §8.8; Goodman §6.3), with `L, M` the x and y
//! direction cosines of the rays and `n'` the image-space index. With the
//! rays launched on a uniform grid of normalised entrance-pupil coordinates
//! `(ξ, η)`, the linear part of the map `(ξ, η) → (L, M)` sets the image
//! scale: a bundle whose `n'·L` spans `a_x·ξ` has its pattern laid out as
//! `1/a_x` along x. On axis `a_x = a_y` is the bundle's numerical
//! aperture. Off axis the bundle converges obliquely on the image plane and
//! narrows in direction cosines: for an exit pupil at distance `z'` seen at
//! the chief ray's angle θ', `∂L/∂ξ ∝ cos θ'/z'` and `∂M/∂η ∝ cos³θ'/z'`, the
//! familiar `1/cos θ'` sagittal and `1/cos³ θ'` tangential growth of an
//! off-axis PSF (two factors of cos θ' from the oblique distance and the
//! foreshortened pupil, one from the tilt of the plane to the chief ray).
//! The traced slopes include the lens's pupil aberrations and vignetting,
//! not just this idealisation.
//!
//! The slopes are least-squares fits of `n'·L` and `n'·M` over a grid of
//! traced rays; their nonlinear remainder (pupil distortion) is neglected.

use crate::error::{LensError, Result};
use crate::paraxial::FirstOrder;
use crate::prescription::Lens;
use crate::sampling::pixel_centre;
use crate::spot::{count, trace_points, traced_chief};

/// Samples across the pupil of the rays behind a slope fit.
const FIT_SAMPLES: usize = 33;

/// The linear extent of one field's image-space bundle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BundleSlopes {
    /// `∂(n'·L)/∂ξ`: the bundle's numerical aperture along x (sagittal).
    pub na_x: f64,
    /// `∂(n'·M)/∂η`: the bundle's numerical aperture along y (tangential).
    pub na_y: f64,
    /// Rays behind the fit.
    pub rays: usize,
}

/// Least-squares slopes of `n'·L` against ξ and of `n'·M` against η, each
/// fitted as `c₀ + c_ξ·ξ + c_η·η` over the field's valid rays on a
/// [`FIT_SAMPLES`]² grid inside the unit circle.
///
/// # Errors
/// The launcher's and the chief ray's errors; [`LensError::NoValidRays`]
/// when fewer than 3 rays reach the image.
pub fn bundle_slopes(
    lens: &Lens,
    fo: &FirstOrder,
    field_deg: f64,
    wavelength_nm: f64,
) -> Result<BundleSlopes> {
    let (tracer, launcher, _) = traced_chief(lens, fo, field_deg, wavelength_nm)?;
    let n = FIT_SAMPLES;
    let pupil: Vec<[f64; 2]> = (0..n * n)
        .map(|k| [pixel_centre(k % n, n), pixel_centre(k / n, n)])
        .filter(|q| q[0] * q[0] + q[1] * q[1] <= 1.0)
        .collect();
    let rays = trace_points(&tracer, &launcher, &pupil);
    let ni = tracer.n_image();
    // normal equations of the fit in (1, ξ, η), one right-hand side per cosine
    let mut g = [[0.0_f64; 3]; 3];
    let (mut bl, mut bm) = ([0.0_f64; 3], [0.0_f64; 3]);
    let mut used = 0usize;
    for r in rays.iter().filter(|r| r.status.is_valid()) {
        let v = [1.0, r.pupil[0], r.pupil[1]];
        for a in 0..3 {
            for b in 0..3 {
                g[a][b] += v[a] * v[b];
            }
            bl[a] += v[a] * ni * r.ray.d[0];
            bm[a] += v[a] * ni * r.ray.d[1];
        }
        used += 1;
    }
    let solved = (used >= 3)
        .then(|| Some((solve3(g, bl)?, solve3(g, bm)?)))
        .flatten();
    let Some((cl, cm)) = solved else {
        let c = count(&rays);
        return Err(LensError::NoValidRays {
            field_deg,
            wavelength_nm,
            missed: c.missed,
            tir: c.tir,
            clipped: c.clipped,
            first_surface: c.first_surface,
        });
    };
    Ok(BundleSlopes {
        na_x: cl[1],
        na_y: cm[2],
        rays: used,
    })
}

/// How much wider the field's PSF is on the image plane than the on-axis
/// layout, `[s_x, s_y] = [a_x(0)/a_x(θ), a_y(0)/a_y(θ)]` from
/// [`bundle_slopes`] at the field and on axis (both at `wavelength_nm`):
/// exactly `[1, 1]` on axis, so on-axis results keep the paraxial scale
/// `λN/Q` of the core. E.g. about `[1.06, 1.19]` for an idealised exit pupil
/// seen at θ' = 19° (`1/cos θ'`, `1/cos³ θ'`).
///
/// # Errors
/// As [`bundle_slopes`]; [`LensError::Paraxial`] when a slope is not
/// positive (a bundle folded over by vignetting or pupil aberration).
pub fn image_stretch(
    lens: &Lens,
    fo: &FirstOrder,
    field_deg: f64,
    wavelength_nm: f64,
) -> Result<[f64; 2]> {
    if field_deg == 0.0 {
        return Ok([1.0, 1.0]);
    }
    let axis = bundle_slopes(lens, fo, 0.0, wavelength_nm)?;
    let field = bundle_slopes(lens, fo, field_deg, wavelength_nm)?;
    let ratio = |a0: f64, a: f64| {
        let s = a0 / a;
        (s.is_finite() && s > 0.0).then_some(s)
    };
    match (ratio(axis.na_x, field.na_x), ratio(axis.na_y, field.na_y)) {
        (Some(sx), Some(sy)) => Ok([sx, sy]),
        _ => Err(LensError::Paraxial {
            what: "image-space ray bundle".into(),
            fix: format!(
                "at field {field_deg} deg the bundle's direction cosines do not grow across the \
                 pupil (slopes {:.4e}, {:.4e} against {:.4e}, {:.4e} on axis): check the \
                 vignetting and the stop of the prescription",
                field.na_x, field.na_y, axis.na_x, axis.na_y
            ),
        }),
    }
}

/// `x` with `g·x = b` (Cramer's rule; `None` when `g` is singular).
fn solve3(g: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(g);
    if d.abs() < 1e-300 || !d.is_finite() {
        return None;
    }
    let mut x = [0.0; 3];
    for (c, xc) in x.iter_mut().enumerate() {
        let mut m = g;
        for r in 0..3 {
            m[r][c] = b[r];
        }
        *xc = det(m) / d;
    }
    Some(x)
}
