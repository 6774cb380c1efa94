#!/usr/bin/env bash
# Sets up (packages + build, see setup.sh) and runs every test through CTest.
# Exits non-zero if the build or any test fails.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export BUILD_DIR="${BUILD_DIR:-$ROOT/build}"

bash "$ROOT/scripts/setup.sh"
cmake --build "$BUILD_DIR" -j"$(nproc 2>/dev/null || echo 2)"
# An empty test list means a broken build configuration, not success.
ctest --test-dir "$BUILD_DIR" --output-on-failure --no-tests=error
