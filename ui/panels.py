"""Render Properties panels, and the built-in panels the engine opts into."""

import os

import bpy
from bl_operators.presets import AddPresetBase
from bl_ui.utils import PresetPanel

from .. import compat, fractals
from ..sync import gradient

ENGINE = 'FRACTAL_TRACER'
PRESET_SUBDIR = os.path.join("fractal_tracer", "quality")
SAMPLING_SUBDIR = os.path.join("fractal_tracer", "sampling")
# Presets shipped with the extension (Draft, Preview, Final, Reference, MSc Report).
# The MSc report's termination rules (4 DE iterations, 1e-4): kept for
# measurement, out of the artist's menu.
REPORT_PRESET = "MSc Report"
SHIPPED_SAMPLING = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "presets", "sampling")
SHIPPED_PRESETS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "presets", "quality")

# Built-in panels that apply to this engine (format, output, colour
# management, camera data, view layer); everything else stays hidden.
BUILTIN_PANEL_PREFIXES = (
    "RENDER_PT_format", "RENDER_PT_frame_range", "RENDER_PT_time_stretching", "RENDER_PT_output",
    "RENDER_PT_encoding", "RENDER_PT_color_management", "RENDER_PT_stamp", "RENDER_PT_post_processing",
    "DATA_PT_context_camera", "DATA_PT_lens", "DATA_PT_camera", "DATA_PT_camera_display",
    "DATA_PT_camera_safe_areas", "DATA_PT_custom_props_camera",
)
# Exact names: their sub-panels (passes, light groups) belong to other engines.
# The World's Mist settings drive the Mist pass and Fog from Mist (EEVEE's
# panel draws exactly them); its Surface panel draws the World's node tree
# from the World Output's Surface, as Cycles' does (Background, Environment
# Texture and their inputs: what sync/lights.py and sync/world.py read).
BUILTIN_PANEL_NAMES = {"VIEWLAYER_PT_layer", "WORLD_PT_context_world", "EEVEE_WORLD_PT_mist",
                      "EEVEE_WORLD_PT_surface", "DATA_PT_context_light"}


def builtin_panels():
    out = []
    for panel in bpy.types.Panel.__subclasses__():
        engines = getattr(panel, "COMPAT_ENGINES", None)
        name = getattr(panel, "bl_idname", None) or panel.__name__
        if isinstance(engines, set) and (name.startswith(BUILTIN_PANEL_PREFIXES) or name in BUILTIN_PANEL_NAMES):
            out.append(panel)
    return out


class FractalTracerPanel:
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = "render"
    COMPAT_ENGINES = {ENGINE}

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES


class RENDER_PT_fractal_tracer_fractal(FractalTracerPanel, bpy.types.Panel):
    bl_label = "Fractal"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.fractal_tracer
        from . import browser
        browser.draw(layout, context)
        layout.prop(s, "fractal")
        reg = fractals.registry()
        formula = reg.of(s)
        # The spec's parameters under their groups; a hybrid's members after it.
        for f in reg.uses(formula):
            if formula.members and f is not formula:
                if f.id not in {getattr(s, formula.prop(p)) for p in formula.params if p.type == 'ENUM'}:
                    continue
                layout.label(text=f.label)
            groups = []
            for p in f.params:
                if p.group not in groups:
                    groups.append(p.group)
            for group in groups:
                col = layout.column(heading=group if len(groups) > 1 else "", align=True)
                for p in f.params:
                    if p.group == group:
                        col.prop(s, f.prop(p))
        layout.menu("FRACTAL_TRACER_MT_gallery", icon='CAMERA_DATA')


def _gallery_entry(layout, key):
    """A gallery view's menu entry: camera, parameters and the view's look
    (its light, fog or glow); the artist's own Quality stays (the operator's
    Redo panel offers the view's rules)."""
    from . import gallery
    op = layout.operator("fractal_tracer.gallery_view", text=gallery.label(key))
    op.view = key
    op.termination = False
    op.look = True


