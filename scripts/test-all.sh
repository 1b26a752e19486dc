#!/usr/bin/env bash
# Every test: formatting, clippy, the Rust tests (physics, integrators, CLI, the FMU's shared
# library loaded from the built .fmu, the FMU through the fmi crate), valgrind over the FMU,
# then the FMU through fmpy in a Python venv, and the README's first command.
# Installs no system package (.ci/run does, as root): when one that a test needs is missing,
# that test alone is skipped, on a line starting SKIP: with the command that installs it.
# The portable build's own tools (cargo-zigbuild, zig) go inside the repository:
# scripts/install-fmu-tools.sh.
# Ends with one line: what passed (with the number of tests) and what was skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/prerequisites.sh
logs=target/test-all
mkdir -p "$logs"
export LAMFIN_SKIPPED="$PWD/$logs/skipped.txt"
: >"$LAMFIN_SKIPPED"
passed=()
# examples/fmi-importer: the fmi crate runs bindgen (fmi-sys), which needs libclang. The other
# members do not depend on it, so the workspace builds and tests without that one member.
members=(--workspace)
if ! have_libclang; then
    skip "examples/fmi-importer (clippy and its test: the FMU through the fmi crate)" libclang-dev
    members=(--workspace --exclude fmi-importer)
fi
# The portable build's zig comes from PyPI into ./venv: without a venv the FMU is a host build,
# and the test of its glibc floor cannot pass.
test_skips=()
python=1
if ! have_python_venv; then
    skip "the Python tests, scripts/main.sh's fmpy run and the FMU's glibc 2.17 check (zig from PyPI)" python3-venv
    test_skips=(-- --skip needs_nothing_newer_than_glibc_2_17)
    python=0
fi
# The Python side comes from PyPI while cargo compiles: the venv, the portable build's zig
# (PyPI's ziglang) and the Python tests' packages are fetched in the background from here on,
# and waited for just before fmu-build, the first to use them (most of their time is the
# download, not the 2 cores).
python_env=""
if [ "$python" = 1 ]; then
    { bash scripts/install-fmu-tools.sh --python && bash scripts/python-venv.sh; } \
        >"$logs/python-env.log" 2>&1 &
    python_env=$!
fi
# cargo-zigbuild (compiled by cargo install) and the rustup targets, beside clippy: the two
# builds' single-threaded stretches fill each other's idle core.
bash scripts/install-fmu-tools.sh --no-python >"$logs/fmu-tools.log" 2>&1 &
fmu_tools=$!
cargo fmt --all -- --check
passed+=("rustfmt")
cargo clippy "${members[@]}" --all-targets --release -- -D warnings
passed+=("clippy")
# The FMU first: the Rust FMU tests load the .so out of target/fmu/LaminatedFin.fmu.
for job in "$fmu_tools" $python_env; do
    log="$logs/fmu-tools.log"
    [ "$job" = "$fmu_tools" ] || log="$logs/python-env.log"
    if ! wait "$job"; then
        cat "$log"
        echo "test-all: $log: the tools could not be installed" >&2
        exit 1
    fi
    cat "$log"
done
cargo run --release -p fmu-build
# The platforms fmu-build left out (no rustup target or cross tool): their tests are skipped.
# Without wine the Windows binary is checked but not run.
while IFS=: read -r platform why; do
    [ -n "$platform" ] || continue
    skip_platform "$platform" "${why# }"
    [ ${#test_skips[@]} -gt 0 ] || test_skips=(--)
    test_skips+=(--skip "${platform}_")
    [ "$platform" != win64 ] || test_skips+=(--skip under_wine_)
done < target/fmu/missing-platforms.txt
if ! have_wine; then
    skip "the FMU's Windows binary run under wine (tests/fmu_win64.rs)" wine64
    [ ${#test_skips[@]} -gt 0 ] || test_skips=(--)
    test_skips+=(--skip under_wine_)
fi
# The FMU tests load the FMUs fmu-build just wrote: with LAMFIN_FMU set, each test binary uses
# them instead of running fmu-build again (about 10 s a binary, with nothing to rebuild).
LAMFIN_FMU="$PWD/target/fmu/LaminatedFin.fmu" \
    cargo test "${members[@]}" --release "${test_skips[@]}" | tee "$logs/cargo-test.log"
passed+=("$(awk '/^test result: ok/ { n += $4 } END { print n }' "$logs/cargo-test.log") Rust tests")
bash scripts/memcheck.sh | tee "$logs/memcheck.log"
if grep -q "^memcheck: clean" "$logs/memcheck.log"; then passed+=("memcheck"); fi
if [ "$python" = 1 ]; then
    bash scripts/python-tests.sh | tee "$logs/python-tests.log"
    count=$(grep -Eo '[0-9]+ passed' "$logs/python-tests.log" | awk '{ n += $1 } END { print n }')
    passed+=("$count Python tests")
    # The README's first command, as a newcomer runs it: the FMU, the table, the pictures.
    bash scripts/main.sh
    passed+=("scripts/main.sh")
fi
summary="test-all: passed: $(IFS=,; echo "${passed[*]}" | sed 's/,/, /g')"
if [ -s "$LAMFIN_SKIPPED" ]; then
    summary+="; skipped (see the SKIP: lines): $(paste -sd ';' "$LAMFIN_SKIPPED" | sed 's/;/; /g')"
else
    summary+="; nothing skipped"
fi
echo "$summary"
