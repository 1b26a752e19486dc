#!/usr/bin/env bash
# The sweep tool's tests (python/tests): builds target/fmu/LaminatedFin.fmu with fmu-build, fills
# the venv ./venv (made if missing) from python/requirements.txt, runs pytest. The tests start a
# Dask LocalCluster and a scheduler with two workers as separate processes, all on 127.0.0.1.
# Needs only crates.io and PyPI.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== fmu-build"
cargo run --release -p fmu-build
export LAMFIN_FMU="$PWD/target/fmu/LaminatedFin.fmu"
PY="${PYTHON:-python3}"
if [ ! -x venv/bin/python ]; then
    "$PY" -m venv venv
fi
venv/bin/python -m pip install -q --disable-pip-version-check -r python/requirements.txt
echo "== sweep tool tests"
venv/bin/python -m pytest -q python/tests
