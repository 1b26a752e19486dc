#!/usr/bin/env bash
# The Python packages of the tests, the examples and the sweep tool, into ./venv (made if
# missing) from PyPI, at the pinned versions of tests/python/requirements.txt and
# python/requirements.txt. Installs only what is missing; nothing outside the repository.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x venv/bin/python ]; then
    "${PYTHON:-python3}" -m venv venv
fi
venv/bin/python -m pip install -q --disable-pip-version-check \
    -r tests/python/requirements.txt -r python/requirements.txt
