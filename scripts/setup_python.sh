#!/usr/bin/env bash
# Creates the Python virtual environment of the plotting and comparison scripts in
# $BUILD_DIR/venv (default build/venv) and installs scripts/requirements.txt into it
# from PyPI. Idempotent: a venv whose installed requirements match is left alone.
#   Usage: scripts/setup_python.sh        Environment: BUILD_DIR, PYTHON (default python3)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
VENV="$BUILD_DIR/venv"
REQ="$ROOT/scripts/requirements.txt"
PYTHON="${PYTHON:-python3}"
STAMP="$VENV/.requirements.installed"

if [ -f "$STAMP" ] && cmp -s "$STAMP" "$REQ" && [ -x "$VENV/bin/python" ]; then
  echo "setup_python: $VENV is up to date"
  exit 0
fi
if [ ! -x "$VENV/bin/python" ]; then
  echo "setup_python: creating $VENV"
  mkdir -p "$BUILD_DIR"
  "$PYTHON" -m venv "$VENV" || {
    echo "setup_python: '$PYTHON -m venv' failed (Debian: install python3-venv)" >&2
    exit 1
  }
fi
echo "setup_python: installing the pinned packages of $REQ"
"$VENV/bin/python" -m pip install --disable-pip-version-check -q -r "$REQ"
"$VENV/bin/python" -c "import lcm, numpy, matplotlib, gtsam" || {
  echo "setup_python: the packages installed but do not import" >&2
  exit 1
}
cp "$REQ" "$STAMP"
echo "setup_python: $VENV ready"
