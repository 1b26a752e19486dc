#!/usr/bin/env bash
# The swimming robot (docs/swim.md): builds the three FMUs (target/fmu/LaminatedFin.fmu, Servo.fmu,
# Hull.fmu), packs them with examples/swim/SystemStructure.ssd and its parameter set into
# target/ssp/swim.ssp, and runs it from rest until it swims steadily (examples/swim.py): prints
# the figures and writes out/swim/swim.png and out/swim/cycles.csv.
# Arguments go to examples/swim.py: e.g. --set EI_gfcm2=314, --set k_A=0 (the drag-only fin; the
# parameter set has the outer water's reactive force, k_A = 1), --t-end 5, or --hull FILE.fmu with
# --hull-thrust/--hull-speed/--hull-mass NAME for your own hull FMU (see --help, docs/swim.md).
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
venv/bin/python examples/swim.py "$@"
