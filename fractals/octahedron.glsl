#include "common_lib.glsl"
/* Octahedron as a kaleidoscopic IFS (Knighty): four mirror folds, then a
 * scale about the offset (docs/formulas.md). Mirrors are isometries, so
 * (|z| - |offset|) / s^n bounds the distance to the level-n set from below. */

void octahedron_fold(inout vec3 z)
{
  float s = OCTAHEDRON_SCALE;
  if (z.x + z.y < 0.0) {
    z.xy = -z.yx;
  }
  if (z.x + z.z < 0.0) {
    z.xz = -z.zx;
  }
  if (z.x - z.y < 0.0) {
    z.xy = z.yx;
  }
  if (z.x - z.z < 0.0) {
    z.xz = z.zx;
  }
  z = s * z - OCTAHEDRON_OFFSET * (s - 1.0);
}

void octahedron_iterate(inout vec3 z, inout float dr, vec3 c)
{
  octahedron_fold(z);
  dr *= OCTAHEDRON_SCALE;
}

float octahedron_de(vec3 p)
{
  vec3 z = p;
  float scale = 1.0;
  for (int i = 0; i < OCTAHEDRON_ITERATIONS; i++) {
    octahedron_fold(z);
    scale *= OCTAHEDRON_SCALE;
  }
  /* No escape test, as the Sierpinski's: far points' |z| may pass float32's
   * square root range, which ft_length_wide keeps finite. */
  return ft_finite_or((ft_length_wide(z) - length(OCTAHEDRON_OFFSET)) / scale, 0.0);
}

/* The folds' orbit for the orbit traps (it never escapes). */
void octahedron_orbit(vec3 p, inout FtTraps traps)
{
  vec3 z = p;
  for (int i = 0; i < OCTAHEDRON_ITERATIONS; i++) {
    octahedron_fold(z);
    ft_trap(traps, z);
  }
}

vec3 octahedron_albedo(vec3 p)
{
  /* The orbit's nearest approach to the plane z = 0: bands per copy. */
  FtTraps traps = ft_traps(OCTAHEDRON_OFFSET, vec3(0.0, 0.0, 1.0));
  octahedron_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_plane, 1.0) * 0.6, 0.0, 1.0);
  return ft_palette(t, vec3(0.6), vec3(0.35), vec3(1.0), vec3(0.55, 0.4, 0.25));
}
