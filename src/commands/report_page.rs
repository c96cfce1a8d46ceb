//! The report's sections live in `aperture_report::sections`; the page in
//! `aperture_report::page`. What the EDOF and superresolution sections of
//! this folder return, until they move beside the others.

/// A section computed in this folder: the library's [`ReportSection`].
///
/// [`ReportSection`]: aperture_report::section::ReportSection
pub type ExtraSection = aperture_report::section::ReportSection;
