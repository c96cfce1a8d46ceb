//! Superresolution: one high-resolution image from several registered
//! low-resolution frames, register → reconstruct (Brady §10.4; models and
//! conventions in [`aperture::superres`]: shifts in low-resolution pixels,
//! `+x` = columns, a positive shift moves content towards `+x`, frame 0 the
//! reference).
//!
//! [`run`] takes a [`SuperresSpec`] (the frames as arrays, the method, how
//! the shifts are found, the forward model, the noise and λ rules, an
//! optional flat field and truth) and returns a [`SuperresResult`] whose
//! serialisation is the command's `summary.json` core. Spec fields are
//! named in error messages as the command-line flags that set them.

mod comparison;
mod forward_model;
mod result;
pub(crate) mod ser;

pub use comparison::{compare_methods, MethodComparison, MethodScore};
pub use forward_model::{ForwardModel, ForwardModelSource, RecordedModel, Source};
pub use result::{
    NoiseEstimateSummary, OpticsSummary, RegisteredFrame, RegistrationSummary, RunSummary, Scores,
    SuperresResult, ESTIMATED_NOISE,
};

use crate::error::{WorkflowError, WorkflowResult};
use aperture::restore::{psnr, ssim};
use aperture::superres::registration::{self, register_all, Background, PhaseCorrelation};
use aperture::superres::{
    bicubic_upsample, estimate_noise, interpolate_smooth, shift_and_add, shift_condition, Combine,
    FixedPattern, Lambda, LeastSquares, MultiFrameOperator, NoiseEstimate, Shift, SuperresReport,
};
use ndarray::Array2;
use serde::Serialize;

/// The reconstruction method.
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Conjugate-gradient least squares with a Tikhonov (gradient) prior.
    #[default]
    Tikhonov,
    /// Conjugate-gradient least squares with a total-variation prior.
    Tv,
    /// Shift-and-add, the mean of the samples landing on each fine pixel.
    ShiftAdd,
    /// Shift-and-add with the median.
    Median,
    /// Scattered-data interpolation with smoothing.
    Interpolate,
    /// Aligned Keys bicubic upsampling of frame 0 (the baseline).
    Bicubic,
}

impl Method {
    /// Every method, in the order of the command line's list.
    pub const ALL: [Method; 6] = [
        Method::Tikhonov,
        Method::Tv,
        Method::ShiftAdd,
        Method::Median,
        Method::Interpolate,
        Method::Bicubic,
    ];

    /// The method spelt `name` ([`Method::name`]), if any.
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }

    /// The name as the command line spells it (`shift-add`, …).
    pub fn name(self) -> &'static str {
        match self {
            Method::Tikhonov => "tikhonov",
            Method::Tv => "tv",
            Method::ShiftAdd => "shift-add",
            Method::Median => "median",
            Method::Interpolate => "interpolate",
            Method::Bicubic => "bicubic",
        }
    }

    /// Whether the method is regularised (fills a grid from fewer than r² frames).
    pub fn is_regularised(self) -> bool {
        matches!(self, Method::Tikhonov | Method::Tv)
    }
}

/// How the shifts are registered against frame 0.
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub enum Register {
    /// Phase correlation with a Hann window and 1/100-pixel refinement.
    #[default]
    #[serde(rename = "phase")]
    Phase,
    /// Difference of intensity centroids after subtracting each frame's minimum.
    #[serde(rename = "com")]
    #[cfg_attr(feature = "clap", value(name = "com"))]
    CentreOfMass,
}

impl Register {
    fn core(self) -> registration::Method {
        match self {
            Register::Phase => registration::Method::PhaseCorrelation(PhaseCorrelation::default()),
            Register::CentreOfMass => registration::Method::CentreOfMass(Background::Minimum),
        }
    }
}

/// Where the shifts come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Shifts {
    /// Known shifts, one per frame, in frame order.
    Known(Vec<Shift>),
    /// Registered against frame 0.
    Register(Register),
}

/// The rule that picks λ when no fixed λ is given.
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LambdaRule {
    /// Gaussian MAP `λ = σ²/ŝ²` ([`Lambda::GradientPrior`]).
    #[default]
    GradientPrior,
    /// Morozov's discrepancy principle ([`Lambda::Discrepancy`]).
    Discrepancy,
}

