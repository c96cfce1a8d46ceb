//! Every reconstruction method on one simulated TOMBO capture, scored
//! against the truth and the aligned bicubic upsampling of one sub-image
//! (the architect's report shows it for `examples/tombo.toml`).

use crate::error::WorkflowResult;
use aperture::restore::{psnr, ssim};
use aperture::superres::registration::{register_all, Method};
use aperture::superres::{
    bicubic_upsample, shift_and_add, simulate, Combine, Lambda, LeastSquares, Shift,
};
use aperture_io::multiaperture::MultiapertureDesign;
use ndarray::Array2;
use serde::Serialize;

/// One method's reconstruction and scores.
#[derive(Debug, Clone, Serialize)]
pub struct MethodScore {
    /// The method, as the report names it.
    pub method: String,
    /// The reconstruction.
    #[serde(skip)]
    pub image: Array2<f64>,
    /// PSNR of the reconstruction clipped to [0, 1] (dB).
    pub psnr_db: f64,
    /// Its SSIM.
    pub ssim: f64,
    /// PSNR over that of the bicubic baseline (dB).
    pub gain_over_bicubic_db: f64,
    /// What the solver did (iterations, λ), or "—".
    #[serde(skip)]
    pub solver: String,
}

/// The comparison; its serialisation is the report's `superresolution` entry.
#[derive(Debug, Clone, Serialize)]
pub struct MethodComparison {
    /// What was simulated.
    pub case: &'static str,
    /// Side of the fine grid.
    pub fine_side: usize,
    /// Noise σ of the capture.
    pub noise_sigma: f64,
    /// Largest error of the phase-correlation shifts (low-resolution pixels).
    pub max_registration_error_px: f64,
    /// Bicubic, shift-and-add, CG Tikhonov and TV with known shifts, CG
    /// Tikhonov with registered shifts, in that order.
    pub methods: Vec<MethodScore>,
    /// The truth (the scene on the fine grid).
    #[serde(skip)]
    pub truth: Array2<f64>,
    /// Sub-image 0.
    #[serde(skip)]
    pub subimage: Array2<f64>,
    /// Sub-imagers per axis.
    #[serde(skip)]
    pub apertures_per_axis: usize,
    /// Magnification of the lenslets.
    #[serde(skip)]
    pub magnification: f64,
    /// Optical cutoff (cycles per low-resolution pixel).
    #[serde(skip)]
    pub cutoff_cyc_per_lowres_px: f64,
}

/// Simulates `design` on `scene` (its fine grid, seed 1) and reconstructs
/// with every method; λ by the gradient-prior rule from the capture's σ.
///
/// # Errors
/// As the design, the simulation and the reconstructions.
pub fn compare_methods(
    design: &MultiapertureDesign,
    scene: &Array2<f64>,
    case: &'static str,
) -> WorkflowResult<MethodComparison> {
    let r = crate::tombo::scale_of(design)?;
    let side = scene.nrows();
    let (tombo, _) = crate::tombo::design_for(design, (side / r, scene.ncols() / r), 1)?;
    let cap = simulate(&tombo, scene)?;
    let regs = register_all(&cap.frames[0], &cap.frames, Method::default())?;
    let registered: Vec<Shift> = regs
        .iter()
        .map(|g| Shift::new(g.shift_x_px, g.shift_y_px))
        .collect();
    let rule = Lambda::GradientPrior {
        sigma: cap.noise_sigma,
    };
    let mut results: Vec<(String, Array2<f64>, String)> = Vec::new();
    let bicubic = bicubic_upsample(&cap.frames[0], cap.shifts[0], r)?;
    results.push(("aligned bicubic of sub-image 0".into(), bicubic, "—".into()));
    let sa = shift_and_add(&cap.frames, &cap.shifts, r, Combine::Mean)?;
    results.push(("shift-and-add (mean)".into(), sa, "—".into()));
    let mut op = cap.operator()?;
    let (tik, rep) = LeastSquares::tikhonov(rule).solve(&mut op, &cap.frames)?;
    let note = format!(
        "{} iterations, λ = {:.3e} ({})",
        rep.iterations, rep.lambda, rep.lambda_rule
    );
    results.push(("CG Tikhonov, known shifts".into(), tik, note));
    let (tv, rep) = LeastSquares::total_variation(rule).solve(&mut op, &cap.frames)?;
    let note = format!("{} iterations, λ = {:.3e}", rep.iterations, rep.lambda);
    results.push(("CG TV, known shifts".into(), tv, note));
    let mut op_reg = cap.operator_with(&registered)?;
    let (tik_reg, rep) = LeastSquares::tikhonov(rule).solve(&mut op_reg, &cap.frames)?;
    let note = format!("{} iterations, λ = {:.3e}", rep.iterations, rep.lambda);
    results.push(("CG Tikhonov, registered shifts".into(), tik_reg, note));
    let max_err = regs
        .iter()
        .zip(&cap.shifts)
        .map(|(g, t)| ((g.shift_x_px - t.dx_px).powi(2) + (g.shift_y_px - t.dy_px).powi(2)).sqrt())
        .fold(0.0, f64::max);
    let score = |x: &Array2<f64>| -> WorkflowResult<(f64, f64)> {
        let c = x.mapv(|v| v.clamp(0.0, 1.0));
        Ok((psnr(&c, scene, 1.0)?, ssim(&c, scene, 1.0)?))
    };
    let base = score(&results[0].1)?.0;
    let mut methods = Vec::new();
    for (method, image, solver) in results {
        let (p, q) = score(&image)?;
        methods.push(MethodScore {
            method,
            image,
            psnr_db: p,
            ssim: q,
            gain_over_bicubic_db: p - base,
            solver,
        });
    }
    Ok(MethodComparison {
        case,
        fine_side: side,
        noise_sigma: cap.noise_sigma,
        max_registration_error_px: max_err,
        methods,
        truth: scene.clone(),
        subimage: cap.frames[0].clone(),
        apertures_per_axis: tombo.apertures_per_axis,
        magnification: tombo.magnification,
        cutoff_cyc_per_lowres_px: design.system.pixel_pitch_lambda_fnum(),
    })
}
