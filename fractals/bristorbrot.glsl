#include "common_lib.glsl"
/* Bristorbrot (Doug Bristor): z' = (x^2 - y^2 - z^2, y (2x - z), z (2x + y))
 * + c with the running derivative dr' = 2 |z| dr + 1, and the Mandelbulb's
 * estimate 0.5 log(r) r / dr (docs/formulas.md). */

void bristorbrot_iterate(inout vec3 z, inout float dr, vec3 c)
{
  dr = 2.0 * length(z) * dr + 1.0;
  z = vec3(z.x * z.x - z.y * z.y - z.z * z.z, z.y * (2.0 * z.x - z.z), z.z * (2.0 * z.x + z.y)) + c;
}

float bristorbrot_de(vec3 p)
{
  vec3 z = p;
  float dr = 1.0;
  for (int i = 0; i < BRISTORBROT_ITERATIONS; i++) {
    bristorbrot_iterate(z, dr, p);
    if (length(z) > BRISTORBROT_ESCAPE_RADIUS) {
      break;
    }
  }
  /* The escape radius is at most 100: one step past it stays far inside
   * float32 (|z| <= 3e4), so the estimate is finite; inside (r < 1) it is
   * negative, a hit. */
  float r = length(z);
  return ft_finite_or(0.5 * log(max(r, 1e-30)) * r / dr, 0.0);
}

void bristorbrot_orbit(vec3 p, inout FtTraps traps)
{
  vec3 z = p;
  float dr = 1.0;
  int i = 0;
  for (; i < BRISTORBROT_ITERATIONS; i++) {
    bristorbrot_iterate(z, dr, p);
    ft_trap(traps, z);
    if (length(z) > BRISTORBROT_ESCAPE_RADIUS) {
      i++;
      break;
    }
  }
  ft_trap_end(traps, i, BRISTORBROT_ITERATIONS);
}

vec3 bristorbrot_albedo(vec3 p)
{
  FtTraps traps = ft_traps(vec3(0.0), vec3(0.0, 0.0, 1.0));
  bristorbrot_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_origin, 1.0) * 0.6, 0.0, 1.0);
  return ft_palette(t, vec3(0.55), vec3(0.35), vec3(0.8), vec3(0.0, 0.12, 0.3));
}
