//! The report as one library call: which workflows run for which designs
//! (PSF and through focus of every imaging design, the analysis of every
//! lenslet array, the EDOF study), then every section in page order.
//! [`build_report`] builds it from designs without the command line; the
//! embedded defaults are [`ReportSpec::embedded_defaults`].

use crate::page::{assemble, Report};
use crate::results::{file_safe_unique, DesignResult};
use crate::section::ReportSection;
use crate::sections;
use crate::{ReportError, ReportResult};
use aperture::through_focus::linspace;
use aperture_io::design::Design;
use aperture_io::lens::LensDesign;
use aperture_io::multiaperture::MultiapertureDesign;
use aperture_workflows::multiaperture::{analyze, AnalysisSpec};
use aperture_workflows::psf::{psf, PsfSpec};
use aperture_workflows::through_focus::{through_focus, ThroughFocusSpec};
use aperture_workflows::{report_edof, Progress};
use ndarray::Array2;
use serde_json::Value;

/// The embedded default designs: a clear f/2 lens, the same lens with a cubic
/// mask, and with a logarithmic asphere.
pub const DEFAULT_DESIGNS: [(&str, &str); 3] = [
    ("clear_f2", include_str!("../../../examples/clear_f2.toml")),
    ("cubic_f2", include_str!("../../../examples/cubic_f2.toml")),
    (
        "log_asphere_f2",
        include_str!("../../../examples/log_asphere_f2.toml"),
    ),
];

/// The embedded default lenslet array: 4×4 TOMBO at M = 0.25 (Brady §10.4, case a).
pub const DEFAULT_MULTIAPERTURE: (&str, &str) = (
    "tombo_4x4_case_a",
    include_str!("../../../examples/tombo_analysis_a.toml"),
);

/// The lenslet array of the superresolution section (Brady §10.4 case a on
/// a 256² fine grid).
pub const SUPERRES_ARRAY: &str = include_str!("../../../examples/tombo.toml");

/// Side of the fine (reconstruction) grid of the superresolution section.
pub const SUPERRES_FINE_SIDE: usize = 256;

/// Side of the crop of the embedded scene of the EDOF search section (report
/// speed).
pub const EDOF_SCENE_SIDE: usize = 128;

/// Most golden-section steps of the report's EDOF search (report speed).
pub const EDOF_OPTIMISE_STEPS: usize = 7;

/// The scene of the EDOF search section when the first design names one in
/// `[edof]` (read by the caller: the report does no file I/O).
#[derive(Debug, Clone)]
pub struct EdofScene {
    /// The scene, values in [0, 1].
    pub image: Array2<f64>,
    /// Where it came from, for the page.
    pub note: String,
}

/// Defocus planes of the through-focus part: W20 from, to (waves), count.
pub const W20_RANGE: (f64, f64, usize) = (-2.0, 2.0, 33);

/// What the report covers.
#[derive(Debug, Clone)]
pub struct ReportSpec {
    /// Imaging designs, each with the common comparison frequency appended
    /// to its MTF frequencies (see [`ReportSpec::new`]).
    pub designs: Vec<Design>,
    /// Lenslet-array designs.
    pub arrays: Vec<MultiapertureDesign>,
    /// Refuse any computation whose memory estimate exceeds this many GB.
    pub max_memory_gb: f64,
    /// The scene of the EDOF search section: `None` for the centre
    /// [`EDOF_SCENE_SIDE`]² of the embedded camera image.
    pub edof_scene: Option<EdofScene>,
    /// The traced lenses among `designs` (`[lens]` design files, each also
    /// in `designs` as its imaging design): each gains a "Real lenses and
    /// scale" section ([`sections::lens`]). Empty by default.
    pub lenses: Vec<LensDesign>,
    /// CASSI designs (`[cassi]` design files): each gains a "Spectral
    /// imaging: CASSI" section ([`sections::spectral`]). Empty by default.
    pub cassi: Vec<aperture_io::cassi::CassiDesign>,
}

