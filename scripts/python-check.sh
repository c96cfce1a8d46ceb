#!/usr/bin/env bash
# The Python package, as a newcomer installs it: a fresh virtualenv,
# `pip install ./python` (maturin is fetched as the PEP 517 build backend),
# the README's acceptance line, then the pytest suite (python/tests) with the
# cross-check peers (scikit-image, scipy, prysm, optiland) installed beside it, as test
# oracles only. pytest's exit code 5 (no tests collected) counts as a failure.
#
# Usage: scripts/python-check.sh          (venv in a temporary folder)
#        PYTHON=python3.12 scripts/python-check.sh
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
python=${PYTHON:-python3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$python" -m venv "$work/venv"
py="$work/venv/bin/python"
"$py" -m pip install -q --upgrade pip
echo "== pip install ./python ($SECONDS s)"
"$py" -m pip install -q ./python
echo "== the README's line ($SECONDS s)"
strehl=$("$py" -c "import aperture; print(aperture.psf(aperture.Design.from_toml('examples/clear_f2.toml')).strehl)")
echo "strehl = $strehl"
[ "$strehl" = "1.0" ] || { echo "python-check: expected 1.0" >&2; exit 1; }
echo "== test oracles ($SECONDS s)"
# prysm 0.21 imports pkg_resources, which setuptools 81 removed
"$py" -m pip install -q pytest scikit-image scipy prysm "setuptools<81" "dask[distributed]" "optiland==0.6.3"
echo "== pytest python/tests ($SECONDS s)"
set +e
APERTURE_REQUIRE_PEERS=1 "$py" -m pytest -q --durations=10 python/tests
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "python-check: pytest collected no tests; that is a failure" >&2
  exit 1
fi
exit "$rc"
