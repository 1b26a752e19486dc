#!/usr/bin/env bash
# valgrind memcheck over the FMU's instantiate / simulate / free cycle: a small C driver
# (tests/memcheck/driver.c) loads binaries/linux64/LaminatedFin.so out of the built .fmu and
# runs Co-Simulation and Model Exchange instances through steps, FMU states and misuse.
# Fails on any definitely-lost byte, invalid read or write, or a call returning the wrong
# status. Needs valgrind and a C compiler: without them it says SKIP: and how to install them
# (it installs no system package: .ci/run does). Builds the .fmu if missing.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/prerequisites.sh
missing=()
command -v valgrind >/dev/null 2>&1 || missing+=(valgrind)
command -v cc >/dev/null 2>&1 || missing+=(gcc libc6-dev)
if [ ${#missing[@]} -gt 0 ]; then
    skip "memcheck (valgrind over the FMU, scripts/memcheck.sh)" "${missing[@]}"
    exit 0
fi
FMU="${LAMFIN_FMU:-target/fmu/LaminatedFin.fmu}"
if [ ! -f "$FMU" ]; then
    bash scripts/install-fmu-tools.sh
    cargo run --release -p fmu-build
fi
OUT=target/memcheck
mkdir -p "$OUT"
python3 - "$FMU" "$OUT" <<'PY'
import sys, zipfile
with zipfile.ZipFile(sys.argv[1]) as z:
    open(sys.argv[2] + "/LaminatedFin.so", "wb").write(z.read("binaries/linux64/LaminatedFin.so"))
    open(sys.argv[2] + "/modelDescription.xml", "wb").write(z.read("modelDescription.xml"))
PY
GUID=$(grep -o 'guid="[^"]*"' "$OUT/modelDescription.xml" | head -1 | cut -d'"' -f2)
NZ=$(grep -o 'numberOfEventIndicators="[0-9]*"' "$OUT/modelDescription.xml" | head -1 | cut -d'"' -f2)
# The continuous states: one <Unknown> each in ModelStructure's <Derivatives>.
NX=$(sed -n '/<Derivatives>/,/<\/Derivatives>/p' "$OUT/modelDescription.xml" | grep -c '<Unknown')
# The driver names its variables by value reference: check them against the XML.
for v in 'tau_A" valueReference="26"' 'theta" valueReference="28"'; do
    if ! grep -q "name=\"$v" "$OUT/modelDescription.xml"; then
        echo "memcheck: tests/memcheck/driver.c's value references are stale (no name=\"$v in modelDescription.xml)" >&2
        exit 1
    fi
done
cc -std=c99 -Wall -Wextra -O1 -g -o "$OUT/driver" tests/memcheck/driver.c -ldl
valgrind --tool=memcheck --leak-check=full --show-leak-kinds=definite \
    --errors-for-leak-kinds=definite --error-exitcode=1 \
    "$OUT/driver" "$PWD/$OUT/LaminatedFin.so" "$GUID" "$NZ" "$NX" "${LAMFIN_MEMCHECK_CYCLES:-20}" \
    2>&1 | tee "$OUT/valgrind.log" | grep -v '^lamfin FMU: ' || true
# tee hides valgrind's exit status: read the verdict from its summary.
grep -q "ERROR SUMMARY: 0 errors" "$OUT/valgrind.log"
grep -Eq "definitely lost: 0 bytes|All heap blocks were freed|no leaks are possible" "$OUT/valgrind.log" \
    || ! grep -q "definitely lost:" "$OUT/valgrind.log"
grep -q "driver: .* 0 failures" "$OUT/valgrind.log"
echo "memcheck: clean"
