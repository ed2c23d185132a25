#include "common_lib.glsl"
/* The Burning Ship on the world plane z = 0 (c = x + iy): from z0 = c,
 * z -> (|x| + i|y|)^2 with its imaginary part negated, + c, banded by the
 * escape count (docs/formulas.md). Not a distance field: the tracer
 * intersects the plane once (FRACTAL_2D). */

vec2 burning_ship_step(vec2 z, vec2 c)
{
  z = abs(z);
  return vec2(z.x * z.x - z.y * z.y, -2.0 * z.x * z.y) + c;
}

int burning_ship_escape_count(vec2 c)
{
  vec2 z = c;
  for (int i = 0; i < BURNING_SHIP_ITERATIONS; i++) {
    z = burning_ship_step(z, c);
    if (dot(z, z) > BURNING_SHIP_BAILOUT) {
      return i + 1;
    }
  }
  return BURNING_SHIP_ITERATIONS;
}

void burning_ship_orbit(vec2 c, inout FtTraps traps)
{
  vec2 z = c;
  int i = 0;
  for (; i < BURNING_SHIP_ITERATIONS; i++) {
    z = burning_ship_step(z, c);
    ft_trap(traps, vec3(z, 0.0));
    if (dot(z, z) > BURNING_SHIP_BAILOUT) {
      i++;
      break;
    }
  }
  ft_trap_end(traps, i, BURNING_SHIP_ITERATIONS);
}

vec3 burning_ship_colour(int n)
{
  if (n >= BURNING_SHIP_ITERATIONS) {
    return vec3(0.0);
  }
  /* Embers: black far out, through red and orange to pale yellow at the
   * boundary, where the count is highest. */
  float t = clamp(float(n) / 40.0, 0.0, 1.0);
  return vec3(t * t, 0.75 * t * t * t, 0.45 * pow(t, 5.0));
}
