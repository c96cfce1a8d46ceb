//! The typed result of a superresolution run; its serialisation is the
//! core of `superres`'s `summary.json` (numbers rounded to ten significant
//! digits, as the summaries have always printed them).

use super::ser::{sig, sig_opt, sig_pairs};
use super::Register;
use aperture::superres::registration::{Issue, Registration};
use aperture::superres::NoiseEstimate;
use ndarray::Array2;
use serde::Serialize;

/// Where the noise σ came from when `--sigma` is not given.
pub const ESTIMATED_NOISE: &str = "estimated from the frames (aperture::superres::estimate_noise): the mean noise eigenvalue of the frames' covariance across frames (Wax–Kailath MDL), or the Haar-diagonal MAD over the blocks without structure when that is lower or the only one; see noise_estimate";

/// `summary.json` of `superres`: the run's result (flattened) with the
/// command's own fields: the frame files, the flags as given (`color`, any
/// value that serialises as the flag's name) and where the noise, the
/// shifts and the forward model came from.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary<'a, C> {
    /// The frame files, in frame order.
    pub frames: Vec<String>,
    /// The result.
    #[serde(flatten)]
    pub result: &'a SuperresResult,
    /// `--sigma`, or how it was estimated ([`ESTIMATED_NOISE`]).
    pub noise_sigma_source: &'static str,
    /// `--color` as given.
    pub color: C,
    /// `--flat-field` as given.
    pub flat_field: Option<&'a str>,
    /// `file` (`--shifts`) or `registration`.
    pub shifts_source: &'static str,
    /// Where each part of the forward model came from.
    pub forward_model_source: super::ForwardModelSource,
}

impl<'a, C> RunSummary<'a, C> {
    /// The summary of `result`, run on the frame files `frames`; `sigma_given`
    /// and `shifts_given` say whether `--sigma` and `--shifts` were passed.
    pub fn new(
        frames: &[std::path::PathBuf],
        result: &'a SuperresResult,
        sigma_given: bool,
        shifts_given: bool,
        color: C,
        flat_field: Option<&'a str>,
        forward_model_source: super::ForwardModelSource,
    ) -> Self {
        RunSummary {
            frames: frames.iter().map(|p| p.display().to_string()).collect(),
            result,
            noise_sigma_source: if sigma_given {
                "--sigma"
            } else {
                ESTIMATED_NOISE
            },
            color,
            flat_field,
            shifts_source: if shifts_given { "file" } else { "registration" },
            forward_model_source,
        }
    }
}

/// What a superresolution run produced.
#[derive(Debug, Clone, Serialize)]
pub struct SuperresResult {
    /// The reconstruction (the Rec. 709 luminance in per-channel mode).
    #[serde(skip)]
    pub image: Array2<f64>,
    /// Per-channel mode: each channel's reconstruction (R, G, B or gray).
    #[serde(skip)]
    pub channels: Option<Vec<Array2<f64>>>,
    /// Size of a frame `[rows, columns]`.
    pub lowres: [usize; 2],
    /// The scale.
    pub scale: usize,
    /// Size of the reconstruction.
    pub output: [usize; 2],
    /// The method's short name (`cg-tikhonov`, `shift-add`, …).
    pub method: String,
    /// CG iterations (0 for direct methods).
    pub iterations: usize,
    /// Relative data residual (NaN, written null, for direct methods).
    #[serde(serialize_with = "sig")]
    pub residual: f64,
    /// The λ used.
    #[serde(serialize_with = "sig")]
    pub lambda: f64,
    /// How λ was chosen.
    pub lambda_rule: String,
    /// Wall-clock time of the reconstruction (s).
    #[serde(serialize_with = "sig")]
    pub seconds: f64,
    /// [`aperture::superres::shift_condition`] of the shifts.
    #[serde(serialize_with = "sig")]
    pub shift_condition: f64,
    /// The noise σ used.
    #[serde(serialize_with = "sig")]
    pub noise_sigma: f64,
    /// The estimate behind σ, when σ was not given.
    pub noise_estimate: Option<NoiseEstimateSummary>,
    /// The optics of the model (`None`: no optical blur).
    pub optics: Option<OpticsSummary>,
    /// The pixel fill factor of the model.
    pub fill_factor: f64,
    /// Channels reconstructed (1, or 3 for a colour per-channel run).
    pub channels_reconstructed: usize,
    /// The shifts used `[dx_px, dy_px]`, in frame order.
    #[serde(serialize_with = "sig_pairs")]
    pub shifts: Vec<[f64; 2]>,
    /// The registration, when the shifts were registered.
    pub registration: Option<RegistrationSummary>,
    /// The scores against the truth, when one was given (flattened into
    /// the summary's top level).
    #[serde(flatten)]
    pub scores: Option<Scores>,
}

