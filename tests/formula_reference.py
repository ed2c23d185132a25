"""The tests' float64 reference distance estimates for the formulas of
docs/formulas.md, written from that page's mathematics only, independently of
the GLSL (fractals/<name>.glsl) and of the specs' numpy DEs (fractals/<name>.py),
so that comparing the GPU trace with these functions means something.

Each `de_<name>(p, v)` takes p, an (N, 3) float64 array of points, and v, a dict
{parameter name: value} with the page's parameter names (vectors as tuples), and
returns the (N,) float64 distance estimates. Vectorised with numpy over points;
the loops run over iterations only. A point that stops early ("stop" on the
page) keeps its state frozen, exactly as a per-point loop with `break`.
Divisions and logarithms are guarded (np.maximum(x, 1e-300)) so the results are
finite."""

import numpy as np

TINY = 1e-300


def _points(p):
    return np.array(p, dtype=np.float64, copy=True).reshape(-1, 3)


def _vec(x, n=3):
    a = np.asarray(x, dtype=np.float64).reshape(-1)
    assert a.shape == (n,), (x, n)
    return a


def _dot(z):
    return np.einsum("ij,ij->i", z, z)


def _len(z):
    return np.sqrt(_dot(z))


# --- one iteration of each formula, on the rows given (all alive) ---------

def _mandelbox_fold(z, dr, v):
    """Box fold then sphere fold (dr scaled by the sphere fold)."""
    L = float(v["fold_limit"])
    m2 = float(v["min_radius"]) ** 2
    f2 = float(v["fixed_radius"]) ** 2
    z = np.clip(z, -L, L) * 2.0 - z
    r2 = _dot(z)
    inner = r2 < m2
    middle = (~inner) & (r2 < f2)
    k = np.ones(len(z))
    k[inner] = f2 / max(m2, TINY)
    k[middle] = f2 / np.maximum(r2[middle], TINY)
    return z * k[:, None], dr * k


def _mandelbox_step(z, dr, c, v):
    s = float(v["scale"])
    z, dr = _mandelbox_fold(z, dr, v)
    z = s * z + c
    dr = dr * abs(s) + 1.0
    return z, dr


def _menger_fold(z, v):
    """abs, sort descending (the three conditional swaps), scale/shift, and
    the z.z shift."""
    s = float(v["scale"])
    o = _vec(v["offset"])
    z = np.abs(z)
    x, y, w = z[:, 0].copy(), z[:, 1].copy(), z[:, 2].copy()
    sw = x < y
    x, y = np.where(sw, y, x), np.where(sw, x, y)
    sw = x < w
    x, w = np.where(sw, w, x), np.where(sw, x, w)
    sw = y < w
    y, w = np.where(sw, w, y), np.where(sw, y, w)
    z = np.stack([x, y, w], 1)
    z = s * z - o * (s - 1.0)
    low = z[:, 2] < -0.5 * o[2] * (s - 1.0)
    z[low, 2] += o[2] * (s - 1.0)
    return z


def _sierpinski_fold(z, v):
    """The three folds, Rz(angle1), scale/shift, Rx(angle2)."""
    s = float(v["scale"])
    o = _vec(v["offset"])
    a1 = np.radians(float(v["angle1"]))
    a2 = np.radians(float(v["angle2"]))
    x, y, w = z[:, 0].copy(), z[:, 1].copy(), z[:, 2].copy()
    f = x + y < 0
    x, y = np.where(f, -y, x), np.where(f, -x, y)
    f = x + w < 0
    x, w = np.where(f, -w, x), np.where(f, -x, w)
    f = y + w < 0
    y, w = np.where(f, -w, y), np.where(f, -y, w)
    ca, sa = np.cos(a1), np.sin(a1)
    x, y = x * ca - y * sa, x * sa + y * ca
    x = s * x - o[0] * (s - 1.0)
    y = s * y - o[1] * (s - 1.0)
    w = s * w - o[2] * (s - 1.0)
    cb, sb = np.cos(a2), np.sin(a2)
    y, w = y * cb - w * sb, y * sb + w * cb
    return np.stack([x, y, w], 1)


