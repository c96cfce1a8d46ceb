#!/usr/bin/env bash
# Run our criterion benches and the Python peer benches back to back (same machine,
# same session), then print the comparison tables (also saved to bench-results/compare.md).
#
# Three suites: optics (benches/optics.rs vs ../shared/bench/peers_optics.py, W1-W4),
# restore (benches/restore.rs vs bench/peers_restore.py, R1-R3) and superres
# (S1 registration and S3 SVD: benches/registration.rs + crates/aperture-tsvd/benches/tsvd.rs
# vs bench/peers_registration.py; S2 CG reconstruction: benches/superres.rs vs
# bench/peers_superres.py).
#
# Usage: bench/compare.sh [options] [CRITERION_FILTER]
#   CRITERION_FILTER   passed to criterion for every bench that runs, e.g. 'w1_', 'optics/w4'
#                      or 'restore/rl50' (default: everything)
#   --suite S          optics, restore, superres or all (default: all, or the suites named
#                      by --only)
#   --only W1,R2,...   peer workloads to run: W* go to peers_optics.py, R* to peers_restore.py,
#                      S1/S3 to peers_registration.py, S2 to peers_superres.py (default:
#                      W1,W2,W3,W4,R1,R2,R3,S1,S2,S3); without --suite, a suite none of whose
#                      workloads is listed is skipped, cargo bench included. In the superres
#                      suite a named S workload also picks its cargo bench and peer script
#                      (S1: registration, S2: superres, S3: tsvd; all three without --only)
#   --suite tomography runs the tomography suite (T1-T3: crates/aperture-tomography/benches/
#                      tomography.rs vs bench/peers_tomography.py); not part of `all`
#   --no-ours          skip cargo bench, reuse the criterion results already on disk
#   (the optics and restore suites also time W1, W2 and R1 through the Python package:
#   bench/peers_python.py, after `pip install ./python` into the peers venv; rows
#   `aperture-python`, and the table "Python call overhead (issue 16)")
#   --no-peers         skip the peer scripts, reuse bench-results/peers.csv, peers_restore.csv,
#                      peers_registration.csv and peers_superres.csv
#   -h, --help         this text
# Environment: PEERS_VENV (default /tmp/peers-venv, made by bench/setup-peers.sh),
#   SHARED_DIR (where bench/peers_optics.py lives if not at ../shared next to the repo),
#   CARGO_TARGET_DIR / CRITERION_HOME (honoured when locating criterion's output).
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"

only=""
suite=""
run_ours=1
run_peers=1
filter=()
while [ $# -gt 0 ]; do
  case "$1" in
    --only) only=$2; shift 2 ;;
    --only=*) only=${1#--only=}; shift ;;
    --suite) suite=$2; shift 2 ;;
    --suite=*) suite=${1#--suite=}; shift ;;
    --no-ours) run_ours=0; shift ;;
    --no-peers) run_peers=0; shift ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    --) shift; filter+=("$@"); break ;;
    *) filter+=("$1"); shift ;;
  esac
done

# split --only into the peer scripts' lists and decide which suites run
only_w=""; only_r=""; only_s=""; only_s2=""
for tok in ${only//,/ }; do
  case "$tok" in
    [Ww]*) only_w+="${only_w:+,}${tok^^}" ;;
    [Rr]*) only_r+="${only_r:+,}${tok^^}" ;;
    [Ss][13]) only_s+="${only_s:+,}${tok^^}" ;;
    [Ss]2) only_s2+="${only_s2:+,}${tok^^}" ;;
    *) echo "compare: unknown workload '$tok' in --only (W1-W4, R1-R3, S1-S3)" >&2; exit 1 ;;
  esac
done
if [ -z "$suite" ]; then
  if [ -z "$only" ]; then suite=all; do_optics=1; do_restore=1; do_superres=1
  else
    do_optics=0; do_restore=0; do_superres=0
    [ -n "$only_w" ] && do_optics=1
    [ -n "$only_r" ] && do_restore=1
    [ -n "$only_s$only_s2" ] && do_superres=1
    suite=only
  fi
fi
case "$suite" in
  only) ;;
  all) do_optics=1; do_restore=1; do_superres=1 ;;
  optics) do_optics=1; do_restore=0; do_superres=0 ;;
  restore) do_optics=0; do_restore=1; do_superres=0 ;;
  superres) do_optics=0; do_restore=0; do_superres=1 ;;
  tomography) do_optics=0; do_restore=0; do_superres=0 ;;
  *) echo "compare: --suite must be optics, restore, superres, tomography or all" >&2; exit 1 ;;
