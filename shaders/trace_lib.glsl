#ifndef FT_TRACE_LIB
#define FT_TRACE_LIB
#include "common_lib.glsl"
#include "camera_lib.glsl"
/* The sphere tracer, shared by the compute and the fragment entry points.
 * Before this file the variant includes exactly one fractal, which provides
 *   float fractal_de(vec3 p);  vec3 fractal_albedo(vec3 p);
 * or, with FRACTAL_2D, fractal_escape_count(vec2 c) and fractal_2d_colour(n).
 *
 * Outputs per pixel (the passes):
 *   colour: rgba combined
 *   geom:   xyz world normal, w view-space depth (1e10 on a miss, as Cycles)
 *   info:   x DE evaluations (trace + shading), y ray distance t,
 *           z status (0 miss, 1 hit, 2 ran out of steps), w trace steps */

#define FT_MISS_DEPTH 1e10

float ft_hit_epsilon(vec3 p, float t)
{
  /* The epsilon mode is compiled in (FT_EPS_PIXEL): a runtime switch in the
   * inner loop costs every step. */
#ifdef FT_EPS_PIXEL
  float eps = P.trace.y * ft_footprint(t);
#else
  float eps = P.trace.x;
#endif
  /* A float32 position cannot resolve less than its own rounding: far out
   * (|p| ~ 7000 in the seed's flythrough) an absolute 1e-4 is below one ulp
   * and the ray would stall; never ask for less than a few ulps. */
  return max(eps, P.trace.w * max(max(abs(p.x), abs(p.y)), abs(p.z)));
}

#ifndef FRACTAL_2D
vec3 ft_normal(vec3 p, float h)
{
  /* Tetrahedral gradient of the DE: 4 evaluations, in a loop so that the
   * DE's code is in the shader once more, not four times (a hybrid's DE is
   * long; the instruction cache holds the march's copy better). */
  const vec3 k[4] = vec3[4](vec3(1.0, -1.0, -1.0), vec3(-1.0, -1.0, 1.0), vec3(-1.0, 1.0, -1.0), vec3(1.0));
  vec3 n = vec3(0.0);
  for (int i = 0; i < 4; i++) {
    n += k[i] * fractal_de(p + k[i] * h);
  }
  float len = length(n);
  return (len > 0.0 && !isnan(len) && !isinf(len)) ? n / len : -P.cam_fwd.xyz;
}
#endif

vec3 ft_heat(float steps)
{
  float x = clamp(steps / max(P.shade.y, 1.0), 0.0, 1.0);
  /* black -> blue -> green -> yellow -> white: monotonic in luminance. */
  return clamp(vec3(3.0 * x - 1.5, 2.0 * x - 0.5, sin(x * FT_PI) + max(3.0 * x - 2.0, 0.0)), 0.0, 1.0);
}

#ifdef FT_GRADIENT
/* The Colour setting's gradient: one orbit trap of the hit's orbit (the
 * formula's <prefix>_orbit), scaled and offset, through the ColorRamp's 64
 * samples (P.ramp, engine/colour.py). */
vec3 ft_gradient(FtTraps t)
{
  int source = int(P.gradient.z);
  float v = (source == 0) ? t.to_point : (source == 1) ? t.to_plane : (source == 2) ? t.to_origin : t.iterations;
  v = ft_finite_or(v * P.gradient.x + P.gradient.y, 0.0);
  v = (P.gradient.w > 0.5) ? fract(v) : clamp(v, 0.0, 1.0);
  float x = v * 63.0;
  int i = min(int(x), 62);
  return mix(P.ramp[i].rgb, P.ramp[i + 1].rgb, x - float(i));
}
#endif

#ifndef FRACTAL_2D
/* The surface colour at a hit: the formula's own, or the gradient. */
vec3 ft_albedo(vec3 p)
{
#if defined(FT_BASE_COLOUR)
  return P.base_colour.rgb; /* the material's Base Colour */
#elif defined(FT_GRADIENT)
  FtTraps t = ft_traps(P.trap_point.xyz, P.trap_plane.xyz);
  fractal_orbit(p, t);
  return ft_gradient(t);
#else
  return fractal_albedo(p);
#endif
}
#endif

#ifdef FT_ENV
/* The World's Environment Texture (engine/world.py): an equirectangular
 * image as Cycles maps one (Blender's world axes, Z up), bilinear by hand
 * with texelFetch (a compute shader has no derivatives for a texture's
 * level of detail, and u wraps around). The specular levels lie stacked in
 * ft_env_levels, level 0 (the image) at the bottom. */
vec2 ft_env_uv(vec3 d)
{
  return vec2(0.5 - atan(d.y, d.x) / (2.0 * FT_PI), 0.5 + atan(d.z, length(d.xy)) / FT_PI);
}

vec3 ft_env_fetch(sampler2D image, vec2 uv, int row0, int rows)
{
  ivec2 size = textureSize(image, 0);
  vec2 x = vec2(uv.x * float(size.x), uv.y * float(rows)) - 0.5;
  ivec2 i = ivec2(floor(x));
  vec2 f = x - vec2(i);
  int x0 = (i.x % size.x + size.x) % size.x, x1 = (x0 + 1) % size.x;
  int y0 = clamp(i.y, 0, rows - 1) + row0, y1 = clamp(i.y + 1, 0, rows - 1) + row0;
  vec3 a = mix(texelFetch(image, ivec2(x0, y0), 0).rgb, texelFetch(image, ivec2(x1, y0), 0).rgb, f.x);
  vec3 b = mix(texelFetch(image, ivec2(x0, y1), 0).rgb, texelFetch(image, ivec2(x1, y1), 0).rgb, f.x);
  return mix(a, b, f.y);
}

vec3 ft_env_background(vec3 d)
{
  return ft_env_fetch(ft_env, ft_env_uv(d), 0, textureSize(ft_env, 0).y);
}

/* Irradiance / pi at normal n: the 9 harmonics (engine/world.py sh_basis). */
vec3 ft_env_irradiance(vec3 n)
{
  vec3 e = P.env_sh[0].rgb * 0.282095 + (P.env_sh[1].rgb * n.y + P.env_sh[2].rgb * n.z + P.env_sh[3].rgb * n.x) * 0.488603
           + (P.env_sh[4].rgb * (n.x * n.y) + P.env_sh[5].rgb * (n.y * n.z) + P.env_sh[7].rgb * (n.x * n.z)) * 1.092548
           + P.env_sh[6].rgb * (0.315392 * (3.0 * n.z * n.z - 1.0)) + P.env_sh[8].rgb * (0.546274 * (n.x * n.x - n.y * n.y));
  return max(e, vec3(0.0));
}