impl ReportSpec {
    /// A report of `designs` and `arrays`. The verdict compares every
    /// design at one frequency, a quarter of the first design's cutoff
    /// 1/(λN), appended to each design's MTF frequencies.
    ///
    /// # Errors
    /// [`ReportError::NoImagingDesign`] when `designs` is empty.
    pub fn new(
        mut designs: Vec<Design>,
        arrays: Vec<MultiapertureDesign>,
        max_memory_gb: f64,
    ) -> ReportResult<Self> {
        let first = designs.first().ok_or(ReportError::NoImagingDesign)?;
        let f_ref = 0.25 * first.system.cutoff_cyc_per_m();
        for d in designs.iter_mut() {
            if d.mtf_frequencies_cyc_per_m.last() != Some(&f_ref) {
                d.mtf_frequencies_cyc_per_m.push(f_ref);
            }
        }
        Ok(ReportSpec {
            designs,
            arrays,
            max_memory_gb,
            edof_scene: None,
            lenses: Vec::new(),
            cassi: Vec::new(),
        })
    }

    /// The embedded defaults: [`DEFAULT_DESIGNS`] and [`DEFAULT_MULTIAPERTURE`].
    ///
    /// # Errors
    /// An embedded design that does not validate (a broken build).
    pub fn embedded_defaults(max_memory_gb: f64) -> ReportResult<Self> {
        let embedded = |name: &str, problems| aperture_io::IoError::Design {
            path: format!("(embedded default {name})"),
            problems,
        };
        let mut designs = Vec::new();
        for (name, text) in DEFAULT_DESIGNS {
            let d = aperture_io::design::parse(text, std::path::Path::new("."), name)
                .map_err(|p| embedded(name, p))?;
            designs.push(d);
        }
        let (name, text) = DEFAULT_MULTIAPERTURE;
        let array = aperture_io::multiaperture::parse(text, name).map_err(|p| embedded(name, p))?;
        Self::new(designs, vec![array], max_memory_gb)
    }

    /// Progress steps of [`build_report`].
    pub fn steps(&self) -> u64 {
        (2 * self.designs.len() + self.arrays.len() + self.lenses.len() + self.cassi.len() + 3)
            as u64
    }
}

/// Runs the workflows of `spec` and renders every section in page order;
/// `extras` (sections computed by the caller) are placed after the section
/// each names.
///
/// # Errors
/// A workflow's error, or a figure that could not be drawn.
pub fn build_report(
    spec: &ReportSpec,
    extras: Vec<ReportSection>,
    progress: &dyn Progress,
) -> ReportResult<Report> {
    let designs = &spec.designs;
    let names = file_safe_unique(designs);
    let (w0, w1, n) = W20_RANGE;
    let w20 = linspace(w0, w1, n);
    let mut results = Vec::new();
    for (d, file_name) in designs.iter().zip(names) {
        progress.stage(&format!("PSF and MTF of {}", d.name), 0);
        let p = psf(&PsfSpec {
            design: d.clone(),
            max_memory_gb: spec.max_memory_gb,
        })?;
        progress.advance(1);
        progress.stage(&format!("through focus of {}", d.name), 0);
        let focus = through_focus(&ThroughFocusSpec {
            design: d.clone(),
            w20_waves: w20.clone(),
            max_memory_gb: spec.max_memory_gb,
        })?;
        progress.advance(1);
        results.push(DesignResult {
            design: d.clone(),
            file_name,
            psf: p,
            focus,
        });
    }
    let mut arrays = Vec::new();
    for m in &spec.arrays {
        progress.stage(&format!("multiaperture analysis of {}", m.name), 0);
        arrays.push((m.clone(), analyze(&AnalysisSpec { design: m.clone() })?));
        progress.advance(1);
    }
    progress.stage("EDOF study: restored quality against distance", 0);
    let edof = report_edof::run(designs)?;
    progress.advance(1);
    progress.stage("EDOF: mask search and noise regimes", 0);
    let mut extras = extras;
    extras.push(edof_search_section(spec));
    progress.advance(1);
    if !spec.arrays.is_empty() {
        progress.stage("superresolution of the acceptance array", 0);
        extras.push(superres());
        for (k, m) in spec.arrays.iter().enumerate() {
            if let Some(sec) = lightfield(m, k) {
                extras.push(sec);
            }
        }
    }
    progress.advance(1);
    for (k, l) in spec.lenses.iter().enumerate() {
        progress.stage(&format!("real lens and scale of {}", l.name), 0);
        extras.push(lens_section(l, k, spec.max_memory_gb));
        progress.advance(1);
    }
    for (k, c) in spec.cassi.iter().enumerate() {
        progress.stage(&format!("CASSI snapshot and verdict of {}", c.name), 0);
        extras.push(cassi_section(c, k));
        progress.advance(1);
    }
    progress.stage("plots and page", 0);
    render(&results, &arrays, &edof, spec, extras)
}

