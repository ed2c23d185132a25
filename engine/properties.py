"""scene.fractal_tracer: every setting of the engine, one PropertyGroup;
the formulas' parameters are generated from their specs (fractals/).

Ranges are the ones the stability tests render without NaN/Inf; all
properties are animatable (keyframes and drivers), as Blender's are by
default. The names are the scripting API documented in the README.
"""

import bpy
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    FloatVectorProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)

from .. import fractals

ACCELERATION_ITEMS = (
    ('NONE', "None", "Sphere trace every pixel from the camera with the distance estimator"),
    ('TEMPORAL_CACHE', "Temporal Cache", "Start rays where the previous frames found the surface (compute only). "
     "A still camera costs one estimate a pixel; in motion use it with Compact Rays (the MSc flythrough on an "
     "H100: 1.6x faster than no cache; without Compact Rays 1.18x slower)"),
    ('SDF', "Baked SDF", "Step through a baked sparse distance grid (.vdb) far from the surface, then the DE "
     "(0-7 % faster on an H100: bake it to inspect or export the distance field)"),
)

SDF_REGION_ITEMS = (
    ('BOUNDS', "Fractal Bounds", "The Mandelbulb's bounding ball: the whole fractal"),
    ('CAMERA', "Camera View", "What the scene camera sees over the frame range, up to the distance limit"),
    ('OBJECT', "Object Bounds", "The bounds of an object (an Empty's display cube)"),
)

CACHE_MODE_ITEMS = (
    ('SEED', "Distance History", "The MSc report's rule: the last frames' distances per pixel; if they agree, "
     "start at a fraction of their minimum (artefacts under motion, as the report showed)"),
    ('REPROJECT', "Reproject", "Reproject last frame's ray end points into the moving camera, start a margin "
     "before the nearest; pixels the camera could not have seen trace from the camera"),
)

EPSILON_ITEMS = (
    ('ABSOLUTE', "Absolute", "Stop when the distance estimate is below Hit Epsilon (the MSc report's rule)"),
    ('PIXEL', "Pixel Footprint", "Stop when the estimate is below a fraction of the pixel's width at that distance: "
     "no detail smaller than a pixel is resolved"),
)

SHADING_ITEMS = (
    ('SEED', "Step Occlusion", "The MSc report's coloring times step-count ambient occlusion; misses white"),
    ('LIT', "Lit", "The formula's coloring with DE-gradient normals, a key light, ambient occlusion and distance "
     "fog"),
    ('HEATMAP', "Step Heat Map", "DE evaluations per pixel as a heat map"),
)

COLOUR_ITEMS = (
    ('FORMULA', "Formula", "The formula's own coloring"),
    ('TRAP_POINT', "Orbit Trap: Point", "The orbit's nearest approach to the Trap Point, through the gradient"),
    ('TRAP_PLANE', "Orbit Trap: Plane", "The orbit's nearest approach to the plane through the origin normal to "
     "Trap Plane, through the gradient"),
    ('TRAP_ORIGIN', "Orbit Trap: Origin", "The orbit's nearest approach to the origin, through the gradient"),
    ('ITERATIONS', "Iterations", "The share of the iterations the orbit ran before it escaped, through the "
     "gradient (formulas that fold without escaping take the gradient's end)"),
    ('BASE', "Base Color", "One color over the whole surface (Base Color)"),
)

BACKEND_ITEMS = (
    ('COMPUTE', "Compute", "Trace in a compute shader writing the pass images (fast on every GPU)"),
    ('FRAGMENT', "Fragment", "Trace in a full-screen fragment shader (same GLSL; for measurement)"),
)

def _bake_setting_changed():
    # The bake is read here, when the setting changes, never while drawing.
    from ..sync import bakes
    bakes.sync_bakes(bpy.data.scenes)


def apply_reference_rules(settings, fractal=None):
    """The reference termination rules of `fractal` (default: the current
    one), the MSc report's for its formulas: absolute epsilon, full steps, no
    guard or secant, and the spec's TERMINATION. Never the fractal itself."""
    formula = fractals.registry()[fractal or settings.fractal]
    settings.epsilon_mode = 'ABSOLUTE'
    settings.step_scale = 1.0
    settings.float32_guard = False
    settings.secant_finish = False
    settings.refine_steps = 0
    settings.relaxation = 1.0
    for name, value in formula.termination.items():
        setattr(settings, name, value)


