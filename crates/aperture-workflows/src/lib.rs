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
//! - [`edof`]: the digital-EDOF study (designs searched, scored over a range
//!   and a noise-regime map).
#![deny(missing_docs)]

pub mod edof;
pub mod error;
pub mod progress;

pub use error::{WorkflowError, WorkflowResult};
pub use progress::{Progress, Silent};
