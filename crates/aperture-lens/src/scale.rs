//! Brady's lens-scale law (§10.4.1, Figs. 10.23–10.24): geometric blur grows
//! with the scale of a lens, the diffraction spot does not.
//!
//! Scaling every length of a lens by s scales every ray's transverse error by
//! s at a fixed f-number, while the Airy radius `1.21967·λ·N` (first dark
//! ring, Born & Wolf §8.5.2) depends on N only. The crossover f-number N*
//! where the RMS spot equals the Airy radius therefore grows with s; for a
//! lens limited by third-order spherical aberration the RMS spot goes as
//! `s·N⁻³`, so `N* ∝ s^(1/4)`; Lohmann's empirical rule (Lohmann, Optik 1989,
//! quoted by Brady) is `N* ∝ s^(1/3)`.

use crate::error::Result;
use crate::opd::opd_map;
use crate::paraxial::first_order;
use crate::prescription::Lens;
use crate::sampling::Sampling;
use crate::spot::Bundle;

/// Airy radius to the first dark ring, µm: `1.21967·λ·N`.
pub fn airy_radius_um(wavelength_nm: f64, f_number: f64) -> f64 {
    1.219_67 * wavelength_nm * 1e-3 * f_number
}

/// One lens-scale point: the lens scaled by `scale`, stopped to `f_number`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalePoint {
    /// Scale factor s.
    pub scale: f64,
    /// Working f-number N (entrance pupil = EFL/N).
    pub f_number: f64,
    /// RMS spot radius about the centroid at the RMS best focus, µm.
    pub rms_best_um: f64,
    /// Airy radius, µm.
    pub airy_radius_um: f64,
    /// Strehl ratio from the OPD referred to the RMS best focus (meaningful
    /// only when `opd_resolved`).
    pub strehl: f64,
    /// Samples across the OPD map actually used (grown from the requested
    /// number until the map is resolved, at most [`MAX_OPD_SAMPLES`]).
    pub opd_samples: usize,
    /// Largest OPD step between neighbouring samples, waves.
    pub max_step_waves: f64,
    /// True when that step is at most 0.5 wave (phase step ≤ π).
    pub opd_resolved: bool,
}

/// The most samples across the OPD map that [`scale_point`] grows to.
pub const MAX_OPD_SAMPLES: usize = 512;

/// Scales `lens` by `scale`, sets its entrance pupil to EFL/`f_number`, and
/// measures the RMS best-focus spot (uniform `rays` × `rays` sampling) and
/// the Strehl ratio (OPD on an `opd_samples`² grid, doubled up to
/// [`MAX_OPD_SAMPLES`] while a step between samples exceeds half a wave;
/// a map still unresolved there is flagged, `opd_resolved = false`) at
/// `field_deg` and the primary wavelength.
///
/// # Errors
/// The paraxial and tracing errors of the scaled lens.
pub fn scale_point(
    lens: &Lens,
    scale: f64,
    f_number: f64,
    field_deg: f64,
    rays: usize,
    opd_samples: usize,
) -> Result<ScalePoint> {
    let lam = lens.primary_wavelength_nm;
    let scaled = lens.scaled(scale);
    let efl = first_order(&scaled, lam)?.efl_mm;
    let stopped = scaled.with_entrance_pupil(efl.abs() / f_number);
    let fo = first_order(&stopped, lam)?;
    let bundle = Bundle::trace_with(
        &stopped,
        &fo,
        field_deg,
        lam,
        &Sampling::Uniform(rays).points(),
    )?;
    let spot = bundle.spot();
    // grow the OPD sampling (doubling) until no step exceeds half a wave
    let mut n = opd_samples;
    let mut opd = opd_map(&stopped, &fo, field_deg, lam, n, spot.best_focus_shift_mm)?;
    while opd.max_step_waves() > 0.5 && n < MAX_OPD_SAMPLES {
        n = (2 * n).min(MAX_OPD_SAMPLES);
        opd = opd_map(&stopped, &fo, field_deg, lam, n, spot.best_focus_shift_mm)?;
    }
    let step = opd.max_step_waves();
    Ok(ScalePoint {
        scale,
        f_number,
        rms_best_um: spot.rms_best_um,
        airy_radius_um: airy_radius_um(lam, f_number),
        strehl: opd.strehl(),
        opd_samples: n,
        max_step_waves: step,
        opd_resolved: step <= 0.5,
    })
}

/// The f-number where the RMS spot equals the Airy radius, by linear
/// interpolation of `ln(rms/airy)` against `ln N` between the first pair of
/// neighbouring f-numbers (in increasing order) that brackets 0; `None` if
/// no pair does.
pub fn crossover_f_number(points: &[ScalePoint]) -> Option<f64> {
    let mut p: Vec<(f64, f64)> = points
        .iter()
        .filter(|q| q.rms_best_um > 0.0 && q.airy_radius_um > 0.0)
        .map(|q| (q.f_number.ln(), (q.rms_best_um / q.airy_radius_um).ln()))
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    p.windows(2).find_map(|w| {
        let ((x0, r0), (x1, r1)) = (w[0], w[1]);
        if r0 == 0.0 {
            return Some(x0.exp());
        }
        ((r0 > 0.0) != (r1 > 0.0)).then(|| (x0 - r0 * (x1 - x0) / (r1 - r0)).exp())
    })
}

/// Least-squares slope of `ln y` against `ln x`: the exponent p of `y ∝ x^p`.
/// `None` with fewer than two distinct x.
pub fn fit_exponent(x: &[f64], y: &[f64]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(a, b)| **a > 0.0 && **b > 0.0)
        .map(|(a, b)| (a.ln(), b.ln()))
        .collect();
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (pts.len() >= 2 && sxx > 0.0).then(|| sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(n: f64, rms: f64, airy: f64) -> ScalePoint {
        ScalePoint {
            scale: 1.0,
            f_number: n,
            rms_best_um: rms,
            airy_radius_um: airy,
            strehl: 1.0,
            opd_samples: 64,
            max_step_waves: 0.1,
            opd_resolved: true,
        }
    }

    /// rms = a·N⁻³ and airy = b·N cross at N* = (a/b)^(1/4); the ratio is a
    /// power law, so the log–log interpolation is exact.
    #[test]
    fn crossover_of_power_laws_is_exact() {
        let (a, b) = (2000.0, 0.7);
        let pts: Vec<ScalePoint> = [12.0, 3.0, 5.0, 8.0, 20.0]
            .iter()
            .map(|&n: &f64| point(n, a * n.powi(-3), b * n))
            .collect();
        let want = (a / b).powf(0.25);
        assert!((crossover_f_number(&pts).unwrap() / want - 1.0).abs() < 1e-12);
        assert_eq!(crossover_f_number(&pts[..1]), None);
    }

    #[test]
    fn exponent_of_a_power_law() {
        let x = [1.0, 2.0, 5.0, 9.0];
        let y: Vec<f64> = x.iter().map(|v: &f64| 3.0 * v.powf(0.3)).collect();
        assert!((fit_exponent(&x, &y).unwrap() - 0.3).abs() < 1e-12);
        assert_eq!(fit_exponent(&[1.0, 1.0], &[2.0, 3.0]), None);
    }
}
