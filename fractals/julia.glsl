#include "common_lib.glsl"
/* The quadratic Julia set on the world plane z = 0: z0 = x + iy, z -> z^2
 * + c with c the Julia constant, banded by the escape count
 * (docs/formulas.md). Not a distance field (FRACTAL_2D). */

int julia_escape_count(vec2 p)
{
  vec2 c = JULIA_C;
  vec2 z = p;
  for (int i = 0; i < JULIA_ITERATIONS; i++) {
    z = vec2(z.x * z.x - z.y * z.y, 2.0 * z.x * z.y) + c;
    if (dot(z, z) > JULIA_BAILOUT) {
      return i + 1;
    }
  }
  return JULIA_ITERATIONS;
}

void julia_orbit(vec2 p, inout FtTraps traps)
{
  vec2 c = JULIA_C;
  vec2 z = p;
  int i = 0;
  for (; i < JULIA_ITERATIONS; i++) {
    z = vec2(z.x * z.x - z.y * z.y, 2.0 * z.x * z.y) + c;
    ft_trap(traps, vec3(z, 0.0));
    if (dot(z, z) > JULIA_BAILOUT) {
      i++;
      break;
    }
  }
  ft_trap_end(traps, i, JULIA_ITERATIONS);
}

vec3 julia_colour(int n)
{
  if (n >= JULIA_ITERATIONS) {
    return vec3(0.0);
  }
  /* Deep blue far out, through teal to white at the boundary. */
  float t = clamp(float(n) / 90.0, 0.0, 1.0);
  return vec3(t * t * t, 0.9 * t * t, 0.15 + 0.85 * t) * t;
}