class FRACTAL_TRACER_MT_gallery(bpy.types.Menu):
    """Every formula's views: camera and parameters"""
    bl_label = "Gallery"

    def draw(self, context):
        layout = self.layout
        for f in fractals.registry():
            keys = [k for k, v in zip(f.view_keys(), f.views) if not v.get("report")]
            if not keys:
                continue
            layout.label(text=f.label)
            for key in keys:
                _gallery_entry(layout, key)
        layout.separator()
        layout.menu("FRACTAL_TRACER_MT_gallery_report")


class FRACTAL_TRACER_MT_gallery_report(bpy.types.Menu):
    """The MSc report's views of the Mandelbulb and the Hall of Pillars"""
    bl_label = "MSc Report Views"

    def draw(self, context):
        layout = self.layout
        for f in fractals.registry():
            for key, v in zip(f.view_keys(), f.views):
                if v.get("report"):
                    _gallery_entry(layout, key)


class FRACTAL_TRACER_MT_quality_presets(bpy.types.Menu):
    bl_label = "Quality Presets"
    preset_subdir = PRESET_SUBDIR
    preset_operator = "script.execute_preset"

    def draw(self, context):
        # The shipped presets first, then the user's own (saved with +); the
        # MSc report's rules only with Developer Extras (the Debug panel's).
        paths = [SHIPPED_PRESETS] + bpy.utils.preset_paths(PRESET_SUBDIR)
        report = context.preferences.view.show_developer_ui
        self.path_menu(paths, self.preset_operator, props_default={"menu_idname": self.bl_idname},
                       filter_ext=lambda ext: ext.lower() == ".py",
                       filter_path=lambda name: report or name != REPORT_PRESET + ".py")


class FRACTAL_TRACER_OT_quality_preset_add(AddPresetBase, bpy.types.Operator):
    """Save the quality settings as a preset"""
    bl_idname = "fractal_tracer.quality_preset_add"
    bl_label = "Add Quality Preset"
    preset_menu = "FRACTAL_TRACER_MT_quality_presets"
    preset_subdir = PRESET_SUBDIR
    preset_defines = ["s = bpy.context.scene.fractal_tracer"]
    preset_values = ["s.epsilon_mode", "s.hit_epsilon", "s.epsilon_pixels", "s.max_steps", "s.step_scale",
                     "s.view_distance", "s.float32_guard", "s.secant_finish", "s.secant_reach",
                     "s.refine_steps", "s.refine_pixels", "s.relaxation"]


class FRACTAL_TRACER_PT_sampling_presets(PresetPanel, bpy.types.Panel):
    """Viewport and Render samples together, as Cycles' Sampling presets"""
    bl_label = "Sampling Presets"
    preset_subdir = SAMPLING_SUBDIR
    preset_operator = "script.execute_preset"
    preset_add_operator = "fractal_tracer.sampling_preset_add"
    COMPAT_ENGINES = {ENGINE}

    def draw(self, context):
        layout = self.layout
        layout.emboss = 'PULLDOWN_MENU'
        layout.operator_context = 'EXEC_DEFAULT'
        # The shipped presets, then the user's own (saved with +), as the Quality menu lists them.
        self.path_menu([SHIPPED_SAMPLING] + bpy.utils.preset_paths(SAMPLING_SUBDIR), self.preset_operator,
                       props_default={"menu_idname": type(self).__name__},
                       filter_ext=lambda ext: ext.lower() == ".py", add_operator=self.preset_add_operator)


class FRACTAL_TRACER_OT_sampling_preset_add(AddPresetBase, bpy.types.Operator):
    """Save the viewport and render samples as a preset"""
    bl_idname = "fractal_tracer.sampling_preset_add"
    bl_label = "Add Sampling Preset"
    preset_menu = "FRACTAL_TRACER_PT_sampling_presets"
    preset_subdir = SAMPLING_SUBDIR
    preset_defines = ["s = bpy.context.scene.fractal_tracer"]
    preset_values = ["s.viewport_samples", "s.render_samples"]


class RENDER_PT_fractal_tracer_sampling(FractalTracerPanel, bpy.types.Panel):
    bl_label = "Sampling"

    def draw_header_preset(self, context):
        FRACTAL_TRACER_PT_sampling_presets.draw_panel_header(self.layout)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.fractal_tracer
        col = layout.column(align=True)
        col.prop(s, "viewport_samples", text="Viewport")
        col.prop(s, "render_samples", text="Render")


