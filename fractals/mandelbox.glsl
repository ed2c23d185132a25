#include "common_lib.glsl"
/* Mandelbox (Tom Lowe): a box fold, a sphere fold, scale and add the point.
 * docs/formulas.md; the DE |z| / |dr| is a lower bound only after the spec's
 * STEP_FACTOR. */

void mandelbox_fold(inout vec3 z, inout float dr)
{
  float limit = MANDELBOX_FOLD_LIMIT;
  z = clamp(z, -limit, limit) * 2.0 - z;
  float m2 = MANDELBOX_MIN_RADIUS * MANDELBOX_MIN_RADIUS;
  float f2 = MANDELBOX_FIXED_RADIUS * MANDELBOX_FIXED_RADIUS;
  float r2 = dot(z, z);
  if (r2 < m2) {
    float k = f2 / max(m2, 1e-30);
    z *= k;
    dr *= k;
  }
  else if (r2 < f2) {
    float k = f2 / max(r2, 1e-30);
    z *= k;
    dr *= k;
  }
}

void mandelbox_iterate(inout vec3 z, inout float dr, vec3 c)
{
  mandelbox_fold(z, dr);
  z = MANDELBOX_SCALE * z + c;
  dr = dr * abs(MANDELBOX_SCALE) + 1.0;
}

float mandelbox_de(vec3 p)
{
  vec3 z = p;
  float dr = 1.0;
  for (int i = 0; i < MANDELBOX_ITERATIONS; i++) {
    mandelbox_iterate(z, dr, p);
    if (dot(z, z) > MANDELBOX_BAILOUT) {
      break;
    }
  }
  return ft_finite_or(length(z) / abs(dr), 0.0);
}

void mandelbox_orbit(vec3 p, inout FtTraps traps)
{
  vec3 z = p;
  float dr = 1.0;
  int i = 0;
  for (; i < MANDELBOX_ITERATIONS; i++) {
    mandelbox_iterate(z, dr, p);
    ft_trap(traps, z);
    if (dot(z, z) > MANDELBOX_BAILOUT) {
      i++;
      break;
    }
  }
  ft_trap_end(traps, i, MANDELBOX_ITERATIONS);
}

vec3 mandelbox_albedo(vec3 p)
{
  /* Orbit trap: the orbit's nearest approach to the origin. */
  FtTraps traps = ft_traps(vec3(0.0), vec3(0.0, 0.0, 1.0));
  mandelbox_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_origin, 1.0) * 0.5, 0.0, 1.0);
  return ft_palette(t, vec3(0.5), vec3(0.4), vec3(1.0), vec3(0.3, 0.2, 0.2));
}