/* The image blurred for this roughness, between its two nearest levels
 * (Roughness 0: the background itself; ft_env_levels from 1 / levels). */
vec3 ft_env_specular(vec3 r, float roughness)
{
  int levels = int(P.env.y);
  int rows = textureSize(ft_env_levels, 0).y / max(levels, 1);
  float l = clamp(roughness, 0.0, 1.0) * float(levels);
  vec2 uv = ft_env_uv(r);
  if (l < 1.0) {
    return mix(ft_env_background(r), ft_env_fetch(ft_env_levels, uv, 0, rows), l);
  }
  int l0 = min(int(l), levels - 1);
  return mix(ft_env_fetch(ft_env_levels, uv, (l0 - 1) * rows, rows),
             ft_env_fetch(ft_env_levels, uv, min(l0, levels - 1) * rows, rows), l - float(l0));
}
#endif

vec3 ft_background(vec3 dir)
{
  if (P.imode.x == 0) {
    return vec3(1.0); /* The seed drew past-view-distance pixels white. */
  }
#ifdef FT_ENV
  return ft_env_background(dir);
#endif
  if (P.background.w > 0.5) {
    return P.background.rgb; /* the World's colour */
  }
  float h = clamp(dot(dir, vec3(0.0, 1.0, 0.0)) * 0.5 + 0.5, 0.0, 1.0);
  return mix(vec3(0.6, 0.65, 0.7), vec3(0.25, 0.4, 0.7), h);
}

#ifdef FT_GLOW
/* The classic glow (Fragmentarium's, Mandelbulber's): a ray that spent
 * many estimates passed close to the fractal, so the halo is the DE
 * evaluations it took, against Glow Steps for a full glow, squared (the
 * few steps of an open ray add nearly nothing), times Glow colour x
 * strength. Added to hits and misses alike: the halo around the fractal
 * and the glow of its crevices. */
vec3 ft_glow(float steps)
{
  float g = clamp(steps / max(P.glow.w, 1.0), 0.0, 1.0);
  return P.glow.rgb * (g * g);
}
#endif

/* A miss: the background, and the glow of a ray that passed close. */
vec3 ft_miss(vec3 dir, float steps)
{
#ifdef FT_GLOW
  if (P.imode.x == 1) {
    return ft_background(dir) + ft_glow(steps);
  }
#endif
  return ft_background(dir);
}

#ifdef FT_SPECULAR
/* A sun's specular light at n seen from v (towards the eye), per unit of
 * its colour: GGX (Trowbridge-Reitz) distribution with alpha =
 * roughness^2 (floored so that Roughness 0 stays a small, finite
 * highlight), Smith-Schlick visibility and Schlick's fresnel from F0 =
 * 0.08 x Specular (Principled's convention), times n.l. */
float ft_ggx(vec3 n, vec3 v, vec3 l)
{
  float nl = dot(n, l);
  if (nl <= 0.0) {
    return 0.0;
  }
  float nv = max(dot(n, v), 1e-4);
  vec3 h = normalize(l + v);
  float nh = max(dot(n, h), 0.0);
  float vh = max(dot(v, h), 0.0);
  float a = P.specular.y;
  float a2 = a * a;
  float q = nh * nh * (a2 - 1.0) + 1.0;
  float D = a2 / (FT_PI * q * q);
  float kk = 0.5 * a;
  float G = (nl / (nl * (1.0 - kk) + kk)) * (nv / (nv * (1.0 - kk) + kk));
  float f0 = 0.08 * P.specular.x;
  float F = f0 + (1.0 - f0) * pow(1.0 - vh, 5.0);
  return D * G * F / (4.0 * nv);
}
#endif

#if !defined(FRACTAL_2D) && defined(FT_SHADOWS)
/* Shadow towards a sun: march from p (just off the surface) along l; in
 * shadow where the estimate falls below eps, the camera rays' own hit
 * epsilon at this hit, so a shadow is cast by what those rays would call
 * surface; lit past the shadow distance or after 96 steps. The test starts
 * once the march has left the surface's band (an estimate above 2 eps):
 * fractal estimates underestimate near their surface by 2-100x, so the
 * first steps off it can read below eps. No penumbra from d / t here (it
 * turned that underestimate into false shadow on a convex ball): each
 * render sample takes its own direction within the sun's disk
 * (engine/lighting.py), and their mean is the penumbra. Steps of at least
 * 5 % of the distance bound the cost; `spent` counts the DE evaluations. */
float ft_shadow(vec3 p, vec3 l, float eps, inout float spent)
{
  float t = 0.0;
  bool left = false;
  for (int i = 0; i < 96 && t < P.lighting.y; i++) {
    float d = fractal_de(p + l * t);
    spent += 1.0;
    if (left && d < eps) {
      return 0.0;
    }
    left = left || d > 2.0 * eps;
    t += max(d, 0.05 * t + 0.5 * eps);
  }
  return 1.0;
}
#endif

#if !defined(FRACTAL_2D) && defined(FT_DE_AO)
#ifndef FT_AO_TAPS
#define FT_AO_TAPS 4
#endif
/* Ambient occlusion from estimates along the normal out to `radius`: where
 * the surface folds back, the estimate grows slower than the distance
 * walked. Measured against the estimate's own slope along the normal near
 * the hit (a fractal's estimate underestimates near its surface by 2-100x:
 * against the distance itself, a flat patch would read as fully occluded,
 * black); nearer taps weigh more (halving every fifth of the radius).
 * The taps' distances are this render sample's own (P.sample_jitter,
 * engine/lighting.py occlusion_jitter): a fixed set of distances lands on
 * the same shells of a few-iteration estimate (where its escape count
 * steps, the estimate jumps) in every pixel and every sample, and draws
 * them as rings that more samples never smooth. Jittered, each sample is
 * one stratified quadrature of the same integral over the radius, so the
 * samples' mean converges to it (tests/test_occlusion.py: 16 samples of 4
 * taps against 256 of 64). Sample 0 takes the fixed distances and the
 * measure of before (0.2 .. 1 x radius, its slope at 0.2, against d0), so a
 * one-sample render is the image it was. FT_AO_TAPS + 2 DE evaluations
 * (the hit, the slope, the taps), in one loop with one DE call (as
 * ft_normal). */
