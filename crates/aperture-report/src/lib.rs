//! # aperture-report
//!
//! Plots (SVG line charts, colour-mapped PSF images) and the self-contained
//! HTML architect's report. Depends on the core, never the reverse. Text is
//! laid out with the bundled DejaVu Sans (Bitstream Vera licence, in
//! `fonts/`), so plots render on machines with no system fonts.
//!
//! Modules: [`build`] (the report as one call: [`build::build_report`]),
//! [`results`] (the typed inputs of the sections), [`sections`] (one file
//! per section), [`section`] (what a section returns), [`page`] (sections →
//! HTML, `report.json`, files), [`html`], [`plots`], [`legend`] (where a chart's legend goes), [`image_map`].
#![deny(missing_docs)]

pub mod build;
pub mod error;
pub mod html;
pub mod image_map;
pub mod legend;
pub mod lens_plots;
pub mod page;
pub mod plots;
pub mod results;
pub mod section;
pub mod sections;

pub use build::{build_report, ReportSpec};
pub use error::{ReportError, ReportResult};
pub use page::Report;
pub mod band_strip;
pub mod cassi_files;
pub mod figures;
pub mod spectral_plots;
pub mod tombo_files;
