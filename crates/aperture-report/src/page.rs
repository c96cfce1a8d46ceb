//! The page: sections in order → one HTML document, `report.json` (every
//! section's entry under its key) and the files the sections reference.

use crate::html::{render, Page};
use crate::section::ReportSection;
use serde_json::{Map, Value};

/// Title of the report.
pub const TITLE: &str = "aperture: architect's report";

/// The rendered report, ready to be written into a folder.
#[derive(Debug, Clone)]
pub struct Report {
    /// `index.html`.
    pub html: String,
    /// `report.json`.
    pub json: Value,
    /// Files beside `index.html` (name, bytes).
    pub files: Vec<(String, Vec<u8>)>,
    /// Lines for the console.
    pub console: Vec<String>,
}

/// Assembles the page: the `ordered` sections in their order, then each of
/// the `placed` ones after the section its `after` names (at the end when
/// `None` or not found); `entries` are `report.json` entries of no section.
pub fn assemble(
    subtitle: String,
    ordered: Vec<ReportSection>,
    placed: Vec<ReportSection>,
    entries: Vec<(String, Value)>,
) -> Report {
    let mut files = Vec::new();
    let mut console = Vec::new();
    let mut json = Map::new();
    let mut sections = Vec::new();
    let mut take = |s: ReportSection, files: &mut Vec<_>, console: &mut Vec<_>| {
        files.extend(s.files);
        console.extend(s.console);
        if !s.json.0.is_empty() {
            json.insert(s.json.0, s.json.1);
        }
        s.section
    };
    for s in ordered {
        sections.push(take(s, &mut files, &mut console));
    }
    for s in placed {
        let after = s.after;
        let section = take(s, &mut files, &mut console);
        match after.and_then(|id| sections.iter().position(|x| x.id == id)) {
            Some(k) => sections.insert(k + 1, section),
            None => sections.push(section),
        }
    }
    for (k, v) in entries {
        json.insert(k, v);
    }
    let page = Page {
        title: TITLE.into(),
        subtitle,
        sections,
    };
    Report {
        html: render(&page),
        json: Value::Object(json),
        files,
        console,
    }
}
