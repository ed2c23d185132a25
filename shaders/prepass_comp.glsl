/* Cone Pre-pass: one invocation per 8x8 tile of the frame (the trace's own
 * work groups) marches the tile's centre ray, shrinking each estimate by how
 * far the tile's other rays can be from the centre ray at that distance, and
 * writes where that stops: every ray of the tile may start there (the trace,
 * FT_PREPASS). Like Keinert et al.'s and "Skipping Spheres"' cone passes.
 *
 * Why it is safe: a DE is 1-Lipschitz, so if the ball of radius d about the
 * centre ray's point p(t) holds no surface, the ball of radius d - e(t)
 * about a tile ray's point q(t) holds none, where e(t) >= |q(t) - p(t)|:
 * e(t) = a + c t, with a the largest distance between the rays' origins
 * (orthographic; 0 for a pinhole) and c the largest |u' - u| between the
 * unit directions (a tile's corners, one pixel wider for the samples'
 * jitter). Stepping the centre ray by d - e(t) therefore steps every tile
 * ray along a stretch that holds no surface.
 *
 * out: x the start (view distance: the whole tile misses), y the DE
 * evaluations spent (shared out over the tile's pixels in the stats). */
void main()
{
  ivec2 tile = ivec2(gl_GlobalInvocationID.xy);
  ivec2 tiles = (ivec2(P.resolution.xy) + 7) / 8;
  if (tile.x >= tiles.x || tile.y >= tiles.y) {
    return;
  }
  vec2 lo = vec2(tile * 8);
  vec2 hi = min(lo + 8.0, P.resolution.xy);
  FtRay ray = ft_camera_ray(0.5 * (lo + hi));
  float a = 0.0, c = 0.0;
  for (int k = 0; k < 4; k++) {
    /* The corners, a pixel beyond the tile: a sample's jittered ray leaves
     * its pixel by up to half a pixel. */
    vec2 corner = vec2((k & 1) == 0 ? lo.x - 1.0 : hi.x + 1.0, (k & 2) == 0 ? lo.y - 1.0 : hi.y + 1.0);
    FtRay r = ft_camera_ray(corner);
    a = max(a, length(r.origin - ray.origin));
    c = max(c, length(r.dir - ray.dir));
  }
  /* Every tile ray starts at or after the clip start (perspective: near /
   * cos >= near along its own ray). */
  float t = (P.iparams.w == 1) ? 0.0 : P.clip.x;
  float t_end = P.clip.z;
  float radius = P.bound.x;
  float spent = 0.0;
  for (int i = 0; i < P.iparams.x && t < t_end; i++) {
    vec3 p = ray.origin + ray.dir * t;
    /* Outside the bounding ball its distance is the true lower bound (a
     * Mandelbulb's estimate far out exceeds the distance). */
    float d = (radius > 0.0 && length(p) > radius) ? length(p) - radius : fractal_de(p);
    spent += 1.0;
    float cone = a + c * t;
    float free = d - cone;
    /* Stop where the shrunk ball is a small part of the tile's cone: closer
     * in, steps shrink towards zero, and the tile's rays do better alone. */
    if (free < 0.25 * cone + ft_hit_epsilon(p, t)) {
      break;
    }
    t += free * P.trace.z;
  }
  imageStore(prepass_out, tile, vec4(min(t, t_end), spent, 0.0, 0.0));
}
