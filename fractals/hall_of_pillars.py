"""Hall of Pillars: the MSc report's pseudo-Kleinian (its figure 4.4, after
Dave Hoskins), with its size clamp (1, 1, 1.3) and k floor 0.027 fixed; the
Pseudo-Kleinian formula opens those up."""

import numpy as np

ID = 'HALL_OF_PILLARS'
LABEL = "Hall of Pillars"
DESCRIPTION = "The MSc report's pseudo-Kleinian fractal (after Dave Hoskins)"
PREFIX = "pillars"
FAMILY = "Boxes and Folds"
DIMENSIONS = 3
PARAMETERS = (
    dict(name="fold", label="Fold", default=2.0, min=1.0, max=3.0,
         description="Fold scale of the pseudo-Kleinian"),
    dict(name="iterations", type='INT', label="DE Iterations", default=12, min=1, max=64, group="Detail",
         description="Fold iterations per distance estimate"),
)
# Over-relaxation may be used: max(rxy - 4, -l z / 4) is negative inside the pillars.
SIGNED_DE = True
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=24000.0)
VIEW_GROUP = "hall_of_pillars"
# Its views are the MSc report's (data/seed-scenes.json), read by the registry.
REPORT_VIEWS = "hall_of_pillars"
# The halls fill the frame to the view distance: without fog nothing says
# what is near, and the built-in key light from behind the camera casts no
# shadow it can see (docs/pictures.md, "The gallery").
_SIDE_LIGHT = (0.9, 0.35, -0.25)
_TOP_LIGHT = (0.3, 0.9, -0.3)
REPORT_LOOKS = {
    "default": dict(light_direction=_SIDE_LIGHT, fog_density=0.01),
    "large_hall": dict(light_direction=_SIDE_LIGHT, fog_density=0.0005),
    "bottleneck_corridor": dict(light_direction=_TOP_LIGHT, fog_density=0.005),
    "intricate_geometry": dict(light_direction=(0.9, 0.35, 0.25), fog_density=0.004),
    "parameter_animation_room": dict(light_direction=_TOP_LIGHT, fog_density=0.0005),
}


def hall_of_pillars(p, fold=2.0, iterations=12, size_clamp=(1.0, 1.0, 1.3), k_floor=0.027):
    p = np.atleast_2d(np.asarray(p, dtype=np.float64))
    z = p[:, [0, 2, 1]].copy()
    scale = np.full(len(p), max(0.1, fold - 1.0))
    size = np.asarray(size_clamp)
    # Large folds overflow to inf on the way (as float32 does in the GLSL):
    # the non-finite estimate becomes 0 below, a hit.
    with np.errstate(all="ignore"):
        for _ in range(iterations):
            z = fold * np.clip(z, -size, size) - z
            r2 = np.maximum(np.einsum("ij,ij->i", z, z), 1e-30)
            k = np.maximum(fold / r2, k_floor)
            z *= k[:, None]
            scale *= k
        l = np.hypot(z[:, 0], z[:, 1])
        rxy = np.maximum(l - 4.0, -l * z[:, 2] / 4.0)
        d = rxy / np.abs(scale)
    return np.where(np.isfinite(d), d, 0.0)


def de(p, v):
    return hall_of_pillars(p, v["fold"], v["iterations"])
