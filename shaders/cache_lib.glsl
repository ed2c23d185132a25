#ifndef FT_CACHE_LIB
#define FT_CACHE_LIB
/* Temporal cache: where a ray may start, from what earlier frames found.
 * A negative start means "no usable history: trace from the camera". */

/* The seed's rule (its section 4.5): the last n ray distances; if they
 * disagree by more than threshold x min, recast from 0, else start at
 * factor x min. `h` holds the newest distance in x. */
float ft_cache_seed_start(vec4 h)
{
  if (P.icache.y == 0) {
    return -1.0;
  }
  int n = P.icache.x;
  float mn = h.x;
  float mx = h.x;
  float oldest = h.x;
  if (n > 1) { mn = min(mn, h.y); mx = max(mx, h.y); oldest = h.y; }
  if (n > 2) { mn = min(mn, h.z); mx = max(mx, h.z); oldest = h.z; }
  if (n > 3) { mn = min(mn, h.w); mx = max(mx, h.w); oldest = h.w; }
  if (oldest < 0.0 || mn < 0.0) {
    return -1.0; /* Not yet n frames of history. */
  }
  if (mx - mn > mn * P.cache.x) {
    return -1.0;
  }
  return mn * P.cache.y;
}

/* Does the direction (or, orthographic, the ray origin) fall inside the
 * previous frame's image, at least the border guard away from its edge?
 * Geometry nearer than the camera's clearance moves at most that many
 * pixels per frame, so nothing unseen can be in front of reprojected
 * samples away from the edges the camera moves towards. */
bool ft_cache_inside_previous(FtRay ray)
{
  vec2 plane;
  if (P.iparams.w == 1) {
    vec3 v = ray.origin - P.prev_eye.xyz;
    plane = vec2(dot(v, P.prev_right.xyz), dot(v, P.prev_up.xyz));
  }
  else {
    float z = dot(ray.dir, P.prev_fwd.xyz);
    if (z <= 1e-6) {
      return false;
    }
    plane = vec2(dot(ray.dir, P.prev_right.xyz), dot(ray.dir, P.prev_up.xyz)) / z;
  }
  vec2 ndc = (plane - P.prev_frustum.zw) / P.prev_frustum.xy;
  vec2 q = (ndc * 0.5 + 0.5) * P.resolution.xy;
  float b = P.cache.w;
  return all(greaterThanEqual(q, vec2(b))) && all(lessThanEqual(q, P.resolution.xy - b));
}
#endif