impl LambdaRule {
    /// The name as the command line spells it.
    pub fn name(self) -> &'static str {
        match self {
            LambdaRule::GradientPrior => "gradient-prior",
            LambdaRule::Discrepancy => "discrepancy",
        }
    }
}

/// The colour channels of the frames, for a per-channel reconstruction.
#[derive(Debug, Clone)]
pub struct Channels {
    /// `[frame][channel]`: R, G, B of a colour file, or its one gray channel.
    pub frames: Vec<Vec<Array2<f64>>>,
    /// The weights `(w_R, w_G, w_B)` of the luminance that [`SuperresSpec::frames`]
    /// hold, with which the channel reconstructions are combined into the
    /// image (Rec. 709: 0.2126, 0.7152, 0.0722).
    pub luminance_weights: [f64; 3],
}

/// A superresolution run.
#[derive(Debug, Clone)]
pub struct SuperresSpec {
    /// One channel per frame (the luminance in per-channel mode): what is
    /// registered and, without [`Self::channels`], reconstructed.
    pub frames: Vec<Array2<f64>>,
    /// Per-channel mode: every channel of every frame, each channel
    /// reconstructed with the shifts found on [`Self::frames`].
    pub channels: Option<Channels>,
    /// Integer scale of the output grid (1 to 16).
    pub scale: usize,
    /// The reconstruction method.
    pub method: Method,
    /// Known or registered shifts.
    pub shifts: Shifts,
    /// The optics and pixels of the model.
    pub forward: ForwardModel,
    /// The noise std of the frames (`None`: estimated from them).
    pub sigma: Option<f64>,
    /// A fixed λ (`None`: chosen by [`Self::lambda_rule`]).
    pub lambda: Option<f64>,
    /// The λ rule.
    pub lambda_rule: LambdaRule,
    /// CG (or interpolation) iterations at most.
    pub iterations: Option<usize>,
    /// Flat field applied to every frame (and channel) before anything else.
    pub flat_field: Option<FixedPattern>,
    /// The true high-resolution image, for the scores.
    pub truth: Option<Array2<f64>>,
}

/// Registers (or takes) the shifts and reconstructs.
///
/// # Errors
/// [`WorkflowError::InvalidSpec`] for a scale outside 1–16, too few frames
/// for an unregularised method, frames of different sizes or channel
/// counts, a noise-free frame set with a σ-based λ rule, a non-finite
/// reconstruction or a truth of another size; [`WorkflowError::Core`] as
/// the registration and reconstruction.
pub fn run(spec: &SuperresSpec) -> WorkflowResult<SuperresResult> {
    let r = spec.scale;
    if !(1..=16).contains(&r) {
        return Err(WorkflowError::invalid(
            "--scale",
            r,
            "use an integer from 1 to 16",
        ));
    }
    let frames = corrected(&spec.flat_field, &spec.frames)?;
    let k = frames.len();
    if k < 2 {
        return Err(WorkflowError::invalid(
            "frames",
            k,
            "superres needs at least two frames",
        ));
    }
    let dim = frames[0].dim();
    if let Some((i, f)) = frames.iter().enumerate().find(|(_, f)| f.dim() != dim) {
        return Err(WorkflowError::invalid(
            format!("frames[{i}]"),
            format!("{}×{}", f.nrows(), f.ncols()),
            format!(
                "frame 0 is {}×{}: all frames must have one size",
                dim.0, dim.1
            ),
        ));
    }
    if k < r * r && !spec.method.is_regularised() {
        return Err(WorkflowError::invalid(
            "--method",
            spec.method.name(),
            format!("{k} frames cannot fill a scale-{r} grid ({} sub-pixel positions); give at least {} frames, a smaller --scale, or a regularised method (tikhonov, tv)", r * r, r * r),
        ));
    }
    let (shifts, registration) = shifts_of(&spec.shifts, &frames)?;
    let cond = shift_condition(&shifts, r);
    let (image, report, noise, channels) = match &spec.channels {
        Some(ch) => per_channel(spec, ch, &shifts, cond)?,
        None => {
            let (i, rep, n) = reconstruct(spec, &frames, &shifts, cond)?;
            (i, rep, n, None)
        }
    };
    let (sigma, estimate) = noise;
    if let Some(((i, j), v)) = image.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(WorkflowError::invalid(
            format!("reconstruction pixel ({i}, {j})"),
            v,
            format!("the reconstruction has a non-finite pixel (shift condition {cond:.3e}); check the shifts"),
        ));
    }
    let scores = match &spec.truth {
        Some(t) => Some(scores(&image, t, &frames[0], shifts[0], r)?),
        None => None,
    };
    Ok(SuperresResult {
        lowres: [dim.0, dim.1],
        scale: r,
        output: [image.nrows(), image.ncols()],
        method: report.method.clone(),
        iterations: report.iterations,
        residual: report.residual,
        lambda: report.lambda,
        lambda_rule: report.lambda_rule.clone(),
        seconds: report.seconds,
        shift_condition: cond,
        noise_sigma: sigma,
        noise_estimate: estimate.as_ref().map(NoiseEstimateSummary::from),
        optics: spec
            .forward
            .cutoff_cyc_per_lowres_px
            .map(|c| OpticsSummary {
                diffraction_cutoff_cyc_per_lowres_px: c,
            }),
        fill_factor: spec.forward.fill_factor,
        channels_reconstructed: channels.as_ref().map_or(1, Vec::len),
        shifts: shifts.iter().map(|s| [s.dx_px, s.dy_px]).collect(),
        registration,
        scores,
        image,
        channels,
    })
}

