//! Rust errors as Python exceptions, in one place.
//!
//! Bad input (a value out of range, an undersampled pupil, a design-file
//! problem, a wrong shape, a NaN) becomes `ValueError`; anything else
//! (a memory limit, a file that cannot be written) becomes `RuntimeError`.
//! A panic in the library is caught and reported as `RuntimeError`, never as
//! `pyo3_runtime.PanicException`. Field names that the library spells as
//! command-line flags (`--scale`) are shown as the Python keyword (`scale`).

use aperture::ErrorKind;
use aperture_workflows::WorkflowError;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::PyErr;

/// A failure computed without the GIL, turned into a Python exception after.
#[derive(Debug)]
pub enum Failure {
    /// The caller's input is wrong: `ValueError`.
    Value(String),
    /// Anything else: `RuntimeError`.
    Runtime(String),
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        match f {
            Failure::Value(m) => PyValueError::new_err(m),
            Failure::Runtime(m) => PyRuntimeError::new_err(m),
        }
    }
}

/// `--focal-length-mm` → `focal_length_mm`, inside a message: the library
/// names command-line flags, the Python user passes keywords.
pub fn python_names(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(i) = rest.find("--") {
        out.push_str(&rest[..i]);
        let flag = &rest[i + 2..];
        let end = flag
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
            .unwrap_or(flag.len());
        if end == 0 {
            out.push_str("--");
        } else {
            out.push_str(&flag[..end].replace('-', "_"));
        }
        rest = &flag[end..];
    }
    out.push_str(rest);
    out
}

impl From<aperture::Error> for Failure {
    fn from(e: aperture::Error) -> Self {
        let m = python_names(&e.to_string());
        match e.kind() {
            ErrorKind::BadInput => Failure::Value(m),
            _ => Failure::Runtime(m),
        }
    }
}

impl From<WorkflowError> for Failure {
    fn from(e: WorkflowError) -> Self {
        match e {
            WorkflowError::Core(c) => c.into(),
            WorkflowError::InvalidSpec { .. } | WorkflowError::InvalidDepth { .. } => {
                Failure::Value(python_names(&e.to_string()))
            }
            other => Failure::Runtime(python_names(&other.to_string())),
        }
    }
}

impl From<aperture_io::IoError> for Failure {
    fn from(e: aperture_io::IoError) -> Self {
        match e {
            aperture_io::IoError::Design { .. } => Failure::Value(e.to_string()),
            aperture_io::IoError::Read { .. } => Failure::Value(e.to_string()),
            other => Failure::Runtime(other.to_string()),
        }
    }
}

impl From<aperture_report::ReportError> for Failure {
    fn from(e: aperture_report::ReportError) -> Self {
        Failure::Runtime(python_names(&e.to_string()))
    }
}

/// A `ValueError` naming the argument, the value and the fix.
pub fn invalid(argument: &str, value: impl std::fmt::Display, fix: &str) -> Failure {
    Failure::Value(format!("invalid {argument} = {value}: {fix}"))
}

/// Runs `work` with the GIL released (other Python threads run meanwhile)
/// and any panic caught as a `RuntimeError`.
pub fn compute<T: Send>(
    py: pyo3::Python<'_>,
    work: impl FnOnce() -> Result<T, Failure> + Send,
) -> Result<T, PyErr> {
    let outcome = py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)));
    match outcome {
        Ok(r) => r.map_err(PyErr::from),
        Err(payload) => {
            let what = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in aperture ({what}); please report it with the call that caused it"
            )))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::python_names;

    #[test]
    fn flags_become_keywords() {
        assert_eq!(
            python_names("invalid --focal-length-mm = -1: must be positive"),
            "invalid focal_length_mm = -1: must be positive"
        );
        assert_eq!(python_names("a -- b"), "a -- b");
        assert_eq!(python_names("--w20 and --scale"), "w20 and scale");
    }
}