class RENDER_PT_fractal_tracer_quality(FractalTracerPanel, bpy.types.Panel):
    """What an artist trades for speed: how fine the detail, how far and how
    long a ray looks (the termination rules' inner knobs: Advanced)."""
    bl_label = "Quality"

    def draw_header_preset(self, context):
        row = self.layout.row(align=True)
        row.menu("FRACTAL_TRACER_MT_quality_presets", text=FRACTAL_TRACER_MT_quality_presets.bl_label)
        row.operator("fractal_tracer.quality_preset_add", text="", icon='ADD')
        row.operator("fractal_tracer.quality_preset_add", text="", icon='REMOVE').remove_active = True

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.fractal_tracer
        layout.prop(s, "epsilon_mode", text="Detail")
        if s.epsilon_mode == 'ABSOLUTE':
            layout.prop(s, "hit_epsilon")
        else:
            layout.prop(s, "epsilon_pixels")
        layout.prop(s, "max_steps")
        layout.prop(s, "view_distance")


class RENDER_PT_fractal_tracer_advanced(FractalTracerPanel, bpy.types.Panel):
    """The termination rules' inner knobs, closed: the presets set them."""
    bl_label = "Advanced"
    bl_parent_id = "RENDER_PT_fractal_tracer_quality"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.fractal_tracer
        layout.prop(s, "step_scale")
        layout.prop(s, "float32_guard")
        row = layout.row(heading="Secant Finish")
        row.prop(s, "secant_finish", text="")
        sub = row.row()
        sub.active = s.secant_finish
        sub.prop(s, "secant_reach", text="Reach")
        row = layout.row()
        row.active = not s.secant_finish and not s.compact_rays and fractals.registry().of(s).signed_de
        row.prop(s, "relaxation")
        row = layout.row(heading="Refine Hits")
        row.prop(s, "refine_steps", text="Steps")
        sub = row.row()
        sub.active = s.refine_steps > 0
        sub.prop(s, "refine_pixels", text="Epsilon")


class RENDER_PT_fractal_tracer_performance(FractalTracerPanel, bpy.types.Panel):
    """How the frame is traced: the same picture, faster (Cycles' Performance)."""
    bl_label = "Performance"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.fractal_tracer
        layout.prop(s, "viewport_pixel_size")
        layout.prop(s, "acceleration")
        if s.acceleration == 'TEMPORAL_CACHE':
            col = layout.column()
            col.prop(s, "cache_mode")
            if s.cache_mode == 'SEED':
                col.prop(s, "cache_history")
                col.prop(s, "cache_threshold")
                col.prop(s, "cache_underestimate")
            else:
                col.prop(s, "reproject_margin")
                col.prop(s, "reproject_dilation")
            if not s.compact_rays:
                col.label(text="In motion, turn on Compact Rays with the cache", icon='INFO')
        row = layout.row()
        row.active = s.backend == 'COMPUTE' and (s.acceleration != 'TEMPORAL_CACHE' or s.cache_mode == 'REPROJECT')
        row.prop(s, "compact_rays")


class RENDER_PT_fractal_tracer_motion_blur(FractalTracerPanel, bpy.types.Panel):
    """Blender's own Motion Blur switch and shutter: each render sample sees
    the scene at its own time within the shutter."""
    bl_label = "Motion Blur"
    bl_options = {'DEFAULT_CLOSED'}

    def draw_header(self, context):
        self.layout.prop(context.scene.render, "use_motion_blur", text="")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        r = context.scene.render
        layout.active = r.use_motion_blur
        layout.prop(r, "motion_blur_position", text="Position")
        layout.prop(r, "motion_blur_shutter")
        if context.scene.fractal_tracer.render_samples < 2:
            layout.label(text="Needs Render Samples above 1 (Sampling)", icon='INFO')


