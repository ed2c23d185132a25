"""Operators: seed views and the seed's termination rules."""

import bpy
from bpy.props import BoolProperty, EnumProperty

from ..engine import properties, seed_scenes


_ITEMS = []


def _seed_view_items(self, context):
    # Blender keeps only pointers to these strings: hold them for good.
    if not _ITEMS:
        _ITEMS.extend((key, key.replace("_", " ").replace("/", ": ").title(), "Seed view %s" % key)
                      for key, _f, _e, _fr in seed_scenes.views())
    return _ITEMS


class FRACTAL_TRACER_OT_seed_view(bpy.types.Operator):
    """Put the scene camera at a representative view of the seed and set its fractal"""
    bl_idname = "fractal_tracer.seed_view"
    bl_label = "Seed View"
    bl_options = {'REGISTER', 'UNDO'}

    view: EnumProperty(name="View", items=_seed_view_items)
    termination: BoolProperty(
        name="Seed Termination", default=True,
        description="Also set the seed's termination rules (steps, epsilon, view distance, DE iterations)")
    resolution: BoolProperty(name="Seed Resolution", default=False,
                             description="Also set the render resolution to the seed's 1280x720 at 100%")

    def execute(self, context):
        scene = context.scene
        try:
            key, fractal, eye, front = seed_scenes.view(self.view)
        except KeyError as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        cam_ob = scene.camera
        if cam_ob is None or cam_ob.type != 'CAMERA':
            cam_ob = bpy.data.objects.new("Seed Camera", bpy.data.cameras.new("Seed Camera"))
            scene.collection.objects.link(cam_ob)
            scene.camera = cam_ob
        cam_ob.matrix_world = seed_scenes.look_matrix(eye, front)
        seed_scenes.apply_camera_model(cam_ob.data, fractal)
        settings = scene.fractal_tracer
        settings.fractal = fractal
        data = seed_scenes.load()["fractals"]
        if fractal == 'MANDELBULB':
            settings.mandelbulb_power = data["mandelbulb"]["default"]
            settings.mandelbulb_escape_radius = data["mandelbulb"]["escape_radius"]
        elif fractal == 'HALL_OF_PILLARS':
            settings.pillars_fold = data["hall_of_pillars"]["default"]
        else:
            settings.mandelbrot_start = data["mandelbrot_2d"]["default"]
        if self.termination:
            properties.apply_seed_termination(settings, fractal)
        if self.resolution:
            w, h = seed_scenes.load()["camera"]["resolution"]
            scene.render.resolution_x, scene.render.resolution_y = w, h
            scene.render.resolution_percentage = 100
        self.report({'INFO'}, "Camera at seed view %s" % key)
        return {'FINISHED'}


class FRACTAL_TRACER_OT_seed_termination(bpy.types.Operator):
    """Set the seed's termination rules for the current fractal (999 steps, 1e-4, its view distance and DE iterations)"""
    bl_idname = "fractal_tracer.seed_termination"
    bl_label = "Seed Termination"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        properties.apply_seed_termination(context.scene.fractal_tracer)
        return {'FINISHED'}


classes = (FRACTAL_TRACER_OT_seed_view, FRACTAL_TRACER_OT_seed_termination)
