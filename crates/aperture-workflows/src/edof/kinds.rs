//! The designs the EDOF study compares, and the names the `[edof]` section
//! gives them and the prior.

use crate::{WorkflowError, WorkflowResult};
use aperture::edof::study::StudyPrior;
use serde::Serialize;

/// A design the study compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CandidateKind {
    /// The clear circular lens at the design f-number.
    Clear,
    /// The clear lens stopped down until its geometric depth of field
    /// covers the range (circle of confusion `edof.coc_um`, default the
    /// Airy diameter `2.44·λ·N0`).
    Stopped,
    /// The clear lens at the searched f-number that restores best.
    StoppedOptimal,
    /// A square cubic phase mask of searched strength (Dowski & Cathey 1995).
    Cubic,
    /// A logarithmic asphere of searched designed half-range.
    LogAsphere,
    /// The design file's own pupil.
    Design,
}

impl CandidateKind {
    /// Every kind, in the order of the `[edof]` documentation.
    pub const ALL: [CandidateKind; 6] = [
        CandidateKind::Clear,
        CandidateKind::Stopped,
        CandidateKind::StoppedOptimal,
        CandidateKind::Cubic,
        CandidateKind::LogAsphere,
        CandidateKind::Design,
    ];

    /// The name in `edof.designs` and in `summary.json`.
    pub fn as_str(self) -> &'static str {
        match self {
            CandidateKind::Clear => "clear",
            CandidateKind::Stopped => "stopped",
            CandidateKind::StoppedOptimal => "stopped_optimal",
            CandidateKind::Cubic => "cubic",
            CandidateKind::LogAsphere => "log_asphere",
            CandidateKind::Design => "design",
        }
    }

    /// A stopped-down clear lens (the conventional baseline).
    pub fn is_stopped(self) -> bool {
        matches!(self, CandidateKind::Stopped | CandidateKind::StoppedOptimal)
    }

    /// A coded pupil (cubic, log asphere or the design's own).
    pub fn is_coded(self) -> bool {
        !self.is_stopped() && self != CandidateKind::Clear
    }
}

impl std::fmt::Display for CandidateKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for CandidateKind {
    type Err = WorkflowError;

    fn from_str(s: &str) -> WorkflowResult<Self> {
        CandidateKind::ALL
            .into_iter()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = CandidateKind::ALL.iter().map(|k| k.as_str()).collect();
                WorkflowError::invalid(
                    "edof.designs",
                    format!("\"{s}\""),
                    format!("unknown design kind; use any of {names:?}"),
                )
            })
    }
}

/// The Wiener prior named by `edof.prior`.
pub(crate) fn prior_of(name: &str) -> WorkflowResult<StudyPrior> {
    match name {
        "scene_spectrum" => Ok(StudyPrior::SceneSpectrum),
        "power_law" => Ok(StudyPrior::FitPowerLaw),
        other => Err(WorkflowError::invalid(
            "edof.prior",
            format!("\"{other}\""),
            "use scene_spectrum or power_law",
        )),
    }
}
