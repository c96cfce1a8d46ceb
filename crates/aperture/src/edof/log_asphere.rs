//! Logarithmic asphere designed from an object-distance range (Chi & George,
//! Opt. Lett. 26, 875 (2001); Brady §10.2.2, eq. 10.10).
//!
//! The element makes the annulus at normalised radius ρ focus an object at
//! `z(ρ) = z_near + (z_far − z_near)·ρ²`. With the lens focused at `s`, an
//! object at `z` carries the defocus `W20(z) = K·(1/z − 1/s)` waves,
//! `K = D²/(8λ)` ([`crate::dof::w20_waves`]). The zone at ρ is in focus when
//! the added phase cancels that defocus locally, `dW/dρ = −2ρ·W20(z(ρ))`,
//! which integrates to
//!
//! `W(ρ) = a·ln(1 + b·ρ²) + c·ρ²`, with `a = −K/(z_far − z_near)`,
//! `b = (z_far − z_near)/z_near`, `c = K/s`,
//!
//! i.e. the project's [`PhaseTerm::LogAsphere`] plus a [`PhaseTerm::Defocus`]
//! (the paraxial thin-element form; the lens term is the pupil's own).

use crate::error::{require_positive, Error, Result};
use crate::pupil::PhaseTerm;

/// The two phase terms of a log asphere covering `[near_m, far_m]` for a lens
/// of focal length `focal_length_m` at f-number `f_number`, focused at
/// `focus_m` (may be infinite), at wavelength `wavelength_m`.
///
/// # Errors
/// [`Error::InvalidInput`] for non-positive values, `near_m ≥ far_m`, an
/// infinite far end, or a near end not beyond the focal length.
pub fn log_asphere_for_range(
    focal_length_m: f64,
    f_number: f64,
    wavelength_m: f64,
    focus_m: f64,
    near_m: f64,
    far_m: f64,
) -> Result<[PhaseTerm; 2]> {
    require_positive("focal_length_m", focal_length_m)?;
    require_positive("f_number", f_number)?;
    require_positive("wavelength_m", wavelength_m)?;
    require_positive("near_m", near_m)?;
    if focus_m.is_nan() || focus_m <= focal_length_m {
        return Err(Error::invalid(
            "focus_m",
            focus_m,
            "the lens must focus beyond its focal length (inf allowed)",
        ));
    }
    if near_m <= focal_length_m {
        return Err(Error::invalid(
            "near_m",
            near_m,
            "the near end must lie beyond the focal length",
        ));
    }
    if !(far_m.is_finite() && far_m > near_m) {
        return Err(Error::invalid(
            "far_m",
            far_m,
            "the far end must be finite and beyond the near end",
        ));
    }
    let d = focal_length_m / f_number;
    let k = d * d / (8.0 * wavelength_m);
    let span = far_m - near_m;
    Ok([
        PhaseTerm::LogAsphere {
            a_waves: -k / span,
            b: span / near_m,
        },
        PhaseTerm::Defocus {
            w20_waves: if focus_m.is_finite() {
                k / focus_m
            } else {
                0.0
            },
        },
    ])
}

