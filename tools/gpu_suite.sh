#!/usr/bin/env bash
# The test suite on the lent NVIDIA machine (../shared/notes/gpu-machine.md):
# Blender from the bundle tools/gpu_env.sh unpacks (parts .c0-.c5 copied to
# /root/bundle by six calls first, tools/gpu_bundle_slim.sh), the .debs and
# pytest, hypothesis and pytest-randomly from a site-packages carried in .c6
# with this call (the site-packages made here by
#   python3.11 -m pip install --target S/site pytest==9.2.0 hypothesis==6.173.2 pytest-randomly==5.1.0 OpenEXR==3.5.3
#   rm -rf S/site/numpy* S/site/bin   (the bundle has numpy; OpenEXR writes the test_world files)
#   tar cf - -C S site | zstd -19 -o .c6/site.tar.zst).
# Each NAME=ARGS argument is one pytest process over tests/ with those extra
# arguments, all run side by side (16 cores, one GPU); logs go to
# $OUT/suite_NAME.txt and their closing lines to $OUT/suite.txt.
#   tools/gpu_suite.sh default="-p no:randomly" random="-p randomly"
# Left out there: tests/test_farm.py (no openjd-cli, no Node) and
# tests/test_package.py (no extension CLI in the slimmed bundle).
set -uo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-/tmp/out}; mkdir -p "$OUT"
mkdir -p /root/debs && cp .c6/debs/*.deb /root/debs/ 2>/dev/null
source tools/gpu_env.sh
if [ ! -d /root/site ]; then
  ZSTD=$(command -v zstd || echo $SYS/usr/bin/zstd)
  $ZSTD -d -q -c .c6/site.tar.zst | tar xf - -C /root
fi
export PYTHONPATH=/root/site
pids=()
for spec in "$@"; do
  name=${spec%%=*}; args=${spec#*=}
  # shellcheck disable=SC2086
  (timeout "${SUITE_TIMEOUT:-540}" $PY -m pytest tests -q -p no:cacheprovider -o addopts= \
     --ignore tests/test_farm.py --ignore tests/test_package.py -rf --tb=line $args \
     > "$OUT/suite_$name.txt" 2>&1; echo "rc=$?" >> "$OUT/suite_$name.txt") &
  pids+=($!)
done
wait "${pids[@]}"
for spec in "$@"; do
  name=${spec%%=*}
  { echo "== $name: ${spec#*=}"; grep -E "randomly-seed|^FAILED|^ERROR|passed|failed|rc=" "$OUT/suite_$name.txt" | tail -60; } >> "$OUT/suite.txt"
done
cat "$OUT/gpu.txt" "$OUT/suite.txt"
