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

/* Was the stretch [s0, s1] of this frame's ray inside the previous frame's
 * view? Then any surface on it would have been seen (or hidden behind one
 * that was) and would have reprojected in front of the start we take.
 * Both ends in front of the previous camera and inside its image suffice:
 * a segment projects to a segment and the image is convex. */
bool ft_cache_seen_before(vec3 a, vec3 b)
{
  vec3 pts[2] = vec3[2](a, b);
  for (int i = 0; i < 2; i++) {
    vec3 v = pts[i] - P.prev_eye.xyz;
    float z = dot(v, P.prev_fwd.xyz);
    if (z < P.prev_eye.w) {
      return false; /* behind the previous camera or its near clip */
    }
    vec2 plane = vec2(dot(v, P.prev_right.xyz), dot(v, P.prev_up.xyz));
    if (P.iparams.w == 0) {
      plane /= z;
    }
    vec2 ndc = (plane - P.prev_frustum.zw) / P.prev_frustum.xy;
    if (any(greaterThan(abs(ndc), vec2(1.0)))) {
      return false;
    }
  }
  return true;
}
#endif
