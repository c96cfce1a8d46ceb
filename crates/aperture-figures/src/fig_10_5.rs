//! Fig. 10.5: the x–z cross section of the 3D PSF of a Chi–George
//! logarithmic asphere for a point at infinity (aperture radius a = 16,000λ,
//! focal length F = 640,000λ, so f/20), against the clear lens of the same
//! aperture.
//!
//! The element focuses the zone at normalised radius ρ at the image
//! distance `d(ρ) = d₁ + (d₂ − d₁)·ρ²`
//! ([`aperture::edof::log_asphere::log_asphere_for_image_range`], Brady
//! eq. 10.10). The designed range is not legible in our copy; we take
//! `d₁,₂ = F ∓ 20,000λ` (reconstructed), which is ±6.25 waves of defocus at
//! the pupil edge (`W20 = z·a²/(2λF²)`), about 14 times the clear lens's
//! depth of focus.
//!
//! The cross section is the Hankel integral of the radial pupil (Brady
//! eq. 10.7 in the paraxial form of [`aperture::propagation::hankel`]); as a
//! cross-check the on-axis intensity is also computed by the 2D FFT path
//! ([`aperture::psf::PsfEngine`]) on every tenth plane.
//!
//! Checks: the clear lens's depth over which the on-axis intensity stays
//! within a factor 2 of its peak against the closed form `16N²λ·W₅₀`
//! (`W₅₀ ≈ 0.443`, the root of `sinc²(W) = 1/2`); the log asphere's depth by
//! the same rule, against the clear lens's (a stated factor, at least 5);
//! FFT against Hankel on axis (2 %).

use crate::error::{core, FigureResult};
use crate::fig_10_2::xz_map;
use crate::figure::{
    linspace, Axis, Check, Figure, MapPanel, MapScale, Panel, Parameter, Quantity,
};
use crate::LAMBDA_M;
use aperture::beams::{depth_of_focus_m, sinc2_half_width_waves};
use aperture::edof::log_asphere::log_asphere_for_image_range;
use aperture::propagation::hankel::{w20_waves, RadialFocus};
use aperture::psf::PsfEngine;
use aperture::pupil::{PhaseTerm, Pupil};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Title.
pub const TITLE: &str =
    "Log asphere for a point at infinity: x–z PSF against the clear lens (f/20)";

/// Aperture radius, λ.
pub const RADIUS_LAMBDA: f64 = 16_000.0;
/// Focal length, λ.
pub const FOCAL_LENGTH_LAMBDA: f64 = 640_000.0;
/// Half-width of the designed image range about F, λ (reconstructed).
pub const DESIGN_HALF_RANGE_LAMBDA: f64 = 20_000.0;
/// The on-axis level of the depth (a factor 2 below the peak).
pub const DROP: f64 = 0.5;

const ID: &str = "10.5";
const PLANES: usize = 401;
const FFT_EVERY: usize = 10;

fn terms() -> FigureResult<[PhaseTerm; 2]> {
    let f = FOCAL_LENGTH_LAMBDA * LAMBDA_M;
    let h = DESIGN_HALF_RANGE_LAMBDA * LAMBDA_M;
    log_asphere_for_image_range(f, RADIUS_LAMBDA * LAMBDA_M, LAMBDA_M, f - h, f + h)
        .map_err(core(ID))
}

/// On-axis intensity by the FFT path at the planes `z_m`, over the clear in-focus peak.
fn fft_on_axis(t: &[PhaseTerm], z_m: &[f64], n_f: f64) -> FigureResult<Vec<f64>> {
    let d = 2.0 * RADIUS_LAMBDA * LAMBDA_M;
    let mut pupil = Pupil::circle();
    for term in t {
        pupil = pupil.with(term.clone());
    }
    let (sampled, clear) = (pupil.sample(256, d), Pupil::circle().sample(256, d));
    let engine = PsfEngine::new(&sampled, 2.0, LAMBDA_M, n_f).map_err(core(ID))?;
    let peak = PsfEngine::new(&clear, 2.0, LAMBDA_M, n_f)
        .map_err(core(ID))?
        .psf(0.0)
        .map_err(core(ID))?
        .centre_value();
    z_m.iter()
        .map(|z| {
            Ok(engine
                .psf(w20_waves(*z, LAMBDA_M, n_f))
                .map_err(core(ID))?
                .centre_value()
                / peak)
        })
        .collect()
}

