#!/usr/bin/env bash
# The tools of the portable FMU build, inside the repository: no root, nothing written outside
# it. cargo-zigbuild goes to target/tools/bin (cargo install --root), the zig compiler comes
# from PyPI's ziglang package into ./venv (made if missing). fmu-build looks for both there and
# builds the FMU's library against glibc 2.17; without them it makes a host build and says so.
# Installs only what is missing. A failed install is a warning: fmu-build then falls back to the
# host build, and tests/fmu_binary.rs tells why that FMU is not portable.
set -euo pipefail
cd "$(dirname "$0")/.."
# Pinned, so that every machine builds the same binary.
ZIGBUILD_VERSION=0.25.0
ZIGLANG_VERSION=0.17.1
if ! target/tools/bin/cargo-zigbuild --version >/dev/null 2>&1; then
    echo "install-fmu-tools: cargo install cargo-zigbuild $ZIGBUILD_VERSION into target/tools (once, about a minute)"
    cargo install -q --locked --root target/tools --version "$ZIGBUILD_VERSION" cargo-zigbuild \
        || echo "WARNING: install-fmu-tools: cargo-zigbuild not installed: fmu-build will make a host build (not portable)"
fi
if [ ! -x venv/bin/python ]; then
    "${PYTHON:-python3}" -m venv venv \
        || echo "WARNING: install-fmu-tools: no ./venv (Debian: apt-get install python3-venv): no zig for the portable build"
fi
if [ -x venv/bin/python ] && ! venv/bin/python -m ziglang version >/dev/null 2>&1; then
    echo "install-fmu-tools: pip install ziglang==$ZIGLANG_VERSION into ./venv"
    venv/bin/python -m pip install -q --disable-pip-version-check "ziglang==$ZIGLANG_VERSION" \
        || echo "WARNING: install-fmu-tools: ziglang not installed: fmu-build will make a host build (not portable)"
fi
