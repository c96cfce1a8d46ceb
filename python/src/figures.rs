//! Brady's chapter 10 figures: `aperture.figures`. The figure is the JSON
//! of the typed [`aperture_figures::Figure`] (parameters, checks, curves)
//! with each map's values beside it as a numpy array; the Python side turns
//! the curves into numpy arrays too.

use crate::arrays::out2;
use crate::errors::{compute, Failure};
use aperture_figures::{FigureError, Panel};
use numpy::PyArray2;
use pyo3::prelude::*;

/// An unknown id is the caller's input (`ValueError`); anything else is ours.
fn failure(e: FigureError) -> Failure {
    match e {
        FigureError::UnknownId { .. } => Failure::Value(e.to_string()),
        other => Failure::Runtime(other.to_string()),
    }
}

type Maps = Vec<(String, usize, Py<PyArray2<f64>>)>;

/// The known figure ids, in page order.
#[pyfunction]
pub fn figure_ids() -> Vec<String> {
    aperture_figures::known_ids()
        .into_iter()
        .map(String::from)
        .collect()
}

/// Native `figures.figure`: (figure JSON, [(panel stem, map index, values)]).
#[pyfunction]
pub fn figure_native(py: Python<'_>, id: String) -> PyResult<(String, Maps)> {
    let fig = compute(py, || aperture_figures::build(&id).map_err(failure))?;
    let json = serde_json::to_string(&fig)
        .map_err(|e| Failure::Runtime(format!("serialising the figure: {e}")))?;
    let mut maps = Vec::new();
    for p in fig.panels {
        if let Panel::Maps(m) = p {
            for (k, map) in m.maps.into_iter().enumerate() {
                maps.push((m.stem.clone(), k, out2(py, map.values)));
            }
        }
    }
    Ok((json, maps))
}
