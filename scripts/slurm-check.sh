#!/usr/bin/env bash
# The sweep on a real scheduler: starts a one-node Slurm cluster
# (scripts/slurm-up.sh), runs examples/sweep_psf.toml in one local process,
# submits the same sweep as a job array of 2 tasks plus its merge job
# (`aperture sweep submit --slurm --wait`), and requires the two tables to
# agree row for row (all columns but `seconds`). Exit 0 on agreement, 1 on
# any difference or when Slurm cannot start.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${APERTURE_BIN:-target/release/aperture}
[ -x "$bin" ] || cargo build --release --quiet
bin=$(realpath "$bin")
scripts/slurm-up.sh

work=$(mktemp -d /tmp/aperture-slurm.XXXXXX)
trap 'rm -rf "$work"' EXIT
"$bin" --quiet sweep run examples/sweep_psf.toml --out "$work/local" >/dev/null
"$bin" --quiet sweep merge "$work/local" --out "$work/local.csv" >/dev/null
start=$(date +%s)
timeout 600 "$bin" --quiet sweep submit examples/sweep_psf.toml --slurm --shards 2 --out "$work/slurm" --wait
echo "slurm-check: job array + merge took $(( $(date +%s) - start )) s"
ls "$work/slurm/records"
strip() { sed -E 's/,[^,]*$//' "$1"; }
if ! diff <(strip "$work/local.csv") <(strip "$work/slurm/results.csv") >"$work/diff"; then
  echo "slurm-check: the job array's table differs from the local run:" >&2
  cat "$work/diff" >&2
  exit 1
fi
rows=$(( $(wc -l <"$work/slurm/results.csv") - 1 ))
[ "$rows" = 12 ] || { echo "slurm-check: $rows rows, expected 12" >&2; exit 1; }
echo "slurm-check: Slurm job array of 2 tasks merged = the local run, $rows rows"
