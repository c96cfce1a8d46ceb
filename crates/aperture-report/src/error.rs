//! Errors of the report: a figure or image that could not be drawn, or a
//! workflow that failed while computing a section.

use thiserror::Error;

/// An error while building the report.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReportError {
    /// A chart could not be drawn.
    #[error("drawing the chart {chart:?}: {reason}")]
    Plot {
        /// The chart's title.
        chart: String,
        /// What the plotting backend reported.
        reason: String,
    },
    /// An image could not be encoded.
    #[error("encoding the image {what}: {reason}")]
    Image {
        /// Which image.
        what: String,
        /// What the encoder reported.
        reason: String,
    },
    /// A section's entry of `report.json` could not be serialised.
    #[error("serialising the report.json entry {key:?}: {reason}")]
    Json {
        /// The entry's key.
        key: String,
        /// What serde reported.
        reason: String,
    },
    /// The report was asked for with no imaging design.
    #[error("the report needs at least one imaging design (a file with [optics] and [pupil]) besides any multiaperture design")]
    NoImagingDesign,
    /// A workflow behind a section failed.
    #[error(transparent)]
    Workflow(#[from] aperture_workflows::WorkflowError),
    /// A design could not be read or validated.
    #[error(transparent)]
    Io(#[from] aperture_io::IoError),
    /// The core library refused an input.
    #[error(transparent)]
    Core(#[from] aperture::Error),
}

/// Result of the report crate.
pub type ReportResult<T> = std::result::Result<T, ReportError>;
