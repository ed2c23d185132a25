/* The parameter block every trace shader reads (uniform buffer `P`, std140).
 * engine/params.py parses this struct to pack the bytes, so this file is the
 * one definition of the layout: add a field here and fill it there. */
struct FractalParams {
  vec4 eye;        /* xyz: camera position, world (= fractal) space */
  vec4 cam_right;  /* xyz: unit camera right */
  vec4 cam_up;     /* xyz: unit camera up */
  vec4 cam_fwd;    /* xyz: unit view direction (camera -Z) */
  vec4 frustum;    /* xy: camera-plane units per NDC unit; zw: NDC offset (lens shift) */
  vec4 clip;       /* x: near, y: far (view-space z); z: view distance along the ray; w: footprint per pixel (radians persp, world units ortho) */
  vec4 trace;      /* x: absolute hit epsilon, y: epsilon in pixel footprints, z: step scale, w: float32 floor factor */
  vec4 light;      /* xyz: unit direction towards the key light, w: fog density */
  vec4 shade;      /* x: AO strength, y: heat-map steps for full scale, z: ambient, w: secant reach in pixel footprints */
  vec4 resolution; /* xy: image size in pixels (bake: 512 x bricks), z: bake voxel size, w: refine epsilon in pixel footprints */
  vec4 bound;      /* x: radius of a ball about the origin outside which no ray hits (0: none), y: over-relaxation, zw: unused */
  ivec4 iparams;   /* x: max steps, y: refine steps (0: off), z: epsilon mode (0 absolute, 1 pixel), w: 1 if orthographic */
  ivec4 imode;     /* x: shading (0 seed, 1 lit, 2 heat map), y: 1 to compute normals, z: 1 for the secant finish, w: unused */
  /* Lit shading's lights (engine/lighting.py): the scene's Suns or the built-in key light, and the sky. */
  vec4 sun_dir[4]; /* xyz: unit direction towards the sun, w: tan of half its angle (the penumbra) */
  vec4 sun_col[4]; /* rgb: colour x strength */
  vec4 sky;        /* rgb: ambient colour (times Ambient) */
  vec4 background; /* rgb: the misses' colour (the World's), w: 1 to use it, 0 for the built-in gradient */
  vec4 mist;       /* the World's Mist: x start, y 1 / depth, z falloff exponent, w 1 if fog follows it */
  vec4 lighting;   /* x: suns, y: shadow distance, z: AO radius (share of the hit's distance), w: AO strength */
  vec4 sample_jitter; /* this render sample's own offsets (engine/lighting.py occlusion_jitter): x DE Occlusion's taps (0, 1], y its slope tap's [0, 1); zw: unused */
  /* The scene's material (engine/lighting.py material): each term compiled in only when on. */
  vec4 base_colour; /* rgb: Base Colour (Colour: Base Colour), w: unused */
  vec4 specular;    /* x: Specular (F0 = 0.08 x it, as Principled), y: GGX alpha (roughness squared, floored), z: Rim power, w: unused */
  vec4 rim;         /* rgb: Rim colour x strength (fresnel sheen from the sky), w: unused */
  vec4 glow;        /* rgb: Glow colour x strength, w: the DE evaluations for a full glow */
  vec4 emission;    /* rgb: Emission colour x strength */
  vec4 mirror;      /* x: Reflection (the mirror's share facing the camera, rising to 1 at grazing angles), yzw: unused */
  /* The World's Environment Texture (engine/world.py; the images are the samplers ft_env, ft_env_levels). */
  vec4 env;        /* x: 1 if the World lights by its image, y: the specular levels in ft_env_levels, zw: unused */
  vec4 env_sh[9];  /* rgb: its irradiance / pi as 9 spherical harmonics */
  /* Colour gradient (engine/colour.py): which orbit trap, mapped how, through the ColorRamp's samples. */
  vec4 gradient;   /* x: scale, y: offset, z: source (0 point, 1 plane, 2 origin, 3 iterations), w: 1 to repeat */
  vec4 trap_point; /* xyz: the trap point */
  vec4 trap_plane; /* xyz: unit normal of the trap plane through the origin */
  vec4 ramp[64];   /* rgba: the ColorRamp at i / 63 */
  /* Temporal cache: the previous frame's camera and the rule's constants. */
  vec4 prev_eye;   /* xyz: previous camera position, w: its clip start */
  vec4 prev_right;
  vec4 prev_up;
  vec4 prev_fwd;
  vec4 prev_frustum;
  vec4 cache;      /* x: invalidation threshold (relative), y: underestimate factor, z: margin in pixel footprints, w: eye clearance (DE at the camera) */
  ivec4 icache;    /* x: history length (SEED), y: 1 warm / 0 cold frame, z: dilation radius (REPROJECT), w: 1 if the camera did not move */
  /* Baked SDF (acceleration 'SDF'). */
  /* Its levels, finest first (one, or Finer Near the Camera's up to 4): a
   * ray traces level k up to sdf_reach[k] from its origin, then the next. */
  vec4 sdf_level[4];       /* xyz: the level's grid corner, w: its voxel size */
  ivec4 sdf_level_dims[4]; /* xyz: its bricks per axis, w: where its index starts along z in sdf_index */
  vec4 sdf_reach;          /* per level: the ray distance up to which it is traced (the last: beyond any) */
  vec4 sdf_info;   /* x: lipschitz, y: hand-over distance in voxels, z: 1 if the coarsest level holds the whole fractal, w: levels */
  vec4 sdf_surface; /* x: Voxels per Footprint (the grid is the surface where a pixel's footprint spans that many of its voxels), y: the value the surface is at, in voxels, zw: unused */
  vec4 sdf_finish; /* Finish with DE: x 1 on, y how far before the grid's surface the DE takes over, in voxels, z how near a ray passing it is handed over too, in voxels, w: unused */
  /* The formula's parameters, packed from its spec (fractals/__init__.py
   * layout; read through the generated macros, e.g. MANDELBULB_POWER). */
  vec4 formula[64];
};