/// The EDOF search section of [`edof_search`]; a study the first design
/// cannot support (a lens too aberrated for the study's wave model) is a
/// paragraph of the section saying why, not a missing report.
pub fn edof_search_section(spec: &ReportSpec) -> ReportSection {
    edof_search(spec).unwrap_or_else(|e| {
        let mut s = ReportSection::not_computed(
            sections::edof_search::ID.into(),
            sections::edof_search::TITLE.into(),
            "EDOF search",
            "edof_study".into(),
            &e,
        );
        s.after = Some("edof");
        s
    })
}

/// The EDOF search section: the study of `aperture edof` on the first
/// design's lens (a traced lens when the first design is one), its `[edof]` settings (at most [`EDOF_OPTIMISE_STEPS`]
/// golden-section steps) or the defaults.
fn edof_search(spec: &ReportSpec) -> ReportResult<ReportSection> {
    let design = &spec.designs[0];
    let mut settings = design.edof.clone().unwrap_or_default();
    settings.optimise_steps = settings.optimise_steps.min(EDOF_OPTIMISE_STEPS);
    let (scene, note) = match &spec.edof_scene {
        Some(s) => (s.image.clone(), s.note.clone()),
        None => {
            let camera = aperture_io::images::embedded_camera()?;
            let (crop, _) =
                aperture::imaging::centre_crop(&camera, EDOF_SCENE_SIDE, EDOF_SCENE_SIDE);
            let n = crop.nrows();
            (
                crop,
                format!("the centre {n}² of the embedded camera image (CC0)"),
            )
        }
    };
    // a traced lens first: the study of `aperture edof LENS.toml` (its
    // wavefront in every design), matched to its imaging design by name
    let study_spec = match spec.lenses.iter().find(|l| l.name == design.name) {
        Some(l) => aperture_workflows::edof::EdofSpec::for_lens(l.clone(), settings, scene, None)?,
        None => aperture_workflows::edof::EdofSpec::new(design.clone(), settings, scene, None)?,
    };
    let study = aperture_workflows::edof::run(&study_spec, &aperture_workflows::Silent)?;
    sections::edof_search::section(&study, &note)
}

/// The "Real lenses and scale" section of lens `k`; a failure becomes a
/// paragraph of the section, never a missing report.
fn lens_section(l: &LensDesign, k: usize, max_memory_gb: f64) -> ReportSection {
    let computed = || -> ReportResult<ReportSection> {
        let r = aperture_workflows::lens_report::run(l, max_memory_gb)?;
        sections::lens::section(&r, k)
    };
    computed().unwrap_or_else(|e| {
        let mut s = ReportSection::not_computed(
            format!("{}-{k}", sections::lens::ID),
            format!("{}: {}", sections::lens::TITLE, l.name),
            &format!("lens section of {}", l.name),
            format!("lens_{k}"),
            &e,
        );
        s.after = Some("through-focus");
        s
    })
}

/// The "Spectral imaging: CASSI" section of CASSI design `k`; a failure
/// becomes a paragraph of the section, never a missing report.
fn cassi_section(c: &aperture_io::cassi::CassiDesign, k: usize) -> ReportSection {
    let computed = || -> ReportResult<ReportSection> {
        let r = aperture_workflows::cassi::report::run(c)?;
        sections::spectral::section(&r, k)
    };
    computed().unwrap_or_else(|e| {
        ReportSection::not_computed(
            format!("{}-{k}", sections::spectral::ID),
            format!("{}: {}", sections::spectral::TITLE, c.name),
            &format!("CASSI section of {}", c.name),
            format!("cassi_{k}"),
            &e,
        )
    })
}

