#!/usr/bin/env bash
# Every test: formatting, clippy, the Rust tests (physics, integrators, CLI, the FMU's shared
# library loaded from the built .fmu), then the FMU through fmpy in a Python venv.
set -euo pipefail
cd "$(dirname "$0")/.."
# The fmi crate (dev-dependency of examples/fmi_importer.rs) runs bindgen, which needs libclang.
if ! dpkg -s libclang-dev >/dev/null 2>&1 && command -v apt-get >/dev/null; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libclang-dev
fi
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --release -- -D warnings
# The FMU first: the Rust FMU tests load the .so out of target/fmu/LaminatedFin.fmu.
cargo run --release -p fmu-build
cargo test --workspace --release
bash scripts/memcheck.sh
bash scripts/python-tests.sh
# The README's first command, as a newcomer runs it: the FMU, the table, the pictures.
bash scripts/main.sh
