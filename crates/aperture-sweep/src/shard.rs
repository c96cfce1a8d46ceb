//! Which points a process runs, and running them.
//!
//! Shard I of N runs the points whose index ≡ I (mod N) (round-robin, so
//! every shard gets a similar mix of the axes). Without an explicit shard,
//! Slurm's array variables decide: shard = `SLURM_ARRAY_TASK_ID` −
//! `SLURM_ARRAY_TASK_MIN` (0 when unset) of `SLURM_ARRAY_TASK_COUNT`.

use crate::error::SweepError;
use crate::points::{base_table, validate_all};
use crate::run_point::run_point;
use crate::spec::SweepSpec;
use crate::store::{claim, read_records, ShardWriter};
use aperture_workflows::Progress;
use rayon::prelude::*;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

/// Shard `index` of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// From 0.
    pub index: usize,
    /// At least 1.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N` (`flag` names the source in errors).
    ///
    /// # Errors
    /// Not `I/N`, N = 0, or I ≥ N.
    pub fn parse(flag: &str, s: &str) -> Result<Shard, SweepError> {
        let bad = |fix: &str| SweepError::Argument {
            flag: flag.into(),
            value: s.into(),
            fix: fix.into(),
        };
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| bad("write I/N, e.g. 0/4 (shards are numbered 0 to N-1)"))?;
        let i: usize = i
            .trim()
            .parse()
            .map_err(|_| bad("I must be a whole number, e.g. 0/4"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("N must be a whole number, e.g. 0/4"))?;
        if n == 0 {
            return Err(bad("N must be at least 1"));
        }
        if i >= n {
            return Err(bad(&format!(
                "I must be below N: shards are numbered 0 to {}",
                n - 1
            )));
        }
        Ok(Shard { index: i, count: n })
    }

    /// The shard of a Slurm array task, from `var` (the environment).
    ///
    /// # Errors
    /// A task id without a task count, or values that are not numbers.
    pub fn from_slurm(var: impl Fn(&str) -> Option<String>) -> Result<Option<Shard>, SweepError> {
        let Some(id) = var("SLURM_ARRAY_TASK_ID") else {
            return Ok(None);
        };
        let num = |name: &str, v: String| -> Result<usize, SweepError> {
            v.trim().parse().map_err(|_| SweepError::Argument {
                flag: name.into(),
                value: v.clone(),
                fix: "a whole number (set by Slurm for job arrays)".into(),
            })
        };
        let id = num("SLURM_ARRAY_TASK_ID", id)?;
        let count = var("SLURM_ARRAY_TASK_COUNT").ok_or_else(|| SweepError::Argument {
            flag: "SLURM_ARRAY_TASK_COUNT".into(),
            value: "unset".into(),
            fix: "pass --shard I/N explicitly (this Slurm sets no task count)".into(),
        })?;
        let count = num("SLURM_ARRAY_TASK_COUNT", count)?;
        let min = var("SLURM_ARRAY_TASK_MIN")
            .map(|v| num("SLURM_ARRAY_TASK_MIN", v))
            .transpose()?
            .unwrap_or(0);
        let s = format!("{}/{count}", id.saturating_sub(min));
        Shard::parse("SLURM_ARRAY_TASK_ID", &s).map(Some)
    }

    /// True when point `index` belongs to this shard.
    pub fn owns(&self, index: usize) -> bool {
        index % self.count == self.index
    }
}

/// What a shard run did.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunSummary {
    /// Points in the sweep.
    pub points: usize,
    /// Points of this shard.
    pub in_shard: usize,
    /// Of those, already recorded before this run.
    pub already_done: usize,
    /// Run now.
    pub ran: usize,
    /// Of those, the workflow failed (recorded with their error).
    pub failed: usize,
    /// Seconds spent validating every point.
    pub validate_seconds: f64,
    /// Seconds of the whole run.
    pub seconds: f64,
}

