//! The records of finished points and the sweep's manifest.
//!
//! **Records.** Each shard appends one JSON line per finished point to its
//! own file, `DIR/records/shard-I-of-N.jsonl`, with one `write` call per
//! line: a process killed at any moment (SIGKILL included) leaves every
//! record it finished, plus at most one torn last line, which carries no
//! newline and is dropped on reading (and cut off when the shard appends
//! again). One file per shard, not per point, keeps a million-point sweep
//! to a few files on a shared file system. The data reach the disk with
//! the kernel's write-back (an explicit `fsync` at the end of each shard
//! and every few seconds), so a crash of the *machine* may lose the last
//! seconds of records, which a rerun recomputes.
//!
//! A record: `{"sweep": HASH, "index": I, "seed": S, "values": [[key,
//! value], …], "metrics": [[column, value], …], "error": null | text,
//! "seconds": t}`; non-finite numbers are written as the strings `"inf"`,
//! `"-inf"`, `"nan"`.
//!
//! **Manifest.** `DIR/sweep.json`: the spec's hash, its path, the command,
//! the axes and the number of points, written (atomically) by the first
//! shard to start and checked by every later one and by `merge`.

use crate::error::{read_error, write_error, SweepError};
use crate::metrics::Cell;
use crate::run_point::PointResult;
use crate::spec::SweepSpec;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The manifest of a sweep's output folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The spec's hash.
    pub sweep: String,
    /// The sweep file (absolute when known).
    pub spec: String,
    /// The command.
    pub command: String,
    /// The axes' keys.
    pub axes: Vec<String>,
    /// Number of points.
    pub points: usize,
}

impl Manifest {
    /// The manifest of `spec`.
    pub fn of(spec: &SweepSpec) -> Manifest {
        Manifest {
            sweep: spec.hash.clone(),
            spec: spec
                .path
                .as_ref()
                .map_or(spec.label.clone(), |p| p.display().to_string()),
            command: spec.command.name().into(),
            axes: spec.keys(),
            points: crate::points::count(spec),
        }
    }
}

/// `DIR/sweep.json`.
pub fn manifest_path(dir: &Path) -> PathBuf {
    dir.join("sweep.json")
}

/// Reads `DIR/sweep.json`.
///
/// # Errors
/// A missing or unreadable manifest.
pub fn read_manifest(dir: &Path) -> Result<Manifest, SweepError> {
    let p = manifest_path(dir);
    let text = std::fs::read_to_string(&p).map_err(|e| {
        read_error(
            &p,
            format!(
                "{e} (is {} the --out folder of a sweep run?)",
                dir.display()
            ),
        )
    })?;
    serde_json::from_str(&text).map_err(|e| read_error(&p, format!("not a sweep manifest: {e}")))
}

/// Writes the manifest of `spec` into `dir` (creating it), or checks the
/// one there.
///
/// # Errors
/// [`SweepError::Foreign`] when `dir` holds another sweep.
pub fn claim(dir: &Path, spec: &SweepSpec) -> Result<(), SweepError> {
    let m = Manifest::of(spec);
    let p = manifest_path(dir);
    if p.exists() {
        let old = read_manifest(dir)?;
        if old.sweep != m.sweep {
            return Err(SweepError::Foreign {
                path: p.display().to_string(),
                found: old.sweep,
                expected: m.sweep,
            });
        }
        return Ok(());
    }
    std::fs::create_dir_all(records_dir(dir)).map_err(|e| write_error(dir, e))?;
    let text = serde_json::to_string_pretty(&m).map_err(|e| write_error(&p, e))?;
    aperture_io::atomic::write_bytes(&p, format!("{text}\n").as_bytes())?;
    Ok(())
}

/// `DIR/records`.
pub fn records_dir(dir: &Path) -> PathBuf {
    dir.join("records")
}

/// The record line of `r` (with its newline).
pub fn line(hash: &str, r: &PointResult) -> String {
    let pairs = |v: &[(String, Cell)]| {
        Value::Array(
            v.iter()
                .map(|(k, c)| Value::Array(vec![Value::from(k.clone()), c.to_json()]))
                .collect(),
        )
    };
    let v = serde_json::json!({
        "sweep": hash,
        "index": r.index,
        "seed": r.seed,
        "values": pairs(&r.values),
        "metrics": pairs(&r.metrics),
        "error": r.error,
        "seconds": r.seconds,
    });
    format!("{v}\n")
}

fn cell_of(v: &Value) -> Cell {
    match v.as_str() {
        Some("inf") => Cell::Float(f64::INFINITY),
        Some("-inf") => Cell::Float(f64::NEG_INFINITY),
        Some("nan") => Cell::Float(f64::NAN),
        _ => Cell::of_json(v),
    }
}

