//! # aperture-report
//!
//! Plots (SVG line charts, colour-mapped PSF images) and the self-contained
//! HTML architect's report. Depends on the core, never the reverse. Text is
//! laid out with the bundled DejaVu Sans (Bitstream Vera licence, in
//! `fonts/`), so plots render on machines with no system fonts.
#![deny(missing_docs)]

pub mod error;
pub mod html;
pub mod image_map;
pub mod plots;
pub mod section;
pub mod sections;

pub use error::{ReportError, ReportResult};
