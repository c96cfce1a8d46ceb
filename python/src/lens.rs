//! Real lenses: `aperture.lens.trace`, `aperture.lens.scale`, and the lens
//! as an imaging design: `aperture.lens.psf` and `aperture.lens.through_focus`. A lens
//! design is given as its TOML text (the Python side reads files); the
//! summaries are the JSON of `aperture lens` / `aperture lens-scale`, from
//! the same serde types, beside numpy arrays of the OPD and the PSF.

use crate::arrays::{image, out2, AnyArray};
use crate::errors::{compute, invalid, Failure};
use crate::optics::{psf_object, through_focus_object, Psf, ThroughFocus};
use crate::progress::Bar;
use aperture_workflows::edof::{check_scene, lens_camera_design, EdofSpec};
use aperture_workflows::lens::{LensSpec, PupilSampling};
use aperture_workflows::lens_imaging::{imaging_design, lens_focus_stack, lens_psf, LensPupilSpec};
use aperture_workflows::lens_scale::LensScaleSpec;
use aperture_workflows::through_focus::{Planes, Range};
use aperture_workflows::WorkflowError;
use numpy::PyArray2;
use pyo3::prelude::*;
use std::path::PathBuf;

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

type Traced = (
    String,
    Py<PyArray2<f64>>,
    Option<Py<PyArray2<f64>>>,
    Option<String>,
);

/// Native `lens.trace`: (summary JSON, OPD map in waves, PSF, mtf.csv text);
/// no PSF nor MTF when the wavefront cannot be resolved (a warning says so).
#[pyfunction]
#[pyo3(signature = (text, name, rays=128, sampling="uniform", opd_samples=None))]
pub fn lens_trace_native(
    py: Python<'_>,
    text: String,
    name: String,
    rays: usize,
    sampling: &str,
    opd_samples: Option<usize>,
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
            r.psf.as_ref().map(|p| p.data.clone()),
            r.psf.as_ref().map(|_| r.mtf_csv()),
        ))
    })?;
    Ok((summary, out2(py, opd), psf.map(|p| out2(py, p)), mtf))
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

/// The pupil of a lens design as the library takes it (`field_deg = None`:
/// the lens's first field angle; padding Q = 2).
fn pupil_spec(field_deg: Option<f64>, opd_samples: Option<usize>) -> LensPupilSpec {
    LensPupilSpec {
        field_deg,
        opd_samples,
        ..LensPupilSpec::default()
    }
}

/// Native `lens.psf`: the polychromatic PSF at one field angle (`aperture
/// psf LENS.toml`).
#[pyfunction]
#[pyo3(signature = (text, name, field_deg=None, opd_samples=None, max_memory_gb=8.0))]
pub fn lens_psf_native(
    py: Python<'_>,
    text: String,
    name: String,
    field_deg: Option<f64>,
    opd_samples: Option<usize>,
    max_memory_gb: f64,
) -> PyResult<Psf> {
    let r = compute(py, move || {
        let d = design(&text, &name)?;
        let spec = pupil_spec(field_deg, opd_samples);
        lens_psf(&d, &spec, max_memory_gb).map_err(lens_failure)
    })?;
    let stretch = r.summary.image_stretch.map(|[x, y]| (x, y));
    let mut p = psf_object(py, r.psf, 0.0);
    p.image_stretch = stretch;
    Ok(p)
}

/// Native `lens.through_focus`: planes as W20 (waves of the primary
/// wavelength) or image-plane shifts (µm), exactly one of the two.
#[pyfunction]
#[pyo3(signature = (text, name, w20_waves=None, dz_um=None, field_deg=None, opd_samples=None, monochromatic=false, max_memory_gb=8.0))]
#[allow(clippy::too_many_arguments)]
pub fn lens_through_focus_native(
    py: Python<'_>,
    text: String,
    name: String,
    w20_waves: Option<Vec<f64>>,
    dz_um: Option<Vec<f64>>,
    field_deg: Option<f64>,
    opd_samples: Option<usize>,
    monochromatic: bool,
    max_memory_gb: f64,
) -> PyResult<ThroughFocus> {
    let r = compute(py, move || {
        let d = design(&text, &name)?;
        let spec = pupil_spec(field_deg, opd_samples);
        let w20 = match (w20_waves, dz_um) {
            (Some(w), None) => w,
            (None, Some(dz)) => {
                let imaging = imaging_design(&d, &spec).map_err(lens_failure)?;
                dz.iter()
                    .flat_map(|z| {
                        Planes::ImageShiftUm(Range {
                            start: *z,
                            stop: *z,
                            count: 1,
                        })
                        .w20_waves(&imaging)
                    })
                    .collect()
            }
            _ => {
                return Err(invalid(
                    "w20_waves / dz_um",
                    "both or neither given",
                    "give the planes as w20_waves (waves) or as dz_um (image-plane shifts, µm)",
                ))
            }
        };
        if let Some(bad) = w20.iter().find(|w| !w.is_finite()) {
            return Err(invalid("w20_waves / dz_um", bad, "planes must be finite"));
        }
        lens_focus_stack(&d, &spec, &w20, monochromatic, max_memory_gb).map_err(lens_failure)
    })?;
    through_focus_object(py, r)
}

/// Native `lens.edof`: the EDOF study with the traced lens as its clear
/// lens (`aperture edof LENS.toml`); `base` resolves the `[edof]` scene
/// file; returns summary.json's text.
#[pyfunction]
#[pyo3(signature = (text, name, base, scene=None, progress=false))]
pub fn lens_edof_native(
    py: Python<'_>,
    text: String,
    name: String,
    base: PathBuf,
    scene: Option<AnyArray<'_>>,
    progress: bool,
) -> PyResult<String> {
    let scene = scene.map(|s| image("scene", &s)).transpose()?;
    compute(py, move || {
        let d = aperture_io::lens::parse_in(&text, &base, &name).map_err(|problems| {
            let lines: Vec<String> = problems.iter().map(ToString::to_string).collect();
            Failure::Value(format!(
                "{name}: {} problem(s):\n  {}",
                lines.len(),
                lines.join("\n  ")
            ))
        })?;
        let camera = lens_camera_design(&d).map_err(lens_failure)?;
        let scene = match scene {
            Some(s) => {
                check_scene(&s, "scene")?;
                s
            }
            None => aperture_sweep::scene::edof_scene(&camera)?,
        };
        let settings = camera.edof.clone().unwrap_or_default();
        let spec = EdofSpec::for_lens(d, settings, scene, None).map_err(lens_failure)?;
        let bar = Bar::new(progress);
        let r = aperture_workflows::edof::run(&spec, &bar).map_err(lens_failure)?;
        bar.finish();
        json(&r.summary())
    })
}