float ft_de_ao(vec3 p, vec3 n, float radius, inout float spent)
{
  const float k = 4.0 / float(FT_AO_TAPS); /* a tap's share of the four fifths */
  const float halve = (FT_AO_TAPS == 4) ? 0.5 : exp2(-k);
  float u = P.sample_jitter.x;
  bool centred = u >= 1.0; /* sample 0 */
  float h1 = 0.2 * radius;
  float d0 = 0.0, slope = 0.0;
  float occlusion = 0.0, wsum = 0.0;
  /* Sample 0's taps at 2, 3, 4, 5 fifths of the radius, weighing 2^-x at
   * x fifths past the slope's (0.5 at 0.4 x radius, halving every fifth)
   * times the tap's share k. */
  float weight = 0.5 * k;
  if (!centred) {
    /* A jittered sample's taps lie u of the way into their strata: the
     * same weights there. */
    weight = (FT_AO_TAPS == 4) ? 0.5 * exp2(1.0 - u) : exp2(-u * k) * k;
  }
  /* A jittered sample's openness of each tap, d / h: each tap is occluded
   * by how far it falls below the slope tap's. Not against the hit's own
   * estimate d0, as sample 0: where a shell of the estimate passes through
   * the hit, d0 is on the other side of its jump, the slope reads 0 or less
   * and every tap "fully occluded": the Mandelbulb's close-ups drew a thin
   * black line along each shell (its bottleneck view). */
  float ratio[FT_AO_TAPS];
  float tap_weight[FT_AO_TAPS];
  float openest = 1e-30;
  for (int i = 0; i <= FT_AO_TAPS + 1; i++) {
    float h = h1 * ((float(i) - 2.0) * k + 2.0);
    if (i == 1) {
      h = h1 * (0.75 + 0.5 * P.sample_jitter.y);
    }
    else if (i >= 2 && !centred) {
      h = h1 * ((float(i) - 2.0 + u) * k + 1.0); /* each tap u of its stratum */
    }
    float d = fractal_de(i == 0 ? p : p + n * h);
    if (i == 0) {
      d0 = d;
    }
    else if (i == 1) {
      slope = max((d - d0) / h, 1e-6);
      openest = max(d / h, 1e-30);
    }
    else if (centred) {
      occlusion += weight * clamp(1.0 - (d - d0) / (slope * h), 0.0, 1.0);
      wsum += weight;
      weight *= halve;
    }
    else {
      ratio[i - 2] = d / h;
      tap_weight[i - 2] = weight;
      weight *= halve;
    }
  }
  if (!centred) {
    for (int j = 0; j < FT_AO_TAPS; j++) {
      occlusion += tap_weight[j] * clamp(1.0 - ratio[j] / openest, 0.0, 1.0);
    }
  }
  spent += float(FT_AO_TAPS + 2);
  /* Normalised so that occlusion everywhere reads 1: sample 0 by its own
   * weights (0.9375 with 4 taps, as before), a jittered sample by their
   * mean over the jitter (their integral, 0.9375 / ln 2). */
  float norm = centred ? wsum : 0.9375 / 0.69314718;
  return clamp(1.0 - P.lighting.w * occlusion / norm, 0.0, 1.0);
}
#endif

/* The AO, Shadow and Mist passes' values of this invocation's pixel (x,
 * y, z), set by its shading; a miss keeps 1 (unoccluded, lit, all mist),
 * as Cycles' passes read there. Written only with FT_LIGHT_PASS. */
vec4 ft_light = vec4(1.0);

/* Blender's Mist pass at distance t (the World's Mist settings, as Cycles
 * computes it): 0 before Start, 1 past Start + Depth, Falloff between. */
float ft_mist(float t)
{
  float m = clamp((t - P.mist.x) * P.mist.y, 0.0, 1.0);
  return pow(m, P.mist.z);
}

#if !defined(FRACTAL_2D) && defined(FT_REFLECT)
/* One bounce: the colour the mirror direction sees (defined after ft_march). */
vec3 ft_reflection(vec3 p, vec3 n, vec3 dir, float hit_eps, float t, inout float spent);
#endif

/* p: the hit, hit_eps: the camera rays' hit epsilon there (shadow rays
 * start two of it off the surface), t: its distance from the camera; spent
 * counts the shading's DE evaluations. */
vec3 ft_shade(vec3 p, float hit_eps, float t, vec3 albedo, vec3 n, vec3 dir, float depth, float steps,
              inout float spent)
{
  /* The seed's free ambient occlusion: fewer steps, brighter. `steps`
   * counts from the camera, also for a cached ray (the seed's cache lost
   * its occlusion; this one keeps it where it knows the steps). */
  float ao = clamp(1.0 - P.shade.x * steps / float(max(P.iparams.x, 1)), 0.0, 1.0);
  /* Orthographic: the distance from the camera plane, as Cycles' mist. */
  ft_light.z = ft_mist(P.iparams.w == 1 ? depth : t);
  if (P.imode.x == 0) {
    ft_light.x = ao;
    return albedo * ao;
  }
#if !defined(FRACTAL_2D) && defined(FT_DE_AO)
  ao *= ft_de_ao(p, n, P.lighting.z * t, spent);
#endif
  ft_light.x = ao;
  /* Ambient (the sky, weighted by Ambient) plus each sun's diffuse light;
   * with the built-in light this is ambient + (1 - ambient) x diffuse. */
#ifdef FT_ENV
  /* The World's image lights as itself: its irradiance, occluded. */
  vec3 light = ft_env_irradiance(n) * ao;
#else
  vec3 light = P.shade.z * P.sky.rgb * ao;
#endif
  float direct = 0.0, unshadowed = 0.0;
#ifdef FT_SPECULAR
  vec3 spec = vec3(0.0);
#endif
  for (int i = 0; i < int(P.lighting.x); i++) {
    vec3 l = P.sun_dir[i].xyz;
    float diffuse = max(dot(n, l), 0.0);
    float weight = diffuse * dot(P.sun_col[i].rgb, vec3(0.2126, 0.7152, 0.0722));
    unshadowed += weight;
#ifdef FT_SPECULAR
    float shadowed = 1.0;
#endif
#if !defined(FRACTAL_2D) && defined(FT_SHADOWS)
    if (diffuse > 0.0) {
      float lit = ft_shadow(p + n * 2.0 * hit_eps, l, hit_eps, spent);
      diffuse *= lit;
      weight *= lit;
#ifdef FT_SPECULAR
      shadowed = lit;
#endif
    }
#endif
    direct += weight;
    light += P.sun_col[i].rgb * diffuse * ao;
#ifdef FT_SPECULAR
    /* Direct light: the suns' shadows darken it, the occlusion does not. */
    spec += P.sun_col[i].rgb * (ft_ggx(n, -dir, l) * shadowed);
#endif
  }
  /* Shadow: the share of the suns' direct light that reaches the hit. */
  ft_light.y = unshadowed > 0.0 ? direct / unshadowed : 1.0;
  vec3 c = albedo * light;
#ifdef FT_SPECULAR
  c += spec;
#ifdef FT_ENV
  {
    /* The image's reflection at this roughness, Schlick's fresnel at n.v
     * (no split-sum table: a little bright at grazing roughness), occluded. */
    float nv = clamp(dot(n, -dir), 0.0, 1.0);
    float f0 = 0.08 * P.specular.x;
    float fresnel = f0 + (1.0 - f0) * pow(1.0 - nv, 5.0);
    c += ft_env_specular(reflect(dir, n), sqrt(P.specular.y)) * (fresnel * ao);
  }
#endif
#endif
#if !defined(FRACTAL_2D) && defined(FT_REFLECT)
  {
    /* Reflection (one bounce) weighed by Schlick's fresnel from Reflection
     * (its value facing the camera) at n.v. */
    float nv = clamp(dot(n, -dir), 0.0, 1.0);
    float f0 = P.mirror.x;
    float fresnel = f0 + (1.0 - f0) * pow(1.0 - nv, 5.0);
    c = mix(c, ft_reflection(p, n, dir, hit_eps, t, spent), fresnel);
  }
#endif
#ifdef FT_RIM
  /* Rim: the sky's sheen at grazing angles, (1 - n.v)^Rim Falloff, times
   * Rim colour x strength and the occlusion. */
  c += P.rim.rgb * (pow(clamp(1.0 - dot(n, -dir), 0.0, 1.0), P.specular.z) * ao);
#endif
#ifdef FT_EMISSION
  c += P.emission.rgb;
#endif
#ifdef FT_GLOW
  c += ft_glow(steps);
#endif
#ifdef FT_FOG
  /* Fog towards the background: the World's Mist curve, or Fog Density. */
  float fog = (P.mist.w > 0.5) ? ft_light.z : 1.0 - exp(-P.light.w * max(depth, 0.0));
  c = mix(c, ft_background(dir), clamp(fog, 0.0, 1.0));
#endif
  return c;
}

