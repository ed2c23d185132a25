#!/usr/bin/env bash
# On the lent NVIDIA machine (see ../shared/notes/gpu-machine.md): unpack the
# Python 3.11 + bpy bundle gathered in /root/bundle and /root/debs, then run
# the benchmarks given as arguments (each a bench/*.py command line), writing
# CSVs and logs to $OUT.
set -uo pipefail
if [ ! -x /root/py/py311/bin/python3.11 ]; then
  for f in /root/debs/*.deb; do dpkg -x "$f" /; done; ldconfig
  mkdir -p /root/py && cat /root/bundle/part* | zstd -d -q | tar xf - -C /root/py
fi
export LD_LIBRARY_PATH=/root/py/py311/lib PYTHONHOME=/root/py/py311 \
  __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
PY=/root/py/py311/bin/python3.11
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > "$OUT/gpu.txt" 2>&1
for cmd in "$@"; do
  name=$(echo "$cmd" | awk '{print $1}' | xargs basename | sed 's/\.py$//')
  echo "== $cmd" | tee -a "$OUT/bench.log"
  $PY $cmd 2>&1 | grep -v -E "EGL|leaked|nanobind|Fra:|Saved|Info: |STATUS" | tee -a "$OUT/bench.log"
done
cp bench/results/*.csv "$OUT/" 2>/dev/null || true
