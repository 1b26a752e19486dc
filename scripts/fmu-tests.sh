#!/usr/bin/env bash
# The FMU's tests, on the built .fmu: builds it with fmu-build, runs the Rust tests that load
# its shared library, then the fmpy / fmu-manipulation-toolbox tests in a venv (./venv, made
# and filled from tests/python/requirements.txt if missing). Needs only crates.io and PyPI.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== fmu-build"
cargo run --release -p fmu-build
export LAMFIN_FMU="$PWD/target/fmu/LaminatedFin.fmu"

echo "== Rust tests of the FMU"
cargo test --test fmu_library --test fmu_model_description

echo "== Python tests of the FMU (fmpy, fmutool)"
PY="${PYTHON:-python3}"
if [ ! -x venv/bin/python ]; then
    "$PY" -m venv venv
fi
venv/bin/python -m pip install -q --disable-pip-version-check -r tests/python/requirements.txt
# -rP shows the figures the tests print (ME/CS agreement, FMU vs library).
PATH="$PWD/venv/bin:$PATH" venv/bin/python -m pytest -rP tests/python
