//! The studies as one call each: the multiaperture analysis and capture,
//! the EDOF study and the architect's report. Each returns its summary as
//! JSON text (the `summary.json` / `report.json` the command line writes,
//! from the same serde types) beside its arrays; the Python package wraps
//! them in result objects.

use crate::arrays::{image, out2, out3, AnyArray};
use crate::design::PyDesign;
use crate::errors::{compute, invalid, Failure};
use crate::progress::Bar;
use aperture_workflows::edof::{check_scene, study_pixels, EdofSpec};
use aperture_workflows::multiaperture::{analyze as analyze_array, AnalysisSpec};
use aperture_workflows::tombo::{
    depth_map, simulate, DepthSpec, FixedPatternSpec, LensletGeometry, SimulateSpec,
};
use ndarray::{Array2, Array3};
use numpy::{PyArray2, PyArray3};
use pyo3::prelude::*;
use std::path::PathBuf;

fn json(v: &impl serde::Serialize) -> Result<String, Failure> {
    serde_json::to_string(v).map_err(|e| Failure::Runtime(format!("serialising the summary: {e}")))
}

/// Native `multiaperture.analyze`: (summary JSON, stf.csv text, mse.csv text).
#[pyfunction]
pub fn analyze_native(
    py: Python<'_>,
    design: PyRef<'_, PyDesign>,
) -> PyResult<(String, String, String)> {
    let d = design.multiaperture("multiaperture.analyze")?.clone();
    compute(py, move || {
        let r = analyze_array(&AnalysisSpec { design: d })?;
        Ok((json(&r.summary)?, r.stf_csv(), r.mse_csv()))
    })
}

/// A depth map: finite values > 0 or +inf (the sky); the library checks the rule.
fn depth_array(a: &AnyArray<'_>) -> Result<Array2<f64>, Failure> {
    let v = a
        .as_array()
        .into_dimensionality::<ndarray::Ix2>()
        .map_err(|_| {
            invalid(
                "depth",
                format!("an array of shape {:?}", a.as_array().shape()),
                "give a 2D array of object distances in metres, one per scene pixel",
            )
        })?;
    Ok(v.to_owned())
}

/// The frames of a capture as one `(k, ny, nx)` array.
fn frames3(frames: &[Array2<f64>]) -> Array3<f64> {
    let (r, c) = frames.first().map(|f| f.dim()).unwrap_or((0, 0));
    Array3::from_shape_fn((frames.len(), r, c), |(k, i, j)| frames[k][[i, j]])
}

type Capture = (
    String,
    Py<PyArray3<f64>>,
    Py<PyArray2<f64>>,
    Py<PyArray2<f64>>,
);

/// Native `multiaperture.simulate`: (summary JSON, frames, shifts (dy, dx)
/// in the registration convention, truth).
#[pyfunction]
#[pyo3(signature = (design, scene, depth=None, seed=1, fixed_pattern=None))]
pub fn simulate_native(
    py: Python<'_>,
    design: PyRef<'_, PyDesign>,
    scene: AnyArray<'_>,
    depth: Option<AnyArray<'_>>,
    seed: u64,
    fixed_pattern: Option<(f64, f64)>,
) -> PyResult<Capture> {
    let d = design.multiaperture("multiaperture.simulate")?.clone();
    let scene = image("scene", &scene)?;
    if let Some(((i, j), v)) = scene
        .indexed_iter()
        .find(|(_, v)| !(0.0..=1.0).contains(*v))
    {
        return Err(invalid(
            "scene",
            format!("{v} at [{i}, {j}]"),
            "scale the scene to [0, 1] (fractions of full well)",
        )
        .into());
    }
    let depth = depth.map(|z| depth_array(&z)).transpose()?;
    let cap = compute(py, move || {
        let depth = match depth {
            Some(z) => Some(DepthSpec {
                map: depth_map("depth", z)?,
                file: "depth (array)".into(),
                geometry: LensletGeometry::of(&d, "design")?,
            }),
            None => None,
        };
        let fixed_pattern = fixed_pattern.map(|(gain_std, offset_std)| FixedPatternSpec {
            gain_std,
            offset_std,
        });
        let cap = simulate(&SimulateSpec {
            design: &d,
            scene,
            depth,
            fixed_pattern,
            seed,
        })?;
        Ok(cap)
    })?;
    let shifts = Array2::from_shape_fn((cap.shifts.len(), 2), |(k, c)| {
        let s = cap.shifts[k];
        if c == 0 {
            -s.dy_px
        } else {
            -s.dx_px
        }
    });
    let mut summary =
        serde_json::to_value(&cap.summary).map_err(|e| Failure::Runtime(e.to_string()))?;
    if let Some(o) = summary.as_object_mut() {
        let w: Vec<String> = cap.warnings.iter().map(|w| w.to_string()).collect();
        o.insert("warnings".into(), serde_json::json!(w));
    }
    Ok((
        summary.to_string(),
        out3(py, frames3(&cap.frames)),
        out2(py, shifts),
        out2(py, cap.truth),
    ))
}