/// Runs shard `shard` of `spec` into `dir` on `workers` threads: every
/// point is validated first (nothing runs if one is invalid), the folder is
/// claimed for this sweep, the points already recorded are skipped, and
/// each finished point is appended to the shard's record file.
///
/// # Errors
/// Invalid points, another sweep's folder, an unwritable folder.
pub fn run(
    spec: &SweepSpec,
    dir: &Path,
    shard: Shard,
    workers: usize,
    progress: &dyn Progress,
) -> Result<RunSummary, SweepError> {
    let start = Instant::now();
    if workers == 0 {
        return Err(SweepError::Argument {
            flag: "--workers".into(),
            value: "0".into(),
            fix: "give at least 1 thread".into(),
        });
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .build()
        .map_err(|e| SweepError::Scheduler(format!("cannot start {workers} threads: {e}")))?;
    let points = pool.install(|| validate_all(spec))?;
    let validate_seconds = start.elapsed().as_secs_f64();
    claim(dir, spec)?;
    let done: std::collections::HashSet<usize> = read_records(dir, &spec.hash)?
        .iter()
        .map(|r| r.index)
        .collect();
    let mine: Vec<_> = points.into_iter().filter(|p| shard.owns(p.index)).collect();
    let in_shard = mine.len();
    let todo: Vec<_> = mine
        .into_iter()
        .filter(|p| !done.contains(&p.index))
        .collect();
    let already_done = in_shard - todo.len();
    let base = base_table(spec)?;
    let writer = Mutex::new(ShardWriter::open(
        dir,
        shard.index,
        shard.count,
        &spec.hash,
    )?);
    progress.stage(
        &format!("sweep shard {}/{}", shard.index, shard.count),
        todo.len() as u64,
    );
    let failed = pool.install(|| {
        todo.par_iter()
            .map(|p| -> Result<usize, SweepError> {
                let r = run_point(spec, &base, p)?;
                let failed = usize::from(r.error.is_some());
                writer
                    .lock()
                    .map_err(|_| SweepError::Scheduler("a worker thread panicked".into()))?
                    .append(&r)?;
                progress.advance(1);
                Ok(failed)
            })
            .try_reduce(|| 0, |a, b| Ok(a + b))
    })?;
    writer
        .lock()
        .map_err(|_| SweepError::Scheduler("a worker thread panicked".into()))?
        .sync()?;
    Ok(RunSummary {
        points: crate::points::count(spec),
        in_shard,
        already_done,
        ran: todo.len(),
        failed,
        validate_seconds,
        seconds: start.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_refuse_out_of_range() {
        assert_eq!(
            Shard::parse("--shard", "2/3").unwrap(),
            Shard { index: 2, count: 3 }
        );
        for bad in ["3/3", "1/0", "a/2", "2", "-1/3"] {
            assert!(Shard::parse("--shard", bad).is_err(), "{bad}");
        }
        let e = Shard::parse("--shard", "3/3").unwrap_err().to_string();
        assert!(e.contains("--shard = 3/3") && e.contains("0 to 2"), "{e}");
    }

    #[test]
    fn slurm_variables_give_the_shard() {
        fn env(
            id: Option<&'static str>,
            count: Option<&'static str>,
            min: Option<&'static str>,
        ) -> impl Fn(&str) -> Option<String> {
            move |k: &str| match k {
                "SLURM_ARRAY_TASK_ID" => id.map(String::from),
                "SLURM_ARRAY_TASK_COUNT" => count.map(String::from),
                "SLURM_ARRAY_TASK_MIN" => min.map(String::from),
                _ => None,
            }
        }
        assert_eq!(Shard::from_slurm(env(None, None, None)).unwrap(), None);
        assert_eq!(
            Shard::from_slurm(env(Some("1"), Some("2"), Some("0"))).unwrap(),
            Some(Shard { index: 1, count: 2 })
        );
        assert_eq!(
            Shard::from_slurm(env(Some("4"), Some("4"), Some("1"))).unwrap(),
            Some(Shard { index: 3, count: 4 })
        );
        assert!(Shard::from_slurm(env(Some("1"), None, None)).is_err());
        let owned: Vec<usize> = (0..7)
            .filter(|&i| Shard { index: 1, count: 3 }.owns(i))
            .collect();
        assert_eq!(owned, [1, 4]);
    }
}
