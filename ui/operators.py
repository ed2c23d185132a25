"""Operators: gallery views, the colour gradient, reference rules, the MSc report's animations,
camera keys and clearance, SDF bake and load."""

import os

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from .. import fractals
from ..engine import properties
from ..sync import gradient
from . import animation, gallery


_ITEMS = []  # (registry, its items): each entry holds its registry, never an id() that could repeat


def _gallery_items(self, context):
    # Blender keeps only pointers to these strings: hold them for as long as
    # the add-on runs (a reload of the formulas makes a new registry).
    reg = fractals.registry()
    for held, items in _ITEMS:
        if held is reg:
            return items
    items = [(key, gallery.label(key), "%s, view %s" % (gallery.view(key)[1], key))
             for key, _f, _e, _fr in gallery.views()]
    _ITEMS.append((reg, items))
    return items


class FRACTAL_TRACER_OT_gallery_view(bpy.types.Operator):
    """Put the scene camera at a formula's reference view, with its parameters"""
    bl_idname = "fractal_tracer.gallery_view"
    bl_label = "Gallery View"
    bl_options = {'REGISTER', 'UNDO'}

    view: EnumProperty(name="View", items=_gallery_items)
    # On for scripts (the view as it was made); the Gallery menu turns it
    # off, so an artist's own Quality stays unless they tick it.
    termination: BoolProperty(
        name="View's Quality", default=True,
        description="Also set the view's termination rules (Max Steps, Detail, View Distance), as it was made")
    # Off for scripts (their renders as before); the Gallery menu turns it on.
    look: BoolProperty(name="View's Look", default=False,
                       description="Also set the view's look: the light, fog or glow its picture was made with")
    resolution: BoolProperty(name="Report Resolution", default=False,
                             description="Also set the render resolution to the MSc report's 1280x720 at 100%")

    def execute(self, context):
        scene = context.scene
        try:
            formula, v = fractals.registry().view(self.view)
        except KeyError as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        cam_ob = scene.camera
        if cam_ob is None or cam_ob.type != 'CAMERA':
            cam_ob = bpy.data.objects.new("Gallery Camera", bpy.data.cameras.new("Gallery Camera"))
            scene.collection.objects.link(cam_ob)
            scene.camera = cam_ob
        cam_ob.matrix_world = gallery.look_matrix(v["eye"], v["front"], v.get("up", (0.0, 1.0, 0.0)))
        gallery.apply_camera_model(cam_ob.data, formula.id)
        settings = scene.fractal_tracer
        gallery.set_formula(settings, formula.id, v.get("parameters"))
        if self.termination:
            properties.apply_reference_rules(settings, formula.id)
        if self.look:
            gallery.apply_look(settings, v)
        if self.resolution:
            w, h = gallery.load()["camera"]["resolution"]
            scene.render.resolution_x, scene.render.resolution_y = w, h
            scene.render.resolution_percentage = 100
        self.report({'INFO'}, "Camera at %s" % gallery.label(self.view))
        return {'FINISHED'}


class FRACTAL_TRACER_OT_reference_rules(bpy.types.Operator):
    """Set the current formula's reference termination rules (the MSc report's for its formulas: 999 steps, absolute epsilon 1e-4, its view distance)"""
    bl_idname = "fractal_tracer.reference_rules"
    bl_label = "Reference Rules"
    bl_options = {'REGISTER', 'UNDO'}

    preset: StringProperty(
        name="Preset", default="", options={'HIDDEN', 'SKIP_SAVE'},
        description="Called by a quality preset of this name: set the rules only if the formula takes its "
                    "reference rules for it (the Mandelbulb's Preview and Final), with the Float32 Guard on")

    def execute(self, context):
        s = context.scene.fractal_tracer
        if not self.preset:
            properties.apply_reference_rules(s)
        elif self.preset in fractals.registry().of(s).reference_presets:
            properties.apply_reference_rules(s)
            s.float32_guard = True
        return {'FINISHED'}


