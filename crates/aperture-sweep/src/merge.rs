//! The table of a sweep: one row per point, ordered by index.
//!
//! Columns: `index`, each axis under its dotted key, `seed`, the metric
//! columns in the order they first appear (by index), `error` when any
//! point failed, and `seconds`. A point recorded twice (two shardings run
//! into one folder) keeps its first record.

use crate::error::SweepError;
use crate::metrics::Cell;
use crate::run_point::PointResult;
use crate::store::{read_manifest, read_records, Manifest};
use std::collections::BTreeMap;
use std::path::Path;

/// A merged table.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// One row per point, in index order.
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// CSV text (RFC 4180 quoting, `\n` line ends).
    pub fn csv(&self) -> String {
        let mut s = self.header.join(",");
        s.push('\n');
        for r in &self.rows {
            s.push_str(&r.iter().map(Cell::csv).collect::<Vec<_>>().join(","));
            s.push('\n');
        }
        s
    }
}

/// `0–3, 7, 9–12`: indices as ranges (the first 40 ranges).
pub fn ranges(ix: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut k = 0;
    while k < ix.len() && parts.len() < 40 {
        let start = ix[k];
        while k + 1 < ix.len() && ix[k + 1] == ix[k] + 1 {
            k += 1;
        }
        parts.push(if ix[k] == start {
            start.to_string()
        } else {
            format!("{start}–{}", ix[k])
        });
        k += 1;
    }
    if k < ix.len() {
        parts.push("…".into());
    }
    parts.join(", ")
}

/// The table of the points themselves, before any run (`aperture sweep
/// points`): index, seed and the value of every axis `axes`, one row per
/// point in index order; no metric and no seconds column.
pub fn points_table(axes: &[String], points: &[crate::points::Point]) -> Table {
    let rows: Vec<PointResult> = points
        .iter()
        .map(|p| PointResult::of_point(p, Vec::new(), None, 0.0))
        .collect();
    let mut t = table(axes, &rows);
    // no work was done: drop the seconds column
    t.header.pop();
    for r in &mut t.rows {
        r.pop();
    }
    t
}

/// The table of the rows `rows` (one per point, any order) of a sweep
/// with axes `axes`.
pub fn table(axes: &[String], rows: &[PointResult]) -> Table {
    let mut sorted: Vec<&PointResult> = rows.iter().collect();
    sorted.sort_by_key(|r| r.index);
    sorted.dedup_by_key(|r| r.index);
    let mut metrics: Vec<String> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for r in &sorted {
        for (k, _) in &r.metrics {
            if seen.insert(k.clone()) {
                metrics.push(k.clone());
            }
        }
    }
    let any_error = sorted.iter().any(|r| r.error.is_some());
    let mut header = vec!["index".to_string()];
    header.extend(axes.iter().cloned());
    header.push("seed".into());
    header.extend(metrics.iter().cloned());
    if any_error {
        header.push("error".into());
    }
    header.push("seconds".into());
    let rows = sorted
        .iter()
        .map(|r| {
            let mut row = vec![Cell::Int(r.index as i64)];
            let values: BTreeMap<&str, &Cell> =
                r.values.iter().map(|(k, c)| (k.as_str(), c)).collect();
            row.extend(
                axes.iter()
                    .map(|a| values.get(a.as_str()).map_or(Cell::Empty, |c| (*c).clone())),
            );
            row.push(Cell::Text(r.seed.to_string()));
            let m: BTreeMap<&str, &Cell> = r.metrics.iter().map(|(k, c)| (k.as_str(), c)).collect();
            row.extend(
                metrics
                    .iter()
                    .map(|k| m.get(k.as_str()).map_or(Cell::Empty, |c| (*c).clone())),
            );
            if any_error {
                row.push(r.error.clone().map_or(Cell::Empty, Cell::Text));
            }
            row.push(Cell::Float((r.seconds * 1e6).round() / 1e6));
            row
        })
        .collect();
    Table { header, rows }
}

/// The merged table of the sweep in `dir`.
///
/// # Errors
/// [`SweepError::Incomplete`] listing the missing points; a foreign or
/// corrupt record.
pub fn merge(dir: &Path) -> Result<Table, SweepError> {
    let m = read_manifest(dir)?;
    let records = read_records(dir, &m.sweep)?;
    let missing = missing(&m, &records);
    if !missing.is_empty() {
        return Err(SweepError::Incomplete {
            missing_count: missing.len(),
            total: m.points,
            missing: missing.into_iter().take(10_000).collect(),
        });
    }
    Ok(table(&m.axes, &records))
}

fn missing(m: &Manifest, records: &[PointResult]) -> Vec<usize> {
    let mut have = vec![false; m.points];
    for r in records {
        if let Some(h) = have.get_mut(r.index) {
            *h = true;
        }
    }
    have.iter()
        .enumerate()
        .filter(|(_, h)| !**h)
        .map(|(i, _)| i)
        .collect()
}

/// Done and missing points of one shard.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ShardStatus {
    /// Shard index.
    pub shard: usize,
    /// Points recorded.
    pub done: usize,
    /// Points without a record.
    pub missing: usize,
    /// Points whose workflow failed.
    pub failed: usize,
}

/// The sweep's progress, per shard of `shards` (round-robin).
///
/// # Errors
/// No manifest; foreign or corrupt records.
pub fn status(dir: &Path, shards: usize) -> Result<(Manifest, Vec<ShardStatus>), SweepError> {
    let m = read_manifest(dir)?;
    if shards == 0 {
        return Err(SweepError::Argument {
            flag: "--shards".into(),
            value: "0".into(),
            fix: "give at least 1".into(),
        });
    }
    let records = read_records(dir, &m.sweep)?;
    let mut done = vec![false; m.points];
    let mut failed = vec![false; m.points];
    for r in &records {
        if r.index < m.points {
            done[r.index] = true;
            failed[r.index] |= r.error.is_some();
        }
    }
    let per = (0..shards)
        .map(|s| {
            let ix = (s..m.points).step_by(shards);
            let (mut d, mut miss, mut f) = (0, 0, 0);
            for i in ix {
                if done[i] {
                    d += 1
                } else {
                    miss += 1
                }
                f += usize::from(failed[i]);
            }
            ShardStatus {
                shard: s,
                done: d,
                missing: miss,
                failed: f,
            }
        })
        .collect();
    Ok((m, per))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_compress_runs() {
        assert_eq!(ranges(&[0, 1, 2, 3, 7, 9, 10]), "0–3, 7, 9–10");
        assert_eq!(ranges(&[]), "");
    }

    #[test]
    fn points_tables_list_the_axes_and_seeds_in_index_order() {
        let point = |index: usize, f: f64| crate::points::Point {
            index,
            values: vec![("optics.f_number".into(), toml::Value::Float(f))],
            seed: 10 + index as u64,
        };
        let t = points_table(&["optics.f_number".into()], &[point(1, 4.0), point(0, 2.0)]);
        assert_eq!(t.header, ["index", "optics.f_number", "seed"]);
        assert_eq!(t.rows.len(), 2);
        assert!(
            t.csv().starts_with("index,optics.f_number,seed\n0,"),
            "{}",
            t.csv()
        );
    }
}
