"""Float64 numpy distance estimators of the fractals, same formulas as the
GLSL libraries (shaders/*_lib.glsl). Used on the CPU: camera clearance of
flight paths, and bakes where compute shaders are missing."""

import numpy as np


def mandelbulb(p, power=8.0, iterations=4, escape=2.0, bounded=False, counts=False):
    """Distance estimates; with bounded=True also the mask of points whose
    orbit never escaped (inside the set, where the DE is no distance); with
    counts=True also how many iterations each point's estimate ran (its cost,
    bench/sdf_headroom.py)."""
    p = np.atleast_2d(np.asarray(p, dtype=np.float64))
    z = p.copy()
    dr = np.ones(len(p))
    r = np.zeros(len(p))
    alive = np.ones(len(p), dtype=bool)
    ran = np.zeros(len(p), dtype=np.int32)
    with np.errstate(all="ignore"):
        for _ in range(iterations):
            rn = np.linalg.norm(z, axis=1)
            r = np.where(alive, rn, r)
            alive &= rn <= escape
            if not alive.any():
                break
            ran += alive
            rs = np.maximum(rn, 1e-300)
            theta = np.arctan2(np.hypot(z[:, 0], z[:, 1]), z[:, 2]) * power
            phi = np.arctan2(z[:, 1], z[:, 0]) * power
            dr = np.where(alive, rs ** (power - 1.0) * power * dr + 1.0, dr)
            zr = rs ** power
            zn = zr[:, None] * np.stack([np.sin(theta) * np.cos(phi), np.sin(phi) * np.sin(theta), np.cos(theta)], 1) + p
            z = np.where(alive[:, None], zn, z)
        d = 0.5 * np.log(np.maximum(r, 1e-300)) * r / dr
    d = np.where(np.isfinite(d), d, 0.5 * np.maximum(np.linalg.norm(p, axis=1) - 1.2, 0.0))
    out = (d,)
    if bounded:
        out += (alive & (np.linalg.norm(z, axis=1) <= escape),)
    if counts:
        out += (ran,)
    return out if len(out) > 1 else d


def hall_of_pillars(p, fold=2.0, iterations=12, size_clamp=(1.0, 1.0, 1.3), k_floor=0.027):
    p = np.atleast_2d(np.asarray(p, dtype=np.float64))
    z = p[:, [0, 2, 1]].copy()
    scale = np.full(len(p), max(0.1, fold - 1.0))
    size = np.asarray(size_clamp)
    for _ in range(iterations):
        z = fold * np.clip(z, -size, size) - z
        r2 = np.maximum(np.einsum("ij,ij->i", z, z), 1e-30)
        k = np.maximum(fold / r2, k_floor)
        z *= k[:, None]
        scale *= k
    l = np.hypot(z[:, 0], z[:, 1])
    rxy = np.maximum(l - 4.0, -l * z[:, 2] / 4.0)
    with np.errstate(all="ignore"):
        d = rxy / np.abs(scale)
    return np.where(np.isfinite(d), d, 0.0)


def bounded_for_settings(settings):
    """p -> (distances, inside mask): inside is where the DE is not a distance
    (the Mandelbulb's bounded orbits); other fractals have no such points."""
    s = settings
    if s.fractal == 'MANDELBULB':
        return lambda p: mandelbulb(p, s.mandelbulb_power, s.mandelbulb_iterations, s.mandelbulb_escape_radius,
                                    bounded=True)
    de = for_settings(settings)
    if de is None:
        return None
    return lambda p: (lambda d: (d, np.zeros(len(d), dtype=bool)))(de(p))


def for_settings(settings):
    """A function p (N, 3) -> distances (N,) for the scene's current fractal,
    or None for the 2D Mandelbrot (no distance field)."""
    s = settings
    if s.fractal == 'MANDELBULB':
        return lambda p: mandelbulb(p, s.mandelbulb_power, s.mandelbulb_iterations, s.mandelbulb_escape_radius)
    if s.fractal == 'HALL_OF_PILLARS':
        return lambda p: hall_of_pillars(p, s.pillars_fold, s.pillars_iterations)
    return None