fn corrected(
    ff: &Option<FixedPattern>,
    frames: &[Array2<f64>],
) -> WorkflowResult<Vec<Array2<f64>>> {
    Ok(match ff {
        Some(ff) => ff.correct(frames)?,
        None => frames.to_vec(),
    })
}

/// The shifts given, or registered against frame 0 with their summary.
fn shifts_of(
    shifts: &Shifts,
    frames: &[Array2<f64>],
) -> WorkflowResult<(Vec<Shift>, Option<RegistrationSummary>)> {
    match shifts {
        Shifts::Known(s) => {
            if s.len() != frames.len() {
                return Err(WorkflowError::invalid(
                    "--shifts",
                    format!("{} shifts for {} frames", s.len(), frames.len()),
                    "give one row per frame, in the frames' order",
                ));
            }
            Ok((s.clone(), None))
        }
        Shifts::Register(method) => {
            let regs = register_all(&frames[0], frames, method.core())?;
            let shifts = regs
                .iter()
                .map(|g| Shift::new(g.shift_x_px, g.shift_y_px))
                .collect();
            Ok((shifts, Some(RegistrationSummary::new(*method, &regs))))
        }
    }
}

/// The noise σ a reconstruction used, with its estimate (without a given σ).
type NoiseUsed = (f64, Option<NoiseEstimate>);

/// Image, report, noise and the per-channel images of one run.
type Reconstruction = (
    Array2<f64>,
    SuperresReport,
    NoiseUsed,
    Option<Vec<Array2<f64>>>,
);

/// Each channel reconstructed with the shifts found on the luminance; the
/// image is the Rec. 709 luminance of R, G, B (or the one gray channel).
fn per_channel(
    spec: &SuperresSpec,
    channels: &Channels,
    shifts: &[Shift],
    cond: f64,
) -> WorkflowResult<Reconstruction> {
    let per = &channels.frames;
    let nch = per.first().map_or(0, Vec::len);
    if nch == 0 || per.iter().any(|c| c.len() != nch) {
        return Err(WorkflowError::invalid(
            "--color",
            "per-channel",
            "the frames mix gray and colour files",
        ));
    }
    let mut out = Vec::new();
    for c in 0..nch {
        let fr: Vec<Array2<f64>> = per.iter().map(|f| f[c].clone()).collect();
        let fr = corrected(&spec.flat_field, &fr)?;
        out.push(reconstruct(spec, &fr, shifts, cond)?);
    }
    let lum = if nch == 3 {
        let w = channels.luminance_weights;
        &out[0].0 * w[0] + &out[1].0 * w[1] + &out[2].0 * w[2]
    } else {
        out[0].0.clone()
    };
    let (rep, noise) = (out[0].1.clone(), out[0].2.clone());
    Ok((
        lum,
        rep,
        noise,
        Some(out.into_iter().map(|o| o.0).collect()),
    ))
}

fn direct_report(method: &str, t0: std::time::Instant, cond: f64) -> SuperresReport {
    SuperresReport {
        method: method.into(),
        iterations: 0,
        residual: f64::NAN,
        solver_residual: f64::NAN,
        lambda: 0.0,
        lambda_rule: "none (direct method)".into(),
        seconds: t0.elapsed().as_secs_f64(),
        shift_condition: cond,
    }
}

