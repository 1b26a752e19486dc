#!/usr/bin/env bash
# The main job: build the FMU (target/fmu/LaminatedFin.fmu) and run the chapter's experiment
# (PD servo, 10 deg at 2 Hz, RK-Gill 1 ms, 3 s) for the chapter's three films.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release -p fmu-build
cargo run --release --bin lamfin -- run --all-films
