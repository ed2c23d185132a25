#include "common_lib.glsl"
/* Quaternion Julia set q -> q^2 + c, sliced at w = slice (docs/formulas.md),
 * with the Hubbard-Douady estimate 0.5 r log r / |q'|. */

vec4 quaternion_julia_square(vec4 q)
{
  return vec4(q.x * q.x - dot(q.yzw, q.yzw), 2.0 * q.x * q.yzw);
}

float quaternion_julia_de(vec3 p)
{
  vec4 q = vec4(p, QUATERNION_JULIA_SLICE);
  vec4 c = QUATERNION_JULIA_C;
  float dq = 1.0;
  for (int i = 0; i < QUATERNION_JULIA_ITERATIONS; i++) {
    dq = 2.0 * length(q) * dq;
    q = quaternion_julia_square(q) + c;
    if (dot(q, q) > QUATERNION_JULIA_BAILOUT) {
      break;
    }
  }
  float r = length(q);
  /* r < 1 (never escaped): log r < 0, a hit. */
  return ft_finite_or(0.5 * r * log(max(r, 1e-30)) / max(dq, 1e-30), 0.0);
}

bool quaternion_julia_bounded(vec3 p)
{
  vec4 q = vec4(p, QUATERNION_JULIA_SLICE);
  for (int i = 0; i < QUATERNION_JULIA_ITERATIONS; i++) {
    q = quaternion_julia_square(q) + QUATERNION_JULIA_C;
    if (dot(q, q) > QUATERNION_JULIA_BAILOUT) {
      return false;
    }
  }
  return true;
}

void quaternion_julia_orbit(vec3 p, inout FtTraps traps)
{
  vec4 q = vec4(p, QUATERNION_JULIA_SLICE);
  int i = 0;
  for (; i < QUATERNION_JULIA_ITERATIONS; i++) {
    q = quaternion_julia_square(q) + QUATERNION_JULIA_C;
    ft_trap4(traps, q);
    if (dot(q, q) > QUATERNION_JULIA_BAILOUT) {
      i++;
      break;
    }
  }
  ft_trap_end(traps, i, QUATERNION_JULIA_ITERATIONS);
}

vec3 quaternion_julia_albedo(vec3 p)
{
  FtTraps traps = ft_traps(vec3(0.0), vec3(0.0, 0.0, 1.0));
  quaternion_julia_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_origin, 1.0), 0.0, 1.0);
  return ft_palette(t, vec3(0.5), vec3(0.5), vec3(1.0, 0.7, 0.4), vec3(0.0, 0.15, 0.2));
}
