#ifndef FT_SDF_LIB
#define FT_SDF_LIB
/* Sampling the baked SDF: a brick index (per 8^3 brick: atlas slot or -1,
 * and a lower bound of the distance from anywhere in the brick) and an
 * atlas of the active bricks' voxel-centre values. Every sample is a lower
 * bound of the DE: the centre value minus lipschitz x the voxel's half
 * diagonal (the seed's rule, with the DE's measured slope), minus the
 * 8-bit rounding of the stored value.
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
      /* The whole fractal is inside: the box is nearer than any surface.
       * Step just into it. */
      return ft_box_distance(p, lo, hi) + 0.01 * h;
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
  /* 8-bit codes over [-band, band] (sdf/grid.py quantize): the nearest
   * code is at most half a step of 2 band / 255 above the value, which the
   * .vdb's half floats rounded by at most band x 2^-11; take both off. */
  float band = P.sdf_info.w;
  float value = (2.0 * texelFetch(sdf_atlas, origin + (v & 7), 0).r - 1.0) * band;
  return value - band * (1.0 / 255.0 + 1.0 / 2048.0) - P.sdf_info.x;
}
#endif
