//! Slurm job arrays: the scripts and their submission.
//!
//! `DIR/sweep.sbatch` is a job array of N tasks, task k running
//! `aperture sweep run SPEC --out DIR --shard k/N` on `--cpus-per-task`
//! threads; `DIR/merge.sbatch` runs `aperture sweep merge DIR --out
//! DIR/results.csv` once the whole array has succeeded
//! (`--dependency=afterok:ARRAY`, `--kill-on-invalid-dep=yes` so a failed
//! array cancels the merge instead of leaving it pending). Task logs go to
//! `DIR/slurm/`.

use crate::error::{write_error, SweepError};
use std::path::{Path, PathBuf};
use std::process::Command;

/// How to submit.
#[derive(Debug, Clone, PartialEq)]
pub struct SlurmOptions {
    /// Array tasks (shards), 1 ..= 100 000.
    pub shards: usize,
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` (Slurm's formats, e.g. `01:00:00`).
    pub time: Option<String>,
    /// `--cpus-per-task` (also the threads of each task).
    pub cpus_per_task: usize,
}

/// Single-quotes `s` for bash.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

fn header(name: &str, o: &SlurmOptions, log: &Path) -> String {
    let mut s = format!("#!/bin/bash\n# written by aperture sweep submit\n#SBATCH --job-name={name}\n#SBATCH --output={}\n#SBATCH --cpus-per-task={}\n", log.display(), o.cpus_per_task);
    if let Some(p) = &o.partition {
        s.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    if let Some(t) = &o.time {
        s.push_str(&format!("#SBATCH --time={t}\n"));
    }
    s
}

/// The array and merge scripts for `spec` (absolute), `dir` (absolute)
/// and the `aperture` executable `exe`.
pub fn scripts(spec: &Path, dir: &Path, exe: &Path, o: &SlurmOptions) -> (String, String) {
    let logs = dir.join("slurm");
    let mut array = header("aperture-sweep", o, &logs.join("task-%A_%a.out"));
    array.push_str(&format!(
        "#SBATCH --array=0-{}\nset -euo pipefail\nexec {} --quiet sweep run {} --out {} --shard \"${{SLURM_ARRAY_TASK_ID}}/{}\" --workers {}\n",
        o.shards - 1,
        quote(&exe.display().to_string()),
        quote(&spec.display().to_string()),
        quote(&dir.display().to_string()),
        o.shards,
        o.cpus_per_task
    ));
    let merge_opts = SlurmOptions {
        cpus_per_task: 1,
        ..o.clone()
    };
    let mut merge = header(
        "aperture-sweep-merge",
        &merge_opts,
        &logs.join("merge-%j.out"),
    );
    merge.push_str(&format!(
        "set -euo pipefail\nexec {} --quiet sweep merge {} --out {}\n",
        quote(&exe.display().to_string()),
        quote(&dir.display().to_string()),
        quote(&dir.join("results.csv").display().to_string())
    ));
    (array, merge)
}

/// Checks the options.
///
/// # Errors
/// Shards or CPUs out of range.
pub fn check(o: &SlurmOptions) -> Result<(), SweepError> {
    if !(1..=100_000).contains(&o.shards) {
        return Err(SweepError::Argument {
            flag: "--shards".into(),
            value: o.shards.to_string(),
            fix: "give 1 to 100000 array tasks".into(),
        });
    }
    if o.cpus_per_task == 0 {
        return Err(SweepError::Argument {
            flag: "--cpus-per-task".into(),
            value: "0".into(),
            fix: "give at least 1".into(),
        });
    }
    Ok(())
}

/// Writes `DIR/sweep.sbatch` and `DIR/merge.sbatch`; returns their paths.
///
/// # Errors
/// The folder cannot be written.
pub fn write_scripts(
    dir: &Path,
    array: &str,
    merge: &str,
) -> Result<(PathBuf, PathBuf), SweepError> {
    std::fs::create_dir_all(dir.join("slurm")).map_err(|e| write_error(dir, e))?;
    let a = dir.join("sweep.sbatch");
    let m = dir.join("merge.sbatch");
    aperture_io::atomic::write_bytes(&a, array.as_bytes())?;
    aperture_io::atomic::write_bytes(&m, merge.as_bytes())?;
    Ok((a, m))
}

fn sbatch(args: &[&str]) -> Result<String, SweepError> {
    let out = Command::new("sbatch").args(args).output().map_err(|e| {
        SweepError::Scheduler(if e.kind() == std::io::ErrorKind::NotFound {
            "sbatch is not on PATH: run on a Slurm login node, or use --dry-run to only write the scripts (then `sbatch DIR/sweep.sbatch`)".into()
        } else {
            format!("cannot run sbatch: {e}")
        })
    })?;
    if !out.status.success() {
        return Err(SweepError::Scheduler(format!(
            "sbatch {} failed ({}): {}",
            args.join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    Ok(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The job id in `sbatch --parsable`'s output (`ID` or `ID;cluster`).
fn job_id(out: &str) -> Result<String, SweepError> {
    let id = out
        .lines()
        .last()
        .unwrap_or("")
        .split(';')
        .next()
        .unwrap_or("")
        .trim();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        return Err(SweepError::Scheduler(format!(
            "sbatch printed {out:?}, not a job id"
        )));
    }
    Ok(id.to_string())
}

/// The submitted jobs.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Submitted {
    /// The array's job id.
    pub array_job: String,
    /// The merge job's id.
    pub merge_job: String,
}

/// Submits the array, then the merge after it; with `wait`, returns when
/// the merge job has ended (`sbatch --wait`).
///
/// # Errors
/// No `sbatch`, a refused submission, a failed merge job.
pub fn submit(array: &Path, merge: &Path, wait: bool) -> Result<Submitted, SweepError> {
    let array_job = job_id(&sbatch(&["--parsable", &array.display().to_string()])?)?;
    let dep = format!("--dependency=afterok:{array_job}");
    let m = merge.display().to_string();
    let mut args = vec!["--parsable", &dep, "--kill-on-invalid-dep=yes"];
    if wait {
        args.push("--wait");
    }
    args.push(&m);
    let merge_job = job_id(&sbatch(&args)?)?;
    Ok(Submitted {
        array_job,
        merge_job,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripts_name_every_shard_and_wait_for_the_array() {
        let o = SlurmOptions {
            shards: 3,
            partition: Some("batch".into()),
            time: None,
            cpus_per_task: 2,
        };
        let (a, m) = scripts(
            Path::new("/s/sweep.toml"),
            Path::new("/o it's"),
            Path::new("/bin/aperture"),
            &o,
        );
        assert!(a.contains("#SBATCH --array=0-2\n"), "{a}");
        assert!(
            a.contains("--shard \"${SLURM_ARRAY_TASK_ID}/3\" --workers 2"),
            "{a}"
        );
        assert!(
            a.contains("#SBATCH --partition=batch\n") && !a.contains("--time"),
            "{a}"
        );
        assert!(a.contains(r"'/o it'\''s'"), "{a}");
        assert!(
            m.contains("sweep merge '/o it'\\''s' --out '/o it'\\''s/results.csv'"),
            "{m}"
        );
        assert_eq!(job_id("1234\n").unwrap(), "1234");
        assert_eq!(job_id("77;cluster").unwrap(), "77");
        assert!(job_id("Submitted batch job 5").is_err());
    }
}
