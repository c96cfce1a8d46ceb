//! numpy arrays in and out.
//!
//! Inputs are anything `numpy.asarray` takes (float32, integers, lists),
//! converted to float64; they are copied into Rust-owned arrays, so the
//! caller's arrays are never modified and may change while the GIL is
//! released. Shapes are checked here, with `ValueError`s that name the
//! argument: arrays are C-order `(ny, nx)`, `[row][column] = [y][x]`.
//! Outputs are new float64 arrays that numpy takes over without a copy.

use crate::errors::{invalid, Failure};
use ndarray::{Array, Array2, Array3, ArrayView, Dimension, Ix2, Ix3};
use numpy::{AllowTypeChange, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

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

/// Samples below which an input is copied on the calling thread alone.
const PARALLEL_COPY_MIN: usize = 1 << 18;

/// A Rust-owned copy of `v`, every sample checked finite in the same pass.
///
/// A C-contiguous input of at least [`PARALLEL_COPY_MIN`] samples (2 MB) is
/// copied by all threads, each checking what it copies while it is in
/// registers: on a 2048² image this replaces a check pass and a copy pass
/// (three streams of 32 MB) by one copy. The error, on the rare failure,
/// comes from a second scan that names the first non-finite sample.
fn owned_finite<D: Dimension>(
    name: &str,
    v: ArrayView<'_, f64, D>,
) -> Result<Array<f64, D>, Failure> {
    let shape_error = |e: ndarray::ShapeError| invalid(name, e, "give a C-ordered numeric array");
    let owned = match v.as_slice() {
        Some(src) if src.len() >= PARALLEL_COPY_MIN => {
            let bad = AtomicBool::new(false);
            let mut data = Vec::with_capacity(src.len());
            src.par_iter()
                .with_min_len(1 << 14)
                .map(|&x| {
                    if !x.is_finite() {
                        bad.store(true, Ordering::Relaxed);
                    }
                    x
                })
                .collect_into_vec(&mut data);
            if bad.load(Ordering::Relaxed) {
                finite(name, src.iter().copied())?;
            }
            Array::from_shape_vec(v.raw_dim(), data).map_err(shape_error)?
        }
        _ => {
            finite(name, v.iter().copied())?;
            v.to_owned()
        }
    };
    Ok(owned)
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
    owned_finite(name, v)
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
