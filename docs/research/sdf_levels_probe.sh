#!/usr/bin/env bash
# One-off (delete once written up): which part of the grid-as-surface march
# leaves test_sdf_levels' hits beyond the finest level to the DE on NVIDIA.
# Each variant is a copy of the tree with one change, run side by side.
set -uo pipefail
source tools/gpu_env.sh; export PYTHONPATH=/root/site
T=tests/test_sdf_levels.py::test_rays_read_the_coarser_levels_and_agree_with_a_float64_trace
variant() {  # name, python snippet editing files in the copy
  rm -rf /tmp/v_$1; cp -r . /tmp/v_$1
  (cd /tmp/v_$1 && python3 -c "$2" 2>/dev/null || $PY -c "$2") || echo "edit $1 failed"
  (cd /tmp/v_$1 && timeout 200 $PY -m pytest -q -p no:cacheprovider -p no:randomly $T --tb=line > $OUT/probe_$1.txt 2>&1) &
}
sub='import sys
def sub(f, a, b):
    s = open(f).read(); assert a in s, (f, a); open(f, "w").write(s.replace(a, b))
'
variant base "$sub"
variant exact "$sub
sub('shaders/sdf_lib.glsl', '  vec3 s = q - vec3(last.b * 8) + 0.5;\n  vec3 texel', '  vec3 gg; return ft_sdf_value(q, last, gg);\n  vec3 s = q - vec3(last.b * 8) + 0.5;\n  vec3 texel')"
variant nofoot "$sub
sub('shaders/trace_lib.glsl', '&& ft_footprint(t) >= P.sdf_surface.x * ft_sdf_o.w) {', ') {')"
variant noplace "$sub
sub('gpu_textures.py', '    shader.uniform_sampler(name, _placeholder[0])\n', '')"
variant nomargin "$sub
sub('shaders/sdf_lib.glsl', ' -\n         last.bound * ft_sdf_o.w * (1.0 / 256.0);', ';')"
wait
for f in $OUT/probe_*.txt; do echo "== $f"; grep -E "AssertionError|passed|failed" $f | tail -3; done
