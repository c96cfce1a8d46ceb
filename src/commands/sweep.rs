//! `aperture sweep run | merge | status | points | submit`: thin faces of
//! [`aperture_sweep`].

use crate::cli_sweep::{
    SweepCommand, SweepMergeArgs, SweepRunArgs, SweepStatusArgs, SweepSubmitArgs,
};
use crate::commands::edof::{progress_bar, Bar};
use crate::output::say_line;
use anyhow::{bail, Context, Result};
use aperture_sweep::merge::{merge, points_table, status};
use aperture_sweep::points::validate_all;
use aperture_sweep::shard::{run as run_shard, Shard};
use aperture_sweep::slurm::{check, scripts, submit, write_scripts, SlurmOptions};
use aperture_sweep::store::{claim, shard_counts};
use aperture_sweep::SweepSpec;
use std::path::Path;

/// Runs a sweep subcommand.
pub fn run(c: SweepCommand, quiet: bool) -> Result<()> {
    match c {
        SweepCommand::Run(a) => run_cmd(&a, quiet),
        SweepCommand::Merge(a) => merge_cmd(&a),
        SweepCommand::Status(a) => status_cmd(&a),
        SweepCommand::Points(a) => points_cmd(&a.spec),
        SweepCommand::Submit(a) => submit_cmd(&a),
    }
}

fn run_cmd(a: &SweepRunArgs, quiet: bool) -> Result<()> {
    let spec = SweepSpec::load(&a.spec)?;
    let shard = match &a.shard {
        Some(s) => Shard::parse("--shard", s)?,
        None => Shard::from_slurm(|k| std::env::var(k).ok())?.unwrap_or(Shard::ALL),
    };
    let workers = a
        .workers
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from));
    let pb = progress_bar(quiet);
    let s = run_shard(&spec, &a.out, shard, workers, &Bar(&pb))?;
    pb.finish_and_clear();
    if a.json {
        println!("{}", serde_json::to_string_pretty(&s)?);
    } else {
        say_line(format_args!(
            "shard {}/{}: {} of {} points ({} already done, {} run, {} failed) in {:.2} s ({:.3} s validating {} points); records in {}",
            shard.index, shard.count, s.in_shard, s.points, s.already_done, s.ran, s.failed, s.seconds, s.validate_seconds, s.points, a.out.display()
        ));
    }
    Ok(())
}

fn merge_cmd(a: &SweepMergeArgs) -> Result<()> {
    let t = merge(&a.dir)?;
    aperture_io::atomic::write_bytes(&a.out, t.csv().as_bytes())?;
    say_line(format_args!(
        "{} rows × {} columns → {}",
        t.rows.len(),
        t.header.len(),
        a.out.display()
    ));
    Ok(())
}

fn status_cmd(a: &SweepStatusArgs) -> Result<()> {
    let shards = match a.shards {
        Some(n) => n,
        None => match shard_counts(&a.dir).as_slice() {
            [n] => *n,
            _ => 1,
        },
    };
    let (m, per) = status(&a.dir, shards)?;
    if a.json {
        println!(
            "{}",
            serde_json::json!({ "sweep": m.sweep, "points": m.points, "shards": per })
        );
        return Ok(());
    }
    let done: usize = per.iter().map(|s| s.done).sum();
    println!(
        "{} points, {done} done, {} missing ({} shards)",
        m.points,
        m.points - done,
        shards
    );
    println!("shard,done,missing,failed");
    for s in &per {
        println!("{},{},{},{}", s.shard, s.done, s.missing, s.failed);
    }
    Ok(())
}

fn points_cmd(path: &Path) -> Result<()> {
    let spec = SweepSpec::load(path)?;
    let pts = validate_all(&spec)?;
    let t = points_table(&spec.keys(), &pts);
    print!("{}", t.csv());
    Ok(())
}

fn submit_cmd(a: &SweepSubmitArgs) -> Result<()> {
    let o = SlurmOptions {
        shards: a.shards,
        partition: a.partition.clone(),
        time: a.time.clone(),
        cpus_per_task: a.cpus_per_task,
    };
    check(&o)?;
    let spec = SweepSpec::load(&a.spec)?;
    validate_all(&spec)?;
    claim(&a.out, &spec)?;
    let spec_abs = std::fs::canonicalize(&a.spec)
        .with_context(|| format!("resolving {}", a.spec.display()))?;
    let out_abs =
        std::fs::canonicalize(&a.out).with_context(|| format!("resolving {}", a.out.display()))?;
    let exe = std::env::current_exe().context("locating the aperture executable")?;
    let (array, merge_script) = scripts(&spec_abs, &out_abs, &exe, &o);
    let (ap, mp) = write_scripts(&out_abs, &array, &merge_script)?;
    if a.dry_run {
        println!(
            "# {}\n{array}\n# {}\n{merge_script}",
            ap.display(),
            mp.display()
        );
        return Ok(());
    }
    let s = submit(&ap, &mp, a.wait)?;
    say_line(format_args!(
        "submitted array job {} ({} tasks) and merge job {} (after it)",
        s.array_job, a.shards, s.merge_job
    ));
    if a.wait {
        let results = out_abs.join("results.csv");
        if !results.exists() {
            bail!(
                "the merge job {} ended without writing {} (see {}/slurm/)",
                s.merge_job,
                results.display(),
                out_abs.display()
            );
        }
        say_line(format_args!("done: {}", results.display()));
    }
    Ok(())
}
