//! The forward model of a reconstruction (optics and pixels) and where
//! each of its parts came from: a flag, the `summary.json` that
//! `multiaperture simulate` recorded beside the frames, or the default.
//! A reconstruction with another model than the capture's loses most of
//! its gain (on the camera crop of `examples/tombo.toml`, +2.5 dB over
//! bicubic without the optical cutoff instead of +5.4 dB with it).

use aperture::superres::Optics;
use serde::{Deserialize, Serialize};

/// The optics and pixels the reconstruction models.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ForwardModel {
    /// Diffraction cutoff (cycles per low-resolution pixel); `None`: no optical blur.
    pub cutoff_cyc_per_lowres_px: Option<f64>,
    /// Pixel fill factor (box pixels), in (0, 1].
    pub fill_factor: f64,
}

impl ForwardModel {
    /// The optics of the operator.
    pub fn optics(&self) -> Optics {
        match self.cutoff_cyc_per_lowres_px {
            Some(c) => Optics::Diffraction {
                cutoff_cyc_per_lowres_px: c,
            },
            None => Optics::None,
        }
    }
}

/// The forward model `multiaperture simulate` records in its `summary.json`
/// (the keys it writes).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct RecordedModel {
    /// The simulated optical cutoff (null: none).
    pub optical_cutoff_cyc_per_lowres_px: Option<f64>,
    /// The simulated fill factor.
    pub fill_factor: f64,
    /// The reconstruction scale `1/M`.
    pub scale: usize,
    /// Present only in a simulation's summary (tells it from others).
    pub apertures_per_axis: usize,
}

impl RecordedModel {
    /// The model recorded in the text of a `summary.json`, or `None` when
    /// the text is not a `multiaperture simulate` summary.
    pub fn from_summary_json(text: &str) -> Option<Self> {
        serde_json::from_str(text).ok()
    }
}

/// Where a part of the model came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Source {
    /// Set on the command line.
    #[serde(rename = "flag")]
    Flag,
    /// Recorded by `multiaperture simulate` beside the frames.
    #[serde(rename = "simulate summary.json")]
    Recorded,
    /// Neither: the default.
    #[serde(rename = "default")]
    Default,
}

/// Where each part of the forward model came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ForwardModelSource {
    /// The optical cutoff.
    pub cutoff: Source,
    /// The fill factor.
    pub fill_factor: Source,
    /// The scale.
    pub scale: Source,
}

/// Defaults without a flag or a recorded model: no optics, fill factor 1, scale 2.
pub const DEFAULT_FILL_FACTOR: f64 = 1.0;
/// The default scale.
pub const DEFAULT_SCALE: usize = 2;

impl ForwardModel {
    /// The model and scale from the flags, else the recorded model, else the
    /// defaults (no optical blur, [`DEFAULT_FILL_FACTOR`], [`DEFAULT_SCALE`]).
    pub fn resolve(
        cutoff: Option<f64>,
        fill_factor: Option<f64>,
        scale: Option<usize>,
        recorded: Option<RecordedModel>,
    ) -> (ForwardModel, usize, ForwardModelSource) {
        fn pick<T>(flag: Option<T>, rec: Option<T>, default: T) -> (T, Source) {
            match (flag, rec) {
                (Some(v), _) => (v, Source::Flag),
                (None, Some(v)) => (v, Source::Recorded),
                (None, None) => (default, Source::Default),
            }
        }
        let (c, cs) = pick(
            cutoff.map(Some),
            recorded.map(|r| r.optical_cutoff_cyc_per_lowres_px),
            None,
        );
        let (f, fs) = pick(
            fill_factor,
            recorded.map(|r| r.fill_factor),
            DEFAULT_FILL_FACTOR,
        );
        let (s, ss) = pick(scale, recorded.map(|r| r.scale), DEFAULT_SCALE);
        (
            ForwardModel {
                cutoff_cyc_per_lowres_px: c,
                fill_factor: f,
            },
            s,
            ForwardModelSource {
                cutoff: cs,
                fill_factor: fs,
                scale: ss,
            },
        )
    }
}
