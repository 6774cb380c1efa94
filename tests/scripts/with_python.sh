#!/usr/bin/env bash
# Runs a Python test with the venv's interpreter (scripts/setup_python.sh) when it
# exists at test time, else with FALLBACK (the Python found at configure time).
#   Usage: with_python.sh VENV_DIR FALLBACK SCRIPT [ARGS...]
set -euo pipefail
venv="$1" fallback="$2"
shift 2
if [ -x "$venv/bin/python" ]; then
  exec "$venv/bin/python" "$@"
fi
exec "$fallback" "$@"
