"""Fractal Fly: the modal operator over ui/fly_speed.py's Flight.

In camera view it flies the scene camera, otherwise the viewport's view.
WASD / QE move, the mouse looks, Shift is faster and Alt slower, the wheel
(or +/-) sets Speed, K keys the scene camera at the current pose on the
current frame, Enter / Space / left click keep the pose, Esc / right click
go back to where the flight started."""

import time

import bpy
from bpy.props import FloatProperty
from mathutils import Vector

from .. import fractals
from . import animation, fly_speed


def _surface_distance(settings):
    """p -> distances, 0 where a point is inside the set (an estimate that
    is no distance there, as the Mandelbulb's bounded orbits)."""
    de_inside = fractals.cpu_de_inside(settings)
    if de_inside is None:
        return None

    def de(p):
        d, inside = de_inside(p)
        d = d.copy()
        d[inside] = 0.0
        return d
    return de


def view_pose(rv3d):
    """The viewport's eye pose (camera-to-world), from its orbit centre,
    rotation and distance: view_matrix is refreshed only when it draws."""
    eye = rv3d.view_location + rv3d.view_rotation @ Vector((0.0, 0.0, rv3d.view_distance))
    m = rv3d.view_rotation.to_matrix().to_4x4()
    m.translation = eye
    return m


class FRACTAL_TRACER_OT_fly(bpy.types.Operator):
    """Fly through the fractal at a speed that follows the distance to its surface, never into it"""
    bl_idname = "fractal_tracer.fly"
    bl_label = "Fractal Fly"
    bl_options = {'REGISTER', 'UNDO', 'BLOCKING', 'GRAB_CURSOR'}

    speed: FloatProperty(
        name="Speed", default=1.0, min=0.01, max=100.0,
        description="Units per second for each unit of distance to the surface at the eye: 1 closes half the "
                    "gap in about 0.7 s, and the view slows down as it closes in")

    @classmethod
    def poll(cls, context):
        return (context.area is not None and context.area.type == 'VIEW_3D' and context.region_data is not None
                and context.scene.render.engine == 'FRACTAL_TRACER')

    def invoke(self, context, event):
        settings = context.scene.fractal_tracer
        de = _surface_distance(settings)
        if de is None:
            self.report({'ERROR'}, "Fractal Fly needs a distance field: %s" % fractals.no_cpu_de_reason(settings))
            return {'CANCELLED'}
        rv3d = context.region_data
        self._camera = context.scene.camera if rv3d.view_perspective == 'CAMERA' else None
        start = self._camera.matrix_world.copy() if self._camera else view_pose(rv3d)
        self._start = start.copy()
        self._flight = fly_speed.Flight(start, de, self.speed)
        if self._flight.distance() <= 0.0:
            self.report({'ERROR'}, "The view is inside the fractal (distance estimate %.3g at the eye): move it "
                        "out first, for example with Gallery View" % self._flight.distance())
            return {'CANCELLED'}
        self._held = set()
        self._boost = {'SHIFT': False, 'ALT': False}
        self._mouse = (event.mouse_x, event.mouse_y)
        self._last = time.perf_counter()
        self._keys = 0
        wm = context.window_manager
        self._timer = wm.event_timer_add(1.0 / 60.0, window=context.window)
        wm.modal_handler_add(self)
        self._header(context)
        return {'RUNNING_MODAL'}

    def _apply(self, context, matrix):
        if self._camera is not None:
            scale = self._camera.matrix_world.to_scale()
            m = matrix.copy()
            for i in range(3):
                m.col[i].xyz = m.col[i].xyz * scale[i]
            self._camera.matrix_world = m
        else:
            rv3d = context.region_data
            q = matrix.to_quaternion()
            rv3d.view_rotation = q
            rv3d.view_location = matrix.translation - q @ Vector((0.0, 0.0, rv3d.view_distance))
        context.area.tag_redraw()

    def _header(self, context):
        context.area.header_text_set(
            "Fractal Fly: speed %.2f x distance, %.4g to the surface, %d keys | WASD/QE move, mouse look, "
            "Shift faster, Alt slower, wheel speed, K key camera, Enter done, Esc cancel"
            % (self._flight.speed, self._flight.distance(), self._keys))

    def _end(self, context):
        context.window_manager.event_timer_remove(self._timer)
        context.area.header_text_set(None)

    def modal(self, context, event):
        f = self._flight
        if event.type == 'TIMER':
            now = time.perf_counter()
            dt, self._last = min(now - self._last, 0.1), now
            boost = (4.0 if self._boost['SHIFT'] else 1.0) * (0.25 if self._boost['ALT'] else 1.0)
            if f.advance(self._held, dt, boost) > 0.0:
                self._apply(context, f.matrix_world)
                self._header(context)
        elif event.type == 'MOUSEMOVE':
            dx, dy = event.mouse_x - self._mouse[0], event.mouse_y - self._mouse[1]
            self._mouse = (event.mouse_x, event.mouse_y)
            if dx or dy:
                f.look(dx, dy)
                self._apply(context, f.matrix_world)
        elif event.type in fly_speed.MOVES:
            if event.value == 'PRESS':
                self._held.add(event.type)
            elif event.value == 'RELEASE':
                self._held.discard(event.type)
        elif event.type in ('LEFT_SHIFT', 'RIGHT_SHIFT', 'LEFT_ALT', 'RIGHT_ALT'):
            self._boost[event.type.split('_')[1]] = event.value == 'PRESS'
        elif event.type in ('WHEELUPMOUSE', 'NUMPAD_PLUS', 'EQUAL') and event.value == 'PRESS':
            f.speed = min(f.speed * 1.25, 100.0)
            self._header(context)
        elif event.type in ('WHEELDOWNMOUSE', 'NUMPAD_MINUS', 'MINUS') and event.value == 'PRESS':
            f.speed = max(f.speed / 1.25, 0.01)
            self._header(context)
        elif event.type == 'K' and event.value == 'PRESS':
            self._key_camera(context)
        elif event.type in ('LEFTMOUSE', 'RET', 'NUMPAD_ENTER', 'SPACE') and event.value == 'PRESS':
            self.speed = f.speed
            self._end(context)
            return {'FINISHED'}
        elif event.type in ('RIGHTMOUSE', 'ESC') and event.value == 'PRESS':
            self._apply(context, self._start)
            self._end(context)
            return {'CANCELLED'}
        return {'RUNNING_MODAL'}

    def _key_camera(self, context):
        scene = context.scene
        animation.key_camera_pose(scene, self._flight.matrix_world)
        self._keys += 1
        self.report({'INFO'}, "Keyed camera at frame %d" % scene.frame_current)
        self._header(context)


classes = (FRACTAL_TRACER_OT_fly,)
