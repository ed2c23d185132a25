"""An independent float64 CPU sphere tracer, written from the seed's
formulas (its figures 4.1, 4.2, 4.4) and camera model, not from our GLSL.
Vectorised over pixels with numpy; rows are top-first like an image file."""

import numpy as np


def mandelbulb_de(p, power=8.0, iterations=4, escape=2.0):
    z = p.copy()
    dr = np.ones(len(p))
    r = np.zeros(len(p))
    alive = np.ones(len(p), dtype=bool)
    for _ in range(iterations):
        r_now = np.linalg.norm(z, axis=1)
        r = np.where(alive, r_now, r)
        alive &= r_now <= escape
        if not alive.any():
            break
        with np.errstate(all="ignore"):
            theta = np.arccos(np.clip(z[:, 2] / np.maximum(r_now, 1e-300), -1, 1))
            phi = np.arctan2(z[:, 1], z[:, 0])
            dr_new = r_now ** (power - 1.0) * power * dr + 1.0
            zr = r_now ** power
        theta *= power
        phi *= power
        z_new = zr[:, None] * np.stack([np.sin(theta) * np.cos(phi), np.sin(phi) * np.sin(theta), np.cos(theta)], 1) + p
        dr = np.where(alive, dr_new, dr)
        z = np.where(alive[:, None], z_new, z)
    with np.errstate(all="ignore"):
        return 0.5 * np.log(np.maximum(r, 1e-300)) * r / dr


def pillars_de(p, fold=2.0, iterations=12):
    z = p[:, [0, 2, 1]].copy()
    scale = np.full(len(p), max(0.1, fold - 1.0))
    size = np.array([1.0, 1.0, 1.3])
    with np.errstate(over="ignore", invalid="ignore"):  # extreme folds overflow: inf/nan, as float32 does
        for _ in range(iterations):
            z = fold * np.clip(z, -size, size) - z
            r2 = np.maximum(np.einsum("ij,ij->i", z, z), 1e-300)
            k = np.maximum(fold / r2, 0.027)
            z *= k[:, None]
            scale *= k
        l = np.hypot(z[:, 0], z[:, 1])
        rxy = np.maximum(l - 4.0, -(l * z[:, 2]) / 4.0)
        return rxy / np.abs(scale)


def seed_rays(eye, front, width, height, up=(0.0, 1.0, 0.0)):
    """The seed's camera: image plane 2 units ahead, half-height 1,
    half-width = aspect. Returns (origins, unit directions, front) per pixel,
    top row first."""
    f = np.asarray(front, float)
    f /= np.linalg.norm(f)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    aspect = width / height
    x = ((np.arange(width) + 0.5) / width * 2 - 1) * aspect
    y = -((np.arange(height) + 0.5) / height * 2 - 1)  # top row first
    X, Y = np.meshgrid(x, y)
    d = 2.0 * f + X[..., None] * r + Y[..., None] * u
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    o = np.broadcast_to(np.asarray(eye, float), d.shape)
    return o.reshape(-1, 3), d.reshape(-1, 3), f


def ortho_rays(eye, front, width, height, ortho_scale, up=(0.0, 1.0, 0.0)):
    """Orthographic rays; ortho_scale is the width of the view (Blender's)."""
    f = np.asarray(front, float)
    f /= np.linalg.norm(f)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    half_w = ortho_scale / 2
    half_h = half_w * height / width
    x = ((np.arange(width) + 0.5) / width * 2 - 1) * half_w
    y = -((np.arange(height) + 0.5) / height * 2 - 1) * half_h
    X, Y = np.meshgrid(x, y)
    o = np.asarray(eye, float) + X[..., None] * r + Y[..., None] * u
    d = np.broadcast_to(f, o.shape)
    return o.reshape(-1, 3), d.reshape(-1, 3).copy(), f


def sphere_trace(de, origins, dirs, max_steps=999, epsilon=1e-4, view_distance=256.0):
    """The seed's loop: t += d; stop when d < epsilon (hit) or t >= view
    distance (miss); running out of steps counts as a hit, as the seed.
    Returns t, hit mask, DE evaluations per ray."""
    n = len(origins)
    t = np.zeros(n)
    steps = np.zeros(n, dtype=np.int64)
    hit = np.zeros(n, dtype=bool)
    active = np.ones(n, dtype=bool)
    for _ in range(max_steps + 1):
        idx = np.nonzero(active)[0]
        if len(idx) == 0:
            break
        d = de(origins[idx] + dirs[idx] * t[idx, None])
        steps[idx] += 1
        t[idx] += d
        h = d < epsilon
        hit[idx[h]] = True
        done = h | (t[idx] >= view_distance)
        active[idx[done]] = False
    hit |= active  # out of steps
    return t, hit, steps
