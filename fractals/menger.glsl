#include "common_lib.glsl"
/* Menger sponge as a fold IFS (after Knighty): abs, sort, scale about the
 * offset. docs/formulas.md. The folds are 1-Lipschitz and the unit box's
 * distance is exact, so box(z) / s^n bounds the distance from below. */

void menger_fold(inout vec3 z)
{
  float s = MENGER_SCALE;
  vec3 o = MENGER_OFFSET;
  z = abs(z);
  if (z.x < z.y) {
    z.xy = z.yx;
  }
  if (z.x < z.z) {
    z.xz = z.zx;
  }
  if (z.y < z.z) {
    z.yz = z.zy;
  }
  z = s * z - o * (s - 1.0);
  if (z.z < -0.5 * o.z * (s - 1.0)) {
    z.z += o.z * (s - 1.0);
  }
}

void menger_iterate(inout vec3 z, inout float dr, vec3 c)
{
  menger_fold(z);
  dr *= MENGER_SCALE;
}

float menger_de(vec3 p)
{
  vec3 z = p;
  float scale = 1.0;
  for (int i = 0; i < MENGER_ITERATIONS; i++) {
    menger_fold(z);
    scale *= MENGER_SCALE;
  }
  vec3 q = abs(z) - vec3(1.0);
  float box = length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0);
  return ft_finite_or(box / scale, 0.0);
}

/* The folds' orbit for the orbit traps (it never escapes). */
void menger_orbit(vec3 p, inout FtTraps traps)
{
  vec3 z = p;
  for (int i = 0; i < MENGER_ITERATIONS; i++) {
    menger_fold(z);
    ft_trap(traps, z);
  }
}

vec3 menger_albedo(vec3 p)
{
  /* The orbit's nearest approach to the plane z = 0: a tint per hole. */
  FtTraps traps = ft_traps(vec3(0.0), vec3(0.0, 0.0, 1.0));
  menger_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_plane, 1.0) * 0.35, 0.0, 1.0);
  return ft_palette(t, vec3(0.6), vec3(0.3), vec3(1.0), vec3(0.0, 0.15, 0.3));
}