class FRACTAL_TRACER_OT_seed_animation(bpy.types.Operator):
    """Write one of the MSc report's animations as keyframes from the scene's start frame"""
    bl_idname = "fractal_tracer.seed_animation"
    bl_label = "MSc Report Animation"
    bl_options = {'REGISTER', 'UNDO'}

    animation: EnumProperty(name="Animation", items=(
        ('MANDELBULB_PARAMETER', "Mandelbulb Power Sweep", "Power 10 -> 16 -> 4 -> 10 over 8000 frames"),
        ('PILLARS_PARAMETER', "Hall of Pillars Fold Sweep", "Fold 2.0 -> 2.4 -> 1.6 -> 2.0 over 8000 frames"),
        ('FLYTHROUGH', "Hall of Pillars Flythrough", "The MSc report's 25-key camera flight, 11300 frames"),
        ('ARTEFACT_SLIDE', "Artefact Slide", "The slow sideways slide that shows temporal-cache artefacts"),
    ))
    time_scale: FloatProperty(
        name="Time Scale", default=1.0, min=0.001, max=100.0,
        description="Multiply key frame numbers (0.1 makes a ten times shorter preview)")

    def execute(self, context):
        scene = context.scene
        try:
            if self.animation == 'MANDELBULB_PARAMETER':
                last = animation.key_parameter_animation(scene, 'MANDELBULB', self.time_scale)
            elif self.animation == 'PILLARS_PARAMETER':
                last = animation.key_parameter_animation(scene, 'HALL_OF_PILLARS', self.time_scale)
            elif self.animation == 'FLYTHROUGH':
                last = animation.key_camera_path(scene, "hall_of_pillars_flythrough", self.time_scale)
            else:
                last = animation.key_camera_path(scene, "hall_of_pillars_artefact_slide", self.time_scale)
        except ValueError as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        self.report({'INFO'}, "Keyed frames %d to %d" % (scene.frame_start, last))
        return {'FINISHED'}


class FRACTAL_TRACER_OT_key_current_view(bpy.types.Operator):
    """Key the scene camera at the 3D viewport's current view (the MSc report's print-position key)"""
    bl_idname = "fractal_tracer.key_current_view"
    bl_label = "Key Current View"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return context.area is not None and context.area.type == 'VIEW_3D' and context.region_data is not None

    def execute(self, context):
        scene = context.scene
        animation.key_camera_pose(scene, context.region_data.view_matrix.inverted())
        self.report({'INFO'}, "Keyed camera at frame %d" % scene.frame_current)
        return {'FINISHED'}


class FRACTAL_TRACER_OT_clear_camera_path(bpy.types.Operator):
    """Move the scene camera's location keys, and add in-between keys, so its path stays clear of the fractal"""
    bl_idname = "fractal_tracer.clear_camera_path"
    bl_label = "Clear Camera Path"
    bl_options = {'REGISTER', 'UNDO'}

    clearance: FloatProperty(name="Clearance", default=0.5, min=1e-6, max=1e4,
                             description="Smallest distance kept between the camera and the fractal surface")
    samples: IntProperty(name="Samples per Segment", default=8, min=1, max=1000,
                         description="Points checked between two keys")

    def execute(self, context):
        scene = context.scene
        if scene.camera is None:
            self.report({'ERROR'}, "Scene has no camera")
            return {'CANCELLED'}
        try:
            moved, inserted, left = animation.clear_path(scene, scene.camera, self.clearance, self.samples)
        except ValueError as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        level = {'WARNING'} if left else {'INFO'}
        self.report(level, "Moved %d keys, inserted %d; %d sampled points still closer than %g"
                    % (moved, inserted, left, self.clearance))
        return {'FINISHED'}


class FRACTAL_TRACER_OT_new_gradient(bpy.types.Operator):
    """Make a colour gradient (a node group holding a ColorRamp) for the orbit-trap colouring"""
    bl_idname = "fractal_tracer.new_gradient"
    bl_label = "New Gradient"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        settings = context.scene.fractal_tracer
        settings.gradient = gradient.new_gradient()
        if settings.colour == 'FORMULA':
            settings.colour = 'TRAP_POINT'
        return {'FINISHED'}


classes = (
    FRACTAL_TRACER_OT_gallery_view,
    FRACTAL_TRACER_OT_new_gradient,
    FRACTAL_TRACER_OT_reference_rules,
    FRACTAL_TRACER_OT_seed_animation,
    FRACTAL_TRACER_OT_key_current_view,
    FRACTAL_TRACER_OT_clear_camera_path,
)