def formula_property(reg, formula, param):
    """The bpy property of one formula parameter, from its spec."""
    kw = dict(name=param.label, description=param.description or param.label, default=param.default)
    if param.type == 'ENUM':
        if param.items == 'FORMULAS':
            items = [(f.id, f.label, f.description, 'NONE', fractals.enum_number(f.id, member=True))
                     for f in reg.members()]
        else:
            items = [tuple(i) for i in param.items]
        return EnumProperty(items=items, **kw)
    kw.update(min=param.min, max=param.max)
    if param.soft_min is not None:
        kw["soft_min"] = param.soft_min
    if param.soft_max is not None:
        kw["soft_max"] = param.soft_max
    if param.type == 'INT':
        return IntProperty(**kw)
    if param.type == 'VECTOR':
        return FloatVectorProperty(size=param.size, subtype=param.subtype, **kw)
    return FloatProperty(**kw)


def formula_annotations(reg):
    items = [(f.id, f.label, f.description, 'NONE', fractals.enum_number(f.id)) for f in reg]
    ann = {"fractal": EnumProperty(name="Fractal", items=items,
                                   default=reg.ids()[0], description="The formula drawn: its settings follow")}
    for f in reg:
        for p in f.params:
            ann[f.prop(p)] = formula_property(reg, f, p)
    return ann