#ifdef ACCEL_SDF
#ifdef FT_SDF_SURFACE
/* The normal of a hit the grid made (the gradient of its values there),
 * w 1 if it has one; the DE's normal otherwise. */
vec4 ft_grid_normal = vec4(0.0);

/* Where the grid's values first came within P.sdf_finish.z voxels of its
 * surface along the ray (x; 1e30: nowhere), and that level's voxel (y).
 * Finish with DE hands the ray to the DE a little before it, not before
 * the crossing: there the ray may pass a sliver thinner than a voxel, which
 * the trilinear values smooth away and the DE hits. At 64x36 and level 6,
 * 5 of the 14 pixels the finish got wrong were such passing misses and 5
 * more were hits up to 6 footprints behind such a sliver (the DE trace had
 * them right). */
vec2 ft_sdf_near = vec2(1e30, 0.0);

/* A hit test passed at t with value v: on to the interpolated zero
 * crossing. Where the ray is already past it (v < 0: a step crossed it,
 * e.g. into a voxel inside the set), false position between the last
 * sample in front (t_prev, v_prev > 0) and t. Otherwise safe steps (value
 * / the brick's slope bound: never past the crossing) while the crossing
 * extrapolated along the gradient lies further on than Refine Epsilon
 * footprints, then that extrapolation, at most a voxel. The DE's Refine
 * Steps do the same on the estimate: both report the surface, not where
 * the hit test first passed, up to a footprint or more in front of it. */
float ft_sdf_settle(FtRay ray, FtSdfRay r, float t, float v, vec3 gradient, float t_prev, float v_prev,
                    inout FtSdfBrick last)
{
  bool known = true;
  vec3 g;
  if (v <= 0.0 && v_prev > 0.0) {
    for (int j = 0; j < 4; j++) {
      float tm = t_prev + (t - t_prev) * v_prev / (v_prev - v);
      float vm = ft_sdf_value_at(r, tm, last, known, g);
      if (!known) {
        break;
      }
      if (vm > 0.0) {
        t_prev = tm;
        v_prev = vm;
      }
      else {
        t = tm;
        v = vm;
      }
    }
    t = t_prev + (t - t_prev) * v_prev / (v_prev - v);
  }
  else {
    float slope = -dot(gradient, ray.dir);
    for (int j = 0; j < 4 && v > 0.0; j++) {
      if (slope > 0.0 && v < slope * P.resolution.w * ft_footprint(t)) {
        break;
      }
      float step = v / last.bound;
      float vn = ft_sdf_value_at(r, t + step, last, known, g);
      if (!known) {
        break;
      }
      t += step;
      v = vn;
      slope = -dot(g, ray.dir);
    }
    if (v > 0.0 && slope > 0.0) {
      t += min(v / slope, ft_sdf_o.w);
    }
  }
  ft_sdf_value_at(r, t, last, known, gradient);
  float len = length(gradient);
  ft_grid_normal = (known && len > 0.0) ? vec4(gradient / len, 1.0) : vec4(0.0);
  return t;
}
#endif

/* From t, where the DE takes over from the baked grid along the ray (the
 * view distance if the grid proves a miss); grid_steps counts its samples.
 * With the grid as the surface, a ray whose pixel footprint there spans
 * Voxels per Footprint voxels or more samples the grid's values at every
 * step in a stored brick: a value under the hit epsilon is a hit of the
 * grid's (grid_hit 1); otherwise it steps by the further of the distance
 * bound and value / slope bound, each safe from the surface it knows of
 * (the distances only know of voxels that may hold the DE's surface, and
 * step whole across the solid's inside: the values do not). Only a finer
 * footprint, or a brick the grid did not store, is handed to the DE. */
