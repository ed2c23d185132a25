#include "common_lib.glsl"
/* The seed's Mandelbulb (its figure 4.2), guarded against NaN/Inf.
 * Fulfils the formula contract (fractals/__init__.py), iterate() included. */

/* The DE's orbit: r and dr where it escaped (or after every iteration);
 * with keep_last (a constant at each call) also the last iterate inside the
 * escape radius and its dr, which only a DE past float32 needs: the plain
 * call's loop carries nothing more (2-9 % on an H100 when it did). */
void mandelbulb_run(vec3 pos, bool keep_last, out float r, out float dr, out float r_last, out float dr_last)
{
  float power = MANDELBULB_POWER;
  float escape = MANDELBULB_ESCAPE_RADIUS;
  int iterations = MANDELBULB_ITERATIONS;
  vec3 z = pos;
  dr = 1.0;
  r = 0.0;
  r_last = 0.0;
  dr_last = 1.0;
  for (int i = 0; i < iterations; i++) {
    r = length(z);
    if (r > escape) {
      break;
    }
    if (keep_last) {
      r_last = r;
      dr_last = dr;
    }
    float rs = max(r, 1e-30);
    /* atan2 instead of the seed's acos(z.z / r): the same angle, but acos
     * loses half its digits near +-1, which showed in deep zooms (20% depth
     * error 1e-4 from the surface). atan(0, 0) is undefined: r = 0 -> 0. */
    float theta = (r > 0.0) ? atan(length(z.xy), z.z) : 0.0;
    float phi = atan(z.y, z.x);
    /* pow of a non-negative base only; rs > 0 keeps pow(r, p-1) finite for p < 1 too. */
    dr = pow(rs, power - 1.0) * power * dr + 1.0;
    float zr = pow(rs, power);
    theta *= power;
    phi *= power;
    z = zr * vec3(sin(theta) * cos(phi), sin(phi) * sin(theta), cos(theta)) + pos;
  }
}

float mandelbulb_de(vec3 pos)
{
  float r, dr, r_last, dr_last;
  mandelbulb_run(pos, false, r, dr, r_last, dr_last);
  /* log of r <= 1 is <= 0: the point is inside, the (negative) value says hit. */
  float d = 0.5 * log(max(r, 1e-30)) * r / dr;
  if (isnan(d) || isinf(d)) {
    /* A high power's escaping step left float32 (|z|^2 or dr past 3.4e38):
     * the orbit again, for the same estimate from the step before, since
     * r -> r^p and dr -> p r^(p-1) dr give 0.5 log(r^p) r^p / (p r^(p-1) dr)
     * = 0.5 log(r) r / dr (ft_escaped_de_or). Where that fails too, the point is
     * far away: step by r. */
    mandelbulb_run(pos, true, r, dr, r_last, dr_last);
    d = ft_escaped_de_or(r_last, dr_last, 0.5 * max(length(pos) - 1.2, 0.0));
  }
  return d;
}

/* Inside the set: the orbit never escapes (the DE is no distance there). */
bool mandelbulb_bounded(vec3 pos)
{
  float power = MANDELBULB_POWER;
  vec3 z = pos;
  for (int i = 0; i < MANDELBULB_ITERATIONS; i++) {
    float r = length(z);
    if (r > MANDELBULB_ESCAPE_RADIUS) {
      return false;
    }
    float rs = max(r, 1e-30);
    float theta = ((r > 0.0) ? atan(length(z.xy), z.z) : 0.0) * power;
    float phi = atan(z.y, z.x) * power;
    z = pow(rs, power) * vec3(sin(theta) * cos(phi), sin(phi) * sin(theta), cos(theta)) + pos;
  }
  return length(z) <= MANDELBULB_ESCAPE_RADIUS;
}

/* One iteration for hybrids: z -> z^power + c with the running derivative. */
void mandelbulb_iterate(inout vec3 z, inout float dr, vec3 c)
{
  float power = MANDELBULB_POWER;
  float r = length(z);
  float rs = max(r, 1e-30);
  float theta = ((r > 0.0) ? atan(length(z.xy), z.z) : 0.0) * power;
  float phi = atan(z.y, z.x) * power;
  dr = pow(rs, power - 1.0) * power * dr + 1.0;
  z = pow(rs, power) * vec3(sin(theta) * cos(phi), sin(phi) * sin(theta), cos(theta)) + c;
}

/* The orbit of pos for the orbit traps, up to its escape. */
void mandelbulb_orbit(vec3 pos, inout FtTraps traps)
{
  vec3 z = pos;
  float dr = 1.0;
  int i = 0;
  for (; i < MANDELBULB_ITERATIONS; i++) {
    if (length(z) > MANDELBULB_ESCAPE_RADIUS) {
      break;
    }
    mandelbulb_iterate(z, dr, pos);
    ft_trap(traps, z);
  }
  ft_trap_end(traps, i, MANDELBULB_ITERATIONS);
}

vec3 mandelbulb_albedo(vec3 pos)
{
  /* Orbit trap: the orbit's closest approach to a fixed point, as the seed. */
  FtTraps traps = ft_traps(vec3(0.25, 0.25, 0.0), vec3(0.0, 0.0, 1.0));
  mandelbulb_orbit(pos, traps);
  float t = clamp(ft_finite_or(traps.to_point, 1.0), 0.0, 1.0);
  return ft_palette(t, vec3(0.55), vec3(0.45), vec3(1.0), vec3(0.0, 0.1, 0.2));
}
