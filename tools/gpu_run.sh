#!/usr/bin/env bash
# On the lent NVIDIA machine (see ../shared/notes/gpu-machine.md): unpack the
# Python 3.11 + bpy bundle gathered in /root/bundle and /root/debs, then run
# the benchmarks given as arguments (each a bench/*.py command line), writing
# CSVs and logs to $OUT.
set -uo pipefail
source "$(dirname "$0")/./gpu_env.sh"
for cmd in "$@"; do
  name=$(echo "$cmd" | awk '{print $1}' | xargs basename | sed 's/\.py$//')
  echo "== $cmd" | tee -a "$OUT/bench.log"
  $PY $cmd 2>&1 | grep -v -E "EGL|leaked|nanobind|Fra:|Saved|Info: |STATUS" | tee -a "$OUT/bench.log"
done
cp bench/results/*.csv "$OUT/" 2>/dev/null || true