float ft_sdf_march(FtRay ray, float t, inout float grid_steps, inout float grid_hit)
{
  FtSdfBrick last = ft_sdf_no_brick();
  ft_sdf_k = -1;
  ft_sdf_level_at(t);
  FtSdfRay r = ft_sdf_ray(ray);
#ifdef FT_SDF_SURFACE
  float v = 0.0, t_prev = t, v_prev = -1.0;
  vec3 gradient;
  int refined = 0;
  ft_sdf_near = vec2(1e30, 0.0);
#endif
  for (int i = 0; i < P.iparams.x && t < ray.t_max; i++) {
    /* Past the level's reach, on with the next (coarser) level: its own
     * voxel units, and no brick of it visited yet. */
    if (t >= ft_sdf_reach_of(ft_sdf_k) && ft_sdf_level_at(t)) {
      r = ft_sdf_ray(ray);
      last = ft_sdf_no_brick();
    }
    float g = ft_sdf_lower_bound(ray, r, t, last);
#ifdef FT_SDF_SURFACE
    vec3 q = r.o + r.d * t;
    if (last.origin.x >= 0 && ft_sdf_in_box(q) && ft_footprint(t) >= P.sdf_surface.x * ft_sdf_o.w) {
      v = ft_sdf_value_fast(q, last);
      grid_steps += 1.0;
      if (ft_sdf_near.x > 1e29 && v < P.sdf_finish.z * ft_sdf_o.w) {
        ft_sdf_near = vec2(t, ft_sdf_o.w);
      }
      if (v < ft_hit_epsilon(ray.origin + ray.dir * t, t)) {
#ifdef FT_REFINE
        /* Refine Steps, as the DE's (ft_refine): the values underestimate
         * the distance as the DE does (they are the DE's), so in a crevice
         * the test passes long before the surface. A hit once the crossing
         * the last two values extrapolate to lies within Refine Epsilon
         * footprints (or the ray is past it, or out of Refine Steps);
         * until then steps of the value x Step Scale, as the DE's refine
         * steps by the estimate, and a value back above the epsilon is a
         * ray passing by. */
        float ahead = (v_prev > v) ? v * (t - t_prev) / (v_prev - v) : 1e30;
        if (v > 0.0 && ahead >= P.resolution.w * ft_footprint(t) && refined < P.iparams.y) {
          refined++;
          t_prev = t;
          v_prev = v;
          t += v * P.trace.z;
          continue;
        }
#endif
        grid_hit = 1.0;
        break;
      }
      t_prev = t;
      v_prev = v;
      /* value / slope bound is safe within this brick's field alone: it
       * ends at the brick's far side, where the next brick's field may
       * fall faster or the brick may not be stored (a brick whose values
       * all sit at the band has a slope bound near 0, and its step would
       * otherwise leap the rest of the grid). */
      t += max(g, min(v / last.bound, ft_sdf_cell_exit(r, q, vec3(last.b * 8), 8.0) + 0.01 * ft_sdf_o.w));
      continue;
    }
#endif
    if (g <= P.sdf_info.y * ft_sdf_o.w) {
      break;
    }
    t += g;
    grid_steps += 1.0;
  }
#ifdef FT_SDF_SURFACE
  /* Settled after the loop, not in it: a SIMD renderer (llvmpipe) runs
   * every branch of a loop's body for all its lanes. */
  if (grid_hit > 0.5) {
    bool known;
    v = ft_sdf_value_at(r, t, last, known, gradient);
    return ft_sdf_settle(ray, r, t, v, gradient, t_prev, v_prev, last);
  }
  /* Finish with DE: a ray whose values came near the grid's surface
   * without crossing it may be passing a sliver the DE hits (ft_sdf_near). */
  if (P.sdf_finish.x > 0.5 && ft_sdf_near.x < 1e29) {
    t = min(t, max(ft_sdf_near.x - P.sdf_finish.y * ft_sdf_near.y, ray.t_min));
  }
#endif
  return min(t, ray.t_max);
}
#endif

/* The camera ray through a pixel, cut to the fractal's bounding ball
 * (P.bound.x > 0): outside it no point is a hit, so a ray that misses the
 * ball is a miss at once and one that leaves it is done. Without the ball a
 * ray past the Mandelbulb's silhouette takes ~19 DE steps out to the view
 * distance; 70 % of the seed view's pixels do. A missed ball leaves an
 * empty span at the view distance, where a miss ends anyway. */
FtRay ft_trace_ray(vec2 pixel_centre)
{
  FtRay ray = ft_camera_ray(pixel_centre);
  float radius = P.bound.x;
  if (radius > 0.0) {
    /* Through the point nearest the centre: no cancellation between two
     * large squares when the camera is far out. */
    float b = dot(ray.origin, ray.dir);
    vec3 q = ray.origin - b * ray.dir;
    float h2 = radius * radius - dot(q, q);
    if (h2 < 0.0) {
      ray.t_min = ray.t_max;
    }
    else {
      float h = sqrt(h2);
      ray.t_min = max(ray.t_min, -b - h);
      ray.t_max = max(min(ray.t_max, -b + h), ray.t_min);
    }
  }
  return ray;
}

/* A ray's march, as it stands between steps: everything the DE loop
 * carries from one step to the next, so that a compute round can stop a
 * ray after a budget of steps and a later round go on with it exactly
 * (trace_comp.glsl FT_ROUNDS). */
struct FtMarch {
  float t;          /* where the next DE is evaluated */
  float t_last;     /* where the last DE was evaluated: restarting there repeats it exactly */
  float d_prev;     /* the estimate before, and where: the secant's other end */
  float t_prev;
  float steps;      /* DE evaluations of the trace */
  float grid_steps; /* baked-grid samples */
  float status;     /* 0 miss (so far), 1 hit */
  int i;            /* loop index: steps before t_start (a cached ray's) + steps */
  float grid_hit;   /* 1 when the baked grid made the hit (the grid as the surface): no DE step follows */
  float settled;    /* 1 when the hit at t_last is final (Refine Steps or a secant jump ended it): a still
                     * camera's restart there takes it as it is, not one plain step on */
  int refined;      /* -1; Refine Steps under way: the steps it took so far. A round that ends there keeps
                     * the refinement's own state in t (the step on), t_last, t_prev and d_prev */
};


/* t_start < 0: start at the camera (clip start); otherwise a temporal
 * cache's conservative start distance along the ray. steps_before: steps a
 * cached ray already spent reaching t_start (they count against Max Steps,
 * so a reused ray stops where an uncached one would). */
FtMarch ft_march_begin(FtRay ray, float t_start, int steps_before)
{
  FtMarch m;
  m.grid_steps = 0.0;
  m.grid_hit = 0.0;
#ifdef ACCEL_SDF
  /* The seed's hybrid, in two phases: march the baked field while it is
   * further than the hand-over distance, then trace with the DE from there.
   * Kept apart, the DE loop is exactly the one without a grid (in one loop
   * the grid's code slowed every DE step), and a warp runs each phase
   * together. A ray that leaves the surface's neighbourhood again goes on
   * with the DE, cheap and nearly exact far from the surface (going back to
   * the grid was slower on an H100: docs/engineering.md). */
  t_start = ft_sdf_march(ray, max(ray.t_min, t_start), m.grid_steps, m.grid_hit);
#endif
  m.t = max(ray.t_min, t_start);
  m.t_last = m.t;
  m.d_prev = 1e30;
  m.t_prev = m.t;
  m.steps = 0.0;
  m.i = steps_before;
  m.settled = 0.0;
  m.refined = -1;
#if defined(ACCEL_SDF) && defined(FT_SDF_SURFACE)
  if (m.grid_hit > 0.5 && P.sdf_finish.x > 0.5) {
    m.grid_hit = 2.0; /* Finish with DE: ft_march's first state */
  }
#endif
  m.status = min(m.grid_hit, 1.0);
  return m;
}

