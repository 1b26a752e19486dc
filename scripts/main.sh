#!/usr/bin/env bash
# The main job: build the FMU (target/fmu/LaminatedFin.fmu), print the library's table of the
# chapter's experiment (lamfin run --all-films), then run the same experiment through the FMU
# with fmpy (examples/paper_experiment.py): the chapter's Figures 9-11, an animation of one
# cycle and the table, in out/paper/. Python packages go to a venv in ./venv (made if missing),
# the portable build's tools to target/tools and ./venv: nothing is installed outside the
# repository, and no system package.
set -euo pipefail
cd "$(dirname "$0")/.."
# The portable build's tools (cargo-zigbuild in target/tools, zig from PyPI in ./venv): the FMU
# then loads on any x86_64 Linux with glibc 2.17 or newer. Without them, a host build.
bash scripts/install-fmu-tools.sh
cargo run --release -p fmu-build
cargo run --release --bin lamfin -- run --all-films
bash scripts/python-venv.sh
venv/bin/python examples/paper_experiment.py
