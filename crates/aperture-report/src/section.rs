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
    /// section's typed result). An empty key: the section has no entry of
    /// its own (its numbers are in another section's entry); see
    /// [`ReportSection::without_json`].
    pub json: (String, Value),
    /// Id of the section it follows (`None`: the end of the page).
    pub after: Option<&'static str>,
}

impl ReportSection {
    /// A section with no entry of its own in `report.json`.
    pub fn without_json(section: Section, files: Vec<(String, Vec<u8>)>) -> Self {
        ReportSection {
            section,
            files,
            console: Vec::new(),
            json: (String::new(), Value::Null),
            after: None,
        }
    }

    /// A section whose entry in `report.json` is `key: value`.
    ///
    /// # Errors
    /// A value that serde cannot represent as JSON (a map with non-string keys).
    pub fn with_json<T: serde::Serialize>(
        section: Section,
        files: Vec<(String, Vec<u8>)>,
        key: &str,
        value: &T,
    ) -> crate::ReportResult<Self> {
        let value = serde_json::to_value(value).map_err(|e| crate::ReportError::Json {
            key: key.to_string(),
            reason: e.to_string(),
        })?;
        Ok(ReportSection {
            section,
            files,
            console: Vec::new(),
            json: (key.to_string(), value),
            after: None,
        })
    }

    /// The section `id` / `title` of a stage that failed: one paragraph
    /// "not computed: …", the same line on the console (`what` names the
    /// stage) and `{"error": …}` under `key` in `report.json`, so that the
    /// rest of the report is still written.
    pub fn not_computed(
        id: String,
        title: String,
        what: &str,
        key: String,
        error: &dyn std::fmt::Display,
    ) -> Self {
        ReportSection {
            section: Section {
                id,
                title,
                blocks: vec![crate::html::Block::Text(format!("not computed: {error}"))],
            },
            files: Vec::new(),
            console: vec![format!("{what} not computed: {error}")],
            json: (key, serde_json::json!({ "error": error.to_string() })),
            after: None,
        }
    }

    /// Whether the section has an entry of its own in `report.json`.
    pub fn has_json(&self) -> bool {
        !self.json.0.is_empty()
    }
}
