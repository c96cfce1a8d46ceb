//! The report's superresolution section: the computation is
//! [`aperture_workflows::superres::compare_methods`] on the centre of the
//! embedded camera image, the rendering
//! [`aperture_report::sections::superres::section`].

use super::report_page::ExtraSection;
use aperture_report::html::{Block, Section};
use aperture_report::sections::superres as render;
use serde_json::json;

const TOMBO: &str = include_str!("../../examples/tombo.toml");

/// Side of the fine (reconstruction) grid of the report's case.
pub const FINE_SIDE: usize = 256;

fn run() -> Result<ExtraSection, String> {
    let d = aperture_io::multiaperture::parse(TOMBO, "tombo").map_err(|p| format!("{p:?}"))?;
    let img = super::scenes::embedded_camera().map_err(|x| x.to_string())?;
    let (scene, _) = super::scenes::centre_crop(&img, FINE_SIDE, FINE_SIDE);
    let c = aperture_workflows::superres::compare_methods(
        &d,
        &scene,
        "examples/tombo.toml on the embedded camera image",
    )
    .map_err(|e| e.to_string())?;
    let s = render::section(&c)?;
    Ok(ExtraSection {
        section: s.section,
        files: s.files,
        console: s.console,
        json: s.json,
        after: s.after,
    })
}

/// The section (its failure becomes a paragraph, never a missing report).
pub fn section() -> ExtraSection {
    run().unwrap_or_else(|msg| ExtraSection {
        section: Section {
            id: render::ID.into(),
            title: render::TITLE.into(),
            blocks: vec![Block::Text(format!("not computed: {msg}"))],
        },
        files: Vec::new(),
        console: vec![format!("superresolution section not computed: {msg}")],
        json: ("superresolution".into(), json!({ "error": msg })),
        after: Some("multiaperture"),
    })
}