#ifndef FRACTAL_2D
/* The trace is one loop with one DE evaluation an iteration; a pixel's
 * state says what this iteration's estimate is for. A GPU runs a warp of 32
 * pixels in lockstep: with the refinement, the secant's jump and the SDF
 * finish as loops or calls of their own beside the march, a warp ran each
 * one for its pixels one after another while the others waited, and paid
 * about the sum of its pixels' refinements (H100: Final 6.78 against 1.86 ms
 * on the pillars' default view, ../shared/notes/gpu-machine.md). As states,
 * every lane's estimate is the same instruction stream, whatever it is for,
 * and a warp pays its slowest pixel. The rules, the points evaluated and
 * their order are the nested loops' exactly (tests/test_one_loop.py). */
const int FT_MARCHING = 0;  /* a sphere-tracing step at m.t */
const int FT_REFINING = 1;  /* Refine Steps, below */
const int FT_JUMPING = 2;   /* Secant Finish: the jump to the estimates' extrapolated zero */
const int FT_FINISHING = 3; /* Finish with DE: looking back from the grid's crossing, below */

/* Refine Steps (FT_REFINING): the hit test passed with estimate d at
 * m.t_last. Two things
 * can be going on, and safe steps on tell them apart:
 * - the ray closes in on a surface the estimate underestimates (folds, IFS;
 *   the Hall of Pillars' by 100x in places): the estimate keeps falling.
 *   How far on the surface lies is not the estimate but where the last two
 *   estimates extrapolate to zero (the DE-ratio test): step on until that
 *   is below Refine Epsilon footprints, so the hit lies on the surface, not
 *   several footprints in front of it.
 * - the ray passes an edge within the hit test's reach (the footprint test
 *   is a cone's, taken on a ray): the estimate rises past the hit epsilon
 *   again, and the surface this pixel's centre ray meets lies behind. The
 *   ray is no hit yet: the march goes on from there
 *   (measured: the Mandelbulb's flips against a converged trace at 96x54
 *   fall from 3.8 % to 0.4 %).
 * Only safe steps (the estimate, a lower bound): jumps along the
 * extrapolation passed through pillars thinner than a footprint (5 % of
 * hits behind the surface at 48x27). Each step counts against Max Steps too.
 * Out of Refine Steps, the hit stands.
 * A round (Compact Rays) can pause a refining ray like a marching one: it
 * keeps its steps so far in m.refined, t0 in m.t_last and d0 in m.t.
 */

/* Finish with DE (FT_FINISHING, P.sdf_finish.x 1; ft_march_begin sets
 * m.grid_hit 2 for it): the grid's surface ended the ray at t,
 * and its crossing lies within about a voxel of the DE's surface (the
 * field's error, not the march's: 90 % within 1.4 voxels), so the DE takes
 * over a little before it (P.sdf_finish.y voxels of the level the march
 * ended on, before the crossing or before where the values first came near
 * it, ft_sdf_near) and the ray ends as the DE trace's does, by the same
 * rules. Where that point is inside (a DE of 0 or less), the grid's surface
 * was late: it looks 3 and then 7 times as far back. Looking back wherever
 * the DE there is under the hit epsilon cost 6.8 DE evaluations a pixel at
 * level 9 against 4.6, for the same depths.
 * Tried and dropped: false position on the DE's zero between points before
 * and behind t (the Mandelbulb's DE is positive inside where an orbit stays
 * bounded beyond radius 1, so the zero it finds lies behind the surface:
 * 91.5 % of hits within a footprint against 94.0 % at level 8). */

/* Step the ray until it hits, passes the view distance or runs out of Max
 * Steps (true: the march is over), or until its loop index reaches i_stop
 * (false: go on later from m). */
