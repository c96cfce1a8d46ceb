//! Real lenses: `aperture.lens.trace` and `aperture.lens.scale`. A lens
//! design is given as its TOML text (the Python side reads files); the
//! summaries are the JSON of `aperture lens` / `aperture lens-scale`, from
//! the same serde types, beside numpy arrays of the OPD and the PSF.

use crate::arrays::out2;
use crate::errors::{compute, invalid, Failure};
use aperture_workflows::lens::{LensSpec, PupilSampling};
use aperture_workflows::lens_scale::LensScaleSpec;
use aperture_workflows::WorkflowError;
use numpy::PyArray2;
use pyo3::prelude::*;

fn json(v: &impl serde::Serialize) -> Result<String, Failure> {
    serde_json::to_string(v).map_err(|e| Failure::Runtime(format!("serialising the summary: {e}")))
}

/// A prescription that cannot be traced is the caller's input: `ValueError`.
fn lens_failure(e: WorkflowError) -> Failure {
    match e {
        WorkflowError::Lens(l) => Failure::Value(l.to_string()),
        other => other.into(),
    }
}

fn design(text: &str, name: &str) -> Result<aperture_io::lens::LensDesign, Failure> {
    aperture_io::lens::parse(text, name).map_err(|problems| {
        let lines: Vec<String> = problems.iter().map(ToString::to_string).collect();
        Failure::Value(format!(
            "{name}: {} problem(s):\n  {}",
            lines.len(),
            lines.join("\n  ")
        ))
    })
}

type Traced = (String, Py<PyArray2<f64>>, Py<PyArray2<f64>>, String);

/// Native `lens.trace`: (summary JSON, OPD map in waves, PSF, mtf.csv text).
#[pyfunction]
#[pyo3(signature = (text, name, rays=128, sampling="uniform", opd_samples=128))]
pub fn lens_trace_native(
    py: Python<'_>,
    text: String,
    name: String,
    rays: usize,
    sampling: &str,
    opd_samples: usize,
) -> PyResult<Traced> {
    let sampling = match sampling {
        "uniform" => PupilSampling::Uniform,
        "hexapolar" => PupilSampling::Hexapolar,
        other => {
            return Err(invalid(
                "sampling",
                format!("{other:?}"),
                "use \"uniform\" or \"hexapolar\"",
            )
            .into())
        }
    };
    let (summary, opd, psf, mtf) = compute(py, move || {
        let d = design(&text, &name)?;
        let r = aperture_workflows::lens::run(&LensSpec {
            design: d,
            rays,
            sampling,
            opd_samples,
            padding: 2.0,
        })
        .map_err(lens_failure)?;
        Ok((
            json(&r.summary)?,
            r.opd_waves.clone(),
            r.psf.data.clone(),
            r.mtf_csv(),
        ))
    })?;
    Ok((summary, out2(py, opd), out2(py, psf), mtf))
}

/// Native `lens.scale`: the lens-scale summary JSON.
#[pyfunction]
#[pyo3(signature = (text, name, scales, f_numbers, field_deg=0.0, rays=128))]
pub fn lens_scale_native(
    py: Python<'_>,
    text: String,
    name: String,
    scales: Vec<f64>,
    f_numbers: Vec<f64>,
    field_deg: f64,
    rays: usize,
) -> PyResult<String> {
    compute(py, move || {
        let d = design(&text, &name)?;
        let r = aperture_workflows::lens_scale::run(&LensScaleSpec {
            design: d,
            scales,
            f_numbers,
            field_deg,
            rays,
            opd_samples: 64,
        })
        .map_err(lens_failure)?;
        json(&r)
    })
}
