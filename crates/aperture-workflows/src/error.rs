//! Errors of the workflows: a core error passed through, or a spec that the
//! workflow refuses, naming the field, the value and the fix.

use thiserror::Error;

/// An error of a workflow.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum WorkflowError {
    /// An error of the core library (bad input, undersampling, memory).
    #[error(transparent)]
    Core(#[from] aperture::Error),
    /// A spec field out of its accepted range.
    #[error("invalid {field} = {value}: {fix}")]
    InvalidSpec {
        /// The field, as the user wrote it (a design key or a flag).
        field: String,
        /// The value found, formatted.
        value: String,
        /// The accepted range, or how to fix it.
        fix: String,
    },
    /// A flag's text refused, in a full sentence that names the flag, the
    /// value and the fix (for flags whose messages do not follow the
    /// `invalid FIELD = VALUE: FIX` shape of [`WorkflowError::InvalidSpec`]).
    #[error("{message}")]
    InvalidInput {
        /// The flag, as the user wrote it (`--fixed-pattern`).
        field: String,
        /// The text given.
        value: String,
        /// The sentence shown.
        message: String,
    },
    /// A depth map pixel outside the rule of
    /// [`aperture::imaging::depth::DepthMap`] (`> 0`, `+∞` = the sky).
    #[error("{field}: pixel (row {row}, column {column}) is {value}; depths are object distances in metres, > 0; use inf for the sky (a point at infinity: zero parallax, no defocus)")]
    InvalidDepth {
        /// The flag and file.
        field: String,
        /// Row of the pixel.
        row: usize,
        /// Column of the pixel.
        column: usize,
        /// The value found.
        value: f64,
    },
    /// A design or a file that does not fit the run (e.g. a cube whose
    /// bands or width do not fit a CASSI design), as the I/O crate reports it.
    #[error(transparent)]
    Io(#[from] aperture_io::IoError),
    /// An error of a lens prescription or its trace.
    #[error(transparent)]
    Lens(#[from] aperture_lens::LensError),
}

impl WorkflowError {
    /// Shorthand for [`WorkflowError::InvalidSpec`].
    pub fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        fix: impl Into<String>,
    ) -> Self {
        WorkflowError::InvalidSpec {
            field: field.into(),
            value: value.to_string(),
            fix: fix.into(),
        }
    }
}

/// Result of a workflow.
pub type WorkflowResult<T> = std::result::Result<T, WorkflowError>;
