/* Compute entry: one invocation per pixel, writing the pass images; with a
 * temporal cache (ACCEL_CACHE_SEED / ACCEL_CACHE_REPROJECT) it starts each
 * ray where the cache allows and stores what the next frame needs.
 *
 * REPROJECT under motion runs in two passes. The first traces the pixels
 * with a usable start and defers the rest (no start, or a start that hit at
 * once) to a list; the second (FT_COLD_PASS) traces the list from the
 * camera. A GPU runs 32-64 pixels in lockstep: traced in place, the ~8 % of
 * deferred pixels, scattered along silhouettes, would put a full-length ray
 * into most groups and the frame would cost what an uncached one does;
 * packed, they fill few groups. */
void ft_store(ivec2 px, vec4 colour, vec4 geom, vec4 info)
{
  imageStore(out_colour, px, colour);
  imageStore(out_geom, px, geom);
  imageStore(out_info, px, info);
#ifdef FT_LIGHT_PASS
  imageStore(out_light, px, ft_light);
#endif
}

#if defined(ACCEL_CACHE_REPROJECT)
/* The cache record's flag (z: + 2) that the Normal image now holds this
 * pixel's hit normal, for a still camera's next frame. */
float ft_normal_stored(vec4 info)
{
  return (info.z == 1.0 && P.imode.y == 1) ? 2.0 : 0.0;
}

/* Under motion: the start the scattered end points of last frame give
 * this pixel (the nearest in its neighbourhood, a margin in front), or -1:
 * none, or one the cache cannot vouch for (ft_cache_seen_before). */
float ft_reproject_start(ivec2 px, FtRay ray)
{
  uint m = 0x7F800000u; /* +inf: nothing reprojected */
  int r = P.icache.z;
  ivec2 size = ivec2(P.resolution.xy);
  for (int dy = -r; dy <= r; dy++) {
    for (int dx = -r; dx <= r; dx++) {
      ivec2 q = clamp(px + ivec2(dx, dy), ivec2(0), size - 1);
      m = min(m, imageLoad(reproj, q).x);
    }
  }
  if (m == 0x7F800000u) {
    return -1.0;
  }
  float t_prev = uintBitsToFloat(m);
  float t0 = max(0.0, t_prev - P.cache.z * ft_footprint(t_prev)) * P.cache.y;
  /* Nothing is nearer to the eye than its clearance (the DE there); the
   * rest of the skipped stretch must have been in the previous view. */
  float s0 = max(ray.t_min, (P.iparams.w == 1) ? 0.0 : P.cache.w);
  if (t0 <= s0 || ft_cache_seen_before(ray.origin + ray.dir * s0, ray.origin + ray.dir * t0)) {
    return t0;
  }
  return -1.0;
}

/* A reprojected start under motion that hits at its very first step may
 * have started past the surface (a neighbour's distance on a surface seen
 * at a grazing angle): that pixel is traced again from the camera. */
bool ft_hit_at_once(float t_start, float status, float steps)
{
  return t_start >= 0.0 && status == 1.0 && steps <= 1.0;
}
#endif

#if defined(ACCEL_CACHE_REPROJECT) && !defined(FT_ROUNDS)
/* Put a pixel on the list for the second pass, with the DE evaluations it
 * has spent so far. */
void ft_defer(ivec2 px, float spent)
{
  uint k = imageAtomicAdd(cold_count, ivec2(0), 1u);
  int w = int(P.resolution.x);
  imageStore(cold_list, ivec2(int(k) % w, int(k) / w), uvec4(uint(px.y * w + px.x), uint(spent), 0u, 0u));
}
#endif

#if defined(FT_ROUNDS)
/* Rounds (no temporal cache, or REPROJECT under motion): the first round
 * marches every pixel for round_budget DE steps; a ray still going is put,
 * with its whole march state, on a list, and each later round
 * (FT_ROUND_LIST) takes the list's rays for its budget, the last round
 * until they end. A GPU runs 32-64
 * rays in lock step, so in one pass a group waits for its slowest ray: the
 * grazing rays along silhouettes, scattered through most groups. Packed
 * after each round, the rays still going fill few groups, and the frame
 * costs closer to the mean ray than to the slowest of each group. Every
 * ray takes exactly the steps it takes in one pass (ft_march carries its
 * whole state): only the order of the work changes.
 *
 * A moving temporal cache (ACCEL_CACHE_REPROJECT, scattered starts) takes
 * the rounds instead of its cold pass: the first round starts each ray
 * where the cache allows (from the camera where it cannot: the cold pass's
 * pixels) and traces one whose reprojected start hit at once again from
 * the camera, and the round that ends a ray writes its cache record. The
 * cache saves the rays' approach, cheap steps; the rounds pack the slow
 * tails that a warp otherwise waits for (docs/speed.md).
 *
 * A list of n entries: entry k's first half at (k % w, k / w), its second
 * at (k % w, k / w + h) of the 2h-row image. */
