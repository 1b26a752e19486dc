#!/usr/bin/env bash
# The benchmarks: criterion (benches/model.rs), then the tables (scripts/bench.py) with the
# FMU through fmpy. Run on a quiet machine: the figures are wall-clock medians.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo bench --bench model
# Instructions per evaluation and per step (callgrind): the measure that shared machines' noise
# does not move.
bash scripts/instructions.sh
# The floor under the chapter's experiment (examples/floor.rs): the flops one evaluation must
# compute, this core's rates measured on the spot, and the measured run against them.
cargo run --release -q --example floor
cargo run --release -p fmu-build
if [ ! -x venv/bin/python ]; then
    "${PYTHON:-python3}" -m venv venv
fi
venv/bin/python -m pip install -q --disable-pip-version-check -r tests/python/requirements.txt
venv/bin/python scripts/bench.py
