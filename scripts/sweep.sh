#!/usr/bin/env bash
# The default design sweep: film stiffness EI from 3.14 to 314 gf cm2 (the chapter's three films
# and six between) x fin length 0.07, 0.08, 0.09 m, 3 s of the chapter's servo each, on all
# cores. Writes out/sweep/sweep.csv and out/sweep/*.png and prints where they are.
# Arguments go to the tool: e.g. --scheduler tcp://HOST:8786, or --grid NAME=V1,V2 (see --help).
set -euo pipefail
cd "$(dirname "$0")/.."
# Its stdout (the listing of the .fmu files) is dropped. CARGO_TERM_QUIET, which the cargo builds
# that fmu-build runs inherit, drops their "Finished" lines; errors and warnings still show.
CARGO_TERM_QUIET=true cargo run --release -q -p fmu-build >/dev/null
# The compiled master that steps the swimming system (target/release/lamfin-swim).
cargo build --release -q -p swim-master
PY="${PYTHON:-python3}"
if [ ! -x venv/bin/python ]; then
    "$PY" -m venv venv
fi
venv/bin/python -m pip install -q --disable-pip-version-check -r python/requirements.txt
PYTHONPATH="$PWD/python${PYTHONPATH:+:$PYTHONPATH}" venv/bin/python -m lamfin_sweep "$@"
