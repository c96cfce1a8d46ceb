//! Design sweeps: one base design, a set of axes (dotted keys of the design
//! schema and the values they take), one workflow run per point, and one
//! table of results, however the points were spread over processes.
//!
//! - [`spec`]: the sweep file (`base`, `command`, `[[axis]]`, `[sample]`,
//!   `[options]`), documented in docs/sweep.md, and its hash.
//! - [`points`]: the points in their fixed order (Cartesian product with the
//!   last axis fastest, zipped axes as one factor, or a Latin hypercube),
//!   each with its design (validated) and its seed.
//! - [`run_point`]: one point through its workflow, its summary flattened
//!   into columns.
//! - [`store`]: the records of finished points (one JSON line each, in an
//!   append-only file per shard) and the sweep's manifest.
//! - [`shard`]: which points a process runs (round-robin `I/N`, or Slurm's
//!   array task), run on a thread pool, skipping what is done.
//! - [`merge`]: the table, ordered by index, refused while points are missing;
//!   and the per-shard status.
//! - [`slurm`]: the job-array and merge scripts, and their submission.

#![deny(missing_docs)]

pub mod error;
pub mod merge;
pub mod metrics;
pub mod points;
pub mod run_point;
pub mod scene;
pub mod shard;
pub mod slurm;
pub mod spec;
pub mod store;
pub mod superres;

pub use error::SweepError;
pub use spec::{SweepCommand, SweepSpec};