def _triplex_power(z, r, k):
    """r^k (sin theta cos phi, sin phi sin theta, cos theta), theta =
    atan2(sqrt(x^2 + y^2), z) * k, phi = atan2(y, x) * k."""
    theta = np.arctan2(np.hypot(z[:, 0], z[:, 1]), z[:, 2]) * k
    phi = np.arctan2(z[:, 1], z[:, 0]) * k
    with np.errstate(over="ignore", under="ignore"):
        zr = np.maximum(r, TINY) ** k
    st = np.sin(theta)
    return zr[:, None] * np.stack([st * np.cos(phi), np.sin(phi) * st, np.cos(theta)], 1)


def _dpow(r, k):
    """k r^(k-1), with r guarded away from 0."""
    with np.errstate(over="ignore", under="ignore"):
        return k * np.maximum(r, TINY) ** (k - 1.0)


# --- the formulas ---------------------------------------------------------

def de_mandelbox(p, v):
    p = _points(p)
    n = int(v["iterations"])
    bailout = float(v["bailout"])
    z = p.copy()
    dr = np.ones(len(p))
    alive = np.ones(len(p), dtype=bool)
    for _ in range(n):
        idx = np.nonzero(alive)[0]
        if len(idx) == 0:
            break
        zi, dri = _mandelbox_step(z[idx], dr[idx], p[idx], v)
        z[idx] = zi
        dr[idx] = dri
        alive[idx[_dot(zi) > bailout]] = False
    return _len(z) / np.maximum(np.abs(dr), TINY)


def de_menger(p, v):
    p = _points(p)
    n = int(v["iterations"])
    s = float(v["scale"])
    z = p.copy()
    for _ in range(n):
        z = _menger_fold(z, v)
    q = np.abs(z) - 1.0
    box = _len(np.maximum(q, 0.0)) + np.minimum(q.max(axis=1), 0.0)
    return box * s ** (-n)


def de_quaternion_julia(p, v):
    p = _points(p)
    n = int(v["iterations"])
    bailout = float(v["bailout"])
    c = _vec(v["c"], 4)
    q = np.concatenate([p, np.full((len(p), 1), float(v["slice"]))], 1)
    dq = np.ones(len(p))
    alive = np.ones(len(p), dtype=bool)
    for _ in range(n):
        idx = np.nonzero(alive)[0]
        if len(idx) == 0:
            break
        qi = q[idx]
        dq[idx] = 2.0 * _len(qi) * dq[idx]
        x, y, w, u = qi[:, 0], qi[:, 1], qi[:, 2], qi[:, 3]
        sq = np.stack([x * x - y * y - w * w - u * u, 2 * x * y, 2 * x * w, 2 * x * u], 1)
        qi = sq + c
        q[idx] = qi
        alive[idx[_dot(qi) > bailout]] = False
    r = _len(q)
    return 0.5 * r * np.log(np.maximum(r, TINY)) / np.maximum(dq, TINY)


def de_sierpinski(p, v):
    p = _points(p)
    n = int(v["iterations"])
    s = float(v["scale"])
    o = _vec(v["offset"])
    z = p.copy()
    for _ in range(n):
        z = _sierpinski_fold(z, v)
    return (_len(z) - np.linalg.norm(o)) * s ** (-n)


