//! The report's EDOF search section on a lens the study cannot sample (the
//! LAC9 singlet opened to f/2: ~5 000 pupil samples for its open wavefront)
//! is a paragraph saying why, with the error in `report.json`, instead of
//! a failed report; the singlet as shipped (f/4) gets the study.

use aperture_report::build::edof_search_section;
use aperture_report::ReportSpec;
use aperture_workflows::lens_imaging::{imaging_design, LensPupilSpec};

/// The report spec of the singlet with its entrance pupil `epd_mm` and a
/// small, nominal-only study (no regime sweep) so the test stays quick.
fn singlet_spec(epd_mm: f64) -> ReportSpec {
    let path = format!(
        "{}/../../examples/singlet_lac9.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut lens = aperture_io::lens::load(std::path::Path::new(&path)).expect("example lens");
    lens.lens = lens.lens.with_entrance_pupil(epd_mm);
    let mut settings = lens.edof.clone().unwrap_or_default();
    settings.distances = 3;
    settings.designs = vec!["clear".into()];
    settings.regimes_full_well_e = Vec::new();
    lens.edof = Some(settings);
    let mut design = imaging_design(&lens, &LensPupilSpec::default()).expect("imaging design");
    design.edof = lens.edof.clone();
    let mut spec = ReportSpec::new(vec![design], Vec::new(), 4.0).expect("spec");
    spec.lenses = vec![lens];
    spec
}

#[test]
fn a_lens_beyond_the_study_gets_a_paragraph_not_a_failed_report() {
    let s = edof_search_section(&singlet_spec(101.5 / 2.0));
    let (key, value) = &s.json;
    assert_eq!(key, "edof_study");
    let error = value["error"].as_str().expect("an error entry");
    for part in [
        "singlet_lac9 at f/2.0",
        "at most 1024",
        "entrance_pupil_diameter_mm",
    ] {
        assert!(error.contains(part), "{part:?} not in {error}");
    }
    assert_eq!(s.section.id, "edof-search");
    assert_eq!(s.after, Some("edof"));
    assert!(s
        .console
        .iter()
        .any(|l| l.starts_with("EDOF search not computed: ")));
    assert!(s.files.is_empty());
    // the shipped f/4 singlet is studied: a summary, no error
    let ok = edof_search_section(&singlet_spec(25.0));
    assert!(ok.json.1.get("error").is_none(), "{}", ok.json.1);
    assert!(ok.json.1.get("designs").is_some(), "{}", ok.json.1);
}