class RENDER_PT_fractal_tracer_debug(FractalTracerPanel, bpy.types.Panel):
    """For measuring the engine, shown with Developer Extras on (Preferences >
    Interface): what no picture needs."""
    bl_label = "Debug"
    bl_options = {'DEFAULT_CLOSED'}

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES and context.preferences.view.show_developer_ui

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.fractal_tracer
        layout.prop(s, "backend")
        layout.operator("fractal_tracer.reference_rules", icon='FILE_REFRESH')
        op = layout.operator("script.execute_preset", text="MSc Report Rules", icon='PRESET')
        op.filepath = os.path.join(SHIPPED_PRESETS, REPORT_PRESET + ".py")
        op.menu_idname = FRACTAL_TRACER_MT_quality_presets.__name__


class RENDER_PT_fractal_tracer_sdf(FractalTracerPanel, bpy.types.Panel):
    bl_label = "Baked SDF"
    bl_parent_id = "RENDER_PT_fractal_tracer_performance"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.fractal_tracer
        layout.prop(s, "sdf_filepath")
        layout.prop(s, "sdf_region")
        if s.sdf_region == 'OBJECT':
            layout.prop(s, "sdf_object")
        elif s.sdf_region == 'CAMERA':
            layout.prop(s, "sdf_distance_limit")
            layout.prop(s, "sdf_visible_only")
            layout.prop(s, "sdf_finer_near_camera")
        layout.prop(s, "sdf_levels_from_camera")
        if s.sdf_levels_from_camera:
            layout.prop(s, "sdf_memory_budget")
        else:
            layout.prop(s, "sdf_levels")
        layout.prop(s, "sdf_band")
        layout.prop(s, "sdf_surface")
        col = layout.column()
        col.active = s.sdf_surface
        col.prop(s, "sdf_voxels_per_footprint")
        col.prop(s, "sdf_de_finish")
        missing = compat.openvdb_missing_reason()
        row = layout.row()
        row.enabled = missing is None
        row.operator("fractal_tracer.bake_sdf", icon='VOLUME_DATA')
        row.operator("fractal_tracer.load_sdf", icon='FILE_FOLDER')
        if missing:
            # Said before the user tries, not as a traceback after.
            layout.label(text="Unavailable: " + missing, icon='ERROR')
        if s.acceleration == 'SDF':
            from ..sdf import grid
            # What was read when the setting changed: no file I/O in draw().
            entry = grid.stored(bpy.path.abspath(s.sdf_filepath))
            if entry is None:
                reason = "not loaded (Load SDF or Bake SDF)"
            else:
                reason = entry.error or grid.stale_reason(entry.meta, s)
            if reason:
                layout.label(text="Not used: " + reason, icon='ERROR')


def draw_colour(layout, s):
    """Color: the formula's, or a trap through the gradient's ColorRamp."""
    layout.prop(s, "colour")
    if s.colour == 'BASE':
        layout.prop(s, "base_colour")
    if s.colour in ('FORMULA', 'BASE'):
        return
    col = layout.column()
    col.template_ID(s, "gradient", new="fractal_tracer.new_gradient")
    node = gradient.ramp_node(s.gradient)
    if node is not None:
        col.template_color_ramp(node, "color_ramp", expand=True)
    else:
        col.label(text="Default gradient (New makes one to edit)", icon='INFO')
    if s.colour == 'TRAP_POINT':
        col.prop(s, "trap_point")
    elif s.colour == 'TRAP_PLANE':
        col.prop(s, "trap_plane")
    sub = col.column(align=True)
    sub.prop(s, "gradient_scale")
    sub.prop(s, "gradient_offset")
    col.prop(s, "gradient_repeat")


class RENDER_PT_fractal_tracer_shading(FractalTracerPanel, bpy.types.Panel):
    bl_label = "Shading"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.fractal_tracer
        layout.prop(s, "shading")
        if s.shading == 'HEATMAP':
            layout.prop(s, "heatmap_scale")
        elif s.shading == 'SEED':
            layout.prop(s, "ao_strength")


class _ShadingPart(FractalTracerPanel):
    """A sub-panel of Shading; `lit`: shown in Lit shading only."""
    bl_parent_id = "RENDER_PT_fractal_tracer_shading"
    lit = True

    @classmethod
    def poll(cls, context):
        if context.engine not in cls.COMPAT_ENGINES:
            return False
        shading = context.scene.fractal_tracer.shading
        return shading == 'LIT' if cls.lit else shading != 'HEATMAP'


