#!/usr/bin/env bash
# The AVX and baseline copies of the hot loops (core/src/complex_kernels.h)
# give the same numbers bit for bit: the batch solve's JSON (F, bound, eta,
# lambda_min, iteration counts, all printed to 17 digits) and a streamed
# solve's per-step iteration counts and final F, with and without
# CPLSLAM_KERNELS=baseline; and so do the factorizations split over two
# threads (SubtreePartition) and run on one (CPLSLAM_THREADS=1). Skipped (77)
# on a CPU without AVX, where both kernel runs would take the same copy.
#   Usage: kernel_copies_agree.sh CPLSLAM_SOLVE TIME_INCREMENTAL FILE...
set -euo pipefail
SOLVE="$1"
STREAM="$2"
shift 2
grep -qw avx /proc/cpuinfo 2>/dev/null || { echo "SKIP: no AVX on this CPU"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
status=0
for file in "$@"; do
  name=$(basename "$file")
  for copy in avx baseline one_thread; do
    env_args=()
    [ "$copy" = baseline ] && env_args=(CPLSLAM_KERNELS=baseline)
    [ "$copy" = one_thread ] && env_args=(CPLSLAM_THREADS=1)
    # Times differ run to run: everything else must not.
    env "${env_args[@]}" "$SOLVE" "$file" --json | sed 's/,"times":{[^}]*}//' >"$work/$copy.json"
    env "${env_args[@]}" CPLSLAM_DUMP="$work/$copy.dump" "$STREAM" "$file" >"$work/$copy.summary"
    # step, RTR and tCG iterations, escalations, rank, reordered, updated, attempts
    awk '{print $1, $3, $4, $5, $10, $11, $12, $13}' "$work/$copy.dump" >"$work/$copy.steps"
    # streamed and batch F, relative difference (the summary's last columns)
    awk 'NR == 2 {print $(NF - 2), $(NF - 1), $NF}' "$work/$copy.summary" >"$work/$copy.final"
  done
  for other in baseline one_thread; do
    for part in json steps final; do
      if ! cmp -s "$work/avx.$part" "$work/$other.$part"; then
        echo "FAIL: $name: the default run and the $other run differ ($part):"
        diff "$work/avx.$part" "$work/$other.$part" | head -5
        status=1
      fi
    done
  done
  [ -s "$work/avx.steps" ] || { echo "FAIL: $name: no streamed solves dumped"; status=1; }
  echo "$name: $(wc -l <"$work/avx.steps") streamed solves, batch $(cut -c1-80 "$work/avx.json")"
done
exit "$status"
