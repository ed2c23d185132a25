#ifndef FT_SDF_LIB
#define FT_SDF_LIB
/* Sampling the baked SDF: a brick index (per 8^3 brick: where it starts in
 * the atlas, or x = -1, and a lower bound of the distance from anywhere in
 * the brick) and an atlas of the stored bricks' distances from each voxel
 * centre to the nearest voxel that may hold surface (sdf/distance.py).
 * Every sample is a lower bound of the distance to the surface; the DE is
 * one too, a looser one, so a sample may exceed the DE: that is the gain. */
#include "camera_lib.glsl"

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

/* The level a march is on (Finer Near the Camera bakes up to 4, finest
 * first; otherwise there is one): its grid corner and voxel size (xyz, w),
 * its bricks per axis and where its index starts in sdf_index (xyz, w),
 * and whether its box holds the whole fractal (the coarsest's may). Set by
 * ft_sdf_level_at before a march samples. */
int ft_sdf_k = -1;
vec4 ft_sdf_o = vec4(0.0, 0.0, 0.0, 1.0);
ivec4 ft_sdf_n = ivec4(1, 1, 1, 0);
bool ft_sdf_whole = false;

/* Level k's reach, read by component: indexed as P.sdf_reach[k] (a vec4
 * of the uniform block by a varying index), NVIDIA's compiler (driver 580)
 * gave reaches that put rays past the finest level on a coarser level's
 * voxels (docs/engineering.md). */
float ft_sdf_reach_of(int k)
{
  return (k <= 0) ? P.sdf_reach.x : (k == 1) ? P.sdf_reach.y : (k == 2) ? P.sdf_reach.z : P.sdf_reach.w;
}

/* The level for the ray distance t: the first whose reach lies beyond it.
 * Each level holds what a camera on the baked path sees within its reach
 * (sdf/scene_region.py octree_levels), and a point at distance t from the
 * eye lies within t of the path: so the level covers every point a ray
 * reaches before its reach. Returns whether the level changed. */
bool ft_sdf_level_at(float t)
{
  int n = int(P.sdf_info.w);
  int k = 0;
  while (k < n - 1 && t >= ft_sdf_reach_of(k)) {
    k++;
  }
  if (k == ft_sdf_k) {
    return false;
  }
  ft_sdf_k = k;
  ft_sdf_o = P.sdf_level[k];
  ft_sdf_n = P.sdf_level_dims[k];
  ft_sdf_whole = P.sdf_info.z > 0.5 && k == n - 1;
  return true;
}

/* Whether q (voxel units of a level of `bricks` bricks per axis) lies
 * inside its box; ft_sdf_in_box: of the level the march is on. */
bool ft_sdf_inside(vec3 q, ivec3 bricks)
{
  return all(greaterThanEqual(q, vec3(0.0))) && all(lessThan(q, vec3(bricks * 8)));
}

bool ft_sdf_in_box(vec3 q)
{
  return ft_sdf_inside(q, ft_sdf_n.xyz);
}

/* A ray in the grid's voxel units, and what every step of its march would
 * otherwise work out again: a grid step should be a handful of
 * instructions and a texture fetch, against a dozen fractal iterations for
 * a DE step, and the box exits' divisions per step were most of it. */
struct FtSdfRay {
  vec3 o;      /* origin, voxel units */
  vec3 d;      /* direction, voxels per unit of t */
  vec3 inv_d;  /* 1 / d, huge on a zero component */
  vec3 far;    /* 1 on an axis where d >= 0: a cell's exit face is its upper side */
  float t_box; /* where the line leaves the grid's box */
};

FtSdfRay ft_sdf_ray(FtRay ray)
{
  FtSdfRay r;
  float inv_h = 1.0 / ft_sdf_o.w;
  r.o = (ray.origin - ft_sdf_o.xyz) * inv_h;
  r.d = ray.dir * inv_h;
  r.far = vec3(greaterThanEqual(r.d, vec3(0.0)));
  /* A zero component gets +1e-30 (its exit, at the upper face, is then
   * ~1e30 away: never the nearest). */
  r.inv_d = 1.0 / mix(vec3(1e-30), r.d, greaterThan(abs(r.d), vec3(1e-30)));
  vec3 exits = (r.far * vec3(ft_sdf_n.xyz * 8) - r.o) * r.inv_d;
  r.t_box = min(min(exits.x, exits.y), exits.z);
  return r;
}

/* From q, inside the cell [c, c + size] (voxel units), the t along the ray
 * to where it leaves the cell. */
float ft_sdf_cell_exit(FtSdfRay r, vec3 q, vec3 c, float size)
{
  vec3 t = (c + r.far * size - q) * r.inv_d;
  return min(min(t.x, t.y), t.z);
}

