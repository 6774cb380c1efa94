#!/usr/bin/env bash
# Sanitizer and fuzzing run for CI (fresh Debian 12, root), well under 15 min on 2 cores:
#  (a) builds core, lcmtypes, the daemon and their tests with clang and
#      -fsanitize=address,undefined -fno-sanitize-recover=all (plus libFuzzer's
#      coverage instrumentation: one build serves (a) and (b)) in its own build
#      dir, without replay, and runs `ctest -L unit`;
#  (b) runs each libFuzzer target (tests/fuzz/) for FUZZ_SECONDS, seeded from
#      tests/corpus/ and tests/data/;
#  (c) builds the core and daemon test binaries with clang -fsanitize=thread
#      (CPLSLAM_TSAN) in a third build dir and runs them: the solver's second
#      thread, the daemon's receive, solver and status threads.
# Any sanitizer report, failing test or fuzzer finding fails the script; a
# fuzzer's crashing input is kept in $BUILD_DIR/fuzz/ (printed).
#   Usage: scripts/ci_sanitizers.sh
#   Environment: BUILD_DIR (default build-sanitize/), TSAN_BUILD_DIR (default
#                build-tsan/), FUZZ_SECONDS (default 45), JOBS (default nproc),
#                SKIP_FUZZ=1, SKIP_UNIT=1, SKIP_TSAN=1.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build-sanitize}"
TSAN_BUILD_DIR="${TSAN_BUILD_DIR:-$ROOT/build-tsan}"
FUZZ_SECONDS="${FUZZ_SECONDS:-45}"
JOBS="${JOBS:-$(nproc 2>/dev/null || echo 2)}"
t0=$(date +%s)
stamp() { echo "ci_sanitizers: [$(( $(date +%s) - t0 )) s] $*"; }

# The project's own packages (no build), then clang with its sanitizer and
# libFuzzer runtimes.
SKIP_BUILD=1 bash "$ROOT/scripts/setup.sh"
EXTRA=(clang libclang-rt-14-dev)
missing=()
for pkg in "${EXTRA[@]}"; do
  if [ "$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null)" != "install ok installed" ]; then
    missing+=("$pkg")
  fi
done
if [ "${#missing[@]}" -gt 0 ]; then
  stamp "installing ${missing[*]}"
  SUDO=()
  if [ "$(id -u)" -ne 0 ]; then SUDO=(sudo); fi
  "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
  "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y --no-install-recommends "${missing[@]}"
fi

# configure_clang DIR OPTION: a clang build of core, lcmtypes and the daemon
# with OPTION (CPLSLAM_FUZZ or CPLSLAM_TSAN) on. -O1 keeps the sanitized
# solver tests fast; no NDEBUG, so Eigen's and our assertions are on as well.
configure_clang() {
  stamp "configuring $1 ($2)"
  cmake -S "$ROOT" -B "$1" \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -D"$2"=ON -DCPLSLAM_BUILD_REPLAY=OFF >"$1.configure.log" 2>&1 \
    || { cat "$1.configure.log"; exit 1; }
}

configure_clang "$BUILD_DIR" CPLSLAM_FUZZ
stamp "building"
cmake --build "$BUILD_DIR" -j"$JOBS"

# halt_on_error and abort_on_error: every report fails the test that made it.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:abort_on_error=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

if [ "${SKIP_UNIT:-0}" != 1 ]; then
  stamp "ctest -L unit under ASan + UBSan"
  ctest --test-dir "$BUILD_DIR" -L unit --output-on-failure --no-tests=error -j"$JOBS"
fi

if [ "${SKIP_FUZZ:-0}" != 1 ]; then
  FUZZ="$BUILD_DIR/fuzz"
  rm -rf "$FUZZ"
  mkdir -p "$FUZZ"
  # Seeds: the first byte of every input selects options / the channel type.
  mkdir -p "$FUZZ/seed_reader" "$FUZZ/seed_validator" "$FUZZ/seed_journal"
  i=0
  for f in "$ROOT"/tests/corpus/g2o/*.g2o "$ROOT"/tests/data/*.g2o; do
    [ -f "$f" ] || continue
    { printf '\000'; head -c 65536 "$f"; } >"$FUZZ/seed_reader/$((i++))"
  done
  for f in "$ROOT"/tests/corpus/lcm/*.lcm; do
    case "$(basename "$f")" in
      pose_*) k='\000' ;; landmark_*) k='\001' ;; *) k='\002' ;;
    esac
    { printf "$k"; cat "$f"; } >"$FUZZ/seed_validator/$((i++))"
  done
  printf 'CPLSJRN1' >"$FUZZ/seed_journal/header"
  status=0
  for target in fuzz_graph_reader fuzz_message_validator fuzz_journal; do
    case "$target" in
      fuzz_graph_reader) seeds="$FUZZ/seed_reader" ;;
      fuzz_message_validator) seeds="$FUZZ/seed_validator" ;;
      *) seeds="$FUZZ/seed_journal" ;;
    esac
    mkdir -p "$FUZZ/$target.corpus"
    stamp "$target for $FUZZ_SECONDS s"
    rc=0
    (cd "$FUZZ" && "$BUILD_DIR/tests/$target" -max_total_time="$FUZZ_SECONDS" -max_len=4096 \
       -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$FUZZ/$target-" \
       "$FUZZ/$target.corpus" "$seeds" >"$FUZZ/$target.log" 2>&1) || rc=$?
    grep -E '^stat::number_of_executed_units|^stat::peak_rss_mb|#[0-9]+ *DONE' "$FUZZ/$target.log" \
      | sed "s/^/  $target: /" || true
    if [ "$rc" -ne 0 ]; then
      echo "ci_sanitizers: $target FAILED (exit $rc); log tail:"
      tail -n 60 "$FUZZ/$target.log"
      ls "$FUZZ/$target-"* 2>/dev/null | sed 's/^/  crashing input: /' || true
      status=1
    fi
  done
  [ "$status" -eq 0 ] || exit 1
fi

if [ "${SKIP_TSAN:-0}" != 1 ]; then
  configure_clang "$TSAN_BUILD_DIR" CPLSLAM_TSAN
  TSAN_TESTS=(core_tests daemon_tests daemon_inprocess_tests)
  stamp "building ${TSAN_TESTS[*]}"
  cmake --build "$TSAN_BUILD_DIR" -j"$JOBS" --target "${TSAN_TESTS[@]}"
  # CHOLMOD's OpenMP loops and OpenBLAS's threads synchronize inside
  # uninstrumented libraries (false reports): one thread each. GLib's mutexes
  # are made visible to ThreadSanitizer by tests/tsan/glib_sync_for_tsan.c.
  for t in "${TSAN_TESTS[@]}"; do
    stamp "$t under ThreadSanitizer"
    OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1 \
      TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1 second_deadlock_stack=1}" \
      "$TSAN_BUILD_DIR/tests/$t" --gtest_brief=1
  done
fi
stamp "done: unit tests and fuzzers clean under ASan + UBSan, threads under TSan"
