#!/usr/bin/env bash
# Session 9's GPU run (one device command): the views benchmark with the bare
# reference at three sizes, and the code before the formula registry
# (commit 200594b, carried as .c6/old.tar) at 1280x720, same machine, same run.
#   run: bash docs/research/gpu_session9.sh   (on the lent machine, after the bundle)
set -uo pipefail
source "$(dirname "$0")/../../tools/gpu_env.sh"
quiet() { grep -v -E "EGL|leaked|nanobind|Fra:|Saved|Info: |STATUS"; }
REPORT="mandelbulb/default mandelbulb/empty_space mandelbulb/no_space mandelbulb/bottleneck hall_of_pillars/default
 hall_of_pillars/large_hall hall_of_pillars/bottleneck_corridor hall_of_pillars/intricate_geometry
 hall_of_pillars/simple_geometry hall_of_pillars/parameter_animation_room"
NEW="mandelbox/overview menger/overview quaternion_julia/overview sierpinski/overview juliabulb/overview
 pseudo_kleinian/gallery hybrid/bulb_box"
# QUICK=1: the ten MSc views only and two views at the other sizes (a short lease).
if [ "${QUICK:-}" = 1 ]; then NEW=""; fi
mkdir -p /tmp/old && tar xf .c6/old.tar -C /tmp/old
echo "== old (200594b) 1280x720" | tee -a "$OUT/bench.log"
(cd /tmp/old && $PY bench/bench.py --resolution 1280 720 --batch 16 --frames 10 --warm-seconds 0.5 \
   --csv "$OUT/gpu_views_before_registry_1280x720.csv" 2>&1 | quiet | tee -a "$OUT/bench.log")
echo "== new, bare reference, 1280x720" | tee -a "$OUT/bench.log"
$PY bench/views.py --views $REPORT $NEW --resolution 1280 720 --batch 16 --frames 10 --warm-seconds 0.5 \
   --csv "$OUT/gpu_views_bare_1280x720.csv" 2>&1 | quiet | tee -a "$OUT/bench.log"
echo "== new, bare reference, 640x360 and 3840x2160" | tee -a "$OUT/bench.log"
SIZES_VIEWS="mandelbulb/default hall_of_pillars/default hall_of_pillars/simple_geometry"
[ "${QUICK:-}" = 1 ] && SIZES_VIEWS="mandelbulb/default hall_of_pillars/default"
$PY bench/views.py --views $SIZES_VIEWS \
   --resolutions 640 360 3840 2160 --batch 16 --frames 8 --warm-seconds 0.5 \
   --csv "$OUT/gpu_views_bare_sizes.csv" 2>&1 | quiet | tee -a "$OUT/bench.log"
