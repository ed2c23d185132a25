#ifndef FT_COMMON_LIB
#define FT_COMMON_LIB
/* Small helpers shared by the fractals and the tracer. */

#define FT_PI 3.14159265358979

/* NaN and Inf never leave a DE: a non-finite value becomes `fallback`. */
float ft_finite_or(float x, float fallback)
{
  return (isnan(x) || isinf(x)) ? fallback : x;
}

/* |v| where its components may pass 1.8e19, whose squares leave float32
 * (an orbit that never escapes: the Sierpinski's z grows as scale^n, up to
 * 4^40 x the view distance, a length of 1e26): length() itself where it is
 * finite (the same bits), else scaled by the largest component. */
float ft_length_wide(vec3 v)
{
  float l = length(v);
  if (l <= 3.0e38) {
    return l;
  }
  float m = max(abs(v.x), max(abs(v.y), abs(v.z)));
  return m * length(v / m);
}

/* A power formula's DE, 0.5 log(r) r / dr, from the last iterate inside its
 * escape radius: what a DE whose escaping step left float32 falls back on
 * (the step r -> r^p, dr -> p r^(p-1) dr leaves the estimate as it was).
 * An iterate at r <= 1 cannot have left float32 in one power step (none was
 * kept: the first already had): `fallback` then, and where it is not finite. */
float ft_escaped_de_or(float r_last, float dr_last, float fallback)
{
  return (r_last > 1.0) ? ft_finite_or(0.5 * log(r_last) * r_last / dr_last, fallback) : fallback;
}

vec3 ft_palette(float t, vec3 a, vec3 b, vec3 c, vec3 d)
{
  /* Inigo Quilez's cosine palette: smooth bands from one scalar. */
  return a + b * cos(2.0 * FT_PI * (c * t + d));
}

/* Orbit traps: a formula's <prefix>_orbit(p, traps) passes each point of
 * the orbit of p to ft_trap, and says at the end how far it ran. They give
 * the formulas' own colouring (<prefix>_albedo, with fixed traps) and the
 * Colour setting's gradient (the user's point and plane). */
struct FtTraps {
  vec3 point;        /* the trap point */
  vec3 normal;       /* unit normal of the trap plane (through the origin) */
  float to_point;    /* the orbit's nearest approach to the point */
  float to_plane;    /* ... to the plane */
  float to_origin;   /* ... to the origin */
  float iterations;  /* share of the formula's iterations run before the orbit escaped (1: never) */
};

FtTraps ft_traps(vec3 point, vec3 normal)
{
  return FtTraps(point, normal, 1e10, 1e10, 1e10, 1.0);
}

void ft_trap(inout FtTraps t, vec3 z)
{
  t.to_point = min(t.to_point, length(z - t.point));
  t.to_plane = min(t.to_plane, abs(dot(z, t.normal)));
  t.to_origin = min(t.to_origin, length(z));
}

/* A 4D orbit (quaternions): point and plane in its first three
 * coordinates, the origin in all four. */
void ft_trap4(inout FtTraps t, vec4 q)
{
  ft_trap(t, q.xyz);
  t.to_origin = min(t.to_origin, length(q));
}

void ft_trap_end(inout FtTraps t, int done, int iterations)
{
  t.iterations = float(done) / float(max(iterations, 1));
}
#endif
