//! Arguments of `aperture sweep` (clap).

use clap::{Args, Subcommand};
use std::path::PathBuf;

/// `aperture sweep …`.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Run the points of a sweep (all, one shard, or the Slurm array task's
    /// shard), skipping those already recorded in --out.
    ///
    /// Example: aperture sweep run examples/sweep_psf.toml --out sweep-out --shard 0/3
    Run(SweepRunArgs),
    /// Merge the records of --out into one table (one row per point, by
    /// index); exits 2 listing the missing points if the sweep is incomplete.
    ///
    /// Example: aperture sweep merge sweep-out --out results.csv
    Merge(SweepMergeArgs),
    /// Count done and missing points per shard.
    ///
    /// Example: aperture sweep status sweep-out --shards 3
    Status(SweepStatusArgs),
    /// List the points (index, axis values, seed) without running them,
    /// after validating every point's design.
    ///
    /// Example: aperture sweep points examples/sweep_psf.toml
    Points(SweepPointsArgs),
    /// Write a Slurm job array (one task per shard) and a dependent merge
    /// job, and submit both with sbatch.
    ///
    /// Example: aperture sweep submit examples/sweep_psf.toml --slurm --shards 4 --out /scratch/sweep --wait
    Submit(SweepSubmitArgs),
}

/// `aperture sweep run`.
#[derive(Debug, Args)]
pub struct SweepRunArgs {
    /// The sweep file (TOML; docs/sweep.md).
    pub spec: PathBuf,
    /// Output folder (records, manifest).
    #[arg(long)]
    pub out: PathBuf,
    /// Run shard I of N (points with index ≡ I mod N); default: the Slurm
    /// array task's shard when SLURM_ARRAY_TASK_ID is set, else all points.
    #[arg(long)]
    pub shard: Option<String>,
    /// Threads (default: all cores).
    #[arg(long)]
    pub workers: Option<usize>,
    /// Print the run summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `aperture sweep merge`.
#[derive(Debug, Args)]
pub struct SweepMergeArgs {
    /// The sweep's output folder.
    pub dir: PathBuf,
    /// The table to write (CSV), atomically.
    #[arg(long)]
    pub out: PathBuf,
}

/// `aperture sweep status`.
#[derive(Debug, Args)]
pub struct SweepStatusArgs {
    /// The sweep's output folder.
    pub dir: PathBuf,
    /// Count per shard of this many (default: the shard count of the
    /// record files when they agree, else 1).
    #[arg(long)]
    pub shards: Option<usize>,
    /// Print as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `aperture sweep points`.
#[derive(Debug, Args)]
pub struct SweepPointsArgs {
    /// The sweep file.
    pub spec: PathBuf,
}

/// `aperture sweep submit`.
#[derive(Debug, Args)]
pub struct SweepSubmitArgs {
    /// The sweep file.
    pub spec: PathBuf,
    /// Submit to Slurm (the one scheduler supported).
    #[arg(long, required = true)]
    pub slurm: bool,
    /// Array tasks (shards).
    #[arg(long)]
    pub shards: usize,
    /// Output folder (records, scripts, logs, results.csv).
    #[arg(long)]
    pub out: PathBuf,
    /// Slurm partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per task (Slurm's format, e.g. 01:00:00).
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs (threads) per task.
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: usize,
    /// Wait for the merge job and check results.csv.
    #[arg(long)]
    pub wait: bool,
    /// Only write and print the scripts.
    #[arg(long)]
    pub dry_run: bool,
}
