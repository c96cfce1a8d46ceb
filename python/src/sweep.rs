//! The sweep from Python: list the points, run one point, build the table,
//! so that Dask, submitit or any executor can map points over its own
//! workers and still get the table `aperture sweep merge` writes. Also the
//! local runner and the merge, the same library calls as the command line.
//! Records cross the boundary as their JSON line (`aperture_sweep::store`).

use crate::errors::{compute, Failure};
use crate::progress::Bar;
use aperture_sweep::merge::{merge, table};
use aperture_sweep::metrics::Cell;
use aperture_sweep::points::{all, base_table, point, validate_all};
use aperture_sweep::run_point::run_point;
use aperture_sweep::shard::{run, Shard};
use aperture_sweep::store::{line, parse_record};
use aperture_sweep::{SweepError, SweepSpec};
use pyo3::prelude::*;
use std::path::PathBuf;

impl From<SweepError> for Failure {
    fn from(e: SweepError) -> Failure {
        if e.is_input() {
            Failure::Value(e.to_string())
        } else {
            Failure::Runtime(e.to_string())
        }
    }
}

fn cell_json(c: &Cell) -> serde_json::Value {
    c.to_json()
}

/// `{"axes": [...], "points": [{"index", "seed", "values": [[key, value], ...]}]}`
/// for the sweep file at `spec` (every point validated when `validate`).
#[pyfunction]
#[pyo3(signature = (spec, validate=true))]
pub fn sweep_points_native(py: Python<'_>, spec: PathBuf, validate: bool) -> PyResult<String> {
    compute(py, move || {
        let s = SweepSpec::load(&spec)?;
        let pts = if validate { validate_all(&s)? } else { all(&s) };
        let points: Vec<serde_json::Value> = pts
            .iter()
            .map(|p| {
                let values: Vec<serde_json::Value> = p
                    .values
                    .iter()
                    .map(|(k, v)| serde_json::json!([k, cell_json(&Cell::of_toml(v))]))
                    .collect();
                serde_json::json!({ "index": p.index, "seed": p.seed.to_string(), "values": values })
            })
            .collect();
        Ok(serde_json::json!({ "axes": s.keys(), "hash": s.hash, "points": points }).to_string())
    })
}

/// The record line of point `index` of the sweep file at `spec`.
#[pyfunction]
pub fn sweep_run_point_native(py: Python<'_>, spec: PathBuf, index: usize) -> PyResult<String> {
    compute(py, move || {
        let s = SweepSpec::load(&spec)?;
        let p = point(&s, index)?;
        let r = run_point(&s, &base_table(&s)?, &p)?;
        Ok(line(&s.hash, &r))
    })
}

/// The CSV table of record lines `records` of the sweep file at `spec`.
#[pyfunction]
pub fn sweep_table_native(py: Python<'_>, spec: PathBuf, records: Vec<String>) -> PyResult<String> {
    compute(py, move || {
        let s = SweepSpec::load(&spec)?;
        let rows = records
            .iter()
            .enumerate()
            .map(|(k, l)| {
                let (hash, r) = parse_record(l).map_err(|e| {
                    Failure::Value(format!("rows[{k}] is not a row of this sweep: {e}"))
                })?;
                if hash != s.hash {
                    return Err(Failure::Value(format!(
                        "rows[{k}] belongs to another sweep (hash {hash}, this sweep's is {})",
                        s.hash
                    )));
                }
                Ok(r)
            })
            .collect::<Result<Vec<_>, Failure>>()?;
        Ok(table(&s.keys(), &rows).csv())
    })
}

/// Runs shard `shard` (`"I/N"`, default all) of the sweep file at `spec`
/// into `out`; returns the run summary as JSON.
#[pyfunction]
#[pyo3(signature = (spec, out, shard=None, workers=None, progress=false))]
pub fn sweep_run_native(
    py: Python<'_>,
    spec: PathBuf,
    out: PathBuf,
    shard: Option<String>,
    workers: Option<usize>,
    progress: bool,
) -> PyResult<String> {
    compute(py, move || {
        let s = SweepSpec::load(&spec)?;
        let shard = shard
            .map(|x| Shard::parse("shard", &x))
            .transpose()?
            .unwrap_or(Shard::ALL);
        let workers =
            workers.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from));
        let bar = Bar::new(progress);
        let r = run(&s, &out, shard, workers, &bar)?;
        bar.finish();
        serde_json::to_string(&r).map_err(|e| Failure::Runtime(e.to_string()))
    })
}

/// The merged table of the sweep folder `out`, as CSV text.
#[pyfunction]
pub fn sweep_merge_native(py: Python<'_>, out: PathBuf) -> PyResult<String> {
    compute(py, move || Ok(merge(&out)?.csv()))
}