ivec2 ft_round_slot(uint k, int half_index)
{
  int w = int(P.resolution.x);
  return ivec2(int(k) % w, int(k) / w + half_index * int(P.resolution.y));
}

/* Three counts take turns (round_counts, texel x): round r reads the count
 * of the list it takes at r % 3, counts the rays it puts on the other list
 * at (r + 1) % 3, and zeroes (r + 2) % 3 for the round after it, which
 * only round r - 1 had read; no clear between the dispatches. */
ivec2 ft_round_count(int r)
{
  return ivec2(r % 3, 0);
}

/* The group's rays still going take one run of list entries: one atomic on
 * the list's count per group, not per ray (one counter for a million rays
 * would serialise on it), and a warp of the next round takes rays that lay
 * side by side in this one.
 * Blender 5.2's shader preprocessor drops a line that declares `shared`
 * (its own shaders declare them through create-info, which its Python API
 * cannot reach): FT_SHARED, defined as `shared` by the create-info
 * (engine/gpu_resources.py), takes the declaration past it. (A #define in
 * this file served 5.2, but under Blender 5.0 the compiler met FT_SHARED
 * undefined, on llvmpipe and NVIDIA alike.) */
FT_SHARED uint ft_round_going;
FT_SHARED uint ft_round_base;

void main()
{
  int w = int(P.resolution.x);
  uint local = gl_LocalInvocationIndex;
  if (local == 0u) {
    ft_round_going = 0u;
    if (gl_WorkGroupID.x == 0u && gl_WorkGroupID.y == 0u) {
      imageStore(round_counts, ft_round_count(round_index + 2), uvec4(0u));
    }
  }
  barrier();
  ivec2 px = ivec2(0);
  FtRay ray;
  FtMarch m;
  bool mine;
  /* 1: a moving cache's ray traced again from the camera (ft_hit_at_once);
   * the estimate its start spent counts in Steps, not in its trace, as the
   * cold pass counted it. */
  uint again = 0u;
#if defined(FT_ROUND_LIST)
  /* Group g takes list entries 64 g .. 64 g + 63; groups past the count
   * return at once (the whole group: no barrier waits for them). */
  uint group = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
  uint first = group * (gl_WorkGroupSize.x * gl_WorkGroupSize.y);
  uint count = imageLoad(round_counts, ft_round_count(round_index)).x;
  if (first >= count) {
    return;
  }
  uint k = first + local;
  mine = k < count;
  if (mine) {
    uvec4 a = imageLoad(round_in, ft_round_slot(k, 0));
    uvec4 b = imageLoad(round_in, ft_round_slot(k, 1));
    px = ivec2(int(a.x) % w, int(a.x) / w);
    ray = ft_trace_ray(vec2(px) + 0.5);
    m.t = uintBitsToFloat(a.y);
    m.d_prev = uintBitsToFloat(a.z);
    m.t_prev = uintBitsToFloat(a.w);
    /* The loop index (at most Max Steps + 1 < 2^16), above it a paused
     * refinement's steps + 1 (at most Refine Steps + 1 < 2^15), the top
     * bit `again`. */
    m.i = int(b.x & 0xffffu);
    m.refined = int((b.x >> 16u) & 0x7fffu) - 1;
    again = b.x >> 31u;
    m.steps = uintBitsToFloat(b.y);
    m.grid_steps = uintBitsToFloat(b.z);
    m.t_last = uintBitsToFloat(b.w);
    m.status = 0.0; /* a ray on the list has not hit yet (a paused refinement's test has: ft_march) */
    m.grid_hit = 0.0;
    m.settled = 0.0;
  }
#else
  px = ivec2(gl_GlobalInvocationID.xy);
  mine = px.x < w && px.y < int(P.resolution.y);
  float t_start = -1.0;
  if (mine) {
    ray = ft_trace_ray(vec2(px) + 0.5);
#if defined(ACCEL_CACHE_REPROJECT)
    t_start = ft_reproject_start(px, ray);
#endif
    m = ft_march_begin(ray, t_start, 0);
  }
#endif
  bool going = false;
  if (mine) {
    going = !ft_march(ray, m, m.i + round_budget);
#if defined(ACCEL_CACHE_REPROJECT) && !defined(FT_ROUND_LIST)
    if (!going && ft_hit_at_once(t_start, m.status, m.steps + m.grid_steps)) {
      again = 1u;
      m = ft_march_begin(ray, -1.0, 0);
      going = !ft_march(ray, m, m.i + round_budget);
    }
#endif
    if (!going) {
      vec4 colour, geom, info;
      ft_march_end(ray, m, 0, colour, geom, info);
#if defined(ACCEL_CACHE_REPROJECT)
      /* As the one-pass trace's record (steps_before 0: the camera moved). */
      vec4 record = vec4(m.t_last, info.w, m.settled + ft_normal_stored(info), 1.0);
      info.x += float(again);
      imageStore(cache_out, px, record);
#endif
      ft_store(px, colour, geom, info);
    }
  }
  uint slot = going ? atomicAdd(ft_round_going, 1u) : 0u;
  barrier();
  if (local == 0u && ft_round_going > 0u) {
    ft_round_base = imageAtomicAdd(round_counts, ft_round_count(round_index + 1), ft_round_going);
  }
  barrier();
  if (going) {
    uint e = ft_round_base + slot;
    imageStore(round_out, ft_round_slot(e, 0),
               uvec4(uint(px.y * w + px.x), floatBitsToUint(m.t), floatBitsToUint(m.d_prev), floatBitsToUint(m.t_prev)));
    imageStore(round_out, ft_round_slot(e, 1),
               uvec4(uint(m.i) | (uint(m.refined + 1) << 16u) | (again << 31u), floatBitsToUint(m.steps),
                     floatBitsToUint(m.grid_steps), floatBitsToUint(m.t_last)));
  }
}
#elif defined(FT_COLD_PASS)
void main()
{
  /* Invocation k takes list entry k; the rest of the grid returns at once. */
  uint k = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) + gl_GlobalInvocationID.x;
  if (k >= imageLoad(cold_count, ivec2(0)).x) {
    return;
  }
  int w = int(P.resolution.x);
  uvec4 entry = imageLoad(cold_list, ivec2(int(k) % w, int(k) / w));
  ivec2 px = ivec2(int(entry.x) % w, int(entry.x) / w);
  FtRay ray = ft_trace_ray(vec2(px) + 0.5);
  vec4 colour, geom, info;
  float t_last, settled;
  ft_trace_pixel(ray, -1.0, 0, 0.0, colour, geom, info, t_last, settled);
  info.x += float(entry.y);
  ft_store(px, colour, geom, info);
  imageStore(cache_out, px, vec4(t_last, info.w, settled + ft_normal_stored(info), 1.0));
}
#else
void main()
{
  ivec2 px = ivec2(gl_GlobalInvocationID.xy);
  if (px.x >= int(P.resolution.x) || px.y >= int(P.resolution.y)) {
    return;
  }
  FtRay ray = ft_trace_ray(vec2(px) + 0.5);
  float t_start = -1.0;
  int steps_before = 0;
  float settled_before = 0.0;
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
      settled_before = mod(own.z, 2.0);
      /* The hit's normal is still in the Normal image, written by this
       * pixel last frame: a restart that finds the same hit takes it
       * (ft_march_end) instead of 4 more estimates. */
      if (own.z >= 2.0) {
        ft_known_normal = vec4(imageLoad(out_geom, px).xyz, t_start);
      }
    }
  }
  else if (P.icache.y == 1) {
    t_start = ft_reproject_start(px, ray);
  }
