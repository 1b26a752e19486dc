#!/usr/bin/env bash
# The benchmarks: criterion (benches/model.rs), then the table (scripts/bench.py).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo bench --bench model
python3 scripts/bench.py
