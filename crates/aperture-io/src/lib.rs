//! # aperture-io
//!
//! Everything that touches files: the design-file schema (TOML; every
//! problem of a file reported at once, each with its line, unknown keys with
//! the closest known key), images (PNG 8/16-bit, TIFF 8/16-bit and 32-bit
//! float, `.npy`; colour as luminance or per channel), arrays (`.npy`) and
//! atomic writes (temporary file in the target folder, then rename).
#![deny(missing_docs)]

pub mod arrays;
pub mod atomic;
pub mod cassi;
mod cassi_check;
pub mod cube;
pub mod design;
pub mod edof;
pub mod error;
pub mod images;
pub mod lens;
pub mod lightfield;
pub mod multiaperture;
pub mod scene;
mod schema;
pub mod superres;

pub use error::{Diagnostic, DiagnosticKind, IoError};
pub mod cassi_files;
