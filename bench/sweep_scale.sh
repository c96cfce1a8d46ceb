#!/usr/bin/env bash
# Sweep throughput on this machine: a 48-point PSF sweep (clear f/2 lens,
# 8 f-numbers × 6 wavelengths) run with 1 worker, 2 workers, and as 2 shard
# processes of 1 worker each, best of REPEATS (default 3), in points/s and
# as a ratio to the single worker; then the bookkeeping cost per point on
# 10,000 trivial points (command = "validate", 1 worker).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${APERTURE_BIN:-target/release/aperture}
[ -x "$bin" ] || cargo build --release --quiet
repeats=${REPEATS:-3}
work=$(mktemp -d /tmp/aperture-sweep-bench.XXXXXX)
trap 'rm -rf "$work"' EXIT
ex=$(realpath examples)
cat >"$work/psf.toml" <<SPEC
base = "$ex/clear_f2.toml"
command = "psf"
[[axis]]
key = "optics.f_number"
range = { start = 2.0, stop = 5.5, count = 8 }
[[axis]]
key = "optics.wavelength_nm"
range = { start = 450.0, stop = 700.0, count = 6 }
SPEC
sed -e 's/command = "psf"/command = "validate"/' -e 's/count = 8 }/count = 100 }/' -e 's/count = 6 }/count = 100 }/' "$work/psf.toml" >"$work/trivial.toml"

now() { date +%s.%N; }
calc() { awk "BEGIN { print $* }"; }
best() { # best time of $repeats runs of "$@" (each into a fresh folder)
  local b=1e9
  for r in $(seq 1 "$repeats"); do
    rm -rf "$work/out"
    local t0; t0=$(now)
    "$@"
    local t; t=$(calc "$(now) - $t0")
    b=$(calc "($t < $b) ? $t : $b")
  done
  echo "$b"
}
one() { "$bin" --quiet sweep run "$work/psf.toml" --out "$work/out" --workers 1 >/dev/null; }
two() { "$bin" --quiet sweep run "$work/psf.toml" --out "$work/out" --workers 2 >/dev/null; }
shards() {
  "$bin" --quiet sweep run "$work/psf.toml" --out "$work/out" --shard 0/2 --workers 1 >/dev/null &
  "$bin" --quiet sweep run "$work/psf.toml" --out "$work/out" --shard 1/2 --workers 1 >/dev/null
  wait
}
t1=$(best one); t2=$(best two); ts=$(best shards)
printf "%-28s %8s %10s %8s\n" run seconds points/s ratio
for row in "1 worker:$t1" "2 workers:$t2" "2 shard processes × 1:$ts"; do
  name=${row%%:*}; t=${row##*:}
  printf "%-28s %8.3f %10.1f %8.2f\n" "$name" "$t" "$(calc "48 / $t")" "$(calc "$t1 / $t")"
done
trivial() { "$bin" --quiet sweep run "$work/trivial.toml" --out "$work/out" --workers 1 >/dev/null; }
tv=$(REPEATS=1 best trivial)
printf "overhead: 10000 trivial points in %.2f s = %.3f ms a point (1 worker; includes validating every point first)\n" "$tv" "$(calc "$tv / 10")"
