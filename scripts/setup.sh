#!/usr/bin/env bash
# Installs the Debian packages cplslam needs (only if some are missing) and
# builds the project into build/. Idempotent; safe to run repeatedly.
#   Usage: scripts/setup.sh
#   Environment: BUILD_DIR (default build/), BUILD_TYPE (default Release),
#                CPLSLAM_CMAKE_ARGS (extra configure arguments, word-split),
#                SKIP_BUILD=1 (only install packages).
set -euo pipefail

# Every Debian package the project needs. Add new dependencies here.
PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev libsuitesparse-dev libspectra-dev
  # Optimized BLAS/LAPACK behind CHOLMOD's supernodal factorizations (the
  # reference BLAS that libsuitesparse-dev pulls in needs ~1.4x the instructions).
  libopenblas0-pthread
  liblcm-dev liblcm-bin libglib2.0-dev
  libmrpt-graphs-dev libmrpt-obs-dev mrpt-common
  # simul-landmarks: MRPT's own rawlog simulator, for the rawlog compatibility test.
  mrpt-apps
  libgtest-dev iproute2 python3 python3-venv
)

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
BUILD_TYPE="${BUILD_TYPE:-Release}"

missing=()
for pkg in "${PACKAGES[@]}"; do
  # "install ok installed" is dpkg's status of a fully installed package.
  if [ "$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null)" != "install ok installed" ]; then
    missing+=("$pkg")
  fi
done

if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing missing packages: ${missing[*]}"
  if [ "$(id -u)" -eq 0 ]; then
    SUDO=()
  elif command -v sudo >/dev/null 2>&1; then
    SUDO=(sudo)
  else
    echo "setup: need root (or sudo) to install: ${missing[*]}" >&2
    exit 1
  fi
  "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
  "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup: all required packages are installed"
fi

if [ "${SKIP_BUILD:-0}" = 1 ]; then
  exit 0
fi
# Python venv (plots, iSAM2 comparison, Python-side message tests).
BUILD_DIR="$BUILD_DIR" bash "$ROOT/scripts/setup_python.sh"
jobs="$(nproc 2>/dev/null || echo 2)"
# shellcheck disable=SC2086  # extra arguments are meant to be word-split
cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE="$BUILD_TYPE" \
  -DCPLSLAM_PYTHON="$BUILD_DIR/venv/bin/python" ${CPLSLAM_CMAKE_ARGS:-}
cmake --build "$BUILD_DIR" -j"$jobs"
