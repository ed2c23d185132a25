#!/usr/bin/env bash
# One-off (delete once written up): does reading the levels' reach by
# component (not P.sdf_reach[k]) bring NVIDIA's level choice to llvmpipe's?
# The probe test on the variant, and the whole suite on it and on the tree.
set -uo pipefail
source tools/gpu_env.sh; export PYTHONPATH=/root/site
T=tests/test_sdf_levels.py::test_rays_read_the_coarser_levels_and_agree_with_a_float64_trace
rm -rf /tmp/v_swz; cp -r . /tmp/v_swz
(cd /tmp/v_swz && $PY - <<'PYEOF'
def sub(f, a, b):
    s = open(f).read(); assert a in s, (f, a); open(f, "w").write(s.replace(a, b))
sub('shaders/sdf_lib.glsl', 'bool ft_sdf_level_at(float t)\n{', '''float ft_sdf_reach_of(int k)
{
  return (k <= 0) ? P.sdf_reach.x : (k == 1) ? P.sdf_reach.y : (k == 2) ? P.sdf_reach.z : P.sdf_reach.w;
}

bool ft_sdf_level_at(float t)
{''')
sub('shaders/sdf_lib.glsl', 't >= P.sdf_reach[k]) {', 't >= ft_sdf_reach_of(k)) {')
sub('shaders/trace_lib.glsl', 'if (t >= P.sdf_reach[ft_sdf_k] && ft_sdf_level_at(t)) {', 'if (t >= ft_sdf_reach_of(ft_sdf_k) && ft_sdf_level_at(t)) {')
PYEOF
) || echo "edit failed"
(cd /tmp/v_swz && timeout 120 $PY -m pytest -q -p no:cacheprovider -p no:randomly $T --tb=line > $OUT/probe_swz.txt 2>&1)
grep -E "AssertionError|passed|failed" $OUT/probe_swz.txt | tail -2
