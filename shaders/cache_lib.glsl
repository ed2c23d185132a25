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

/* Where a point lies in the previous frame: .xy its pixel (may be outside
 * the image), .z its distance along that frame's ray, .w its view depth. */
vec4 ft_cache_prev_pixel(vec3 q)
{
  vec3 v = q - P.prev_eye.xyz;
  float z = dot(v, P.prev_fwd.xyz);
  vec2 plane = vec2(dot(v, P.prev_right.xyz), dot(v, P.prev_up.xyz));
  float dist;
  if (P.iparams.w == 0) {
    plane /= max(z, 1e-30);
    dist = length(v);
  }
  else {
    dist = z - P.prev_eye.w;
  }
  vec2 ndc = (plane - P.prev_frustum.zw) / P.prev_frustum.xy;
  return vec4((ndc * 0.5 + 0.5) * P.resolution.xy, dist, z);
}

/* Was the stretch [a, b] of this frame's ray empty space in the previous
 * frame? Every point of it must have been inside the previous view and in
 * front of what that frame's ray through it found: then a surface on the
 * stretch would have been seen and reprojected in front of the start we
 * take. Inside the view alone is not enough: a surface hidden behind
 * another last frame (a disocclusion) lies on rays whose reprojected hits
 * are farther away. The stretch projects to a segment of the previous
 * image; it is checked at up to 32 points evenly spaced along that segment
 * (perspective-correct), against the previous frame's ray distances. */
bool ft_cache_seen_before(vec3 a, vec3 b)
{
  vec4 pa = ft_cache_prev_pixel(a);
  vec4 pb = ft_cache_prev_pixel(b);
  if (min(pa.w, pb.w) < P.prev_eye.w) {
    return false; /* behind the previous camera or its near clip */
  }
  vec2 size = P.resolution.xy;
  if (any(lessThan(min(pa.xy, pb.xy), vec2(0.0))) || any(greaterThanEqual(max(pa.xy, pb.xy), size))) {
    return false; /* partly outside the previous image (the image is convex) */
  }
  int n = int(clamp(ceil(distance(pa.xy, pb.xy)), 1.0, 32.0));
  for (int k = 0; k <= n; k++) {
    float w = float(k) / float(n);
    /* Image-space fraction w of the segment -> fraction u along [a, b]. */
    float u = (P.iparams.w == 0) ? w * pa.w / max((1.0 - w) * pb.w + w * pa.w, 1e-30) : w;
    vec4 pq = ft_cache_prev_pixel(mix(a, b, u));
    vec4 h = texelFetch(cache_in, ivec2(clamp(pq.xy, vec2(0.0), size - 1.0)), 0);
    if (h.w < 0.5) {
      return false; /* that pixel has no history */
    }
    /* In front of the previous ray's end, with the slack of a few pixel
     * footprints for the spread of depths within one pixel. */
    if (pq.z > h.x + (4.0 + P.cache.z) * ft_footprint(h.x)) {
      return false;
    }
  }
  return true;
}
#endif