/// A record line read back: its hash and its row.
///
/// # Errors
/// The line is not a record (the reason in words).
pub fn parse_record(text: &str) -> Result<(String, PointResult), String> {
    let v: Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let field = |k: &str| v.get(k).ok_or_else(|| format!("no \"{k}\""));
    let pairs = |k: &str| -> Result<Vec<(String, Cell)>, String> {
        field(k)?
            .as_array()
            .ok_or_else(|| format!("\"{k}\" is not a list"))?
            .iter()
            .map(|p| match p.as_array().map(Vec::as_slice) {
                Some([Value::String(name), x]) => Ok((name.clone(), cell_of(x))),
                _ => Err(format!("\"{k}\" holds {p}, not [name, value]")),
            })
            .collect()
    };
    let hash = field("sweep")?
        .as_str()
        .ok_or("\"sweep\" is not text")?
        .to_string();
    let index = field("index")?.as_u64().ok_or("\"index\" is not a count")? as usize;
    let row = PointResult {
        index,
        seed: field("seed")?.as_u64().ok_or("\"seed\" is not a count")?,
        values: pairs("values")?,
        metrics: pairs("metrics")?,
        error: v.get("error").and_then(Value::as_str).map(str::to_string),
        seconds: field("seconds")?
            .as_f64()
            .ok_or("\"seconds\" is not a number")?,
    };
    Ok((hash, row))
}

/// Every record in `dir`, in file order, checked against `hash`; a torn
/// last line (no newline) is skipped.
///
/// # Errors
/// [`SweepError::Foreign`] for another sweep's record, [`SweepError::Corrupt`]
/// for a complete line that is not a record.
pub fn read_records(dir: &Path, hash: &str) -> Result<Vec<PointResult>, SweepError> {
    let rd = records_dir(dir);
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&rd) {
        Ok(it) => it
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "jsonl"))
            .collect(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(read_error(&rd, e)),
    };
    files.sort();
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).map_err(|e| read_error(&f, e))?;
        let complete = text.rfind('\n').map_or("", |end| &text[..end]);
        for (n, l) in complete
            .split('\n')
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
        {
            let (h, r) = parse_record(l).map_err(|reason| SweepError::Corrupt {
                path: f.display().to_string(),
                line: n + 1,
                reason,
            })?;
            if h != hash {
                return Err(SweepError::Foreign {
                    path: f.display().to_string(),
                    found: h,
                    expected: hash.into(),
                });
            }
            out.push(r);
        }
    }
    Ok(out)
}

/// A shard's record file, open for appending.
pub struct ShardWriter {
    file: std::fs::File,
    path: PathBuf,
    hash: String,
    last_sync: Instant,
}

impl ShardWriter {
    /// Opens (or creates) the record file of shard `i` of `n` in `dir`,
    /// cutting off a torn last line left by a killed run.
    ///
    /// # Errors
    /// The folder or file cannot be written.
    pub fn open(dir: &Path, i: usize, n: usize, hash: &str) -> Result<ShardWriter, SweepError> {
        let rd = records_dir(dir);
        std::fs::create_dir_all(&rd).map_err(|e| write_error(&rd, e))?;
        let path = rd.join(format!("shard-{i}-of-{n}.jsonl"));
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .append(true)
            .create(true)
            .open(&path)
            .map_err(|e| write_error(&path, e))?;
        let mut text = Vec::new();
        file.read_to_end(&mut text)
            .map_err(|e| read_error(&path, e))?;
        if text.last().is_some_and(|&b| b != b'\n') {
            let keep = text.iter().rposition(|&b| b == b'\n').map_or(0, |k| k + 1);
            file.set_len(keep as u64)
                .map_err(|e| write_error(&path, e))?;
            file.seek(SeekFrom::End(0))
                .map_err(|e| write_error(&path, e))?;
        }
        Ok(ShardWriter {
            file,
            path,
            hash: hash.into(),
            last_sync: Instant::now(),
        })
    }

    /// Appends the record of `r` in one write.
    ///
    /// # Errors
    /// The write fails (disk full, file removed).
    pub fn append(&mut self, r: &PointResult) -> Result<(), SweepError> {
        let l = line(&self.hash, r);
        self.file
            .write_all(l.as_bytes())
            .map_err(|e| write_error(&self.path, e))?;
        if self.last_sync.elapsed() > Duration::from_secs(5) {
            self.sync()?;
        }
        Ok(())
    }

    /// Flushes the file to disk.
    ///
    /// # Errors
    /// The sync fails.
    pub fn sync(&mut self) -> Result<(), SweepError> {
        self.file
            .sync_data()
            .map_err(|e| write_error(&self.path, e))?;
        self.last_sync = Instant::now();
        Ok(())
    }
}

/// The shard counts N named by the record files in `dir` (`shard-I-of-N`).
pub fn shard_counts(dir: &Path) -> Vec<usize> {
    let mut ns: Vec<usize> = std::fs::read_dir(records_dir(dir))
        .map(|it| {
            it.filter_map(Result::ok)
                .filter_map(|e| {
                    let name = e.file_name().to_string_lossy().to_string();
                    let n = name
                        .strip_suffix(".jsonl")?
                        .rsplit_once("-of-")?
                        .1
                        .parse()
                        .ok()?;
                    Some(n)
                })
                .collect()
        })
        .unwrap_or_default();
    ns.sort_unstable();
    ns.dedup();
    ns
}
