"""Fly navigation for fractals: the speed follows the distance to the surface.

Blender's walk and fly modes move a fixed number of metres per second, which
suits a room and not a fractal: the UI test's walk left a 2-unit Mandelbulb
behind within a second (52.8 units moved), and near the surface the same
speed dives through it. Here, as in Mandelbulber's and GMT's fly modes, the
speed is Speed x the distance estimate at the eye (units per second), so the
view slows down as it closes in and never reaches the surface: no step is
longer than half the estimate, which is a lower bound of the distance (the
formula's STEP_FACTOR makes it one), so a step cannot enter the solid.

Pure logic on mathutils, no bpy: ui/fly.py turns Blender's events into
`held` keys and mouse deltas and applies the pose."""

import math

from mathutils import Matrix, Vector

# Keys and their directions in view space (-Z looks ahead, +Y is up).
MOVES = {'W': (0.0, 0.0, -1.0), 'S': (0.0, 0.0, 1.0), 'A': (-1.0, 0.0, 0.0), 'D': (1.0, 0.0, 0.0),
         'Q': (0.0, -1.0, 0.0), 'E': (0.0, 1.0, 0.0)}
# No step longer than this share of the distance estimate at the eye.
SAFE_SHARE = 0.5
# Radians per pixel of mouse motion.
LOOK = 0.004


class Flight:
    """A pose (eye, rotation: camera-to-world 3x3) moved by held keys.

    de: p (N, 3) -> distances (float64, fractals.cpu_de); speed: units per
    second per unit of distance to the surface."""

    def __init__(self, matrix_world, de, speed=1.0):
        m = Matrix(matrix_world)
        self.eye = m.translation.copy()
        self.rotation = m.to_3x3().normalized()
        # Yaw turns about the up axis the flight started with, as a camera
        # operator would hold it: the horizon stays level.
        self.up = (self.rotation @ Vector((0.0, 1.0, 0.0))).normalized()
        self.de = de
        self.speed = speed
        self.travelled = 0.0

    @property
    def matrix_world(self):
        m = self.rotation.to_4x4()
        m.translation = self.eye
        return m

    def distance(self, point=None):
        p = self.eye if point is None else point
        d = float(self.de([tuple(p)])[0])
        return d if math.isfinite(d) else 0.0

    def look(self, dx, dy):
        """Turn by a mouse motion of (dx, dy) pixels: yaw about the start's up
        axis, pitch about the view's right axis, never over the pole."""
        yaw = Matrix.Rotation(-dx * LOOK, 3, self.up)
        r = yaw @ self.rotation
        right = r @ Vector((1.0, 0.0, 0.0))
        pitched = Matrix.Rotation(dy * LOOK, 3, right) @ r
        ahead = pitched @ Vector((0.0, 0.0, -1.0))
        if abs(ahead.dot(self.up)) < 0.995:
            r = pitched
        self.rotation = r.normalized()

    def velocity(self, held, boost=1.0):
        """Units per second for the held keys (0 where none are held or the
        eye is on or in the surface)."""
        direction = Vector((0.0, 0.0, 0.0))
        for key in held:
            direction += Vector(MOVES.get(key, (0.0, 0.0, 0.0)))
        if direction.length == 0.0:
            return Vector((0.0, 0.0, 0.0)), 0.0
        d = self.distance()
        return (self.rotation @ direction).normalized(), max(d, 0.0) * self.speed * boost

    def advance(self, held, dt, boost=1.0):
        """Move for dt seconds with `held` keys; returns the distance moved."""
        direction, speed = self.velocity(held, boost)
        if speed <= 0.0 or dt <= 0.0:
            return 0.0
        step = min(speed * dt, SAFE_SHARE * self.distance())
        target = self.eye + direction * step
        if self.distance(target) <= 0.0:
            return 0.0  # a DE that is no lower bound here: stay out
        self.eye = target
        self.travelled += step
        return step
