//! One point through its workflow.

use crate::error::SweepError;
use crate::metrics::{flatten, Cell};
use crate::points::{design, Point};
use crate::spec::{SweepCommand, SweepSpec};
use aperture_io::design::any::AnyDesign;
use aperture_workflows::edof::EdofSpec;
use aperture_workflows::psf::PsfSpec;
use aperture_workflows::through_focus::ThroughFocusSpec;
use aperture_workflows::Silent;
use std::time::Instant;

/// The result of one point: a row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct PointResult {
    /// The point's index.
    pub index: usize,
    /// The point's seed.
    pub seed: u64,
    /// The axis values, `(key, value)` in the order of the sweep file.
    pub values: Vec<(String, Cell)>,
    /// The workflow's summary, flattened ([`crate::metrics`]).
    pub metrics: Vec<(String, Cell)>,
    /// Why the workflow failed at this point, when it did (the metrics are
    /// then empty).
    pub error: Option<String>,
    /// Wall-clock seconds of the point (design, workflow, flattening).
    pub seconds: f64,
}

impl PointResult {
    /// The result of point `p`: its index, seed and axis values (as cells),
    /// with the metrics, error and seconds given.
    pub fn of_point(
        p: &crate::points::Point,
        metrics: Vec<(String, Cell)>,
        error: Option<String>,
        seconds: f64,
    ) -> Self {
        PointResult {
            index: p.index,
            seed: p.seed,
            values: p
                .values
                .iter()
                .map(|(k, v)| (k.clone(), Cell::of_toml(v)))
                .collect(),
            metrics,
            error,
            seconds,
        }
    }
}

/// Runs point `p` of `spec`; `base` is the base design's table
/// ([`crate::points::base_table`]). A point whose design is invalid is an
/// error (the sweep validates every point first); a workflow that fails
/// at the point is recorded in [`PointResult::error`].
///
/// # Errors
/// The point's design problems.
pub fn run_point(
    spec: &SweepSpec,
    base: &toml::Table,
    p: &Point,
) -> Result<PointResult, SweepError> {
    let start = Instant::now();
    let d = design(spec, base, p).map_err(|e| SweepError::Points {
        invalid: 1,
        total: crate::points::count(spec),
        shown: vec![format!("  {}: {e}", crate::points::describe(p))],
    })?;
    let (metrics, error) = match summary(spec, d, p.seed) {
        Ok(v) => (flatten(&v), None),
        Err(e) => (Vec::new(), Some(e.to_string())),
    };
    Ok(PointResult::of_point(
        p,
        metrics,
        error,
        start.elapsed().as_secs_f64(),
    ))
}

fn json(v: &impl serde::Serialize) -> Result<serde_json::Value, SweepError> {
    serde_json::to_value(v).map_err(|e| {
        SweepError::Scheduler(format!("internal: the summary does not serialise: {e}"))
    })
}

/// The command's summary at one design.
fn summary(spec: &SweepSpec, d: AnyDesign, seed: u64) -> Result<serde_json::Value, SweepError> {
    match (&spec.command, d) {
        (SweepCommand::Validate, d) => Ok(serde_json::json!({ "kind": d.kind() })),
        (SweepCommand::Superres(o), AnyDesign::Multiaperture(m)) => {
            crate::superres::summary(o, &m, seed)
        }
        (SweepCommand::Superres(_), AnyDesign::Imaging(_)) => Err(SweepError::spec(
            &spec.label,
            "command",
            "superres",
            "superres needs a multiaperture design (a [multiaperture] section)",
        )),
        (_, d) => imaging_summary(spec, d),
    }
}

fn imaging_summary(spec: &SweepSpec, d: AnyDesign) -> Result<serde_json::Value, SweepError> {
    let AnyDesign::Imaging(design) = d else {
        return Err(SweepError::spec(
            &spec.label,
            "command",
            spec.command.name(),
            "this command needs an imaging design ([optics] and [pupil])",
        ));
    };
    let design = *design;
    match &spec.command {
        SweepCommand::Validate | SweepCommand::Superres(_) => {
            Ok(serde_json::json!({ "kind": "imaging" }))
        }
        SweepCommand::Psf => {
            let r = aperture_workflows::psf::psf(&PsfSpec {
                design,
                max_memory_gb: spec.max_memory_gb,
            })?;
            json(&r.summary)
        }
        SweepCommand::ThroughFocus(planes) => {
            let w20_waves = planes.w20_waves(&design);
            let r = aperture_workflows::through_focus::through_focus(&ThroughFocusSpec {
                design,
                w20_waves,
                max_memory_gb: spec.max_memory_gb,
            })?;
            json(&r.summary)
        }
        SweepCommand::Edof => {
            let scene = crate::scene::edof_scene(&design)?;
            let settings = design.edof.clone().unwrap_or_default();
            let es = EdofSpec::new(design, settings, scene, None)?;
            let r = aperture_workflows::edof::run(&es, &Silent)?;
            json(&r.summary())
        }
    }
}
