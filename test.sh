#!/usr/bin/env bash
# The tests (README, "Two commands"): cargo test, then the Python package's
# pytest. The Python side runs in a local virtual environment, .venv/
# (made on first use, with the pinned maturin, numpy, pandas and pytest of
# python/requirements-dev.txt), and its extension is built from the same
# crate into the same target/ (the dev profile, which cargo test has just
# built). Exits non-zero if either fails, or if pytest collects no test.
set -euo pipefail
cd "$(dirname "$0")"

cargo test

venv="$PWD/.venv"
if ! "$venv/bin/python" -c '' 2>/dev/null; then
    rm -rf "$venv"
    "${PYTHON:-python3}" -m venv "$venv"
fi
"$venv/bin/python" -m pip install -q --disable-pip-version-check -r python/requirements-dev.txt
VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" maturin develop -q -m python/Cargo.toml

status=0
COSIM_BIN="$PWD/target/debug/cosim" "$venv/bin/python" -m pytest python/tests -q || status=$?
if [ "$status" -eq 5 ]; then
    echo "pytest collected no tests: that is a failure here" >&2
    exit 1
fi
exit "$status"