esac
[ -z "$only_w" ] && only_w=W1,W2,W3,W4
[ -z "$only_r" ] && only_r=R1,R2,R3
# within the superres suite: S1/S3 (registration + tsvd benches, peers_registration.py) and
# S2 (superres bench, peers_superres.py) run unless --only names S workloads of the other kind only
run_s13=1; run_s2=1
if [ -n "$only_s$only_s2" ]; then
  [ -z "$only_s" ] && run_s13=0
  [ -z "$only_s2" ] && run_s2=0
fi
[ -z "$only_s" ] && only_s=S1,S3
[ -z "$only_s2" ] && only_s2=S2

venv=${PEERS_VENV:-/tmp/peers-venv}
results=$repo/bench-results
mkdir -p "$results"
criterion_dir=${CRITERION_HOME:-${CARGO_TARGET_DIR:-$repo/target}/criterion}
case "$criterion_dir" in /*) ;; *) criterion_dir=$repo/$criterion_dir ;; esac

peers_script=""
for cand in "$repo/../shared/bench/peers_optics.py" ${SHARED_DIR:+"$SHARED_DIR/bench/peers_optics.py"}; do
  if [ -f "$cand" ]; then peers_script=$cand; break; fi
done

if [ "$run_peers" = 1 ]; then
  if [ "$do_optics" = 1 ] && [ -z "$peers_script" ]; then
    echo "compare: peers_optics.py not found (looked in $repo/../shared/bench and \$SHARED_DIR/bench)" >&2
    exit 1
  fi
  if [ ! -x "$venv/bin/python" ]; then
    echo "compare: no peers venv at $venv; run bench/setup-peers.sh first (or set PEERS_VENV)" >&2
    exit 1
  fi
fi

since=$(date +%s)
echo "== session start $(date '+%F %T'); $(nproc) CPUs; load average: $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo '?')"

echo "== suites: $suite (optics=$do_optics restore=$do_restore superres=$do_superres)"
if [ "$do_superres" = 1 ]; then
  s_list=()
  [ "$run_s13" = 1 ] && s_list+=("$only_s")
  [ "$run_s2" = 1 ] && s_list+=("$only_s2")
  echo "== superres workloads: $(IFS=,; echo "${s_list[*]}")"
fi

if [ "$run_ours" = 1 ]; then
  if [ "$do_optics" = 1 ]; then
    echo "== aperture: cargo bench --bench optics -- --noplot ${filter[*]:-}"
    cargo bench --bench optics -- --noplot "${filter[@]}" 2>&1 | tee "$results/ours.log"
  fi
  if [ "$do_restore" = 1 ]; then
    echo "== aperture: cargo bench --bench restore -- --noplot ${filter[*]:-}"
    cargo bench --bench restore -- --noplot "${filter[@]}" 2>&1 | tee "$results/ours_restore.log"
  fi
  if [ "$do_superres" = 1 ]; then
    : >"$results/ours_superres.log"
    if [ "$run_s13" = 1 ] && [[ ",$only_s," == *,S1,* ]]; then
      echo "== aperture: cargo bench --bench registration -- --noplot ${filter[*]:-}"
      cargo bench --bench registration -- --noplot "${filter[@]}" 2>&1 | tee -a "$results/ours_superres.log"
    fi
    if [ "$run_s2" = 1 ]; then
      echo "== aperture: cargo bench --bench superres -- --noplot ${filter[*]:-}"
      cargo bench --bench superres -- --noplot "${filter[@]}" 2>&1 | tee -a "$results/ours_superres.log"
    fi
    if [ "$run_s13" = 1 ] && [[ ",$only_s," == *,S3,* ]]; then
      echo "== aperture: cargo bench -p aperture-tsvd --bench tsvd -- --noplot ${filter[*]:-}"
      cargo bench -p aperture-tsvd --bench tsvd -- --noplot "${filter[@]}" 2>&1 | tee -a "$results/ours_superres.log"
    fi
  fi
fi

# Our own workloads called from Python (rows `aperture-python`): the current python/
# built into the peers venv once, then bench/peers_python.py --only WORKLOADS >> FILE.
python_installed=0
python_rows() {
  if [ "$python_installed" = 0 ]; then
    echo "== aperture from Python: pip install ./python into $venv"
    "$venv/bin/python" -m pip install -q "$repo/python" >&2 || echo "compare: pip install ./python failed" >&2
    python_installed=1
  fi
  echo "== aperture from Python: bench/peers_python.py --only $1"
  PYTHONWARNINGS=ignore "$venv/bin/python" "$repo/bench/peers_python.py" --only "$1" | tee -a "$2"
}

if [ "$run_peers" = 1 ]; then
  # stdout is the CSV (including FAILED rows the scripts do not write to their own files)
  if [ "$do_optics" = 1 ]; then
    echo "== peers: $venv/bin/python $peers_script --only $only_w"
    BENCH_RESULTS=$results PYTHONWARNINGS=ignore "$venv/bin/python" "$peers_script" --only "$only_w" \
      | tee "$results/peers.csv.tmp"
    mv "$results/peers.csv.tmp" "$results/peers.csv"
    if [[ ",$only_w," == *,W1,* || ",$only_w," == *,W2,* ]]; then
      python_rows "$only_w" "$results/peers.csv"
    fi
  fi
  if [ "$do_restore" = 1 ]; then
    echo "== peers: $venv/bin/python bench/peers_restore.py --only $only_r"
    BENCH_RESULTS=$results PYTHONWARNINGS=ignore "$venv/bin/python" "$repo/bench/peers_restore.py" \
      --only "$only_r" | tee "$results/peers_restore.csv.tmp"
    mv "$results/peers_restore.csv.tmp" "$results/peers_restore.csv"
    if [[ ",$only_r," == *,R1,* ]]; then
      python_rows R1 "$results/peers_restore.csv"
    fi
  fi
  if [ "$do_superres" = 1 ] && [ "$run_s13" = 1 ]; then
    echo "== peers: $venv/bin/python bench/peers_registration.py --only $only_s"
    BENCH_RESULTS=$results PYTHONWARNINGS=ignore "$venv/bin/python" "$repo/bench/peers_registration.py" \
      --only "$only_s" | tee "$results/peers_registration.csv.tmp"
    mv "$results/peers_registration.csv.tmp" "$results/peers_registration.csv"
  fi
  if [ "$do_superres" = 1 ] && [ "$run_s2" = 1 ]; then
    echo "== peers: $venv/bin/python bench/peers_superres.py --only $only_s2"
    BENCH_RESULTS=$results PYTHONWARNINGS=ignore "$venv/bin/python" "$repo/bench/peers_superres.py" \
      --only "$only_s2" | tee "$results/peers_superres.csv.tmp"
    mv "$results/peers_superres.csv.tmp" "$results/peers_superres.csv"
  fi
fi

do_tomography=0
[ "$suite" = tomography ] && do_tomography=1
if [ "$do_tomography" = 1 ]; then
  if [ "$run_ours" = 1 ]; then
    echo "== aperture: cargo bench -p aperture-tomography --bench tomography -- --noplot ${filter[*]:-}"
    cargo bench -p aperture-tomography --bench tomography -- --noplot "${filter[@]}" 2>&1 \
      | tee "$results/ours_tomography.log"
  fi
  if [ "$run_peers" = 1 ]; then
    echo "== peers: $venv/bin/python bench/peers_tomography.py"
    BENCH_RESULTS=$results PYTHONWARNINGS=ignore "$venv/bin/python" "$repo/bench/peers_tomography.py" \
      | tee "$results/peers_tomography.csv.tmp"
    mv "$results/peers_tomography.csv.tmp" "$results/peers_tomography.csv"
  fi
fi

echo "== comparison"
since_arg=()
[ "$run_ours" = 1 ] && since_arg=(--since "$since")
peers_args=()
[ "$do_optics" = 1 ] && [ -f "$results/peers.csv" ] && peers_args+=(--peers "$results/peers.csv")
[ "$do_restore" = 1 ] && [ -f "$results/peers_restore.csv" ] && peers_args+=(--peers "$results/peers_restore.csv")
# superres: each peer file is read only when its workloads are selected, so --only S2 does not
# show an earlier session's S1/S3 peer rows
[ "$do_superres" = 1 ] && [ "$run_s13" = 1 ] && [ -f "$results/peers_registration.csv" ] \
  && peers_args+=(--peers "$results/peers_registration.csv")
[ "$do_superres" = 1 ] && [ "$run_s2" = 1 ] && [ -f "$results/peers_superres.csv" ] \
  && peers_args+=(--peers "$results/peers_superres.csv")
[ "$do_tomography" = 1 ] && [ -f "$results/peers_tomography.csv" ] \
  && peers_args+=(--peers "$results/peers_tomography.csv")
suites_arg=""
[ "$do_optics" = 1 ] && suites_arg+="${suites_arg:+,}optics"
[ "$do_restore" = 1 ] && suites_arg+="${suites_arg:+,}restore"
[ "$do_superres" = 1 ] && suites_arg+="${suites_arg:+,}superres"
[ "$do_tomography" = 1 ] && suites_arg+="${suites_arg:+,}tomography"
python3 "$repo/bench/compare.py" --criterion-dir "$criterion_dir" "${peers_args[@]}" --suites "$suites_arg" \
  --out "$results/compare.md" "${since_arg[@]}"
