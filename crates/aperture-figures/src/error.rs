//! Errors of the figures.

use thiserror::Error;

/// An error while selecting or computing a figure.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum FigureError {
    /// A figure id that is not in the registry.
    #[error("unknown figure {id:?}: the known figures are {known}")]
    UnknownId {
        /// The id given.
        id: String,
        /// The known ids, comma-separated.
        known: String,
    },
    /// The core refused a parameter of a figure (a bug in the figure's
    /// parameters, since none comes from the user).
    #[error("figure {figure}: {source}")]
    Core {
        /// Figure id.
        figure: &'static str,
        /// The core's error.
        source: aperture::Error,
    },
    /// The lens library refused a prescription of a figure.
    #[error("figure {figure}: {reason}")]
    Lens {
        /// Figure id.
        figure: &'static str,
        /// The lens library's message.
        reason: String,
    },
}

/// Result of this crate.
pub type FigureResult<T> = Result<T, FigureError>;

/// Wraps a core error with the figure's id.
pub(crate) fn core(figure: &'static str) -> impl Fn(aperture::Error) -> FigureError {
    move |source| FigureError::Core { figure, source }
}
