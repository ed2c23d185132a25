#include "common_lib.glsl"
/* ABox Mod Kali (Kali; Mandelbulb3D): z = corner - |z|, a sphere fold that
 * scales by scale / clamp(r^2, min, 1), and the point added
 * (docs/formulas.md). |z| / |dr| is a lower bound only after the spec's
 * STEP_FACTOR. */

void abox_mod_kali_iterate(inout vec3 z, inout float dr, vec3 c)
{
  z = ABOX_MOD_KALI_CORNER - abs(z);
  float rr = dot(z, z);
  float m = ABOX_MOD_KALI_SCALE / (rr < ABOX_MOD_KALI_MIN_RADIUS ? ABOX_MOD_KALI_MIN_RADIUS : min(rr, 1.0));
  z *= m;
  dr = dr * abs(m) + 1.0;
  z += c;
}

float abox_mod_kali_de(vec3 p)
{
  vec3 z = p;
  float dr = 1.0;
  for (int i = 0; i < ABOX_MOD_KALI_ITERATIONS; i++) {
    abox_mod_kali_iterate(z, dr, p);
    if (length(z) > ABOX_MOD_KALI_ESCAPE_RADIUS) {
      break;
    }
  }
  return ft_finite_or(length(z) / abs(dr), 0.0);
}

void abox_mod_kali_orbit(vec3 p, inout FtTraps traps)
{
  vec3 z = p;
  float dr = 1.0;
  int i = 0;
  for (; i < ABOX_MOD_KALI_ITERATIONS; i++) {
    abox_mod_kali_iterate(z, dr, p);
    ft_trap(traps, z);
    if (length(z) > ABOX_MOD_KALI_ESCAPE_RADIUS) {
      i++;
      break;
    }
  }
  ft_trap_end(traps, i, ABOX_MOD_KALI_ITERATIONS);
}

vec3 abox_mod_kali_albedo(vec3 p)
{
  /* The orbit's nearest approach to the origin. */
  FtTraps traps = ft_traps(vec3(0.0), vec3(0.0, 0.0, 1.0));
  abox_mod_kali_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_origin, 1.0) * 0.6, 0.0, 1.0);
  return ft_palette(t, vec3(0.55), vec3(0.35), vec3(1.0), vec3(0.05, 0.2, 0.35));
}
