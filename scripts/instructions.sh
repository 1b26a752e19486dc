#!/usr/bin/env bash
# Instructions per derivative evaluation, per RK-Gill step (1 ms) and per step of the chapter's
# experiment (servo and outputs at every step) at film refinements m = 1 and m = 16, counted by
# valgrind's callgrind: a machine-independent measure beside criterion's medians
# (scripts/bench.sh runs both). Each figure is the difference between the
# instruction counts of two runs of examples/instructions.rs, N and 2N repetitions, over N, so
# that the set-up (building the model, reaching the benchmark's state) cancels.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/prerequisites.sh
if ! command -v valgrind >/dev/null 2>&1; then
    skip "instruction counts (scripts/instructions.sh)" valgrind
    exit 0
fi
cargo build --release -q --example instructions
bin=target/release/examples/instructions
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# Total instructions (Ir) of one run under callgrind.
count() {
    valgrind --tool=callgrind --callgrind-out-file="$out/cg" "$bin" "$@" >/dev/null 2>&1
    awk '/^(summary|totals):/ { print $2; exit }' "$out/cg"
}
echo "| what | m | instructions (callgrind, Ir) |"
echo "|---|---|---|"
for what in evaluation step experiment; do
    for m in 1 16; do
        case "$what" in
            evaluation) n=2000 ;;
            step) n=200 ;;
            experiment) n=500 ;;
        esac
        # Evaluations and steps are at one state, so fewer repetitions at m = 16 count the same;
        # the experiment's steps are counted over the same window (steps N to 2N) at both m,
        # since the run's early transient costs more a step than its steady swing.
        if [ "$m" = 16 ] && [ "$what" != experiment ]; then
            n=$((n / 10))
        fi
        a=$(count "$what" "$m" "$n")
        b=$(count "$what" "$m" $((2 * n)))
        case "$what" in
            experiment) label="one step of the chapter's experiment (servo, outputs)" ;;
            *) label="one $what" ;;
        esac
        echo "| $label | $m | $(( (b - a) / n )) |"
    done
done
# What those instructions are at m = 1 (scripts/flops.py): the flops executed, beside
# examples/floor.rs's count of the flops an evaluation must do, and the instructions around them.
if command -v objdump >/dev/null 2>&1; then
    n=500
    for k in $n $((2 * n)); do
        valgrind --tool=callgrind --dump-instr=yes --callgrind-out-file="$out/cgi$k" \
            "$bin" experiment 1 "$k" >/dev/null 2>&1
    done
    echo
    echo "One step of the chapter's experiment at m = 1 (four evaluations), by instruction:"
    python3 scripts/flops.py "$out/cgi$n" "$out/cgi$((2 * n))" "$n" 15
else
    skip "flops executed (scripts/flops.py)" binutils
fi
