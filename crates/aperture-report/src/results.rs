//! The typed inputs of the report's sections: what the workflows computed
//! for each imaging design, and the file-safe names its files carry.

use aperture_io::design::Design;
use aperture_workflows::psf::PsfResult;
use aperture_workflows::through_focus::ThroughFocusResult;

/// Everything computed for one imaging design.
#[derive(Debug, Clone)]
pub struct DesignResult {
    /// The design (with the report's comparison frequency appended).
    pub design: Design,
    /// Its file-safe, unique name, for the files of the report.
    pub file_name: String,
    /// PSF, MTF and metrics at focus.
    pub psf: PsfResult,
    /// The through-focus stack with its Strehl ratio and MTF per plane.
    pub focus: ThroughFocusResult,
}

pub use aperture_workflows::table::file_safe;

/// File-safe names of the designs, made unique by `_2`, `_3`, … suffixes.
pub fn file_safe_unique(designs: &[Design]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for d in designs {
        let stem = file_safe(&d.name);
        let (mut name, mut k) = (stem.clone(), 2);
        while names.contains(&name) {
            name = format!("{stem}_{k}");
            k += 1;
        }
        names.push(name);
    }
    names
}

/// A number with three decimals, `—` when not finite.
pub(crate) fn f3(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3}")
    } else {
        "—".into()
    }
}

/// A number with four decimals, `—` when not finite.
pub(crate) fn f4(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "—".into()
    }
}

/// Table header cells from string literals.
pub(crate) fn cells(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| s.to_string()).collect()
}