def de_juliabulb(p, v):
    p = _points(p)
    n = int(v["iterations"])
    k = float(v["power"])
    c = _vec(v["julia"])
    R = float(v["escape_radius"])
    z = p.copy()
    dr = np.ones(len(p))
    # "the last r computed" (at the head of the last iteration run, as the
    # Mandelbulb); with no iteration at all, |p|.
    r = _len(z)
    alive = np.ones(len(p), dtype=bool)
    for _ in range(n):
        idx = np.nonzero(alive)[0]
        if len(idx) == 0:
            break
        zi = z[idx]
        ri = _len(zi)
        r[idx] = ri
        esc = ri > R
        alive[idx[esc]] = False
        go = ~esc
        idx, zi, ri = idx[go], zi[go], ri[go]
        dr[idx] = _dpow(ri, k) * dr[idx]
        z[idx] = _triplex_power(zi, ri, k) + c
    with np.errstate(over="ignore"):
        return np.maximum(0.5 * np.log(np.maximum(r, TINY)) * r / np.maximum(dr, TINY), 0.0)


def de_pseudo_kleinian(p, v):
    p = _points(p)
    n = int(v["iterations"])
    C = _vec(v["box"])
    S = float(v["size"])
    t = _vec(v["shift"])
    T = float(v["thickness"])
    z = p[:, [0, 2, 1]].copy()
    k_total = np.ones(len(p))
    for _ in range(n):
        z = 2.0 * np.clip(z, -C, C) - z
        k = np.maximum(S / np.maximum(_dot(z), TINY), 1.0)
        z *= k[:, None]
        k_total *= k
        z += t
    rxy = np.hypot(z[:, 0], z[:, 1])
    d = np.maximum(rxy - T, np.abs(rxy * z[:, 2]) / np.maximum(_len(z), TINY))
    return d / k_total


# --- the hybrid -----------------------------------------------------------

def _hyb_mandelbulb(z, dr, c, v):
    k = float(v["power"])
    r = _len(z)
    dr = _dpow(r, k) * dr + 1.0
    z = _triplex_power(z, r, k) + c
    return z, dr


def _hyb_juliabulb(z, dr, c, v):
    k = float(v["power"])
    r = _len(z)
    dr = _dpow(r, k) * dr
    z = _triplex_power(z, r, k) + _vec(v["julia"])
    return z, dr


def _hyb_menger(z, dr, c, v):
    return _menger_fold(z, v), dr * float(v["scale"])


def _hyb_sierpinski(z, dr, c, v):
    return _sierpinski_fold(z, v), dr * float(v["scale"])


HYBRID_STEPS = {
    "MANDELBULB": _hyb_mandelbulb,
    "MANDELBOX": _mandelbox_step,
    "JULIABULB": _hyb_juliabulb,
    "MENGER": _hyb_menger,
    "SIERPINSKI": _hyb_sierpinski,
}


def de_hybrid(p, v):
    p = _points(p)
    n = int(v["iterations"])
    bailout = float(v["bailout"])
    members = v["members"]
    seq = []  # one round: member IDs, one entry per step
    for slot in "abc":
        fid = v["formula_" + slot]
        seq += [fid] * max(int(v["iterations_" + slot]), 0)
    z = p.copy()
    dr = np.ones(len(p))
    alive = np.ones(len(p), dtype=bool)
    if seq:
        for i in range(n):
            idx = np.nonzero(alive)[0]
            if len(idx) == 0:
                break
            fid = seq[i % len(seq)]
            with np.errstate(over="ignore", invalid="ignore"):
                zi, dri = HYBRID_STEPS[fid](z[idx], dr[idx], p[idx], members[fid])
            z[idx] = zi
            dr[idx] = dri
            alive[idx[_dot(zi) > bailout]] = False
    r = _len(z)
    drs = np.maximum(dr, TINY)
    if v["distance_estimate"] == "LOG":
        return 0.5 * np.log(np.maximum(r, TINY)) * r / drs
    return r / drs


DE = {
    "MANDELBOX": de_mandelbox,
    "MENGER": de_menger,
    "QUATERNION_JULIA": de_quaternion_julia,
    "SIERPINSKI": de_sierpinski,
    "JULIABULB": de_juliabulb,
    "PSEUDO_KLEINIAN": de_pseudo_kleinian,
    "HYBRID": de_hybrid,
}