/// The superresolution section on the centre of the embedded camera image;
/// a failure becomes a paragraph of the section, never a missing report.
fn superres() -> ReportSection {
    let computed = || -> ReportResult<ReportSection> {
        let d = aperture_io::multiaperture::parse(SUPERRES_ARRAY, "tombo").map_err(|problems| {
            aperture_io::IoError::Design {
                path: "(embedded examples/tombo.toml)".into(),
                problems,
            }
        })?;
        let camera = aperture_io::images::embedded_camera()?;
        let (scene, _) =
            aperture::imaging::centre_crop(&camera, SUPERRES_FINE_SIDE, SUPERRES_FINE_SIDE);
        let c = aperture_workflows::superres::compare_methods(
            &d,
            &scene,
            "examples/tombo.toml on the embedded camera image",
        )?;
        sections::superres::section(&c)
    };
    computed().unwrap_or_else(|e| sections::superres::not_computed(&e.to_string()))
}

/// The light-field section of an array with a `[camera]` and its lens
/// pitch (`None` otherwise); a failure becomes a paragraph of the section.
fn lightfield(m: &MultiapertureDesign, k: usize) -> Option<ReportSection> {
    let c = m.camera.as_ref()?;
    c.lens_pitch_m?;
    let tag = k.to_string();
    let computed = || -> ReportResult<ReportSection> {
        let camera = aperture_io::images::embedded_camera()?;
        let (scene, _) =
            aperture::imaging::centre_crop(&camera, SUPERRES_FINE_SIDE, SUPERRES_FINE_SIDE);
        let demo = aperture_workflows::lightfield::demo(m, &scene, &m.name)?;
        sections::lightfield::section(&demo, &tag)
    };
    Some(computed().unwrap_or_else(|e| ReportSection {
        section: crate::html::Section {
            id: format!("{}-{tag}", sections::lightfield::ID),
            title: sections::lightfield::TITLE.into(),
            blocks: vec![crate::html::Block::Text(format!("not computed: {e}"))],
        },
        files: Vec::new(),
        console: vec![format!("light-field section not computed: {e}")],
        json: (
            format!("lightfield_{tag}"),
            serde_json::json!({ "error": e.to_string() }),
        ),
        after: Some("superres"),
    }))
}

/// Every section of the computed results, in page order.
fn render(
    results: &[DesignResult],
    arrays: &[(
        MultiapertureDesign,
        aperture_workflows::multiaperture::Analysis,
    )],
    edof: &report_edof::EdofStudy,
    spec: &ReportSpec,
    extras: Vec<ReportSection>,
) -> ReportResult<Report> {
    let dof = sections::dof::entries(results);
    let mut ordered = vec![
        sections::systems::section(results)?,
        sections::dof::section(results)?,
        sections::psf::section(results)?,
        sections::mtf::section(results)?,
        sections::through_focus::section(results)?,
        sections::verdict::section(results, &dof, edof)?,
        sections::edof::section(edof)?,
    ];
    let mut entries = vec![(
        "edof_stopped_f_number".to_string(),
        serde_json::to_value(edof.stopped_f_number).unwrap_or(Value::Null),
    )];
    if arrays.is_empty() {
        entries.push(("multiaperture".into(), Value::Array(Vec::new())));
    } else {
        ordered.push(sections::multiaperture::section(arrays)?);
    }
    let mut placed = extras;
    placed.push(sections::xz::section(results)?);
    placed.push(sections::scaling::section(&spec.designs, &spec.arrays)?);
    let names: Vec<&str> = results.iter().map(|r| r.design.name.as_str()).collect();
    let subtitle = format!("{} design(s): {}. All numbers are in report.json; each figure's data is in the CSV named under it.", results.len(), names.join(", "));
    Ok(assemble(subtitle, ordered, placed, entries))
}
