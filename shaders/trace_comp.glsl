/* Compute entry: one invocation per pixel, writing the pass images; with a
 * temporal cache (ACCEL_CACHE_SEED / ACCEL_CACHE_REPROJECT) it starts each
 * ray where the cache allows and stores what the next frame needs. */
void main()
{
  ivec2 px = ivec2(gl_GlobalInvocationID.xy);
  if (px.x >= int(P.resolution.x) || px.y >= int(P.resolution.y)) {
    return;
  }
  FtRay ray = ft_camera_ray(vec2(px) + 0.5);
  float t_start = -1.0;
  int steps_before = 0;
#if defined(ACCEL_CACHE_SEED)
  vec4 history = texelFetch(cache_in, px, 0);
  t_start = ft_cache_seed_start(history);
#elif defined(ACCEL_CACHE_REPROJECT)
  if (P.icache.w == 1) {
    /* Same camera as last frame: restart exactly where this pixel last
     * evaluated the DE, with the steps it had spent to get there. */
    vec4 own = texelFetch(cache_in, px, 0);
    if (own.w > 0.5) {
      t_start = own.x;
      steps_before = max(int(own.y) - 1, 0);
    }
  }
  else if (P.icache.y == 1) {
    uint m = 0x7F800000u; /* +inf: nothing reprojected */
    int r = P.icache.z;
    ivec2 size = ivec2(P.resolution.xy);
    for (int dy = -r; dy <= r; dy++) {
      for (int dx = -r; dx <= r; dx++) {
        ivec2 q = clamp(px + ivec2(dx, dy), ivec2(0), size - 1);
        m = min(m, imageLoad(reproj, q).x);
      }
    }
    if (m != 0x7F800000u) {
      float t_prev = uintBitsToFloat(m);
      float t0 = max(0.0, t_prev - P.cache.z * ft_footprint(t_prev)) * P.cache.y;
      /* Nothing is nearer to the eye than its clearance (the DE there); the
       * rest of the skipped stretch must have been in the previous view. */
      float s0 = max(ray.t_min, (P.iparams.w == 1) ? 0.0 : P.cache.w);
      if (t0 <= s0 || ft_cache_seen_before(ray.origin + ray.dir * s0, ray.origin + ray.dir * t0)) {
        t_start = t0;
      }
    }
  }
#endif
  vec4 colour, geom, info;
  float t_last;
  ft_trace_pixel(ray, t_start, steps_before, colour, geom, info, t_last);
#if defined(ACCEL_CACHE_REPROJECT)
  /* A reprojected start under motion that hits at its very first step may
   * have started past the surface (a neighbour's distance on a surface seen
   * at a grazing angle): trace that pixel again from the camera. */
  if (P.icache.w == 0 && t_start >= 0.0 && info.z == 1.0 && info.w <= 1.0) {
    float spent = info.x;
    steps_before = 0;
    ft_trace_pixel(ray, -1.0, 0, colour, geom, info, t_last);
    info.x += spent;
  }
#endif
  imageStore(out_colour, px, colour);
  imageStore(out_geom, px, geom);
  imageStore(out_info, px, info);
#if defined(ACCEL_CACHE_SEED)
  /* Shift the history and put this frame's distance first (no copy pass:
   * cache_in and cache_out swap every frame). */
  imageStore(cache_out, px, vec4(info.y, history.x, history.y, history.z));
#elif defined(ACCEL_CACHE_REPROJECT)
  /* Where along the ray the DE was last evaluated (misses: just before the
   * view distance stopped them) and the steps taken from the camera. */
  imageStore(cache_out, px, vec4(t_last, float(steps_before) + info.w, 0.0, 1.0));
#endif
}