class FractalTracerSceneSettings:
    """The engine's own settings (the template register() completes with the
    formulas' parameters and registers as a PropertyGroup)."""

    # The formulas' own properties are added from the registry (register()).

    max_steps: IntProperty(
        name="Max Steps", description="Steps a ray takes before it gives up: raise it where deep "
                                      "crevices come out black",
        default=999, min=1, max=10000)
    hit_epsilon: FloatProperty(
        name="Hit Epsilon", description="Distance under which a ray has hit the surface: smaller "
                                        "shows finer detail, at more steps",
        default=1e-4, min=1e-7, max=1.0, precision=7, step=0.001, unit='LENGTH')
    epsilon_mode: EnumProperty(name="Epsilon", items=EPSILON_ITEMS, default='ABSOLUTE',
                               description="When a ray has hit: under a fixed distance, or under a share of a pixel")
    epsilon_pixels: FloatProperty(
        name="Pixel Fraction", description="With Pixel Footprint epsilon: hit below this fraction of a pixel's width",
        default=0.5, min=0.01, max=8.0)
    float32_guard: BoolProperty(
        name="Float32 Guard", default=True,
        description="Never stop closer than float32 can tell apart: far from the origin a tiny Hit "
                    "Epsilon makes rays stall until Max Steps. Keep on")
    secant_finish: BoolProperty(
        name="Secant Finish", default=False,
        description="Jump to where the last two estimates meet the surface and hit there if the "
                    "estimate agrees: the same hits in fewer steps near a surface")
    relaxation: FloatProperty(
        name="Over-Relaxation", default=1.0, min=1.0, max=1.95,
        description="Take longer steps while it is safe, shorter where it is not: fewer steps to a "
                    "surface, never past it. 1: off. For Hall of Pillars, Menger and Sierpinski")
    refine_steps: IntProperty(
        name="Refine Steps", default=0, min=0, max=256,
        description="After a hit, this many steps at most closer to the true surface, so folds and "
                    "IFS sit on it rather than a few pixels in front. 0: off")
    refine_pixels: FloatProperty(
        name="Refine Epsilon", default=0.02, min=0.001, max=1.0, precision=3,
        description="Refinement stops below this fraction of a pixel's width at that distance")
    secant_reach: FloatProperty(
        name="Secant Reach", default=1.0, min=0.01, max=4.0,
        description="Longest secant jump, in pixel footprints: bounds how far the hit can lie behind a surface "
                    "the jump stepped over")
    step_scale: FloatProperty(
        name="Step Scale", description="Multiplier of each step; below 1 trades speed for safety",
        default=1.0, min=0.05, max=1.0)
    view_distance: FloatProperty(
        name="View Distance", description="Rays that travel this far without a hit show the "
                                          "background",
        default=256.0, min=1e-3, max=1e6, unit='LENGTH')

    shading: EnumProperty(name="Shading", items=SHADING_ITEMS, default='LIT',
                          description="How the surface is shaded: lit by the scene, by step count, or as a heat map")
    ao_strength: FloatProperty(
        name="Ambient Occlusion", description="How much each step a ray takes darkens it: crevices "
                                              "that take many steps come out darker",
        default=1.0, min=0.0, max=100.0, soft_max=20.0)
    light_direction: FloatVectorProperty(
        name="Key Light", description="Direction towards the key light (Lit shading)",
        default=(0.4, 0.8, 0.45), subtype='DIRECTION', size=3)
    ambient: FloatProperty(name="Ambient", default=0.25, min=0.0, max=1.0, subtype='FACTOR',
                           description="Weight of the sky (the World's color, else white) in Lit shading")
    use_world: BoolProperty(
        name="World", default=True,
        description="Take the background and the ambient term's hue from the scene's World (Lit shading); off, "
                    "or without a World: the built-in sky")
    soft_shadows: BoolProperty(
        name="Shadows", default=True,
        description="Shadows from each Sun, marched through the fractal; their softness follows the "
                    "Sun's Angle as render samples add up. Costs up to a second trace a lit pixel")
    de_ao: BoolProperty(
        name="DE Occlusion", default=True,
        description="Ambient occlusion from distance samples along the normal: darkens crevices, "
                    "smooth as samples add up (Lit shading)")
    de_ao_taps: IntProperty(
        name="Occlusion Taps", default=4, min=1, max=64,
        description="DE samples along the normal per render sample, besides the hit and the slope (4: 6 DE "
                    "evaluations a lit pixel); more taps, less noise at few samples, more cost")
    de_ao_radius: FloatProperty(
        name="Occlusion Radius", default=0.02, min=1e-4, max=1.0, precision=3,
        description="How far along the normal occlusion is looked for, as a share of the hit's distance from "
                    "the camera (so it scales with the view)")
    de_ao_strength: FloatProperty(name="Occlusion Strength", default=1.0, min=0.0, max=4.0,
                                  description="How dark DE Occlusion makes crevices (0: none)")
    fog_density: FloatProperty(
        name="Fog Density", description="Distance fog per unit of depth (Lit shading); costs nothing "
                                        "at 0",
        default=0.0, min=0.0, max=100.0, precision=5)
    fog_from_mist: BoolProperty(
        name="Fog from Mist", default=False,
        description="Fog follows the World's Mist settings (Start, Depth, Falloff: World properties), as the Mist "
                    "pass does, instead of Fog Density (Lit shading)")
    colour: EnumProperty(
        name="Color", items=COLOUR_ITEMS, default='FORMULA',
        description="Surface color of the Lit and Step Occlusion shadings: the formula's own, or an orbit trap "
                    "through the gradient")
    gradient: PointerProperty(
        name="Gradient", type=bpy.types.NodeTree,
        poll=lambda self, tree: any(n.bl_idname == 'ShaderNodeValToRGB' for n in tree.nodes),
        description="Node group whose ColorRamp maps the orbit trap to a color (New makes one); none: the "
                    "default gradient")
    trap_point: FloatVectorProperty(name="Trap Point", default=(0.25, 0.25, 0.0), size=3, subtype='TRANSLATION',
                                    description="Point of the point orbit trap, in the formula's coordinates")
    trap_plane: FloatVectorProperty(name="Trap Plane", default=(0.0, 0.0, 1.0), size=3, subtype='DIRECTION',
                                    description="Normal of the plane orbit trap (through the origin)")
    gradient_scale: FloatProperty(name="Scale", default=0.5, min=-1000.0, max=1000.0, soft_min=-10.0,
                                  soft_max=10.0, description="The trap's value is multiplied by this before the "
                                  "gradient")
    gradient_offset: FloatProperty(name="Offset", default=0.0, min=-1000.0, max=1000.0, soft_min=-1.0,
                                   soft_max=1.0, description="Added to the scaled value before the gradient")
    gradient_repeat: BoolProperty(name="Repeat", default=False,
                                  description="Repeat the gradient (values past 1 wrap) instead of holding its ends")
    base_colour: FloatVectorProperty(
        name="Base Color", default=(0.8, 0.8, 0.8), size=3, subtype='COLOR', min=0.0, max=1.0,
        description="Surface color with Color: Base Color")
    use_specular: BoolProperty(
        name="Specular", default=False,
        description="Highlights of the suns (GGX, as Principled's), shadowed with the suns (Lit "
                    "shading); costs nothing when off")
    specular: FloatProperty(
        name="Specular", default=0.5, min=0.0, max=1.0, subtype='FACTOR',
        description="Strength of the highlights: reflectance 0.08 x this facing the camera (0.5: 4 %, "
                    "Principled's default), rising to 1 at grazing angles (fresnel)")
    roughness: FloatProperty(
        name="Roughness", default=0.3, min=0.0, max=1.0, subtype='FACTOR',
        description="0: a small, sharp highlight where the mirror direction meets the sun; 1: spread over the "
                    "surface, no highlight")
    use_rim: BoolProperty(
        name="Rim", default=False,
        description="A sheen of the sky at grazing angles, outlining the shapes (Lit shading); costs "
                    "nothing when off")
    rim_colour: FloatVectorProperty(name="Rim Color", default=(0.8, 0.9, 1.0), size=3, subtype='COLOR',
                                    min=0.0, max=1.0, description="Color of the rim light")
    rim_strength: FloatProperty(name="Rim Strength", default=0.5, min=0.0, max=10.0,
                                description="Brightness of the rim light")
    rim_falloff: FloatProperty(name="Rim Falloff", default=4.0, min=0.5, max=16.0,
                               description="How close to grazing the rim stays: higher, a thinner outline")
    use_glow: BoolProperty(
        name="Glow", default=False,
        description="The classic fractal halo: rays that pass close to the surface or into crevices "
                    "glow, misses included (Lit shading)")
    glow_colour: FloatVectorProperty(name="Glow Color", default=(0.3, 0.6, 1.0), size=3, subtype='COLOR',
                                     min=0.0, max=1.0, description="Color of the glow")
    glow_strength: FloatProperty(name="Glow Strength", default=1.0, min=0.0, max=100.0, soft_max=10.0,
                                 description="Brightness of a full glow")
    glow_steps: FloatProperty(name="Glow Steps", default=100.0, min=1.0, max=10000.0,
                              description="DE evaluations of a ray for a full glow: lower, a wider halo")
    use_emission: BoolProperty(
        name="Emission", default=False,
        description="Light the surface gives off itself, unshadowed (Lit shading); costs nothing when"
                    " off")
    emission_colour: FloatVectorProperty(name="Emission Color", default=(1.0, 0.5, 0.2), size=3,
                                         subtype='COLOR', min=0.0, max=1.0, description="Color of the emission")
    emission_strength: FloatProperty(name="Emission Strength", default=0.2, min=0.0, max=100.0, soft_max=10.0,
                                     description="Brightness of the emission")
    use_reflection: BoolProperty(
        name="Reflection", default=False,
        description="One mirror bounce: what each hit reflects, lit simply (no shadows). Costs up to "
                    "a second trace a pixel (Lit shading)")
    reflection: FloatProperty(
        name="Reflection", default=0.2, min=0.0, max=1.0, subtype='FACTOR',
        description="How much of the mirror image shows facing the camera, rising to all of it at grazing "
                    "angles (fresnel)")
    heatmap_scale: FloatProperty(
        name="Heat Map Scale", description="DE evaluations shown at full heat",
        default=200.0, min=1.0, max=10000.0)

    log_performance: BoolProperty(
        name="Performance Log", default=False, options=set(),
        description="Write a CSV beside the render output: per frame fenced ms, DE evaluations per pixel, acceleration")
    log_warmup: IntProperty(
        name="Warm-up", default=0, min=0, max=1000, options=set(),
        description="Unmeasured traces before the first logged frame of a render job")
    log_reference: BoolProperty(
        name="Compare with Reference", default=False, options=set(),
        description="Also trace every logged frame without acceleration and log the share of pixels "
                    "that differ (the artefact rate). Doubles the cost")
    log_repeats: IntProperty(
        name="Repeats", default=1, min=1, max=1000, options=set(),
        description="Traces per logged frame; the log keeps their median time")
    log_batch: IntProperty(
        name="Frames per Fence", default=1, min=1, max=256, options=set(),
        description="Traces sent back to back before each wait for the GPU: above 1 the log times the"
                    " GPU's own work, without each frame's wait (docs/speed.md)")

    render_samples: IntProperty(
        name="Render Samples", default=16, min=1, max=4096, soft_max=256, options=set(),
        description="Samples per pixel of a final render: rays jittered in the pixel (and across the "
                    "lens with Depth of Field), averaged. Depth, Normal and Steps come from the first")
    viewport_samples: IntProperty(
        name="Viewport Samples", default=16, min=1, max=4096, soft_max=256, options=set(),
        description="Samples the viewport adds up while nothing changes, one a redraw")
    viewport_pixel_size: EnumProperty(
        name="Pixel Size", default='AUTO', options=set(),
        items=(('AUTO', "Automatic", "While the view moves, the largest pixels that keep the last full frame's "
                "time under a 60th of a second; full resolution once still"),
               ('1', "1x", "Always full resolution"), ('2', "2x", "Pixels of 2x2 while the view moves"),
               ('4', "4x", "Pixels of 4x4 while the view moves"), ('8', "8x", "Pixels of 8x8 while the view moves")),
        description="Viewport resolution while the view moves (as BlendLuxCore's); full resolution once it stops")
    acceleration: EnumProperty(name="Acceleration", items=ACCELERATION_ITEMS, default='NONE',
                               description="A faster way to the surface: reuse the last frames, or a baked grid",
                               update=lambda self, context: _bake_setting_changed())
    backend: EnumProperty(name="Trace In", items=BACKEND_ITEMS, default='COMPUTE',
                          description="The kind of shader that traces: Compute, unless comparing the two")
    compact_rays: BoolProperty(
        name="Compact Rays", default=False,
        description="Trace in short rounds, packing the rays still going, so the GPU waits less for "
                    "slow rays: the same image, faster on long traces (Hall of Pillars), slower on "
                    "quick frames")

    sdf_filepath: StringProperty(
        name="SDF File", subtype='FILE_PATH', default="//fractal_sdf.vdb", options=set(),
        description="OpenVDB file the SDF is baked to and traced from",
        update=lambda self, context: _bake_setting_changed())
    sdf_region: EnumProperty(name="Region", items=SDF_REGION_ITEMS, default='BOUNDS', options=set(),
                             description="Which part of space the SDF bake covers")
    sdf_object: PointerProperty(name="Region Object", type=bpy.types.Object, options=set(),
                                description="Object whose bounds are baked (Object Bounds region)")
    sdf_levels: IntProperty(
        name="Octree Levels", default=8, min=4, max=12, options=set(),
        description="Grid resolution: 2^levels voxels along the region's longest side (8: 256, 9: "
                    "512). Above 10 only with Finer Near the Camera")
    sdf_levels_from_camera: BoolProperty(
        name="Levels from Camera", default=False, options=set(),
        description="Choose Octree Levels from the camera: voxels about a pixel wide where it comes "
                    "nearest the fractal, within the GPU Memory Budget")
    sdf_finer_near_camera: BoolProperty(
        name="Finer Near the Camera", default=False, options=set(),
        description="Camera View: fine voxels near the camera's path and coarser ones further out (up"
                    " to 4 levels), so a pixel always spans about Voxels per Footprint voxels")
    sdf_memory_budget: FloatProperty(
        name="GPU Memory Budget", default=2048.0, min=16.0, max=65536.0, options=set(),
        description="Most GPU memory, in MB, that Levels from Camera may give the baked grid (estimated from "
                    "the bricks near the surface at a coarse level)")
    sdf_band: FloatProperty(name="Narrow Band", default=2.0, min=1.0, max=16.0, options=set(),
                            description="Least half width, in voxels, of the band kept around the "
                                        "surface; the bake widens it where the fractal is steep (up "
                                        "to 16)")
    sdf_surface: BoolProperty(
        name="Grid as Surface", default=False, options=set(),
        description="Where a pixel spans enough voxels, the grid's own smooth surface ends the ray: "
                    "no DE there, up to about a voxel off the fractal. Off: the grid only skips empty"
                    " space")
    sdf_voxels_per_footprint: FloatProperty(
        name="Voxels per Footprint", default=1.0, min=0.25, max=64.0, options=set(),
        description="How many voxels a pixel's footprint must span before the grid is the surface there: "
                    "more is more exact (nearer pixels go to the DE), fewer is faster")
    sdf_de_finish: BoolProperty(
        name="Finish with DE", default=True, options=set(),
        description="Near the grid's surface, hand over to the DE to end on the fractal's own "
                    "surface, thin parts included: a few DE steps a pixel for full accuracy")
    sdf_distance_limit: FloatProperty(
        name="Distance Limit", default=50.0, min=1e-3, max=1e5, options=set(), unit='LENGTH',
        description="How far from the camera the Camera View region reaches")
    sdf_visible_only: BoolProperty(
        name="Visible Surface Only", default=False, options=set(),
        description="Camera View: bake only the surface the camera's rays reach over the frame range."
                    " Fewer bricks and finer voxels for the same memory; never wrong, slower where "
                    "rays leave it")

    cache_mode: EnumProperty(name="Cache Mode", items=CACHE_MODE_ITEMS, default='REPROJECT',
                             description="How the Temporal Cache carries the last frames into this one")
    cache_history: IntProperty(
        name="History", description="Frames of ray distances kept per pixel (Distance History mode)",
        default=4, min=1, max=4)
    cache_threshold: FloatProperty(
        name="Invalidation Threshold", description="Trace from the camera again where the kept "
                                                   "distances differ by more than this fraction of "
                                                   "their minimum (Distance History mode)",
        default=1e-4, min=0.0, max=1.0, precision=6, step=0.001)
    cache_underestimate: FloatProperty(
        name="Underestimate", description="Start rays at this fraction of the kept minimum distance "
                                          "(Distance History mode)",
        default=0.9, min=0.0, max=1.0)
    reproject_margin: FloatProperty(
        name="Margin", description="Start this many pixel footprints before the reprojected distance (Reproject)",
        default=2.0, min=0.0, max=1000.0)
    reproject_dilation: IntProperty(
        name="Dilation", description="Take the nearest reprojected distance within this many pixels (Reproject)",
        default=1, min=0, max=4)


_registered = []


def register():
    """Build the settings from the formula registry (the built-in formulas,
    the user's formula folder, $FRACTAL_TRACER_FORMULAS) and attach them."""
    reg = fractals.reload(extra=[user_formula_folder()])
    ann = dict(FractalTracerSceneSettings.__annotations__)
    ann.update(formula_annotations(reg))
    cls = type("FractalTracerSceneSettings", (bpy.types.PropertyGroup,),
               {"__annotations__": ann, "__doc__": FractalTracerSceneSettings.__doc__,
                "__module__": __name__})
    bpy.utils.register_class(cls)
    bpy.types.Scene.fractal_tracer = PointerProperty(
        name="Fractal Tracer", description="Fractal Tracer render settings", type=cls)
    _registered.append(cls)


def unregister():
    del bpy.types.Scene.fractal_tracer
    while _registered:
        bpy.utils.unregister_class(_registered.pop())


def user_formula_folder():
    """<extension user folder>/formulas: the user's own formula pairs."""
    try:
        return bpy.utils.extension_path_user(__package__.rsplit(".", 1)[0], path="formulas", create=False)
    except (ValueError, AttributeError):
        return ""  # not installed as an extension (no user folder)


classes = ()
