//! `.npy` arrays in and out (numpy-compatible, float64 out; float32/float64 in).

use crate::atomic::write_with;
use crate::error::IoError;
use ndarray::{Array2, Array3};
use ndarray_npy::{ReadNpyExt, WriteNpyExt};
use std::path::Path;

/// Writes a 2D float64 array to `.npy`, atomically.
///
/// # Errors
/// [`IoError::Write`].
pub fn write_npy2(path: &Path, a: &Array2<f64>) -> Result<(), IoError> {
    write_with(path, |w| a.write_npy(w).map_err(|e| e.to_string()))
}

/// Writes a 3D float64 array to `.npy`, atomically.
///
/// # Errors
/// [`IoError::Write`].
pub fn write_npy3(path: &Path, a: &Array3<f64>) -> Result<(), IoError> {
    write_with(path, |w| a.write_npy(w).map_err(|e| e.to_string()))
}

/// Reads a 2D `.npy` of float64 or float32 into float64.
///
/// # Errors
/// [`IoError::Read`] for a missing, corrupt or non-2D/non-float file.
pub fn read_npy2(path: &Path) -> Result<Array2<f64>, IoError> {
    let err = |reason: String| IoError::Read {
        path: path.display().to_string(),
        reason,
    };
    let bytes = std::fs::read(path).map_err(|e| err(e.to_string()))?;
    if let Ok(a) = Array2::<f64>::read_npy(&bytes[..]) {
        return Ok(a);
    }
    match Array2::<f32>::read_npy(&bytes[..]) {
        Ok(a) => Ok(a.mapv(f64::from)),
        Err(e) => Err(err(format!("not a 2D float64/float32 .npy array ({e})"))),
    }
}

/// Reads a 2D or 3D `.npy` of float64 or float32 into float64 as a stack of
/// 2D planes (a 2D array is one plane; a 3D array `(planes, rows, columns)`
/// gives its planes in order).
///
/// # Errors
/// [`IoError::Read`] for a missing, corrupt or non-float file, or another
/// dimensionality.
pub fn read_npy_planes(path: &Path) -> Result<Vec<Array2<f64>>, IoError> {
    let err = |reason: String| IoError::Read {
        path: path.display().to_string(),
        reason,
    };
    let bytes = std::fs::read(path).map_err(|e| err(e.to_string()))?;
    let planes = |a: Array3<f64>| a.outer_iter().map(|p| p.to_owned()).collect::<Vec<_>>();
    if let Ok(a) = Array3::<f64>::read_npy(&bytes[..]) {
        return Ok(planes(a));
    }
    if let Ok(a) = Array3::<f32>::read_npy(&bytes[..]) {
        return Ok(planes(a.mapv(f64::from)));
    }
    if let Ok(a) = Array2::<f64>::read_npy(&bytes[..]) {
        return Ok(vec![a]);
    }
    match Array2::<f32>::read_npy(&bytes[..]) {
        Ok(a) => Ok(vec![a.mapv(f64::from)]),
        Err(e) => Err(err(format!(
            "not a 2D or 3D float64/float32 .npy array ({e})"
        ))),
    }
}