/// The optics of the forward model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OpticsSummary {
    /// Diffraction cutoff in cycles per low-resolution pixel.
    pub diffraction_cutoff_cyc_per_lowres_px: f64,
}

/// The noise estimate ([`aperture::superres::estimate_noise`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NoiseEstimateSummary {
    /// Which estimate was used (`cross_frame` or `single_frame`).
    pub used: &'static str,
    /// The cross-frame estimate, when computed.
    #[serde(serialize_with = "sig_opt")]
    pub cross_frame: Option<f64>,
    /// Noise dimensions of the cross-frame estimate.
    pub noise_dimensions: usize,
    /// Frames in its largest group.
    pub group_size: usize,
    /// The single-frame estimate.
    #[serde(serialize_with = "sig")]
    pub single_frame: f64,
    /// Blocks behind the single-frame estimate.
    pub single_frame_blocks: usize,
}

impl From<&NoiseEstimate> for NoiseEstimateSummary {
    fn from(e: &NoiseEstimate) -> Self {
        NoiseEstimateSummary {
            used: e.source.as_str(),
            cross_frame: e.cross_frame,
            noise_dimensions: e.noise_dimensions,
            group_size: e.group_size,
            single_frame: e.single_frame,
            single_frame_blocks: e.single_frame_blocks,
        }
    }
}

/// The registration of the frames against frame 0.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegistrationSummary {
    /// The method.
    pub method: Register,
    /// Frames whose registration failed its checks.
    pub unreliable_frames: Vec<usize>,
    /// Each frame's estimate.
    pub frames: Vec<RegisteredFrame>,
}

impl RegistrationSummary {
    /// The summary of `regs`, registered with `method`.
    pub fn new(method: Register, regs: &[Registration]) -> Self {
        RegistrationSummary {
            method,
            unreliable_frames: regs
                .iter()
                .enumerate()
                .filter(|(_, g)| !g.reliable)
                .map(|(i, _)| i)
                .collect(),
            frames: regs
                .iter()
                .map(|g| RegisteredFrame {
                    dx_px: g.shift_x_px,
                    dy_px: g.shift_y_px,
                    peak: g.peak,
                    reliable: g.reliable,
                    issue: g.issue,
                })
                .collect(),
        }
    }
}

/// One frame's registration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RegisteredFrame {
    /// Shift along x (low-resolution pixels).
    #[serde(serialize_with = "sig")]
    pub dx_px: f64,
    /// Shift along y.
    #[serde(serialize_with = "sig")]
    pub dy_px: f64,
    /// Quality of the match in [0, 1].
    #[serde(serialize_with = "sig")]
    pub peak: f64,
    /// Whether the estimate passed its method's checks.
    pub reliable: bool,
    /// Why not, when not.
    #[serde(skip)]
    pub issue: Option<Issue>,
}

/// Scores of the reconstruction against the truth, with the bicubic baseline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Scores {
    /// PSNR of the reconstruction clipped to [0, 1] (dB, peak 1).
    #[serde(serialize_with = "sig")]
    pub psnr_db: f64,
    /// SSIM of the clipped reconstruction.
    #[serde(serialize_with = "sig")]
    pub ssim: f64,
    /// PSNR of the aligned bicubic upsampling of frame 0.
    #[serde(serialize_with = "sig")]
    pub bicubic_psnr_db: f64,
    /// Its SSIM.
    #[serde(serialize_with = "sig")]
    pub bicubic_ssim: f64,
    /// `psnr_db − bicubic_psnr_db`.
    #[serde(serialize_with = "sig")]
    pub gain_over_bicubic_db: f64,
    /// How the scores were taken.
    pub note: &'static str,
}