bool ft_march(FtRay ray, inout FtMarch m, int i_stop)
{
  /* The seed's loop (figure 4.1): add the estimate, then stop when it was
   * below the threshold or the ray has gone past the view distance. */
  int max_steps = P.iparams.x;
  float step_scale = P.trace.z;
  int state = FT_MARCHING;
  /* The refinement's last point and step (FT_REFINING), the march step's
   * point and estimate (kept over a secant jump), the jump. */
  float t0 = 0.0, d0 = 0.0, t_here = 0.0, d = 0.0, tj = 0.0, jump = 0.0;
#ifdef FT_SDF_SURFACE
  /* From the crossing, or where the values first came near the surface
   * before it (ft_sdf_near); k: the look back's 0, 1, 2. */
  vec2 from = vec2(0.0);
  int k = 0;
  if (m.grid_hit > 1.5) {
    state = FT_FINISHING;
    from = (ft_sdf_near.x < m.t) ? ft_sdf_near : vec2(m.t, ft_sdf_o.w);
  }
  else if (m.grid_hit > 0.5) {
    return true;
  }
#endif
#if defined(FT_REFINE)
  if (m.refined >= 0) {
    /* A refinement the last round paused: on with it, then (passing by)
     * with the loop's step after the one whose hit test started it. */
    m.status = 1.0;
    state = FT_REFINING;
    t0 = m.t_last;
    d0 = m.t;
  }
#endif
  /* A start at or past the view distance (the baked grid's miss); after
   * each step the test at the loop's end keeps it so. */
  if (state == FT_MARCHING && m.t >= ray.t_max && m.i <= max_steps && m.i < i_stop) {
    return true;
  }
#ifdef FT_RELAX
  /* Over-relaxation (Keinert et al. 2014): step omega x the estimate while
   * the spheres of the last two points overlap (nothing between them); where
   * they part, go back to the last point's own sphere and plain steps. */
  float omega = P.bound.y;
#endif
  for (;;) {
    /* Where this iteration's estimate is taken. */
    float te = m.t;
    if (state == FT_MARCHING) {
      if (m.i > max_steps || m.i >= i_stop) {
        return m.i > max_steps;
      }
      m.t_last = m.t;
    }
#ifdef FT_REFINE
    else if (state == FT_REFINING) {
      /* Settled: out of Refine Steps (or Max Steps), the extrapolated zero
       * within Refine Epsilon footprints, or no step on (float32 cannot
       * step on, or the next point lies past the view distance: the hit
       * stays where the test passed, so t0 stays below the view distance). */
      bool settled = m.refined >= P.iparams.y || m.i >= max_steps;
      te = t0 + d0;
      if (!settled) {
        float ahead = d0;
        if (m.t_prev >= 0.0) {
          /* An estimate that no longer falls is no approach to a surface:
           * the ray passes a sliver closer than the hit test's cone; step
           * on until the pass-by test or Refine Steps ends it. */
          ahead = (m.d_prev > d0) ? max(d0, d0 * (t0 - m.t_prev) / (m.d_prev - d0)) : 1e30;
        }
        settled = ahead < P.resolution.w * ft_footprint(t0) || te <= t0 || te >= ray.t_max;
      }
      if (settled) {
        m.refined = -1;
        m.t = t0;
        m.t_last = t0;
        m.settled = 1.0;
        return true;
      }
      if (m.i >= i_stop) {
        m.t = d0;
        m.t_last = t0;
        return false;
      }
    }
#endif
#ifdef FT_SECANT
    else if (state == FT_JUMPING) {
      te = tj;
    }
#endif
#ifdef FT_SDF_SURFACE
    else {
      te = max(from.x - P.sdf_finish.y * from.y * float((2 << k) - 1), ray.t_min);
    }
#endif
    vec3 p = ray.origin + ray.dir * te;
    float de = fractal_de(p);
    m.steps += 1.0;

#ifdef FT_REFINE
    if (state == FT_REFINING) {
      m.i++;
      float dn_step = max(de, 0.0) * step_scale;
      if (de >= ft_hit_epsilon(p, te)) {
        /* Passing by: go on marching from this (safe) point, with the
         * loop's step after the one whose hit test started the refinement. */
        m.status = 0.0;
        m.refined = -1;
        m.t_last = te;
        m.t = te + dn_step;
        m.t_prev = te;
#ifdef FT_RELAX
        m.d_prev = dn_step;
#else
        m.d_prev = de;
#endif
        if (m.t >= ray.t_max) {
          return true;
        }
        m.i++;
        state = FT_MARCHING;
        continue;
      }
      m.t_prev = t0;
      m.d_prev = d0;
      t0 = te;
      d0 = dn_step;
      m.refined++;
      continue;
    }
#endif
#ifdef FT_SECANT
    if (state == FT_JUMPING) {
      m.i++;
      if (de < ft_hit_epsilon(p, tj)) {
        m.t = tj;
        m.t_last = tj;
        m.status = 1.0;
        m.settled = 1.0;
        return true;
      }
      if (jump <= (d + de) * step_scale) {
        /* The two spheres overlap: nothing between them, go on from tj. */
        t_here = tj;
        m.t_last = tj;
        d = de;
        m.t = tj + de * step_scale;
      }
      /* else: the jump missed and proves nothing; one estimate wasted. */
      m.t_prev = t_here;
      m.d_prev = d;
      if (m.t >= ray.t_max) {
        return true;
      }
      m.i++;
      state = FT_MARCHING;
      continue;
    }
#endif
#ifdef FT_SDF_SURFACE
    if (state == FT_FINISHING) {
      m.i++;
      if (de > 0.0 || te <= ray.t_min || k == 2) {
        /* A step by the estimate at te is safe; from inside, the march's
         * first test ends the ray where it is. */
        m.grid_hit = 0.0;
        ft_grid_normal = vec4(0.0);
        m.t = te + max(de, 0.0) * step_scale;
        m.t_last = m.t;
        m.t_prev = m.t;
        m.status = 0.0;
        state = FT_MARCHING;
        if (m.t >= ray.t_max && m.i <= max_steps && m.i < i_stop) {
          return true;
        }
      }
      else {
        k++;
      }
      continue;
    }
#endif
    d = de;
    t_here = m.t;
#ifdef FT_RELAX
    if (omega > 1.0 && m.d_prev < 1e30 && d * step_scale + m.d_prev < m.t - m.t_prev) {
      omega = 1.0;
      m.t = m.t_prev + m.d_prev;
      if (m.t >= ray.t_max) {
        return true;
      }
      m.i++;
      continue;
    }
    m.t_prev = m.t;
    m.d_prev = d * step_scale;
    m.t += omega * d * step_scale;
#else
    m.t += d * step_scale;
#endif
    if (d < ft_hit_epsilon(p, m.t)) {
      m.status = 1.0;
      if (m.settled > 0.5) {
        m.t = t_here; /* a still camera's restart at a settled hit: as it was */
        return true;
      }
#ifdef FT_RELAX
      m.t = t_here + d * step_scale; /* the hit as a plain step reports it */
#endif
#ifdef FT_REFINE
      m.refined = 0;
      t0 = m.t_last;
      d0 = max(d, 0.0) * step_scale;
      m.t_prev = -1.0;
      m.d_prev = 0.0;
      state = FT_REFINING;
      continue;
#else
      return true;
#endif
    }
#ifdef FT_SECANT
    /* Compiled in only with Secant Finish on: the plain loop stays lean. */
    if (d < m.d_prev && m.i < max_steps) {
      /* Secant finish. The estimate falls along the ray about linearly
       * near a surface, so where the last two extrapolate to zero is close
       * to the hit, which plain steps reach only geometrically. Aim a little
       * past it (the root is then bracketed) and accept the point only if
       * it passes the same hit test: the plain trace could not have passed
       * a point where the estimate is below epsilon either. The jump is
       * capped so that a surface it stepped over lies within `reach`
       * footprints of the hit reported. */
      jump = 1.05 * d * (t_here - m.t_prev) / (m.d_prev - d);
      if (jump > 2.0 * d * step_scale && jump <= P.shade.w * ft_footprint(t_here)) {
        tj = t_here + jump;
        state = FT_JUMPING;
        continue;
      }
    }
    m.t_prev = t_here;
    m.d_prev = d;
#endif /* FT_SECANT */
    if (m.t >= ray.t_max) {
      return true;
    }
    m.i++;
  }
  return false; /* not reached: every state returns or goes on */
}
#endif

#if !defined(FRACTAL_2D) && defined(FT_REFLECT)
/* The reflected ray, traced with the same loop (ft_march, its rules and
 * Max Steps) from just off the surface (four of the camera ray's hit
 * epsilon) along the mirror direction; its distance from the camera
 * continues the camera ray's (t), so its hit test and Refine Epsilon keep
 * the footprint of the pixel. What it meets is shaded simply: the formula's
 * colour (or the material's) under the ambient light and the suns' diffuse
 * light, unshadowed and unoccluded; a miss sees the background. Its DE
 * evaluations count in the pixel's. */