class _SwitchedPart(_ShadingPart):
    """A Lit term with its switch in the header (off: compiled out of the
    shader) and its settings below, greyed out while it is off."""
    bl_options = {'DEFAULT_CLOSED'}
    switch = ""
    rows = ()

    def draw_header(self, context):
        self.layout.prop(context.scene.fractal_tracer, self.switch, text="")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.fractal_tracer
        layout.active = getattr(s, self.switch)
        col = layout.column(align=True)
        for name, text in self.rows:
            col.prop(s, name, text=text)


class RENDER_PT_fractal_tracer_colour(_ShadingPart, bpy.types.Panel):
    bl_label = "Color"
    lit = False

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        draw_colour(layout, context.scene.fractal_tracer)


class RENDER_PT_fractal_tracer_lighting(_ShadingPart, bpy.types.Panel):
    bl_label = "Lighting"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.fractal_tracer
        col = layout.column()
        # The scene's Sun lights, where it has any, replace the key light.
        col.active = not any(ob.type == 'LIGHT' and ob.data.type == 'SUN' for ob in context.scene.objects)
        col.prop(s, "light_direction")
        layout.prop(s, "ambient")
        layout.prop(s, "use_world")
        layout.prop(s, "ao_strength", text="Step Occlusion")


class RENDER_PT_fractal_tracer_occlusion(_SwitchedPart, bpy.types.Panel):
    bl_label = "Ambient Occlusion"
    switch = "de_ao"
    rows = (("de_ao_radius", "Radius"), ("de_ao_strength", "Strength"), ("de_ao_taps", "Taps"))


class RENDER_PT_fractal_tracer_shadows(_SwitchedPart, bpy.types.Panel):
    bl_label = "Shadows"
    switch = "soft_shadows"
    rows = ()

    def draw(self, context):
        self.layout.label(text="Soft, from each Sun's Angle (Light tab)")


class RENDER_PT_fractal_tracer_specular(_SwitchedPart, bpy.types.Panel):
    bl_label = "Specular"
    switch = "use_specular"
    rows = (("specular", "Specular"), ("roughness", "Roughness"))


class RENDER_PT_fractal_tracer_rim(_SwitchedPart, bpy.types.Panel):
    bl_label = "Rim"
    switch = "use_rim"
    rows = (("rim_colour", "Color"), ("rim_strength", "Strength"), ("rim_falloff", "Falloff"))


class RENDER_PT_fractal_tracer_glow(_SwitchedPart, bpy.types.Panel):
    bl_label = "Glow"
    switch = "use_glow"
    rows = (("glow_colour", "Color"), ("glow_strength", "Strength"), ("glow_steps", "Steps"))


class RENDER_PT_fractal_tracer_emission(_SwitchedPart, bpy.types.Panel):
    bl_label = "Emission"
    switch = "use_emission"
    rows = (("emission_colour", "Color"), ("emission_strength", "Strength"))


class RENDER_PT_fractal_tracer_reflection(_SwitchedPart, bpy.types.Panel):
    bl_label = "Reflection"
    switch = "use_reflection"
    rows = (("reflection", "Amount"),)


class RENDER_PT_fractal_tracer_fog(_ShadingPart, bpy.types.Panel):
    bl_label = "Fog"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.fractal_tracer
        col = layout.column()
        col.active = not s.fog_from_mist
        col.prop(s, "fog_density")
        layout.prop(s, "fog_from_mist")


class RENDER_PT_fractal_tracer_log(FractalTracerPanel, bpy.types.Panel):
    bl_label = "Performance Log"
    bl_context = "output"
    bl_options = {'DEFAULT_CLOSED'}

    def draw_header(self, context):
        self.layout.prop(context.scene.fractal_tracer, "log_performance", text="")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.fractal_tracer
        layout.active = s.log_performance
        layout.prop(s, "log_warmup")
        layout.prop(s, "log_repeats")
        layout.prop(s, "log_batch")
        layout.prop(s, "log_reference")


