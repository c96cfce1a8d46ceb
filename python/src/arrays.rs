//! numpy arrays in and out.
//!
//! Inputs are anything `numpy.asarray` takes (float32, integers, lists),
//! converted to float64; they are copied into Rust-owned arrays, so the
//! caller's arrays are never modified and may change while the GIL is
//! released. Shapes are checked here, with `ValueError`s that name the
//! argument: arrays are C-order `(ny, nx)`, `[row][column] = [y][x]`.
//! Outputs are new float64 arrays that numpy takes over without a copy.

use crate::errors::{invalid, Failure};
use ndarray::{Array2, Array3, Ix2, Ix3};
use numpy::{AllowTypeChange, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// An input array of any shape, as float64.
pub type AnyArray<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;

fn finite(name: &str, values: impl Iterator<Item = f64>) -> Result<(), Failure> {
    for (k, v) in values.enumerate() {
        if !v.is_finite() {
            return Err(invalid(
                name,
                format!("{v} (flat index {k})"),
                "every sample must be finite: replace NaN and inf before the call",
            ));
        }
    }
    Ok(())
}

/// A 2D image `(ny, nx)`, non-empty and finite.
pub fn image(name: &str, a: &AnyArray<'_>) -> Result<Array2<f64>, Failure> {
    let shape = a.shape().to_vec();
    let v = a.as_array().into_dimensionality::<Ix2>().map_err(|_| {
        invalid(
            name,
            format!("an array of shape {shape:?}"),
            "give a 2D array (ny, nx)",
        )
    })?;
    if v.is_empty() {
        return Err(invalid(
            name,
            format!("an array of shape {shape:?}"),
            "give a non-empty 2D array",
        ));
    }
    finite(name, v.iter().copied())?;
    Ok(v.to_owned())
}

/// A stack `(k, ny, nx)` of 2D frames (a 3D array or a list of 2D arrays).
pub fn stack(name: &str, a: &AnyArray<'_>) -> Result<Vec<Array2<f64>>, Failure> {
    let shape = a.shape().to_vec();
    let v = a.as_array().into_dimensionality::<Ix3>().map_err(|_| {
        invalid(
            name,
            format!("an array of shape {shape:?}"),
            "give a 3D array (frames, ny, nx) or a list of equal-size 2D arrays",
        )
    })?;
    if v.is_empty() {
        return Err(invalid(
            name,
            format!("an array of shape {shape:?}"),
            "give at least one non-empty frame",
        ));
    }
    finite(name, v.iter().copied())?;
    Ok(v.outer_iter().map(|f| f.to_owned()).collect())
}

/// A 1D sequence of finite values.
pub fn vector(name: &str, a: &AnyArray<'_>) -> Result<Vec<f64>, Failure> {
    let shape = a.shape().to_vec();
    let v = a.as_array();
    let v = if v.ndim() == 0 {
        vec![v.iter().copied().next().unwrap_or(f64::NAN)]
    } else if v.ndim() == 1 {
        v.iter().copied().collect()
    } else {
        return Err(invalid(
            name,
            format!("an array of shape {shape:?}"),
            "give a 1D sequence of numbers",
        ));
    };
    finite(name, v.iter().copied())?;
    Ok(v)
}

/// A new numpy array owning `a` (no copy).
pub fn out2(py: Python<'_>, a: Array2<f64>) -> Py<numpy::PyArray2<f64>> {
    numpy::PyArray2::from_owned_array(py, a).unbind()
}

/// A new numpy array owning `a` (no copy).
pub fn out3(py: Python<'_>, a: Array3<f64>) -> Py<numpy::PyArray3<f64>> {
    numpy::PyArray3::from_owned_array(py, a).unbind()
}

/// A new 1D numpy array owning `v` (no copy).
pub fn out1(py: Python<'_>, v: Vec<f64>) -> Py<numpy::PyArray1<f64>> {
    numpy::PyArray1::from_vec(py, v).unbind()
}
