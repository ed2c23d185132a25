#include "common_lib.glsl"
/* The 2D Mandelbrot set on the world plane z = 0 (c = x + iy), iterated from
 * z0 = (start, 0) and banded by escape count as the seed drew it: points
 * inside the set are white. Not a distance field: the tracer intersects the
 * plane once (FRACTAL_2D, set by the registry for a 2D formula). */

int mandelbrot_escape_count(vec2 c)
{
  int iterations = MANDELBROT_ITERATIONS;
  vec2 z = vec2(MANDELBROT_START, 0.0);
  for (int i = 0; i < iterations; i++) {
    z = vec2(z.x * z.x - z.y * z.y, 2.0 * z.x * z.y) + c;
    if (dot(z, z) > 4.0) {
      return i + 1;
    }
  }
  return iterations;
}

/* The orbit of c (in the plane z = 0) for the orbit traps. */
void mandelbrot_orbit(vec2 c, inout FtTraps traps)
{
  vec2 z = vec2(MANDELBROT_START, 0.0);
  int i = 0;
  for (; i < MANDELBROT_ITERATIONS; i++) {
    z = vec2(z.x * z.x - z.y * z.y, 2.0 * z.x * z.y) + c;
    ft_trap(traps, vec3(z, 0.0));
    if (dot(z, z) > 4.0) {
      i++;
      break;
    }
  }
  ft_trap_end(traps, i, MANDELBROT_ITERATIONS);
}

vec3 mandelbrot_colour(int n)
{
  if (n >= MANDELBROT_ITERATIONS) {
    return vec3(1.0);
  }
  float t = float(n) / 32.0;
  return ft_palette(t, vec3(0.25), vec3(0.25), vec3(1.0), vec3(0.0, 0.1, 0.2));
}
