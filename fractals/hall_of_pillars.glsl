#include "common_lib.glsl"
/* Hall of Pillars: the seed's pseudo-Kleinian (its figure 4.4, after Dave
 * Hoskins), guarded against r2 = 0. Fulfils the formula contract (fractals/__init__.py). The seed's size
 * clamp (1, 1, 1.3) and k floor 0.027 are fixed here; the Pseudo-Kleinian
 * formula opens them up. */
#define PILLARS_SIZE_CLAMP vec3(1.0, 1.0, 1.3)
#define PILLARS_K_FLOOR 0.027

float pillars_de(vec3 position)
{
  float fold = PILLARS_FOLD;
  vec3 size_clamp = PILLARS_SIZE_CLAMP;
  float k_floor = PILLARS_K_FLOOR;
  int iterations = PILLARS_ITERATIONS;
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

vec3 pillars_albedo(vec3 position)
{
  /* Accumulated difference between successive orbit points, as the seed. */
  float fold = PILLARS_FOLD;
  vec3 size_clamp = PILLARS_SIZE_CLAMP;
  int iterations = PILLARS_ITERATIONS;
  vec3 z = position.xzy;
  vec3 acc = vec3(0.0);
  for (int i = 0; i < iterations; i++) {
    vec3 prev = z;
    z = fold * clamp(z, -size_clamp, size_clamp) - z;
    float r2 = max(dot(z, z), 1e-30);
    z *= max(fold / r2, PILLARS_K_FLOOR);
    acc += abs(z - prev);
  }
  vec3 c = clamp(acc / (1.0 + acc), 0.0, 1.0);
  return mix(vec3(0.35, 0.3, 0.25), vec3(0.95, 0.85, 0.7), ft_finite_or(c.x * 0.6 + c.y * 0.4, 0.5));
}

/* The folds' orbit, in the formula's own axes (z up), for the orbit traps
 * (the seed's colouring above keeps its own accumulation). */
void pillars_orbit(vec3 position, inout FtTraps traps)
{
  vec3 z = position.xzy;
  for (int i = 0; i < PILLARS_ITERATIONS; i++) {
    z = PILLARS_FOLD * clamp(z, -PILLARS_SIZE_CLAMP, PILLARS_SIZE_CLAMP) - z;
    z *= max(PILLARS_FOLD / max(dot(z, z), 1e-30), PILLARS_K_FLOOR);
    ft_trap(traps, z);
  }
}
