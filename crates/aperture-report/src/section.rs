//! One section of the architect's report as its renderer returns it: the
//! HTML section, the files it references, its console lines and its entry of
//! `report.json`. Every section renderer in [`crate::sections`] takes typed
//! workflow results and returns one of these; the page assembles them in
//! order.

use crate::html::Section;
use serde_json::Value;

/// A rendered section with what travels with it.
pub struct ReportSection {
    /// The section.
    pub section: Section,
    /// Files it references (name beside `index.html`, bytes).
    pub files: Vec<(String, Vec<u8>)>,
    /// Lines printed on the console.
    pub console: Vec<String>,
    /// Key and value in `report.json` (the value serialised from the
    /// section's typed result).
    pub json: (String, Value),
    /// Id of the section it follows (`None`: the end of the page).
    pub after: Option<&'static str>,
}