/* The brick a march last sampled: most steps near the surface stay in one
 * brick, and then skip the index fetch that the atlas fetch waits for. */
struct FtSdfBrick {
  ivec3 b;        /* brick coordinates, or -1 before the first sample */
  float bound;    /* the index's w: not stored, a lower bound of the distance from the brick; stored, a bound of
                   * its values' slope (sdf/grid.py slope_bound) */
  ivec3 origin;   /* its first voxel in the atlas; x < 0: not stored */
};

FtSdfBrick ft_sdf_no_brick()
{
  FtSdfBrick c;
  c.b = ivec3(-1);
  c.bound = 0.0;
  c.origin = ivec3(-1);
  return c;
}

/* Brick b's index entry into `last`, fetched only when the march has moved
 * to another brick. */
void ft_sdf_visit(ivec3 b, inout FtSdfBrick last)
{
  if (any(notEqual(b, last.b))) {
    vec4 cell = texelFetch(sdf_index, b + ivec3(0, 0, ft_sdf_n.w), 0);
    last.b = b;
    last.bound = cell.w;
    last.origin = (cell.x >= 0.0) ? ivec3(cell.xyz) : ivec3(-1);
  }
}

/* Where a finer level's brick is empty: the coarsest level's bound at p (0
 * where its brick is stored or p lies outside it). Every level is a lower
 * bound wherever it holds p, and the coarsest holds every point; its
 * bricks are 2^(levels - 1) times as wide, and an empty brick's bound
 * reaches up to 3 bricks, so in empty space it steps that much further
 * than the finer level alone. */
float ft_sdf_coarsest_bound(vec3 p)
{
  int n = int(P.sdf_info.w) - 1;
  vec4 o = P.sdf_level[n];
  ivec4 dims = P.sdf_level_dims[n];
  vec3 q = (p - o.xyz) / o.w;
  if (!ft_sdf_inside(q, dims.xyz)) {
    return 0.0;
  }
  vec4 cell = texelFetch(sdf_index, (ivec3(q) >> 3) + ivec3(0, 0, dims.w), 0);
  return (cell.x >= 0.0) ? 0.0 : cell.w;
}

/* How far the ray may safely step from t: the grid's lower bound, or, in a
 * brick whose bound is positive (no surface anywhere in it), to the brick's
 * far side, whichever is further. Returns < 0 where the grid knows nothing
 * (outside it): use the DE. */
float ft_sdf_lower_bound(FtRay ray, FtSdfRay r, float t, inout FtSdfBrick last)
{
  float h = ft_sdf_o.w;
  vec3 q = r.o + r.d * t;
  if (!ft_sdf_in_box(q)) {
    if (ft_sdf_whole) {
      /* The whole fractal is inside: step just into the box, or, if the
       * ray never enters it, past the view distance (a miss). */
      vec3 lo = ft_sdf_o.xyz;
      float enter = ft_box_enter(ray.origin + ray.dir * t, ray.dir, lo, lo + vec3(ft_sdf_n.xyz * 8) * h);
      return (enter < 0.0) ? 1e30 : enter + 0.01 * h;
    }
    return -1.0;
  }
  ivec3 v = ivec3(q);
  ivec3 b = v >> 3;
  ft_sdf_visit(b, last);
  float g;
  if (last.origin.x < 0) {
    /* A bound > 0: no surface anywhere in the brick, cross it whole. */
    g = (last.bound > 0.0) ? max(last.bound, ft_sdf_cell_exit(r, q, vec3(b * 8), 8.0) + 0.01 * h) : 0.0;
    if (ft_sdf_k < int(P.sdf_info.w) - 1) {
      /* Also where this level cannot tell (a steep DE measured on its fine
       * lattice leaves empty bricks at 0: the pillars' at voxels of 0.3). */
      g = max(g, ft_sdf_coarsest_bound(ray.origin + ray.dir * t));
    }
    if (g <= 0.0) {
      return 0.0; /* the surface may be here: ask the DE */
    }
  }
  else {
    /* The nearest centre's distance to the nearest voxel that may hold
     * surface (sdf/distance.py: 16 codes a voxel, rounded down), less the
     * distance to that centre: a distance is 1-lipschitz. */
    float code = texelFetch(sdf_atlas, last.origin + (v & 7), 0).r * (255.0 / 16.0);
    g = (code - length(q - (vec3(v) + 0.5)) - 1e-4) * h;
    if (code > 0.0) {
      /* Only a voxel that may hold surface has code 0 (its own box is at
       * distance 0, any other's half a voxel or more), and any other holds
       * no DE under the hit margin anywhere in its box: the ray may cross
       * it whole. Next to the shell, where the bound above shrinks towards
       * 0, each step still reaches the next voxel, so the grid can march
       * up to the shell itself (hand-over 0) in few steps. */
      g = max(g, ft_sdf_cell_exit(r, q, vec3(v), 1.0) + 0.01 * h);
    }
  }
  /* The distances know only the box: a box that does not hold the whole
   * fractal ends each step at its face, where the DE takes over. */
  return (ft_sdf_whole) ? g : min(g, r.t_box - t);
}

