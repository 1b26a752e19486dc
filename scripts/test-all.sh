#!/usr/bin/env bash
# Every test: formatting, clippy, the Rust tests (physics, integrators, CLI, FMU loaded as a
# shared library), then the FMU itself through fmpy in a Python venv (scripts/fmu-tests.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --release -- -D warnings
# The FMU first: the Rust FMU tests load the .so out of target/fmu/LaminatedFin.fmu.
cargo run --release -p fmu-build
cargo test --workspace --release
bash scripts/fmu-tests.sh