class RENDER_PT_fractal_tracer_animation(FractalTracerPanel, bpy.types.Panel):
    bl_label = "Animation"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        layout.operator_menu_enum("fractal_tracer.seed_animation", "animation", text="MSc Report Animation")
        layout.operator("fractal_tracer.clear_camera_path", icon='CON_DISTLIMIT')


class DATA_PT_fractal_tracer_light(FractalTracerPanel, bpy.types.Panel):
    """The Light tab: what Lit shading reads of a light (pipeline/lighting.py):
    a Sun's color, strength and angle; other lights are said to be unused."""
    bl_label = "Light"
    bl_context = "data"

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES and context.light is not None

    def draw(self, context):
        layout = self.layout
        light = context.light
        layout.row().prop(light, "type", expand=True)
        layout.use_property_split = True
        if light.type != 'SUN':
            layout.label(text="Fractal Tracer lights with Sun lights only: this one is not used", icon='INFO')
            return
        col = layout.column()
        col.prop(light, "color")
        col.prop(light, "energy", text="Strength")
        col.prop(light, "angle")
        if context.scene.fractal_tracer.shading != 'LIT':
            layout.label(text="Lights show in Lit shading (Shading panel)", icon='INFO')


class VIEWLAYER_PT_fractal_tracer_passes(FractalTracerPanel, bpy.types.Panel):
    bl_label = "Passes"
    bl_context = "view_layer"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        vl = context.view_layer
        layout.prop(vl, "use_pass_z")
        layout.prop(vl, "use_pass_mist")
        layout.prop(vl, "use_pass_normal")
        layout.prop(vl, "use_pass_ambient_occlusion", text="Ambient Occlusion")
        if hasattr(vl, "use_pass_shadow"):
            layout.prop(vl, "use_pass_shadow")
        layout.label(text="Combined and Steps (DE evaluations) are always written", icon='INFO')


classes = (
    FRACTAL_TRACER_MT_gallery,
    FRACTAL_TRACER_MT_gallery_report,
    FRACTAL_TRACER_MT_quality_presets,
    FRACTAL_TRACER_OT_quality_preset_add,
    FRACTAL_TRACER_PT_sampling_presets,
    FRACTAL_TRACER_OT_sampling_preset_add,
    RENDER_PT_fractal_tracer_fractal,
    RENDER_PT_fractal_tracer_sampling,
    RENDER_PT_fractal_tracer_quality,
    RENDER_PT_fractal_tracer_advanced,
    RENDER_PT_fractal_tracer_performance,
    RENDER_PT_fractal_tracer_sdf,
    RENDER_PT_fractal_tracer_motion_blur,
    RENDER_PT_fractal_tracer_shading,
    RENDER_PT_fractal_tracer_colour,
    RENDER_PT_fractal_tracer_lighting,
    RENDER_PT_fractal_tracer_occlusion,
    RENDER_PT_fractal_tracer_shadows,
    RENDER_PT_fractal_tracer_specular,
    RENDER_PT_fractal_tracer_rim,
    RENDER_PT_fractal_tracer_glow,
    RENDER_PT_fractal_tracer_emission,
    RENDER_PT_fractal_tracer_reflection,
    RENDER_PT_fractal_tracer_fog,
    RENDER_PT_fractal_tracer_animation,
    RENDER_PT_fractal_tracer_log,
    RENDER_PT_fractal_tracer_debug,
    DATA_PT_fractal_tracer_light,
    VIEWLAYER_PT_fractal_tracer_passes,
)


def draw_view_menu(self, context):
    if context.engine == ENGINE:
        self.layout.separator()
        self.layout.operator("fractal_tracer.fly", icon='VIEW_CAMERA')
        self.layout.operator("fractal_tracer.key_current_view", icon='KEY_HLT')


def register():
    for panel in builtin_panels():
        panel.COMPAT_ENGINES.add(ENGINE)
    bpy.types.VIEW3D_MT_view.append(draw_view_menu)


def unregister():
    bpy.types.VIEW3D_MT_view.remove(draw_view_menu)
    for panel in builtin_panels():
        panel.COMPAT_ENGINES.discard(ENGINE)
