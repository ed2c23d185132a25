#include "common_lib.glsl"
/* Hybrid: up to three registered formulas' iterations in turn, a x na, then
 * b x nb, then c x nc, round again (docs/formulas.md). ft_hybrid_step, the
 * call of member m's <prefix>_iterate, is generated from the registry
 * (fractals.glsl_members) before this file. */

/* The hybrid's orbit: z and dr after it, with the orbit traps when
 * `trapping` (a constant at each call: the DE's copy has none). */
void hybrid_run(vec3 p, out vec3 z, out float dr, bool trapping, inout FtTraps traps)
{
  int counts[3] = int[3](HYBRID_ITERATIONS_A, HYBRID_ITERATIONS_B, HYBRID_ITERATIONS_C);
  int members[3] = int[3](HYBRID_FORMULA_A, HYBRID_FORMULA_B, HYBRID_FORMULA_C);
  z = p;
  dr = 1.0;
  if (counts[0] + counts[1] + counts[2] <= 0) {
    return;
  }
  int slot = 0;
  int left = counts[0];
  int i = 0;
  for (; i < HYBRID_ITERATIONS; i++) {
    while (left <= 0) {
      slot = (slot + 1) % 3;
      left = counts[slot];
    }
    ft_hybrid_step(members[slot], z, dr, p);
    left--;
    if (trapping) {
      ft_trap(traps, z);
    }
    if (dot(z, z) > HYBRID_BAILOUT) {
      i++;
      break;
    }
  }
  if (trapping) {
    ft_trap_end(traps, i, HYBRID_ITERATIONS);
  }
}

float hybrid_de(vec3 p)
{
  vec3 z;
  float dr;
  FtTraps none = ft_traps(vec3(0.0), vec3(0.0, 0.0, 1.0));
  hybrid_run(p, z, dr, false, none);
  float r = length(z);
  float adr = max(abs(dr), 1e-30);
  float d = (HYBRID_DISTANCE_ESTIMATE == 1) ? 0.5 * log(max(r, 1e-30)) * r / adr : r / adr;
  return ft_finite_or(d, 0.0);
}

void hybrid_orbit(vec3 p, inout FtTraps traps)
{
  vec3 z;
  float dr;
  hybrid_run(p, z, dr, true, traps);
}

vec3 hybrid_albedo(vec3 p)
{
  FtTraps traps = ft_traps(vec3(0.0), vec3(0.0, 0.0, 1.0));
  hybrid_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_origin, 1.0) * 0.5, 0.0, 1.0);
  return ft_palette(t, vec3(0.5), vec3(0.45), vec3(1.0), vec3(0.05, 0.25, 0.45));
}