#ifdef FT_SDF_SURFACE
/* The grid as the surface (Voxels per Footprint): the DE at the voxel
 * centres, clamped to the band (sdf/bake.py de_values; the level set's
 * values in a file from before them), trilinear between the centres, less
 * the value the surface is at (engine/options.py sdf_surface_level). Each brick of the value atlas carries a one-voxel
 * apron (sdf/grid.py padded_values), so a sample anywhere in the brick
 * reads 8 texels of its own, found from the brick's slot in the distance
 * atlas (origin / 8 x 10). q: voxel units, inside brick `last` (stored). */
float ft_sdf_value(vec3 q, FtSdfBrick last, out vec3 gradient)
{
  ivec3 base = (last.origin >> 3) * 10;
  vec3 s = q - vec3(last.b * 8) + 0.5;
  ivec3 j = clamp(ivec3(floor(s)), ivec3(0), ivec3(8));
  vec3 f = clamp(s - vec3(j), 0.0, 1.0);
  ivec3 o = base + j;
  float c000 = texelFetch(sdf_values, o, 0).r;
  float c100 = texelFetch(sdf_values, o + ivec3(1, 0, 0), 0).r;
  float c010 = texelFetch(sdf_values, o + ivec3(0, 1, 0), 0).r;
  float c110 = texelFetch(sdf_values, o + ivec3(1, 1, 0), 0).r;
  float c001 = texelFetch(sdf_values, o + ivec3(0, 0, 1), 0).r;
  float c101 = texelFetch(sdf_values, o + ivec3(1, 0, 1), 0).r;
  float c011 = texelFetch(sdf_values, o + ivec3(0, 1, 1), 0).r;
  float c111 = texelFetch(sdf_values, o + ivec3(1, 1, 1), 0).r;
  /* Along x, then y, then z; the gradient from the same corners. */
  float x00 = mix(c000, c100, f.x), x10 = mix(c010, c110, f.x);
  float x01 = mix(c001, c101, f.x), x11 = mix(c011, c111, f.x);
  float y0 = mix(x00, x10, f.y), y1 = mix(x01, x11, f.y);
  float dx = mix(mix(c100 - c000, c110 - c010, f.y), mix(c101 - c001, c111 - c011, f.y), f.z);
  float dy = mix(x10 - x00, x11 - x01, f.z);
  gradient = vec3(dx, dy, y1 - y0) / ft_sdf_o.w;
  return mix(y0, y1, f.z) - P.sdf_surface.y * ft_sdf_o.w;
}

/* The same value from one filtered fetch, for the march: Blender binds the
 * atlas with linear filtering, so the texture unit interpolates (the apron
 * keeps it inside the brick's slot). Its weights are fixed point on GPUs
 * (8 bits of fraction on NVIDIA), off by up to 1/512 of each difference
 * between neighbours: the bound of that, 1/256 of the slope bound's
 * voxel, comes off, so a step by it stays safe. Hits are settled with the
 * exact eight-fetch interpolation above. */
float ft_sdf_value_fast(vec3 q, FtSdfBrick last)
{
  vec3 s = q - vec3(last.b * 8) + 0.5;
  vec3 texel = vec3((last.origin >> 3) * 10) + clamp(s, 0.5, 8.5) + 0.5;
  return texture(sdf_values, texel / vec3(textureSize(sdf_values, 0))).r - P.sdf_surface.y * ft_sdf_o.w -
         last.bound * ft_sdf_o.w * (1.0 / 256.0);
}

/* The value at t along the ray, if the brick there is stored (known). */
float ft_sdf_value_at(FtSdfRay r, float t, inout FtSdfBrick last, out bool known, out vec3 gradient)
{
  vec3 q = r.o + r.d * t;
  known = false;
  gradient = vec3(0.0);
  if (!ft_sdf_in_box(q)) {
    return 0.0;
  }
  ft_sdf_visit(ivec3(q) >> 3, last);
  if (last.origin.x < 0) {
    return 0.0;
  }
  known = true;
  return ft_sdf_value(q, last, gradient);
}
#endif
#endif