def _sdf_volume_object(context, path, with_mesh):
    """A Volume object showing the .vdb (and optionally its zero iso-surface)."""
    name = "Fractal SDF"
    vol = bpy.data.volumes.get(name) or bpy.data.volumes.new(name)
    vol.filepath = path
    vol.grids.load()
    # The finest level's level set (a bake of several levels has a grid of
    # each: sdf/vdb_io.py level_name).
    names = [g.name for g in vol.grids]
    if "sdf" in names:
        vol.grids.active_index = names.index("sdf")
    ob = bpy.data.objects.get(name)
    if ob is None or ob.data != vol:
        ob = bpy.data.objects.new(name, vol)
        context.scene.collection.objects.link(ob)
    if with_mesh:
        mesh_name = "Fractal SDF Surface"
        mob = bpy.data.objects.get(mesh_name)
        if mob is None:
            mob = bpy.data.objects.new(mesh_name, bpy.data.meshes.new(mesh_name))
            context.scene.collection.objects.link(mob)
        mod = mob.modifiers.get("Volume to Mesh") or mob.modifiers.new("Volume to Mesh", 'VOLUME_TO_MESH')
        mod.object = ob
        mod.grid_name = "sdf"
        mod.threshold = 0.0
    return ob


class FRACTAL_TRACER_OT_bake_sdf(bpy.types.Operator):
    """Bake the fractal's distance field over the chosen region to a sparse OpenVDB level set"""
    bl_idname = "fractal_tracer.bake_sdf"
    bl_label = "Bake SDF"
    bl_options = {'REGISTER', 'UNDO'}

    overwrite: BoolProperty(name="Overwrite", default=False, description="Replace an existing file")
    iso_mesh: BoolProperty(name="Show Iso-Surface", default=False,
                           description="Also add a mesh that shows the zero iso-surface (Volume to Mesh)")
    backend: EnumProperty(name="Bake On", items=(
        ('AUTO', "Auto", "The GPU where a GPU context is available, else the CPU"),
        ('GPU', "GPU", "Compute shaders"), ('CPU', "CPU", "numpy, float64")), default='AUTO')

    _timer = None
    _steps = None

    def _start(self, context):
        from ..pipeline import gpu_bake
        from ..sync.settings import snapshot
        from ..sdf import grid, scene_region
        scene = context.scene
        s = scene.fractal_tracer
        de = fractals.cpu_de_inside(s)
        if de is None:
            raise ValueError("%s to bake" % fractals.no_cpu_de_reason(s))
        if s.sdf_filepath.startswith("//") and not bpy.data.filepath:
            # Relative to a .blend that has no folder yet: Blender would
            # resolve it against the process's working folder.
            raise ValueError("SDF File %s is relative to the .blend file, which is not saved yet: save the .blend "
                             "first or choose an absolute SDF File" % s.sdf_filepath)
        path = bpy.path.abspath(s.sdf_filepath)
        if not path:
            raise ValueError("set an SDF file path")
        if os.path.exists(path) and not self.overwrite:
            raise ValueError("%s exists: enable Overwrite to replace it" % path)
        from ..sdf import vdb_io
        vdb_io.check_target(path, self.overwrite)  # before the bake's seconds, not after
        use_gpu = self.backend == 'GPU' or (self.backend == 'AUTO' and gpu_bake.gpu_available())
        if self.backend == 'GPU' and not gpu_bake.gpu_available():
            raise ValueError("no GPU context here (background mode): bake on the CPU")
        evaluate_points = gpu_bake.gpu_point_evaluator(snapshot(s)) if use_gpu else None
        self._path = path
        self._meta = grid.fractal_meta(s)
        regions = scene_region.region_steps(scene, evaluate_points)
        next(regions)  # the region's checks: a bad setting raises here, before the progress bar
        self._levels_note = None
        # Visible Surface Only's rays take the first tenth of the bar.
        share = 0.1 if scene_region.visible_only(s) else 0.0
        self._steps = self._bake_steps(regions, share, de, s.sdf_band, evaluate_points, "GPU" if use_gpu else "CPU")

    def _bake_steps(self, regions, share, de, band, evaluate_points, backend):
        """The region's steps (`share` of the bar), then the bake's; returns the BakeResult."""
        from ..sdf import bake
        from ..sdf.region import scaled
        region = yield from scaled(regions, 0.0, share)
        self._levels_note = region.note
        return (yield from scaled(bake.bake_levels_steps(de, region, band, evaluate_points=evaluate_points,
                                                         backend=backend), share, 1.0 - share))

    def _finish(self, context, result):
        from ..sdf import bake, distance, vdb_io
        nbytes = vdb_io.write(self._path, result, self._meta, overwrite=self.overwrite)
        levels = result.levels
        dense = bake.dense_bytes_of(result)
        info = "Baked %d of %d bricks in %.1f s (%s): %s, %d bytes (dense: %d)%s" % (
            sum(len(r.bricks) for r in levels), sum(int(np.prod(r.region.bricks)) for r in levels), result.seconds,
            result.backend, self._path, nbytes, dense, "; " + self._levels_note if self._levels_note else "")
        widened = ["%.2g" % r.band + (" at voxels of %.4g" % r.region.voxel if len(levels) > 1 else "")
                   for r in levels if r.band > r.band_asked]
        if widened:
            info += "; Narrow Band widened to %s for the DE's steepness" % ", ".join(widened)
        narrow = next((
            "Narrow Band %.2g is too narrow for the DE's measured steepness (lipschitz %.2f%s): the tracer cannot "
            "cross the bricks left out (it needs a band over %.2f voxels%s)"
            % (r.band, r.lipschitz, " at voxels of %.4g" % r.region.voxel if len(levels) > 1 else "",
               distance.narrowest_band(r), ", and the bake widens it to %g at most" % bake.MAX_BAND
               if r.band >= bake.MAX_BAND else "") for r in levels if not distance.gaps_hold(r)), None)
        # The tracer reads the file back: the bake's own arrays go first, or
        # a level-10 bake would be in memory twice (about 1.5 GB each).
        result.release()
        from ..sync import bakes
        bakes.sync_bakes(bpy.data.scenes, reload=[self._path])
        _sdf_volume_object(context, self._path, self.iso_mesh)
        self.report({'INFO'}, info)
        if narrow:
            self.report({'WARNING'}, narrow)

    def execute(self, context):
        wm = context.window_manager
        try:
            self._start(context)
            wm.progress_begin(0, 100)
            try:
                while True:
                    try:
                        wm.progress_update(int(100 * next(self._steps)))
                    except StopIteration as done:
                        result = done.value
                        break
            finally:
                wm.progress_end()
            self._finish(context, result)
        except (ValueError, OSError) as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        return {'FINISHED'}

    def invoke(self, context, event):
        try:
            self._start(context)
        except (ValueError, OSError) as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        wm = context.window_manager
        wm.progress_begin(0, 100)
        self._timer = wm.event_timer_add(0.01, window=context.window)
        wm.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        wm = context.window_manager
        if event.type == 'ESC':
            self._end(context)
            self.report({'WARNING'}, "SDF bake cancelled; nothing written")
            return {'CANCELLED'}
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        try:
            wm.progress_update(int(100 * next(self._steps)))
            return {'RUNNING_MODAL'}
        except (ValueError, OSError) as ex:  # e.g. Visible Surface Only's rays reach nothing
            self._end(context)
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        except StopIteration as done:
            self._end(context)
            try:
                self._finish(context, done.value)
            except (ValueError, OSError) as ex:
                self.report({'ERROR'}, str(ex))
                return {'CANCELLED'}
            return {'FINISHED'}

    def _end(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()


class FRACTAL_TRACER_OT_load_sdf(bpy.types.Operator):
    """Trace with an existing baked .vdb, without baking again"""
    bl_idname = "fractal_tracer.load_sdf"
    bl_label = "Load SDF"
    bl_options = {'REGISTER', 'UNDO'}

    filepath: StringProperty(subtype='FILE_PATH')
    show_volume: BoolProperty(name="Show as Volume", default=True)

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        from ..sync import bakes
        from ..sdf import grid
        path = bpy.path.abspath(self.filepath)
        entry = grid.load(path)
        if entry.error is not None:
            self.report({'ERROR'}, entry.error)
            return {'CANCELLED'}
        meta = entry.meta
        s = context.scene.fractal_tracer
        s.sdf_filepath = self.filepath
        s.acceleration = 'SDF'
        bakes.sync_bakes(bpy.data.scenes)  # keeps this one, evicts what no scene uses
        if self.show_volume:
            _sdf_volume_object(context, path, False)
        reason = grid.stale_reason(meta, s)
        if reason:
            self.report({'WARNING'}, "Loaded %s, but it is stale (%s): the DE is used until they match" % (
                path, reason))
        else:
            self.report({'INFO'}, "Loaded %s" % path)
        return {'FINISHED'}


classes = classes + (FRACTAL_TRACER_OT_bake_sdf, FRACTAL_TRACER_OT_load_sdf)
