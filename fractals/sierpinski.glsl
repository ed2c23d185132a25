#include "common_lib.glsl"
/* Sierpinski tetrahedron as a kaleidoscopic IFS (Knighty): three reflection
 * folds, a rotation, scale about the offset, a second rotation
 * (docs/formulas.md). (|z| - |offset|) / s^n bounds the distance to the
 * level-n set from below: reflections and rotations are isometries. */

vec3 sierpinski_rotate_z(vec3 z, float a)
{
  float c = cos(a), s = sin(a);
  return vec3(c * z.x - s * z.y, s * z.x + c * z.y, z.z);
}

vec3 sierpinski_rotate_x(vec3 z, float a)
{
  float c = cos(a), s = sin(a);
  return vec3(z.x, c * z.y - s * z.z, s * z.y + c * z.z);
}

void sierpinski_fold(inout vec3 z)
{
  float s = SIERPINSKI_SCALE;
  if (z.x + z.y < 0.0) {
    z.xy = -z.yx;
  }
  if (z.x + z.z < 0.0) {
    z.xz = -z.zx;
  }
  if (z.y + z.z < 0.0) {
    z.zy = -z.yz;
  }
  z = sierpinski_rotate_z(z, radians(SIERPINSKI_ANGLE1));
  z = s * z - SIERPINSKI_OFFSET * (s - 1.0);
  z = sierpinski_rotate_x(z, radians(SIERPINSKI_ANGLE2));
}

void sierpinski_iterate(inout vec3 z, inout float dr, vec3 c)
{
  sierpinski_fold(z);
  dr *= SIERPINSKI_SCALE;
}

float sierpinski_de(vec3 p)
{
  vec3 z = p;
  float scale = 1.0;
  for (int i = 0; i < SIERPINSKI_ITERATIONS; i++) {
    sierpinski_fold(z);
    scale *= SIERPINSKI_SCALE;
  }
  /* No escape test: every point folds n times, and far from the set |z|
   * passes float32's square root range (at scale 4, 32 iterations, from
   * 1 unit away): length() there was inf, the DE 0, a hit. */
  return ft_finite_or((ft_length_wide(z) - length(SIERPINSKI_OFFSET)) / scale, 0.0);
}

/* The folds' orbit for the orbit traps (it never escapes). */
void sierpinski_orbit(vec3 p, inout FtTraps traps)
{
  vec3 z = p;
  for (int i = 0; i < SIERPINSKI_ITERATIONS; i++) {
    sierpinski_fold(z);
    ft_trap(traps, z);
  }
}

vec3 sierpinski_albedo(vec3 p)
{
  /* The orbit's nearest approach to the fold's fixed vertex. */
  FtTraps traps = ft_traps(SIERPINSKI_OFFSET, vec3(0.0, 0.0, 1.0));
  sierpinski_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_point, 1.0) * 0.3, 0.0, 1.0);
  return ft_palette(t, vec3(0.55), vec3(0.4), vec3(1.0), vec3(0.1, 0.3, 0.5));
}
