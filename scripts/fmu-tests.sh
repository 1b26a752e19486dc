#!/usr/bin/env bash
# The FMU's own tests, on the built .fmu: builds it with fmu-build (the portable build's tools
# installed first, inside the repository), runs the Rust tests that read and load its shared
# library, then the fmpy / fmu-manipulation-toolbox tests in a venv.
# (scripts/test-all.sh runs all of these among every other test.)
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== fmu-build"
bash scripts/install-fmu-tools.sh
cargo run --release -p fmu-build
echo "== Rust tests of the FMU"
cargo test --release --test fmu_binary --test fmu_library --test fmu_model_description
echo "== Python tests of the FMU (fmpy, fmutool)"
bash scripts/python-tests.sh
