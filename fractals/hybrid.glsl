#include "common_lib.glsl"
/* Hybrid: up to three registered formulas' iterations in turn, a x na, then
 * b x nb, then c x nc, round again (docs/formulas.md). ft_hybrid_step, the
 * call of member m's <prefix>_iterate, is generated from the registry
 * (fractals.glsl_members) before this file. */

/* The hybrid's orbit: z and dr after it, with the orbit traps when
 * `trapping` and z and dr before its last step (z_last, dr_last) when
 * `keep_last` (constants at each call: the DE's plain copy has neither). */
void hybrid_run(vec3 p, out vec3 z, out float dr, out vec3 z_last, out float dr_last, bool trapping,
                bool keep_last, inout FtTraps traps)
{
  int counts[3] = int[3](HYBRID_ITERATIONS_A, HYBRID_ITERATIONS_B, HYBRID_ITERATIONS_C);
  int members[3] = int[3](HYBRID_FORMULA_A, HYBRID_FORMULA_B, HYBRID_FORMULA_C);
  z = p;
  dr = 1.0;
  z_last = z;
  dr_last = dr;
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
    if (keep_last) {
      z_last = z;
      dr_last = dr;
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
  vec3 z, z_last;
  float dr, dr_last;
  FtTraps none = ft_traps(vec3(0.0), vec3(0.0, 0.0, 1.0));
  hybrid_run(p, z, dr, z_last, dr_last, false, false, none);
  float r = length(z);
  float adr = max(abs(dr), 1e-30);
  float d = (HYBRID_DISTANCE_ESTIMATE == 1) ? 0.5 * log(max(r, 1e-30)) * r / adr : r / adr;
  if (isnan(d) || isinf(d)) {
    /* A power member's last step past the bailout left float32 (|z|^2
     * past 3.4e38): the orbit again, for the step before's estimate, the
     * same one (mandelbulb_de; r / dr keeps its ratio under any member's step). */
    hybrid_run(p, z, dr, z_last, dr_last, false, true, none);
    float r_last = length(z_last);
    float adr_last = max(abs(dr_last), 1e-30);
    d = (HYBRID_DISTANCE_ESTIMATE == 1) ? ft_escaped_de_or(r_last, adr_last, 0.0) : ft_finite_or(r_last / adr_last, 0.0);
  }
  return d;
}

void hybrid_orbit(vec3 p, inout FtTraps traps)
{
  vec3 z, z_last;
  float dr, dr_last;
  hybrid_run(p, z, dr, z_last, dr_last, true, false, traps);
}

vec3 hybrid_albedo(vec3 p)
{
  FtTraps traps = ft_traps(vec3(0.0), vec3(0.0, 0.0, 1.0));
  hybrid_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_origin, 1.0) * 0.5, 0.0, 1.0);
  return ft_palette(t, vec3(0.5), vec3(0.45), vec3(1.0), vec3(0.05, 0.25, 0.45));
}
