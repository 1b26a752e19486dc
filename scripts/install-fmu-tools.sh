#!/usr/bin/env bash
# The tools of the FMU's portable and cross builds, inside the repository: no root, nothing
# written outside it but rustup's own targets. cargo-zigbuild goes to target/tools/bin (cargo
# install --root), the zig compiler comes from PyPI's ziglang package into ./venv (made if
# missing), and rustup adds the Windows and macOS targets' standard libraries. fmu-build looks
# for them and builds the FMU's library for linux64 (against glibc 2.17), win64 and darwin64;
# without them it makes what it can (a host build at worst) and names what is missing.
# Installs only what is missing. A failed install is a warning: fmu-build then leaves that
# platform out, and test-all.sh skips its tests with a SKIP: line.
#
#   bash scripts/install-fmu-tools.sh [--python | --no-python]
#
# --python: only the venv and zig (test-all.sh fetches them while cargo compiles);
# --no-python: only cargo-zigbuild and the rustup targets.
set -euo pipefail
cd "$(dirname "$0")/.."
part=${1:-all}
case "$part" in
    all | --python | --no-python) ;;
    *)
        echo "usage: bash scripts/install-fmu-tools.sh [--python | --no-python]" >&2
        exit 2
        ;;
esac
# Pinned, so that every machine builds the same binary.
ZIGBUILD_VERSION=0.25.0
ZIGLANG_VERSION=0.17.1
if [ "$part" != --python ] && ! target/tools/bin/cargo-zigbuild --version >/dev/null 2>&1; then
    echo "install-fmu-tools: cargo install cargo-zigbuild $ZIGBUILD_VERSION into target/tools (once, about a minute)"
    # --debug: a wrapper that runs zig, it needs no optimisation, and compiles in half the time.
    cargo install -q --locked --debug --root target/tools --version "$ZIGBUILD_VERSION" cargo-zigbuild \
        || echo "WARNING: install-fmu-tools: cargo-zigbuild not installed: fmu-build will make a host build (not portable)"
fi
if [ "$part" = --no-python ]; then
    :
elif [ ! -x venv/bin/python ]; then
    "${PYTHON:-python3}" -m venv venv \
        || echo "WARNING: install-fmu-tools: no ./venv (Debian: apt-get install python3-venv): no zig for the portable build"
fi
if [ "$part" != --no-python ] && [ -x venv/bin/python ] \
    && ! venv/bin/python -m ziglang version >/dev/null 2>&1; then
    echo "install-fmu-tools: pip install ziglang==$ZIGLANG_VERSION into ./venv"
    venv/bin/python -m pip install -q --disable-pip-version-check "ziglang==$ZIGLANG_VERSION" \
        || echo "WARNING: install-fmu-tools: ziglang not installed: fmu-build will make a host build (not portable)"
fi
# The cross builds' standard libraries (rustup's own store, as rustup installs Rust itself).
TARGETS=(x86_64-pc-windows-gnu x86_64-apple-darwin aarch64-apple-darwin)
if [ "$part" = --python ]; then
    :
elif command -v rustup >/dev/null 2>&1; then
    installed=$(rustup target list --installed 2>/dev/null || true)
    missing=()
    for t in "${TARGETS[@]}"; do
        grep -qx "$t" <<<"$installed" || missing+=("$t")
    done
    if [ ${#missing[@]} -gt 0 ]; then
        echo "install-fmu-tools: rustup target add ${missing[*]}"
        rustup target add "${missing[@]}" \
            || echo "WARNING: install-fmu-tools: rustup target add ${missing[*]} failed: fmu-build will leave those platforms out"
    fi
else
    echo "WARNING: install-fmu-tools: no rustup: the FMU gets no win64 and darwin64 binaries"
fi