/// Computes the figure.
///
/// # Errors
/// The core's error (none is expected for these parameters).
pub fn figure() -> FigureResult<Figure> {
    let f = FOCAL_LENGTH_LAMBDA * LAMBDA_M;
    let a = RADIUS_LAMBDA * LAMBDA_M;
    let n_f = f / (2.0 * a);
    let t = terms()?;
    let profile = |rho: f64| {
        let w: f64 = t.iter().map(|x| x.waves(rho, 0.0)).sum();
        Complex64::from_polar(1.0, 2.0 * PI * w)
    };
    let clear = |_: f64| Complex64::new(1.0, 0.0);
    let focus = RadialFocus::new(LAMBDA_M, f, a).map_err(core(ID))?;
    let z_half = 2.0 * DESIGN_HALF_RANGE_LAMBDA * LAMBDA_M;
    let z = linspace(-z_half, z_half, PLANES);
    let r = linspace(-12.0 * LAMBDA_M * n_f, 12.0 * LAMBDA_M * n_f, 121);
    let xz = focus.intensity_xz(&profile, &r, &z).map_err(core(ID))?;
    let xz_clear = focus.intensity_xz(&clear, &r, &z).map_err(core(ID))?;
    let c = r.len() / 2;
    let axis: Vec<f64> = xz.column(c).to_vec();
    let axis_clear: Vec<f64> = xz_clear.column(c).to_vec();
    let depth = depth_of_focus_m(&axis, &z, DROP).map_err(core(ID))?;
    // the clear lens's focus is narrow: measure it on a fine grid
    let zc = linspace(-4000.0 * LAMBDA_M, 4000.0 * LAMBDA_M, 801);
    let fine = focus.intensity_xz(&clear, &[0.0], &zc).map_err(core(ID))?;
    let depth_clear = depth_of_focus_m(&fine.column(0).to_vec(), &zc, DROP).map_err(core(ID))?;
    let closed = 16.0 * n_f * n_f * LAMBDA_M * sinc2_half_width_waves(DROP).map_err(core(ID))?;
    let z_fft: Vec<f64> = z.iter().step_by(FFT_EVERY).copied().collect();
    let fft = fft_on_axis(&t, &z_fft, n_f)?;
    let hankel: Vec<f64> = axis.iter().step_by(FFT_EVERY).copied().collect();
    let peak = axis.iter().cloned().fold(0.0, f64::max);
    let worst = fft
        .iter()
        .zip(&hankel)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / peak;
    let to_l = |v: &[f64]| v.iter().map(|x| x / LAMBDA_M).collect::<Vec<_>>();
    let (rl, zl) = (to_l(&r), to_l(&z));
    let factor = depth / depth_clear;
    Ok(Figure {
        id: ID.into(),
        title: TITLE.into(),
        caption: format!("Irradiance through the axis of the focal region of a logarithmic asphere (left) and of the clear lens with the same aperture (right), a = 16,000 λ, F = 640,000 λ (f/20), for a point at infinity; z from the paraxial focus. The asphere's zones focus along a line segment: its on-axis irradiance stays within a factor 2 of its peak over {:.0} λ, {factor:.1} times the clear lens's {:.0} λ, at about {:.0} % of the clear lens's peak. Computed by the Hankel integral of the radial pupil; the FFT path agrees on axis to {:.3} % of the peak. Reconstructed: the designed range F ± 20,000 λ. Log scale over three decades.", depth / LAMBDA_M, depth_clear / LAMBDA_M, peak * 100.0, worst * 100.0),
        parameters: vec![
            Parameter::given("aperture_radius_lambda", RADIUS_LAMBDA, "λ", "a = 16,000 λ"),
            Parameter::given("focal_length_lambda", FOCAL_LENGTH_LAMBDA, "λ", "F = 640,000 λ"),
            Parameter::chosen("design_half_range_lambda", DESIGN_HALF_RANGE_LAMBDA, "λ", "zones focus from F − 20,000 λ to F + 20,000 λ (the book's range is not legible)"),
            Parameter::chosen("depth_level", DROP, "", "within a factor 2 of the on-axis peak"),
        ],
        quantities: vec![
            Quantity::new("log_asphere_depth_lambda", depth / LAMBDA_M, "λ"),
            Quantity::new("clear_depth_lambda", depth_clear / LAMBDA_M, "λ"),
            Quantity::new("log_asphere_peak_over_clear_peak", peak, ""),
            Quantity::new("clear_peak_on_axis", axis_clear.iter().cloned().fold(0.0, f64::max), ""),
        ],
        checks: vec![
            Check::within("clear lens: factor-2 depth against 16N²λ·W50 (λ)", depth_clear / LAMBDA_M, closed / LAMBDA_M, 0.01),
            Check::at_least("log asphere depth over clear lens depth (factor 2 rule)", factor, 5.0),
            Check::at_most("on axis, FFT against Hankel, worst difference over the peak", worst, 0.02),
        ],
        panels: vec![Panel::Maps(MapPanel {
            stem: "fig_10_5".into(),
            title: "x–z PSF, log asphere and clear lens".into(),
            x: Axis::new("z", "λ"),
            y: Axis::new("x", "λ"),
            colour: Axis::new("log10 irradiance / peak", ""),
            scale: MapScale::Log { decades: 3.0 },
            maps: vec![
                xz_map("log asphere".into(), &xz, &rl, &zl),
                xz_map("clear lens".into(), &xz_clear, &rl, &zl),
            ],
        })],
    })
}