#endif
#if defined(ACCEL_CACHE_REPROJECT)
  bool moving = P.icache.y == 1 && P.icache.w == 0;
  if (moving && t_start < 0.0) {
    ft_defer(px, 0.0);
    return;
  }
#endif
  vec4 colour, geom, info;
  float t_last, settled;
  ft_trace_pixel(ray, t_start, steps_before, settled_before, colour, geom, info, t_last, settled);
#if defined(ACCEL_CACHE_REPROJECT)
  if (moving && ft_hit_at_once(t_start, info.z, info.w)) {
    ft_defer(px, info.x);
    return;
  }
#endif
  ft_store(px, colour, geom, info);
#if defined(ACCEL_CACHE_SEED)
  /* Shift the history and put this frame's distance first (no copy pass:
   * cache_in and cache_out swap every frame). */
  imageStore(cache_out, px, vec4(info.y, history.x, history.y, history.z));
#elif defined(ACCEL_CACHE_REPROJECT)
  /* Where along the ray the DE was last evaluated (misses: just before the
   * view distance stopped them), the steps taken from the camera, and z:
   * settled (1) + 2 where the Normal image now holds this hit's normal. */
  imageStore(cache_out, px, vec4(t_last, float(steps_before) + info.w, settled + ft_normal_stored(info), 1.0));
#endif
}
#endif
