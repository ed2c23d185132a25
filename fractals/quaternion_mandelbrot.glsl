#include "common_lib.glsl"
/* Quaternion Mandelbrot set q -> q^2 + c, q0 = c = (p, slice): a 3D slice
 * of the 4D set (docs/formulas.md). The running derivative is the scalar
 * bound |q'| <- 2 |q| |q'| + 1; the estimate 0.5 log(r) r / |q'|. No
 * hybrid member: its orbit is 4D. */

vec4 quaternion_mandelbrot_square(vec4 q)
{
  return vec4(q.x * q.x - dot(q.yzw, q.yzw), 2.0 * q.x * q.yzw);
}

float quaternion_mandelbrot_de(vec3 p)
{
  vec4 c = vec4(p, QUATERNION_MANDELBROT_SLICE);
  vec4 q = c;
  float dr = 1.0;
  float r = length(q);
  for (int i = 0; i < QUATERNION_MANDELBROT_ITERATIONS; i++) {
    dr = 2.0 * r * dr + 1.0;
    q = quaternion_mandelbrot_square(q) + c;
    r = length(q);
    if (r > QUATERNION_MANDELBROT_ESCAPE_RADIUS) {
      break;
    }
  }
  /* One step past an escape radius of at most 100 stays far inside float32. */
  return ft_finite_or(0.5 * log(max(r, 1e-30)) * r / dr, 0.0);
}

void quaternion_mandelbrot_orbit(vec3 p, inout FtTraps traps)
{
  vec4 c = vec4(p, QUATERNION_MANDELBROT_SLICE);
  vec4 q = c;
  int i = 0;
  for (; i < QUATERNION_MANDELBROT_ITERATIONS; i++) {
    q = quaternion_mandelbrot_square(q) + c;
    ft_trap4(traps, q);
    if (length(q) > QUATERNION_MANDELBROT_ESCAPE_RADIUS) {
      i++;
      break;
    }
  }
  ft_trap_end(traps, i, QUATERNION_MANDELBROT_ITERATIONS);
}

vec3 quaternion_mandelbrot_albedo(vec3 p)
{
  FtTraps traps = ft_traps(vec3(0.0), vec3(0.0, 0.0, 1.0));
  quaternion_mandelbrot_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_origin, 1.0) * 0.4, 0.0, 1.0);
  return ft_palette(t, vec3(0.6), vec3(0.3), vec3(0.7), vec3(0.0, 0.1, 0.25));
}