/// One reconstruction of `frames` (one channel) with `shifts`.
fn reconstruct(
    spec: &SuperresSpec,
    frames: &[Array2<f64>],
    shifts: &[Shift],
    cond: f64,
) -> WorkflowResult<(Array2<f64>, SuperresReport, NoiseUsed)> {
    let (r, dim) = (spec.scale, frames[0].dim());
    let (sigma, estimate) = match spec.sigma {
        Some(s) if !(s.is_finite() && s >= 0.0) => {
            return Err(WorkflowError::invalid(
                "--sigma",
                s,
                "the noise σ is a finite standard deviation ≥ 0 in the frames' units (leave it out to estimate it)",
            ))
        }
        Some(s) => (s, None),
        None => {
            let e = estimate_noise(frames)?;
            (e.sigma, Some(e))
        }
    };
    let needs_sigma = spec.method.is_regularised() && spec.lambda.is_none();
    if needs_sigma && estimate.is_some() && sigma <= 0.0 {
        return Err(WorkflowError::invalid(
            "--lambda-rule",
            spec.lambda_rule.name(),
            "the frames show no noise (estimated σ = 0: noise-free or flat frames), so the rule has no σ to use; give --sigma S or --lambda L",
        ));
    }
    let t0 = std::time::Instant::now();
    let (image, report) = match spec.method {
        Method::Tikhonov | Method::Tv => {
            let lambda = match (spec.lambda, spec.lambda_rule) {
                (Some(l), _) => Lambda::Fixed(l),
                (None, LambdaRule::Discrepancy) => Lambda::Discrepancy { sigma },
                (None, LambdaRule::GradientPrior) => Lambda::GradientPrior { sigma },
            };
            let mut ls = if spec.method == Method::Tv {
                LeastSquares::total_variation(lambda)
            } else {
                LeastSquares::tikhonov(lambda)
            };
            if let Some(n) = spec.iterations {
                ls.max_iterations = n;
            }
            let optics = [spec.forward.optics()];
            let mut op =
                MultiFrameOperator::new(dim, r, spec.forward.fill_factor, shifts, &optics)?;
            ls.solve(&mut op, frames)?
        }
        Method::ShiftAdd | Method::Median => {
            let comb = if spec.method == Method::Median {
                Combine::Median
            } else {
                Combine::Mean
            };
            let img = shift_and_add(frames, shifts, r, comb)?;
            (img, direct_report(spec.method.name(), t0, cond))
        }
        Method::Interpolate => {
            interpolate_smooth(frames, shifts, r, 1.0, spec.iterations.unwrap_or(200))?
        }
        Method::Bicubic => {
            let img = bicubic_upsample(&frames[0], shifts[0], r)?;
            (img, direct_report("bicubic", t0, cond))
        }
    };
    Ok((image, report, (sigma, estimate)))
}

/// PSNR and SSIM of the reconstruction (clipped to [0, 1]) and of the
/// aligned bicubic upsampling of frame 0 against the truth.
fn scores(
    image: &Array2<f64>,
    truth: &Array2<f64>,
    frame0: &Array2<f64>,
    shift0: Shift,
    r: usize,
) -> WorkflowResult<Scores> {
    if truth.dim() != image.dim() {
        return Err(WorkflowError::invalid(
            "--truth",
            format!("{}×{}", truth.nrows(), truth.ncols()),
            format!("the reconstruction is {}×{}", image.nrows(), image.ncols()),
        ));
    }
    let base = bicubic_upsample(frame0, shift0, r)?;
    let clip = |x: &Array2<f64>| x.mapv(|v| v.clamp(0.0, 1.0));
    let (p, q) = (
        psnr(&clip(image), truth, 1.0)?,
        ssim(&clip(image), truth, 1.0)?,
    );
    let (pb, qb) = (
        psnr(&clip(&base), truth, 1.0)?,
        ssim(&clip(&base), truth, 1.0)?,
    );
    Ok(Scores {
        psnr_db: p,
        ssim: q,
        bicubic_psnr_db: pb,
        bicubic_ssim: qb,
        gain_over_bicubic_db: p - pb,
        note: "the reconstruction clipped to [0, 1]; bicubic = aligned Keys upsampling of frame 0",
    })
}