/// The EDOF scene when none is given: the `[edof]` scene file (luminance,
/// centre-cropped to `scene_size`) or its generated target.
#[pyfunction]
#[pyo3(signature = (design, scene=None, depth=None, progress=false, precision=None))]
pub fn edof_native(
    py: Python<'_>,
    design: PyRef<'_, PyDesign>,
    scene: Option<AnyArray<'_>>,
    depth: Option<AnyArray<'_>>,
    progress: bool,
    precision: Option<String>,
) -> PyResult<String> {
    let mut d = design.imaging("edof.study")?.clone();
    d.system.sampling.precision =
        crate::optics::precision_keyword(precision.as_deref(), d.system.sampling.precision)?;
    let scene = scene.map(|s| image("scene", &s)).transpose()?;
    let depth = depth.map(|z| depth_array(&z)).transpose()?;
    compute(py, move || {
        // the study's pixel model must exist before any scene is read
        study_pixels(&d.system)?;
        let scene = match scene {
            Some(s) => {
                check_scene(&s, "scene")?;
                s
            }
            None => aperture_sweep::scene::edof_scene(&d)?,
        };
        let depth = depth
            .map(|z| aperture::imaging::depth::DepthMap::new("depth", z).map_err(Failure::from))
            .transpose()?;
        let settings = d.edof.clone().unwrap_or_default();
        let spec = EdofSpec::new(d, settings, scene, depth)?;
        let bar = Bar::new(progress);
        let r = aperture_workflows::edof::run(&spec, &bar)?;
        bar.finish();
        json(&r.summary())
    })
}

/// Native `report`: writes `index.html`, `report.json` and the section
/// files into `out_dir` (atomically) and returns report.json's text.
#[pyfunction]
#[pyo3(signature = (designs, out_dir, progress=false, max_memory_gb=8.0))]
pub fn report_native(
    py: Python<'_>,
    designs: Vec<PyRef<'_, PyDesign>>,
    out_dir: PathBuf,
    progress: bool,
    max_memory_gb: f64,
) -> PyResult<String> {
    let (mut imaging, mut arrays) = (Vec::new(), Vec::new());
    for d in &designs {
        match &d.parsed {
            crate::design::Parsed::Imaging(x) => imaging.push((**x).clone()),
            crate::design::Parsed::Multiaperture(x) => arrays.push((**x).clone()),
        }
    }
    compute(py, move || {
        let spec = if imaging.is_empty() && arrays.is_empty() {
            aperture_report::ReportSpec::embedded_defaults(max_memory_gb)?
        } else {
            aperture_report::ReportSpec::new(imaging, arrays, max_memory_gb)?
        };
        let bar = Bar::new(progress);
        let page = aperture_report::build_report(&spec, Vec::new(), &bar)?;
        bar.finish();
        std::fs::create_dir_all(&out_dir).map_err(|e| {
            Failure::Runtime(format!(
                "cannot create the output folder {}: {e}",
                out_dir.display()
            ))
        })?;
        for (name, bytes) in &page.files {
            aperture_io::atomic::write_bytes(&out_dir.join(name), bytes)?;
        }
        let text = serde_json::to_string_pretty(&page.json)
            .map_err(|e| Failure::Runtime(e.to_string()))?
            + "\n";
        aperture_io::atomic::write_bytes(&out_dir.join("report.json"), text.as_bytes())?;
        aperture_io::atomic::write_bytes(&out_dir.join("index.html"), page.html.as_bytes())?;
        Ok(text)
    })
}
