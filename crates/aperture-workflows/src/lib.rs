//! # aperture workflows: every study as one library call
//!
//! Each workflow takes a typed, validated spec and returns a typed result;
//! the command line, the Python package and sweeps are thin faces of these
//! calls. Results derive `serde::Serialize`: `summary.json`, `report.json`
//! and the CSV rows are written from them by the caller, never assembled by
//! hand. No file I/O happens here (a guard test keeps it so): arrays come in
//! and go out; reading scenes and writing files belongs to `aperture-io` and
//! the binary.
//!
//! Modules in data-flow order:
//! - [`error`]: the one error type of the workflows, with data.
//! - [`progress`]: how a long workflow reports its progress.
//! - [`dof`]: thin-lens depth of field (hyperfocal distance, near and far limits, depth of focus).
//! - [`tombo`]: the TOMBO lenslet array as a simulation design.
//! - [`superres`]: register → reconstruct several low-resolution frames into one image.
//! - [`characterise`]: the measurement matrix of a lenslet array, its SVD and truncated-SVD reconstructions.
#![deny(missing_docs)]

pub mod characterise;
pub mod dof;
pub mod error;
pub mod progress;
pub mod superres;
pub mod tombo;

pub use error::{WorkflowError, WorkflowResult};
pub use progress::{Progress, Silent};
