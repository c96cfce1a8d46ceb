//! The sweep's errors: each names the file, key, point or shard at fault
//! and says what to do.

use thiserror::Error;

/// Why a sweep could not be read, run or merged.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The sweep file is malformed or a value is out of range.
    #[error("{path}: {key}: {problem}; {fix}")]
    Spec {
        /// The sweep file.
        path: String,
        /// The key at fault (`axis[1].values`, `command`, …).
        key: String,
        /// What is wrong, with the value found.
        problem: String,
        /// What to write instead.
        fix: String,
    },
    /// Some points give invalid designs; nothing was run.
    #[error("{invalid} of {total} points are invalid designs, nothing was run:\n{}", shown.join("\n"))]
    Points {
        /// How many points are invalid.
        invalid: usize,
        /// How many points the sweep has.
        total: usize,
        /// The first few, each `point I (key = value, …): problems`.
        shown: Vec<String>,
    },
    /// A command-line choice is out of range (`--shard`, `--workers`).
    #[error("{flag} = {value}: {fix}")]
    Argument {
        /// The flag or environment variable.
        flag: String,
        /// The value given.
        value: String,
        /// The accepted values.
        fix: String,
    },
    /// The output folder holds another sweep's records.
    #[error("{path} belongs to another sweep (spec hash {found}, this sweep's is {expected}): use a new --out folder, or the spec that wrote it")]
    Foreign {
        /// The record file or manifest.
        path: String,
        /// The hash found there.
        found: String,
        /// This sweep's hash.
        expected: String,
    },
    /// A record line that is complete but not a record.
    #[error("{path}: line {line} is not a sweep record ({reason}); move the file aside and run the shard again")]
    Corrupt {
        /// The record file.
        path: String,
        /// 1-based line.
        line: usize,
        /// The parser's words.
        reason: String,
    },
    /// The sweep is not finished; the table was not written.
    #[error("the sweep is incomplete: {missing_count} of {total} points have no record ({}); run the missing shards again (`aperture sweep status DIR` lists them)", crate::merge::ranges(missing))]
    Incomplete {
        /// How many points are missing.
        missing_count: usize,
        /// How many points the sweep has.
        total: usize,
        /// The missing indices (the first ones, in order).
        missing: Vec<usize>,
    },
    /// The scheduler could not be used.
    #[error("slurm: {0}")]
    Scheduler(String),
    /// Reading or writing a file.
    #[error(transparent)]
    Io(#[from] aperture_io::IoError),
    /// A workflow failed at a point.
    #[error(transparent)]
    Workflow(#[from] aperture_workflows::WorkflowError),
}

impl SweepError {
    /// A [`SweepError::Spec`].
    pub fn spec(
        path: &str,
        key: impl Into<String>,
        problem: impl Into<String>,
        fix: impl Into<String>,
    ) -> Self {
        SweepError::Spec {
            path: path.to_string(),
            key: key.into(),
            problem: problem.into(),
            fix: fix.into(),
        }
    }

    /// True for problems of the input (the CLI exits 2 on these).
    pub fn is_input(&self) -> bool {
        !matches!(self, SweepError::Scheduler(_) | SweepError::Workflow(_))
    }
}

/// A read failure of `path`.
pub(crate) fn read_error(path: &std::path::Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::Io(aperture_io::IoError::Read {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}

/// A write failure of `path`.
pub(crate) fn write_error(path: &std::path::Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::Io(aperture_io::IoError::Write {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}
