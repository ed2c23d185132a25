#ifndef FT_SDF_LIB
#define FT_SDF_LIB
/* Sampling the baked SDF: a brick index (per 8^3 brick: atlas slot or -1,
 * and a lower bound of the distance from anywhere in the brick) and an
 * atlas of the active bricks' voxel-centre values. Every sample is a lower
 * bound of the DE: the DE is lipschitz-continuous (slope measured by the
 * bake), so each stored centre value minus lipschitz x the distance to it
 * bounds the DE at p from below, and so does the largest of them. Over the
 * 8 centres around p this is much tighter than the seed's single centre
 * minus the half diagonal: the centre that lies towards the surface gives
 * nearly the distance itself. Less the 8-bit rounding of the stored value.
 * Returns < 0 where the grid knows nothing (outside it): use the DE. */

float ft_box_distance(vec3 p, vec3 lo, vec3 hi)
{
  vec3 q = max(max(lo - p, p - hi), vec3(0.0));
  return length(q);
}

/* Distance along dir from p (inside the box) to where it leaves the box. */
float ft_box_exit(vec3 p, vec3 dir, vec3 lo, vec3 hi)
{
  vec3 inv = 1.0 / max(abs(dir), vec3(1e-20));
  vec3 t = mix((p - lo), (hi - p), greaterThan(dir, vec3(0.0))) * inv;
  return min(min(t.x, t.y), t.z);
}

/* Distance along dir from p (outside the box) to where it enters the box,
 * or -1 if it never does. */
float ft_box_enter(vec3 p, vec3 dir, vec3 lo, vec3 hi)
{
  vec3 inv = 1.0 / mix(vec3(1e-20), dir, greaterThan(abs(dir), vec3(1e-20)));
  vec3 t0 = (lo - p) * inv;
  vec3 t1 = (hi - p) * inv;
  vec3 tn = min(t0, t1);
  vec3 tf = max(t0, t1);
  float t_near = max(max(tn.x, tn.y), max(tn.z, 0.0));
  float t_far = min(min(tf.x, tf.y), tf.z);
  return (t_far >= t_near) ? t_near : -1.0;
}

/* How far the ray may safely step from p: the grid's lower bound, or, in a
 * brick whose bound is positive (no surface anywhere in it), to the brick's
 * far side, whichever is further. */
float ft_sdf_lower_bound(vec3 p, vec3 dir)
{
  float h = P.sdf_origin.w;
  ivec3 bricks = P.sdf_dims.xyz;
  vec3 lo = P.sdf_origin.xyz;
  vec3 hi = lo + vec3(bricks * 8) * h;
  vec3 q = (p - lo) / h;
  if (any(lessThan(q, vec3(0.0))) || any(greaterThanEqual(q, vec3(bricks * 8)))) {
    if (P.sdf_info.z > 0.5) {
      /* The whole fractal is inside: step just into the box, or, if the
       * ray never enters it, past the view distance (a miss). */
      float enter = ft_box_enter(p, dir, lo, hi);
      return (enter < 0.0) ? 1e30 : enter + 0.01 * h;
    }
    return -1.0;
  }
  ivec3 v = ivec3(q);
  ivec3 b = v >> 3;
  vec2 cell = texelFetch(sdf_index, b, 0).rg;
  if (cell.r < 0.0) {
    if (cell.g <= 0.0) {
      return 0.0; /* the surface may be here: ask the DE */
    }
    vec3 blo = lo + vec3(b * 8) * h;
    return max(cell.g, ft_box_exit(p, dir, blo, blo + vec3(8.0 * h)) + 0.01 * h);
  }
  int slot = int(cell.r);
  int ax = P.sdf_dims.w;
  int ay = P.sdf_atlas.x;
  ivec3 origin = ivec3(slot % ax, (slot / ax) % ay, slot / (ax * ay)) * 8;
  /* The 8 centres around p, within this brick (a subset of centres still
   * gives a bound: fewer terms in the max). */
  vec3 local = q - vec3(b * 8);
  ivec3 c0 = clamp(ivec3(floor(local - 0.5)), ivec3(0), ivec3(6));
  float lipschitz = P.sdf_info.x;
  float best = -1e30;
  for (int k = 0; k < 8; k++) {
    ivec3 c = c0 + ivec3(k & 1, (k >> 1) & 1, k >> 2);
    float code = texelFetch(sdf_atlas, origin + c, 0).r;
    best = max(best, code - lipschitz * length(local - (vec3(c) + 0.5)) * (h / (2.0 * P.sdf_info.w)));
  }
  /* 8-bit codes over [-band, band] (sdf/grid.py quantize): the nearest
   * code is at most half a step of 2 band / 255 above the value, which the
   * .vdb's half floats rounded by at most band x 2^-11; take both off. */
  float band = P.sdf_info.w;
  return (2.0 * best - 1.0) * band - band * (1.0 / 255.0 + 1.0 / 2048.0);
}
#endif
