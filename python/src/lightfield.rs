//! Light fields from a camera array (`aperture.lightfield`): refocus, depth
//! and reconstruct on `aperture_workflows::lightfield`, the frames a
//! `(K, ny, nx)` array in lens order (frame k = lenslet row·n + column, as
//! `multiaperture.simulate` returns them).

use crate::arrays::{out2, out3, stack, AnyArray};
use crate::design::PyDesign;
use crate::errors::{compute, invalid, Failure};
use aperture_workflows::lightfield::{
    depth, depth_search, lenslet_array, reconstruct, refocus, DepthRange, DepthSpec,
    LightfieldMethod, ReconstructSpec, RefocusSpec,
};
use ndarray::{Array2, Array3};
use numpy::{PyArray2, PyArray3};
use pyo3::prelude::*;

fn json(v: &impl serde::Serialize) -> Result<String, Failure> {
    serde_json::to_string(v).map_err(|e| Failure::Runtime(format!("serialising the summary: {e}")))
}

fn range(depths_m: (f64, f64, usize)) -> Result<DepthRange, Failure> {
    let (a, b, n) = depths_m;
    Ok(DepthRange::parse("depths_m", &format!("{a}:{b}:{n}"))?)
}

fn volume(planes: &[Array2<f64>]) -> Array3<f64> {
    let (h, w) = planes[0].dim();
    Array3::from_shape_fn((planes.len(), h, w), |(k, i, j)| planes[k][[i, j]])
}

type Pair = (Py<PyArray2<f64>>, Py<PyArray2<f64>>);

/// Native `lightfield.refocus`: (summary JSON, stack, all-in-focus, depth from focus).
#[pyfunction]
pub fn lightfield_refocus_native(
    py: Python<'_>,
    design: PyRef<'_, PyDesign>,
    frames: AnyArray<'_>,
    depths_m: (f64, f64, usize),
    focus_window_px: usize,
) -> PyResult<(String, Py<PyArray3<f64>>, Pair)> {
    let d = design.multiaperture("lightfield.refocus")?.clone();
    let frames = stack("frames", &frames)?;
    let depths = range(depths_m)?;
    let res = compute(py, move || {
        let array = lenslet_array(&d, &d.name)?;
        Ok(refocus(&RefocusSpec {
            array,
            frames,
            depths,
            focus_window_px,
        })?)
    })?;
    let s = json(&res)?;
    Ok((
        s,
        out3(py, volume(&res.stack)),
        (out2(py, res.all_in_focus), out2(py, res.depth_from_focus_m)),
    ))
}

/// Native `lightfield.depth`: (summary JSON, depth_m, confidence).
#[pyfunction]
#[pyo3(signature = (design, frames, near_m=None, far_m=None, window_px=2, min_confidence=0.5))]
pub fn lightfield_depth_native(
    py: Python<'_>,
    design: PyRef<'_, PyDesign>,
    frames: AnyArray<'_>,
    near_m: Option<f64>,
    far_m: Option<f64>,
    window_px: usize,
    min_confidence: f64,
) -> PyResult<(String, Pair)> {
    let d = design.multiaperture("lightfield.depth")?.clone();
    let frames = stack("frames", &frames)?;
    let search =
        depth_search(&d, near_m, far_m, window_px, min_confidence).map_err(Failure::from)?;
    let res = compute(py, move || {
        let array = lenslet_array(&d, &d.name)?;
        Ok(depth(&DepthSpec {
            array,
            frames,
            search,
        })?)
    })?;
    let s = json(&res)?;
    Ok((s, (out2(py, res.depth_m), out2(py, res.confidence))))
}

/// Native `lightfield.reconstruct`: (summary JSON, volume).
#[pyfunction]
pub fn lightfield_reconstruct_native(
    py: Python<'_>,
    design: PyRef<'_, PyDesign>,
    frames: AnyArray<'_>,
    depths_m: (f64, f64, usize),
    method: &str,
    iterations: Option<usize>,
    non_negative: bool,
) -> PyResult<(String, Py<PyArray3<f64>>)> {
    let d = design.multiaperture("lightfield.reconstruct")?.clone();
    let frames = stack("frames", &frames)?;
    let depths = range(depths_m)?;
    let method = match method {
        "backproject" => LightfieldMethod::Backproject,
        "sart" => LightfieldMethod::Sart,
        "sirt" => LightfieldMethod::Sirt,
        "cgls" => LightfieldMethod::Cgls,
        other => {
            return Err(invalid(
                "method",
                format!("'{other}'"),
                "use 'backproject', 'sart', 'sirt' or 'cgls'",
            )
            .into())
        }
    };
    let res = compute(py, move || {
        let array = lenslet_array(&d, &d.name)?;
        Ok(reconstruct(&ReconstructSpec {
            array,
            frames,
            depths,
            method,
            iterations,
            non_negative,
        })?)
    })?;
    let s = json(&res)?;
    Ok((s, out3(py, volume(&res.volume))))
}
