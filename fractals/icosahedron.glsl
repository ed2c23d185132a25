#include "common_lib.glsl"
/* Icosahedron as a kaleidoscopic IFS (Knighty): abs and the icosahedral
 * mirrors once, then per iteration abs, one mirror and a scale about the
 * offset (docs/formulas.md). Mirrors are isometries: (|z| - |offset|) / s^n
 * bounds the distance to the level-n set from below. */

vec3 icosahedron_n1()
{
  float phi = ICOSAHEDRON_PHI;
  return normalize(vec3(-phi, phi - 1.0, 1.0));
}

vec3 icosahedron_mirror(vec3 z, vec3 n)
{
  float t = dot(z, n);
  return t > 0.0 ? z - 2.0 * t * n : z;
}

vec3 icosahedron_prefold(vec3 z)
{
  float phi = ICOSAHEDRON_PHI;
  vec3 n1 = icosahedron_n1();
  vec3 n2 = normalize(vec3(1.0, -phi, phi + 1.0));
  vec3 n3 = vec3(0.0, 0.0, -1.0);
  z = abs(z);
  z = icosahedron_mirror(z, n1);
  z = icosahedron_mirror(z, n2);
  z = icosahedron_mirror(z, n3);
  return icosahedron_mirror(z, n2);
}

void icosahedron_fold(inout vec3 z, vec3 n1)
{
  float s = ICOSAHEDRON_SCALE;
  z = icosahedron_mirror(abs(z), n1);
  z = s * z - ICOSAHEDRON_OFFSET * (s - 1.0);
}

void icosahedron_iterate(inout vec3 z, inout float dr, vec3 c)
{
  icosahedron_fold(z, icosahedron_n1());
  dr *= ICOSAHEDRON_SCALE;
}

float icosahedron_de(vec3 p)
{
  vec3 n1 = icosahedron_n1();
  vec3 z = icosahedron_prefold(p);
  float scale = 1.0;
  for (int i = 0; i < ICOSAHEDRON_ITERATIONS; i++) {
    icosahedron_fold(z, n1);
    scale *= ICOSAHEDRON_SCALE;
  }
  return ft_finite_or((ft_length_wide(z) - length(ICOSAHEDRON_OFFSET)) / scale, 0.0);
}

void icosahedron_orbit(vec3 p, inout FtTraps traps)
{
  vec3 n1 = icosahedron_n1();
  vec3 z = icosahedron_prefold(p);
  for (int i = 0; i < ICOSAHEDRON_ITERATIONS; i++) {
    icosahedron_fold(z, n1);
    ft_trap(traps, z);
  }
}

vec3 icosahedron_albedo(vec3 p)
{
  /* The orbit's nearest approach to the offset's vertex. */
  FtTraps traps = ft_traps(ICOSAHEDRON_OFFSET, vec3(0.0, 0.0, 1.0));
  icosahedron_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_point, 1.0) * 0.7, 0.0, 1.0);
  return ft_palette(t, vec3(0.5), vec3(0.45), vec3(1.0), vec3(0.0, 0.15, 0.35));
}
