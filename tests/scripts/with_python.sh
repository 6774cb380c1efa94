#!/usr/bin/env bash
# Runs a Python test with the first interpreter that exists at test time: the venv's
# (scripts/setup_python.sh), then the given fallbacks (CPLSLAM_PYTHON, the Python
# found at configure time).
#   Usage: with_python.sh VENV_DIR FALLBACK[,FALLBACK...] SCRIPT [ARGS...]
set -euo pipefail
venv="$1" fallbacks="$2"
shift 2
IFS=, read -r -a candidates <<<"$venv/bin/python,$fallbacks"
for py in "${candidates[@]}"; do
  if [ -n "$py" ] && [ -x "$py" ]; then exec "$py" "$@"; fi
done
echo "with_python.sh: no Python among: ${candidates[*]}" >&2
exit 1
