#include "common_lib.glsl"
/* Knighty's pseudo-Kleinian with its box, sphere size, shift and thickness
 * open (docs/formulas.md); the Hall of Pillars is one member of the family
 * with these fixed. A lower bound only after the spec's STEP_FACTOR. */

void pseudo_kleinian_fold(inout vec3 z, inout float k_total)
{
  vec3 box = PSEUDO_KLEINIAN_BOX;
  z = 2.0 * clamp(z, -box, box) - z;
  float k = max(PSEUDO_KLEINIAN_SIZE / max(dot(z, z), 1e-30), 1.0);
  z *= k;
  k_total *= k;
  z += PSEUDO_KLEINIAN_SHIFT;
}

float pseudo_kleinian_de(vec3 p)
{
  vec3 z = p.xzy;
  float k_total = 1.0;
  for (int i = 0; i < PSEUDO_KLEINIAN_ITERATIONS; i++) {
    pseudo_kleinian_fold(z, k_total);
  }
  float rxy = length(z.xy);
  float d = max(rxy - PSEUDO_KLEINIAN_THICKNESS, abs(rxy * z.z) / max(length(z), 1e-30)) / k_total;
  return ft_finite_or(d, 0.0);
}

/* The folds' orbit, in the formula's own axes (z up), for the orbit traps. */
void pseudo_kleinian_orbit(vec3 p, inout FtTraps traps)
{
  vec3 z = p.xzy;
  float k_total = 1.0;
  for (int i = 0; i < PSEUDO_KLEINIAN_ITERATIONS; i++) {
    pseudo_kleinian_fold(z, k_total);
    ft_trap(traps, z);
  }
}

vec3 pseudo_kleinian_albedo(vec3 p)
{
  FtTraps traps = ft_traps(vec3(0.0), vec3(0.0, 0.0, 1.0));
  pseudo_kleinian_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_plane, 1.0) * 0.8, 0.0, 1.0);
  return mix(vec3(0.3, 0.32, 0.4), vec3(0.9, 0.8, 0.65), t);
}