/// The two phase terms of a Chi–George log asphere for a point at infinity:
/// the zone at normalised radius ρ focuses at the image distance
/// `d(ρ) = d_near + (d_far − d_near)·ρ²` behind a lens of focal length
/// `focal_length_m` and aperture radius `aperture_radius_m`.
///
/// The zone's local focal length is `d(ρ)`, so the total paraxial phase is
/// `W(ρ) = −(a²/λ)∫₀^ρ ρ'dρ'/d(ρ') = −(a²/(2λs))·ln(1 + s·ρ²/d_near)`,
/// `s = d_far − d_near` (Chi & George, Opt. Lett. 26, 875 (2001); Brady
/// §10.2.2, eq. 10.10). Removing the lens's own `−a²ρ²/(2λF)` leaves
/// `a_w·ln(1 + b·ρ²) + c·ρ²` with `a_w = −a²/(2λs)`, `b = s/d_near`,
/// `c = a²/(2λF)`: a [`PhaseTerm::LogAsphere`] and a [`PhaseTerm::Defocus`]
/// (positive extra defocus moves the focus away from the lens, as in
/// [`crate::propagation::hankel`]).
///
/// # Errors
/// [`Error::InvalidInput`] for non-positive values or `near_m ≥ far_m`.
pub fn log_asphere_for_image_range(
    focal_length_m: f64,
    aperture_radius_m: f64,
    wavelength_m: f64,
    near_m: f64,
    far_m: f64,
) -> Result<[PhaseTerm; 2]> {
    require_positive("focal_length_m", focal_length_m)?;
    require_positive("aperture_radius_m", aperture_radius_m)?;
    require_positive("wavelength_m", wavelength_m)?;
    require_positive("near_m", near_m)?;
    if !(far_m.is_finite() && far_m > near_m) {
        return Err(Error::invalid(
            "far_m",
            far_m,
            "the far end must be finite and beyond the near end",
        ));
    }
    let a2 = aperture_radius_m * aperture_radius_m;
    let span = far_m - near_m;
    Ok([
        PhaseTerm::LogAsphere {
            a_waves: -a2 / (2.0 * wavelength_m * span),
            b: span / near_m,
        },
        PhaseTerm::Defocus {
            w20_waves: a2 / (2.0 * wavelength_m * focal_length_m),
        },
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_zone_focuses_at_its_image_distance() {
        let (f, a, lam) = (0.32, 8e-3, 0.5e-6);
        let (d1, d2) = (0.31, 0.33);
        let terms = log_asphere_for_image_range(f, a, lam, d1, d2).unwrap();
        let w = |r: f64| terms.iter().map(|t| t.waves(r, 0.0)).sum::<f64>();
        for rho in [0.1f64, 0.4, 0.8, 1.0] {
            let h = 1e-6;
            let local = (w(rho + h) - w(rho - h)) / (2.0 * h) / (2.0 * rho);
            // extra defocus that moves the lens's focus F to d: a²/(2λ)·(1/F − 1/d)
            let d = d1 + (d2 - d1) * rho * rho;
            let want = a * a / (2.0 * lam) * (1.0 / f - 1.0 / d);
            assert!(
                (local - want).abs() < 1e-4 * want.abs().max(1.0),
                "ρ={rho}: {local} vs {want}"
            );
        }
        assert!(log_asphere_for_image_range(f, a, lam, d2, d1).is_err());
        assert!(log_asphere_for_image_range(f, -a, lam, d1, d2).is_err());
    }

    #[test]
    fn each_zone_cancels_the_defocus_of_its_object() {
        let (f, n, lam, s, z1, z2) = (0.05, 2.0, 550e-9, 3.25, 3.0, 3.5);
        let terms = log_asphere_for_range(f, n, lam, s, z1, z2).unwrap();
        for rho in [0.0f64, 0.3, 0.7, 1.0] {
            // local defocus of the element: (dW/dρ)/(2ρ), by a central difference
            let h = 1e-6;
            let w = |r: f64| terms.iter().map(|t| t.waves(r, 0.0)).sum::<f64>();
            let local = if rho == 0.0 {
                (w(h) - w(0.0)) / (h * h)
            } else {
                (w(rho + h) - w(rho - h)) / (2.0 * h) / (2.0 * rho)
            };
            let z = z1 + (z2 - z1) * rho * rho;
            let object = crate::dof::w20_waves(f, n, s, z, lam);
            assert!(
                (local + object).abs() < 1e-4,
                "ρ={rho}: element {local}, object {object}"
            );
        }
    }

    #[test]
    fn bad_ranges_are_refused() {
        assert!(log_asphere_for_range(0.05, 2.0, 550e-9, 3.0, 3.5, 3.0).is_err());
        assert!(log_asphere_for_range(0.05, 2.0, 550e-9, 3.0, 0.01, 3.0).is_err());
        assert!(log_asphere_for_range(0.05, 2.0, 550e-9, 3.0, 2.0, f64::INFINITY).is_err());
        assert!(log_asphere_for_range(0.05, 2.0, 550e-9, f64::INFINITY, 2.0, 3.0).is_ok());
    }
}
