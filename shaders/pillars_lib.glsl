#ifndef FT_PILLARS_LIB
#define FT_PILLARS_LIB
#include "common_lib.glsl"
/* Hall of Pillars: the seed's pseudo-Kleinian (its figure 4.4, after Dave
 * Hoskins), guarded against r2 = 0. Fulfils the fractal contract. */

float fractal_de(vec3 position)
{
  float fold = P.fractal.z;
  vec3 size_clamp = P.pillars.xyz;
  float k_floor = P.pillars.w;
  int iterations = P.iparams.y;
  vec3 z = position.xzy;
  float scale = max(0.1, fold - 1.0);
  for (int i = 0; i < iterations; i++) {
    z = fold * clamp(z, -size_clamp, size_clamp) - z;
    /* r2 = 0 would give k = inf and z = 0 * inf = NaN. */
    float r2 = max(dot(z, z), 1e-30);
    float k = max(fold / r2, k_floor);
    z *= k;
    scale *= k;
  }
  float l = length(z.xy);
  float rxy = l - 4.0;
  float n = l * z.z;
  rxy = max(rxy, -n / 4.0);
  return ft_finite_or(rxy / abs(scale), 0.0);
}

bool fractal_bounded(vec3 position)
{
  return false; /* its DE is a distance everywhere */
}

vec3 fractal_albedo(vec3 position)
{
  /* Accumulated difference between successive orbit points, as the seed. */
  float fold = P.fractal.z;
  vec3 size_clamp = P.pillars.xyz;
  int iterations = P.iparams.y;
  vec3 z = position.xzy;
  vec3 acc = vec3(0.0);
  for (int i = 0; i < iterations; i++) {
    vec3 prev = z;
    z = fold * clamp(z, -size_clamp, size_clamp) - z;
    float r2 = max(dot(z, z), 1e-30);
    z *= max(fold / r2, P.pillars.w);
    acc += abs(z - prev);
  }
  vec3 c = clamp(acc / (1.0 + acc), 0.0, 1.0);
  return mix(vec3(0.35, 0.3, 0.25), vec3(0.95, 0.85, 0.7), ft_finite_or(c.x * 0.6 + c.y * 0.4, 0.5));
}
#endif
