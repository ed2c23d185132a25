#include "common_lib.glsl"
/* Juliabulb: the Mandelbulb's triplex power with a constant Julia seed in
 * place of the point (docs/formulas.md). */

vec3 juliabulb_power(vec3 z, float r, float k)
{
  float rs = max(r, 1e-30);
  float theta = ((r > 0.0) ? atan(length(z.xy), z.z) : 0.0) * k;
  float phi = atan(z.y, z.x) * k;
  return pow(rs, k) * vec3(sin(theta) * cos(phi), sin(phi) * sin(theta), cos(theta));
}

void juliabulb_iterate(inout vec3 z, inout float dr, vec3 c)
{
  float k = JULIABULB_POWER;
  float r = length(z);
  dr = k * pow(max(r, 1e-30), k - 1.0) * dr;
  z = juliabulb_power(z, r, k) + JULIABULB_JULIA;
}

/* The DE's orbit, as mandelbulb_run: the last iterate inside the escape
 * radius only with keep_last (a constant at each call). */
void juliabulb_run(vec3 p, bool keep_last, out float r, out float dr, out float r_last, out float dr_last)
{
  float k = JULIABULB_POWER;
  vec3 z = p;
  dr = 1.0;
  r = length(z);
  r_last = 0.0;
  dr_last = 1.0;
  for (int i = 0; i < JULIABULB_ITERATIONS; i++) {
    r = length(z);
    if (r > JULIABULB_ESCAPE_RADIUS) {
      break;
    }
    if (keep_last) {
      r_last = r;
      dr_last = dr;
    }
    dr = k * pow(max(r, 1e-30), k - 1.0) * dr;
    z = juliabulb_power(z, r, k) + JULIABULB_JULIA;
  }
}

float juliabulb_de(vec3 p)
{
  float r, dr, r_last, dr_last;
  juliabulb_run(p, false, r, dr, r_last, dr_last);
  /* Inside, dr shrinks (no +1) and d would reach -1e11: 0 is a hit, and a
   * ray never steps backwards (docs/formulas.md). */
  float d = max(0.5 * log(max(r, 1e-30)) * r / max(dr, 1e-30), 0.0);
  if (isnan(d) || isinf(d)) {
    /* Past float32 in the escaping step: the step before's estimate (mandelbulb_de). */
    juliabulb_run(p, true, r, dr, r_last, dr_last);
    d = max(ft_escaped_de_or(r_last, max(dr_last, 1e-30), 0.5 * max(length(p) - 1.2, 0.0)), 0.0);
  }
  return d;
}

bool juliabulb_bounded(vec3 p)
{
  vec3 z = p;
  for (int i = 0; i < JULIABULB_ITERATIONS; i++) {
    float r = length(z);
    if (r > JULIABULB_ESCAPE_RADIUS) {
      return false;
    }
    z = juliabulb_power(z, r, JULIABULB_POWER) + JULIABULB_JULIA;
  }
  return length(z) <= JULIABULB_ESCAPE_RADIUS;
}

void juliabulb_orbit(vec3 p, inout FtTraps traps)
{
  vec3 z = p;
  int i = 0;
  for (; i < JULIABULB_ITERATIONS; i++) {
    float r = length(z);
    if (r > JULIABULB_ESCAPE_RADIUS) {
      break;
    }
    z = juliabulb_power(z, r, JULIABULB_POWER) + JULIABULB_JULIA;
    ft_trap(traps, z);
  }
  ft_trap_end(traps, i, JULIABULB_ITERATIONS);
}

vec3 juliabulb_albedo(vec3 p)
{
  /* The orbit's nearest approach to the Julia seed. */
  FtTraps traps = ft_traps(JULIABULB_JULIA, vec3(0.0, 0.0, 1.0));
  juliabulb_orbit(p, traps);
  float t = clamp(ft_finite_or(traps.to_point, 1.0), 0.0, 1.0);
  return ft_palette(t, vec3(0.5), vec3(0.45), vec3(1.0), vec3(0.6, 0.4, 0.2));
}
