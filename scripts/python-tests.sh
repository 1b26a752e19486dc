#!/usr/bin/env bash
# The Python tests, in a venv (./venv, made and filled from the requirements files if needed):
# the built FMU through fmpy and fmu-manipulation-toolbox (tests/python), then the co-design
# sweep tool (python/tests: a Dask LocalCluster, and a scheduler with two workers as separate
# processes, all on 127.0.0.1). Expects target/fmu/LaminatedFin.fmu (cargo run --release -p
# fmu-build). Needs only PyPI, and a Python that can make a venv: without one it says SKIP:
# and how to install it (Debian's python3-venv).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/prerequisites.sh
if ! have_python_venv; then
    skip "the Python tests (scripts/python-tests.sh)" python3-venv
    exit 0
fi
export LAMFIN_FMU="$PWD/target/fmu/LaminatedFin.fmu"
# The swimming system's compiled master (python/tests/test_swim.py); built already after the
# Rust tests.
cargo build --release -q -p swim-master
bash scripts/python-venv.sh
# A passing test's output stays hidden (the FMU's expected error logs, fmpy's warnings); the
# figures the tests measure (ME/CS agreement, FMU vs library) end the run, under their heading
# (tests/python/conftest.py); a failing test shows everything it printed.
# The two suites run side by side, one a core (tests/python is one process; the sweep tool's
# tests start their own small Dask clusters); the sweep tool's output follows the FMU's.
mkdir -p target/test-all
sweep_log=target/test-all/python-sweep-tests.log
PATH="$PWD/venv/bin:$PATH" venv/bin/python -m pytest -q python/tests >"$sweep_log" 2>&1 &
sweep=$!
fmu_status=0
PATH="$PWD/venv/bin:$PATH" venv/bin/python -m pytest tests/python || fmu_status=$?
sweep_status=0
wait "$sweep" || sweep_status=$?
cat "$sweep_log"
if [ "$fmu_status" != 0 ] || [ "$sweep_status" != 0 ]; then
    echo "python-tests: failed (tests/python: $fmu_status, python/tests: $sweep_status)" >&2
    exit 1
fi