vec3 ft_reflection(vec3 p, vec3 n, vec3 dir, float hit_eps, float t, inout float spent)
{
  FtRay ray;
  ray.dir = reflect(dir, n);
  ray.origin = p + n * (4.0 * hit_eps) - ray.dir * t;
  ray.t_min = t;
  ray.t_max = t + P.clip.z;
  ray.depth_scale = 1.0;
  ray.depth_offset = 0.0;
  /* Cut to the bounding ball as the camera rays are (ft_trace_ray): a ray
   * leaving it is a miss there, not a march out through the estimate's
   * slow shells (the 1-iteration Mandelbulb's crawls below 1e-3 out to its
   * escape radius: 1000 steps). */
  float radius = P.bound.x;
  if (radius > 0.0) {
    vec3 o = p + n * (4.0 * hit_eps);
    float b = dot(o, ray.dir);
    float h2 = radius * radius - dot(o - b * ray.dir, o - b * ray.dir);
    ray.t_max = (h2 < 0.0) ? t : min(ray.t_max, t + max(-b + sqrt(max(h2, 0.0)), 0.0));
  }
  FtMarch m = ft_march_begin(ray, -1.0, 0);
  ft_march(ray, m, P.iparams.x + 1);
  spent += m.steps;
  if (m.status == 0.0 && m.t >= ray.t_max) {
    return ft_background(ray.dir);
  }
  vec3 q = ray.origin + ray.dir * max(m.t, ray.t_min);
  vec3 nq = ft_normal(q, max(ft_hit_epsilon(q, m.t), 0.5 * ft_footprint(m.t)));
  spent += 4.0;
#ifdef FT_ENV
  vec3 light = ft_env_irradiance(nq);
#else
  vec3 light = P.shade.z * P.sky.rgb;
#endif
  for (int i = 0; i < int(P.lighting.x); i++) {
    light += P.sun_col[i].rgb * max(dot(nq, P.sun_dir[i].xyz), 0.0);
  }
  return ft_albedo(q) * light;
}
#endif

/* A still camera's restart (trace_comp.glsl, REPROJECT): the normal of the
 * hit it restarts at, computed last frame, and that hit's t (w; -1: none). */
vec4 ft_known_normal = vec4(0.0, 0.0, 0.0, -1.0);

/* Whether this march ended on exactly last frame's hit: a settled hit is
 * taken as it was; otherwise one estimate at the restart point passed the
 * hit test and, without Refine Steps, reported the same plain step. Then
 * the normal, a function of the hit point and the epsilon alone (both in
 * the cache's key), is the one computed there last frame. */
bool ft_same_hit_as_before(FtMarch m, float status)
{
  if (ft_known_normal.w < 0.0 || status != 1.0) {
    return false;
  }
  if (m.settled > 0.5 && m.t == ft_known_normal.w) {
    return true;
  }
#ifdef FT_REFINE
  return false;
#else
  return m.steps == 1.0;
#endif
}

/* The pass values of a finished march: status, normal, shading. */
void ft_march_end(FtRay ray, FtMarch m, int steps_before, out vec4 colour, out vec4 geom, out vec4 info)
{
  float t = m.t;
  float status = m.status;
  float steps = m.steps;
  float evaluations = 0.0;
  vec3 normal = vec3(0.0);

#ifdef FRACTAL_2D
  /* One plane, z = 0: no marching. */
  if (abs(ray.dir.z) > 1e-12) {
    float tp = -ray.origin.z / ray.dir.z;
    if (tp >= ray.t_min && tp <= ray.t_max) {
      t = tp;
      status = 1.0;
      vec3 p = ray.origin + ray.dir * t;
      int n = fractal_escape_count(p.xy);
      steps = float(n);
      evaluations = steps;
      normal = vec3(0.0, 0.0, ray.dir.z < 0.0 ? 1.0 : -1.0);
#ifdef FT_GRADIENT
      FtTraps traps = ft_traps(P.trap_point.xyz, P.trap_plane.xyz);
      fractal_orbit(p.xy, traps);
      vec3 albedo = ft_gradient(traps);
#else
      vec3 albedo = fractal_2d_colour(n);
#endif
      colour = vec4(P.imode.x == 2 ? ft_heat(steps) : albedo, 1.0);
    }
  }
#else
  if (status == 0.0 && t < ray.t_max) {
    /* Out of steps (in the DE or the baked grid) short of the view
     * distance: counted as a hit, as the seed did. */
    status = 2.0;
  }
  evaluations = steps;
  if (status > 0.0) {
    /* A DE that is negative inside (the camera in a solid) steps backwards:
     * the hit is at the start, never behind the camera. */
    t = max(t, ray.t_min);
    vec3 p = ray.origin + ray.dir * t;
    /* Normals cost 4 DE evaluations: only when lit or the Normal pass is on. */
    if (P.imode.y == 1) {
#ifdef FT_SDF_SURFACE
      if (m.grid_hit > 0.5 && ft_grid_normal.w > 0.5) {
        normal = ft_grid_normal.xyz;
      }
      else
#endif
      if (ft_same_hit_as_before(m, status)) {
        normal = ft_known_normal.xyz;
      }
      else {
        normal = ft_normal(p, max(ft_hit_epsilon(p, t), 0.5 * ft_footprint(t)));
        evaluations += 4.0;
      }
    }
  }
#endif

  float depth = FT_MISS_DEPTH;
  if (status > 0.0) {
    depth = ray.depth_offset + t * ray.depth_scale;
#ifndef FRACTAL_2D
    vec3 hit_p = ray.origin + ray.dir * t;
    if (P.imode.x == 2) {
      colour = vec4(ft_heat(evaluations), 1.0);
    }
    else {
      vec3 albedo = ft_albedo(hit_p);
      float spent = 0.0;
      colour = vec4(ft_shade(hit_p, ft_hit_epsilon(hit_p, t), t, albedo, normal, ray.dir, depth,
                             float(steps_before) + steps, spent), 1.0);
      evaluations += spent;
    }
#endif
  }
  else {
    colour = vec4(P.imode.x == 2 ? ft_heat(evaluations) : ft_miss(ray.dir, evaluations), 1.0);
    normal = vec3(0.0);
  }
  geom = vec4(normal, depth);
  info = vec4(evaluations, t, status, steps + m.grid_steps);
}

/* A whole trace in one go (fragment entry, temporal cache). */
/* settled_before: a still camera's restart at a hit that was settled (the
 * cache's record, FtMarch.settled); settled: whether this one's is. */
void ft_trace_pixel(FtRay ray, float t_start, int steps_before, float settled_before, out vec4 colour, out vec4 geom,
                    out vec4 info, out float t_last, out float settled)
{
  FtMarch m = ft_march_begin(ray, t_start, steps_before);
  m.settled = settled_before;
#ifndef FRACTAL_2D
  ft_march(ray, m, P.iparams.x + 1);
#endif
  t_last = m.t_last;
  settled = m.settled;
  ft_march_end(ray, m, steps_before, colour, geom, info);
}
#endif
