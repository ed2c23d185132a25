#include "common_lib.glsl"
/* Amazing Surf (Kali, DarkBeam; Mandelbulb3D): the box fold on x and y
 * only, a sphere fold that scales by scale / clamp(r^2, sqrt(min), 1), and
 * the point added with x and y swapped (docs/formulas.md). |z| / |dr| is a
 * lower bound only after the spec's STEP_FACTOR. */

void amazing_surf_iterate(inout vec3 z, inout float dr, vec3 c)
{
  vec2 f = AMAZING_SURF_FOLD;
  z.xy = abs(z.xy + f) - abs(z.xy - f) - z.xy;
  float rr = dot(z, z);
  float inner = sqrt(AMAZING_SURF_MIN_RADIUS);
  float m = AMAZING_SURF_SCALE / (rr < inner ? inner : min(rr, 1.0));
  z *= m;
  dr = dr * abs(m) + 1.0;
  z += c.yxz;
}

float amazing_surf_de(vec3 p)
{
  vec3 z = p;
  float dr = 1.0;
  for (int i = 0; i < AMAZING_SURF_ITERATIONS; i++) {
    amazing_surf_iterate(z, dr, p);
    if (length(z) > AMAZING_SURF_ESCAPE_RADIUS) {
      break;
    }
  }
  return ft_finite_or(length(z) / abs(dr), 0.0);
}

void amazing_surf_orbit(vec3 p, inout FtTraps traps)
{
  vec3 z = p;
  float dr = 1.0;
  int i = 0;
  for (; i < AMAZING_SURF_ITERATIONS; i++) {
    amazing_surf_iterate(z, dr, p);
    ft_trap(traps, z);
    if (length(z) > AMAZING_SURF_ESCAPE_RADIUS) {
      i++;
      break;
    }
  }
  ft_trap_end(traps, i, AMAZING_SURF_ITERATIONS);
}

vec3 amazing_surf_albedo(vec3 p)
{
  /* The orbit's nearest approach to the origin: foam on the crests. */
  FtTraps traps = ft_traps(vec3(0.0), vec3(0.0, 0.0, 1.0));
  amazing_surf_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_origin, 1.0) * 0.6, 0.0, 1.0);
  return ft_palette(t, vec3(0.5), vec3(0.4), vec3(1.0), vec3(0.55, 0.6, 0.7));
}
