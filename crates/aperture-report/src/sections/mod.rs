//! The report's sections, one file each, in page order. Each takes typed
//! results of the workflows and returns a [`crate::section::ReportSection`].

pub mod superres;
