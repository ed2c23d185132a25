"""Float64 distance estimates of the library's formulas after the MSc
report's (issue 45: the seven of docs/formulas.md; issue 52: the later ones,
Octahedron on, which have no other reference), each transcribed from a
published implementation, not from docs/formulas.md, the specs
(fractals/<name>.py) or tests/formula_reference.py; a 2D formula's escape
counts likewise (ESCAPES). Each source's own
loop and variable names are kept, in numpy over (N, 3) points; where our
formula deliberately differs from its source (a parameter the source fixes,
a bailout, the final distance, the axes), the difference is written out in
`ours_<name>` on top of the source's own state and named in DIFFERENCES, and
tests/test_outside_reference.py tests both the agreement and the difference.

Sources (repository, path, commit of the stored version read):

MANDELBOX   Rrrola's Mandelbox (Boxplorer), as shipped by Fragmentarium:
            Syntopia/Fragmentarium, "Fragmentarium-Source/Examples/Historical
            3D Fractals/Mandelbox.frag" @ 00db27eb0b53d3e3778817344603d98adfdccfed.
MENGER      Knighty's KIFS Menger, Syntopia/Fragmentarium,
            "Fragmentarium-Source/Examples/Kaleidoscopic IFS/Menger.frag"
            @ 00db27eb0b53d3e3778817344603d98adfdccfed.
QUATERNION_JULIA  Syntopia/Fragmentarium, "Fragmentarium-Source/Examples/
            Historical 3D Fractals/QuaternionJulia.frag"
            @ 00db27eb0b53d3e3778817344603d98adfdccfed (after Subblue and Keenan
            Crane; the full quaternion derivative dp, not a scalar).
SIERPINSKI  Knighty's KIFS tetrahedron, Syntopia/Fragmentarium,
            "Fragmentarium-Source/Examples/Kaleidoscopic IFS/Tetrahedron.frag"
            @ 1d7cf73dcc6a9cf15c850d8070f3cf250e4173b7.
JULIABULB   The Mandelbulb DE of Mikael Hvidtfeldt Christensen (Syntopia),
            "Distance Estimated 3D Fractals (V): The Mandelbulb & Different DE
            Approximations", http://blog.hvidtfeldts.net/index.php/2011/09/
            distance-estimated-3d-fractals-v-the-mandelbulb-different-de-approximations/
            (theta = acos(z.z / r), phi = atan(z.y, z.x)), in its Julia form.
PSEUDO_KLEINIAN  Knighty's pseudo-Kleinian, Syntopia/Fragmentarium,
            "Fragmentarium-Source/Examples/Contributed/PseudoKleinian.frag"
            @ 42816a2eb8c62e26dc72132a3702fdabdc3b0b2c (Thing2's loop).
OCTAHEDRON  Knighty's KIFS octahedron, Syntopia/Fragmentarium,
            "Fragmentarium-Source/Examples/Kaleidoscopic IFS/Octahedron.frag"
            @ 00db27eb0b53d3e3778817344603d98adfdccfed.
ICOSAHEDRON Knighty's KIFS icosahedron, Syntopia/Fragmentarium,
            "Fragmentarium-Source/Examples/Kaleidoscopic IFS/Icosahedron.frag"
            @ 00db27eb0b53d3e3778817344603d98adfdccfed (M = translate(Offset)
            scale4(Scale) translate(-Offset), the rotations the identity).
AMAZING_SURF  Mandelbulber's Amazing Surf (Kali, DarkBeam; from Mandelbulb3D),
            buddhi1980/mandelbulber2, "mandelbulber2/formula/opencl/amazing_surf.cl"
            @ 19f82d026a73e94835efc548fd9f62dd389e668f (its double branch), in the
            iteration loop of "mandelbulber2/src/compute_fractal.cpp"
            @ 79446c3f80b22bc84b9781c698d8536351d16129 (the constant c added
            with x and y swapped for amazingSurf, the break at r > bailout,
            analyticFunctionLinear: r / fabs(aux.DE)).
ABOX_MOD_KALI  Mandelbulber's Abox - Mod Kali (Kali; from Mandelbulb3D),
            buddhi1980/mandelbulber2, "mandelbulber2/formula/opencl/abox_mod_kali.cl"
            @ 19f82d026a73e94835efc548fd9f62dd389e668f (its double branch; the
            main rotation off, Mandelbulber's default), in compute_fractal.cpp's
            loop as above (the default branch: z += c).
BRISTORBROT Mandelbulber's Bristorbrot (Doug Bristor), buddhi1980/mandelbulber2,
            "mandelbulber2/formula/opencl/bristorbrot.cl"
            @ 19f82d026a73e94835efc548fd9f62dd389e668f (its double branch: the
            running derivative aux->r_dz, which analyticFunctionLogarithmic
            reads), in compute_fractal.cpp's loop as above (z += c, the break
            at r > bailout, 0.5 r log(r) / r_dz).
QUATERNION_MANDELBROT  Mandelbulber's Quaternion, buddhi1980/mandelbulber2,
            "mandelbulber2/formula/opencl/quaternion.cl"
            @ 19f82d026a73e94835efc548fd9f62dd389e668f (its double branch, 4D:
            z.w squared in too), in compute_fractal.cpp's loop as above with
            z.w = the initial W axis (our slice), c = z (4D), r = the 4D length.
BURNING_SHIP, JULIA (2D)  Syntopia/Fragmentarium's escape-time loop,
            "Fragmentarium-Source/Examples/Include/2DJulia.frag"
            @ 0b0188dca47a32fffffa166e3aa7448b5c2b9fd6 (z = c; for i < Iterations:
            z = formula(z, Julia ? c2 : c), break at dot(z, z) > escape;
            ColoringType 2's count i), with the formulas of
            "Fragmentarium-Source/Examples/2D Systems/BurningShip.frag"
            @ 14130ad5dcf8024868e7e2d34c64d911329fd83c (Julia false) and
            "Fragmentarium-Source/Examples/Tutorials/01 - Simple 2D Escape Time
            Fractal.frag" @ 0b0188dca47a32fffffa166e3aa7448b5c2b9fd6 (z = cMul(z, z)
            + offset; Julia true), cMul from "Fragmentarium-Source/Examples/
            Include/Complex.frag" @ 00b8fd173d766008209432bbef1eb1a78037d43c.
            Escape counts, not distances: ESCAPES below.
HYBRID      The members' iterations above (the Mandelbulb's from the same
            blog post, with its + 1 and z += pos; the Mandelbox's Rrrola's one
            iteration; Menger and Sierpinski one pass of Knighty's loops). The
            sequence rule (a, b, c in turn) and the final distance are ours
            (docs/formulas.md; DIFFERENCES): no published hybrid was
            transcribed.

What this does not catch: a mistake shared by a source and ours in a
part where ours is written out on top of it (the `ours_*` final distances,
the hybrid's sequence). Transcribed against tests/formula_reference.py in
float64 the two agree to 1e-14 on every view's parameters: the shared
mathematics of docs/formulas.md matches the published loops.
"""

import numpy as np

TINY = 1e-300


def _pts(p):
    return np.array(p, dtype=np.float64, copy=True).reshape(-1, 3)


def _dot(a, b=None):
    return np.einsum("ij,ij->i", a, a if b is None else b)


# --- MANDELBOX: Rrrola's loop -------------------------------------------------

def rrrola_state(pos, Scale, Iterations, bailout=None):
    """Rrrola's loop as published: p = vec4(pos, 1), p.w the derivative;
    box fold to [-1, 1], sphere fold with minRad2 = 0.25 and a fixed radius 1
    (p *= clamp(max(minRad2 / r2, minRad2), 0, 1) then p = p * scale + p0,
    scale = (S, S, S, |S|) / minRad2). `bailout` (ours, None in the source):
    a point whose |p.xyz|^2 passes it stops. Returns (p.xyz, p.w, published DE)."""
    pos = _pts(pos)
    minRad2 = 0.25
    scale = np.array([Scale, Scale, Scale, abs(Scale)]) / minRad2
    p = np.concatenate([pos, np.ones((len(pos), 1))], 1)
    p0 = p.copy()
    alive = np.ones(len(pos), dtype=bool)
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(int(Iterations)):
            q = p.copy()
            q[:, :3] = np.clip(q[:, :3], -1.0, 1.0) * 2.0 - q[:, :3]
            r2 = _dot(q[:, :3])
            q *= np.clip(np.maximum(minRad2 / np.maximum(r2, TINY), minRad2), 0.0, 1.0)[:, None]
            q = q * scale + p0
            p[alive] = q[alive]
            if bailout is not None:
                alive &= _dot(p[:, :3]) <= bailout
        absScalem1 = abs(Scale - 1.0)
        AbsScaleRaisedTo1mIters = abs(Scale) ** (1 - int(Iterations))
        de = (np.linalg.norm(p[:, :3], axis=1) - absScalem1) / p[:, 3] - AbsScaleRaisedTo1mIters
    return p[:, :3], p[:, 3], de


def rrrola_mandelbox(pos, v):
    """The published DE (no bailout), for our parameters where they match
    the source's fixed ones."""
    return rrrola_state(pos, v["scale"], v["iterations"])[2]


def ours_mandelbox(pos, v):
    """Ours on Rrrola's orbit: (1) a bailout (the source iterates always),
    (2) the final |z| / |dr| (the source subtracts |S - 1| / dr and
    |S|^(1 - n), a tighter bound; ours needs the spec's STEP_FACTOR 0.9),
    (3) fold limit, minimum and fixed radius open (the source fixes them at 1,
    0.5, 1: `matches_source` says where they are)."""
    z, w, _ = rrrola_state(pos, v["scale"], v["iterations"], bailout=v["bailout"])
    with np.errstate(over="ignore", invalid="ignore"):
        d = np.linalg.norm(z, axis=1) / np.abs(w)
    return np.where(np.isfinite(d), d, 0.0)


# --- MENGER: Knighty's KIFS loop ------------------------------------------

def knighty_menger_state(z, Scale, Offset, Iterations):
    """Menger.frag's loop (RotAngle 0: rot is the identity). Returns (z, n)."""
    z = _pts(z)
    Offset = np.asarray(Offset, dtype=np.float64)
    n = 0
    while n < int(Iterations):
        z = np.abs(z)
        s = z[:, 0] < z[:, 1]
        z[s, 0], z[s, 1] = z[s, 1].copy(), z[s, 0].copy()
        s = z[:, 0] < z[:, 2]
        z[s, 0], z[s, 2] = z[s, 2].copy(), z[s, 0].copy()
        s = z[:, 1] < z[:, 2]
        z[s, 1], z[s, 2] = z[s, 2].copy(), z[s, 1].copy()
        z[:, 0] = Scale * z[:, 0] - Offset[0] * (Scale - 1.0)
        z[:, 1] = Scale * z[:, 1] - Offset[1] * (Scale - 1.0)
        z[:, 2] = Scale * z[:, 2]
        s = z[:, 2] > 0.5 * Offset[2] * (Scale - 1.0)
        z[s, 2] -= Offset[2] * (Scale - 1.0)
        n += 1
    return z, n


def knighty_menger(p, v):
    """The published DE: length(z) * Scale^-n (the distance to the level-n
    points, not to the sponge's cubes)."""
    z, n = knighty_menger_state(p, v["scale"], v["offset"], v["iterations"])
    return np.linalg.norm(z, axis=1) * float(v["scale"]) ** (-n)


def ours_menger(p, v):
    """Ours on Knighty's orbit: the final distance is the unit box's (the
    sponge's solid cubes) in place of the point's length."""
    z, n = knighty_menger_state(p, v["scale"], v["offset"], v["iterations"])
    q = np.abs(z) - 1.0
    box = np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)
    return box * float(v["scale"]) ** (-n)


# --- QUATERNION_JULIA: the full quaternion derivative ----------------------

def fragmentarium_quaternion_julia(pos, v):
    """QuaternionJulia.frag as published (Threshold = our bailout, c our
    Julia constant); the slice w (0 in the source) is ours, `slice`."""
    pos = _pts(pos)
    c = np.asarray(v["c"], dtype=np.float64)
    p = np.concatenate([pos, np.full((len(pos), 1), float(v.get("slice", 0.0)))], 1)
    dp = np.zeros_like(p)
    dp[:, 0] = 1.0
    alive = np.ones(len(pos), dtype=bool)
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(int(v["iterations"])):
            pv, dv = p[:, 1:], dp[:, 1:]
            ndp = 2.0 * np.concatenate([(p[:, 0] * dp[:, 0] - _dot(pv, dv))[:, None],
                                        p[:, :1] * dv + dp[:, :1] * pv + np.cross(pv, dv)], 1)
            np_ = np.concatenate([(p[:, 0] ** 2 - _dot(pv))[:, None], 2.0 * p[:, :1] * pv], 1) + c
            dp[alive], p[alive] = ndp[alive], np_[alive]
            alive &= _dot(p) <= float(v["bailout"])  # "if (p2 > Threshold) break;"
        r = np.linalg.norm(p, axis=1)
        d = 0.5 * r * np.log(np.maximum(r, TINY)) / np.linalg.norm(dp, axis=1)
    return d


# --- SIERPINSKI: Knighty's KIFS tetrahedron -------------------------------

def _rz(z, deg):
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    return np.stack([c * z[:, 0] - s * z[:, 1], s * z[:, 0] + c * z[:, 1], z[:, 2]], 1)


def _rx(z, deg):
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    return np.stack([z[:, 0], c * z[:, 1] - s * z[:, 2], s * z[:, 1] + c * z[:, 2]], 1)


def knighty_tetrahedron_state(z, Scale, Offset, Iterations, angle1=0.0, angle2=0.0):
    """Tetrahedron.frag's loop: the three folds, z*Scale - Offset*(Scale-1).
    The source rotates by fracRotation1 (about Rot1) *before* the folds and
    by fracRotation2 after the scale; ours rotates about Z *after* the folds
    and about X after the scale: angle1 and angle2 here are ours (both 0 in
    the source's default preset, where the two agree)."""
    z = _pts(z)
    Offset = np.asarray(Offset, dtype=np.float64)
    n = 0
    while n < int(Iterations):
        f = z[:, 0] + z[:, 1] < 0
        z[f, 0], z[f, 1] = -z[f, 1], -z[f, 0].copy()
        f = z[:, 0] + z[:, 2] < 0
        z[f, 0], z[f, 2] = -z[f, 2], -z[f, 0].copy()
        f = z[:, 1] + z[:, 2] < 0
        z[f, 2], z[f, 1] = -z[f, 1], -z[f, 2].copy()
        if angle1:
            z = _rz(z, angle1)
        z = z * Scale - Offset * (Scale - 1.0)
        if angle2:
            z = _rx(z, angle2)
        n += 1
    return z, n


def knighty_tetrahedron(p, v):
    """The published DE, length(z) * Scale^-n (rotations 0)."""
    z, n = knighty_tetrahedron_state(p, v["scale"], v["offset"], v["iterations"])
    return np.linalg.norm(z, axis=1) * float(v["scale"]) ** (-n)


def ours_sierpinski(p, v):
    """Ours: (|z| - |Offset|) * Scale^-n, the published estimate less the
    radius of the level-0 vertex sphere; rotations as `knighty_tetrahedron_state`."""
    z, n = knighty_tetrahedron_state(p, v["scale"], v["offset"], v["iterations"], v["angle1"], v["angle2"])
    return (np.linalg.norm(z, axis=1) - np.linalg.norm(v["offset"])) * float(v["scale"]) ** (-n)


# --- JULIABULB: the blog's Mandelbulb loop, Julia form ---------------------

def _bulb_power(z, r, Power):
    theta = np.arccos(np.clip(z[:, 2] / np.maximum(r, TINY), -1.0, 1.0))
    phi = np.arctan2(z[:, 1], z[:, 0])
    with np.errstate(over="ignore", under="ignore"):
        zr = np.maximum(r, TINY) ** Power
    theta, phi = theta * Power, phi * Power
    return zr[:, None] * np.stack([np.sin(theta) * np.cos(phi), np.sin(phi) * np.sin(theta), np.cos(theta)], 1)


def hvidtfeldts_bulb(pos, Power, Iterations, Bailout, julia=None):
    """The post's DE loop: r = length(z); if (r > Bailout) break; dr =
    pow(r, Power - 1) * Power * dr + 1; z = zr * (...); z += pos. With
    `julia` (ours): z += julia in place of pos and no + 1 in dr (the Julia
    set's derivative is with respect to z0, which has no additive term)."""
    pos = _pts(pos)
    z = pos.copy()
    dr = np.ones(len(pos))
    r = np.zeros(len(pos))
    alive = np.ones(len(pos), dtype=bool)
    add = pos if julia is None else np.asarray(julia, dtype=np.float64)[None, :]
    one = 1.0 if julia is None else 0.0
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):
        for _ in range(int(Iterations)):
            rn = np.linalg.norm(z, axis=1)
            r = np.where(alive, rn, r)
            alive &= ~(rn > Bailout)
            ndr = np.maximum(rn, TINY) ** (Power - 1.0) * Power * dr + one
            nz = _bulb_power(z, rn, Power) + add
            dr = np.where(alive, ndr, dr)
            z = np.where(alive[:, None], nz, z)
        d = 0.5 * np.log(np.maximum(r, TINY)) * r / np.maximum(dr, TINY)
    return d


def ours_juliabulb(p, v):
    """Ours: the Julia form of the post's loop, and max(d, 0) (inside the
    set dr shrinks and d would be far below 0; 0 is a hit and a ray never
    steps back)."""
    return np.maximum(hvidtfeldts_bulb(p, v["power"], v["iterations"], v["escape_radius"], julia=v["julia"]), 0.0)


# --- PSEUDO_KLEINIAN: Knighty's Thing2 loop --------------------------------

def knighty_pk_state(p, CSize, Size, C, MI):
    """Thing2's loop as published: ap = p + 1; for (i < MI && ap != p):
    p = 2 clamp(p, -CSize, CSize) - p; k = max(Size / r2, 1); p *= k;
    DEfactor *= k; p += C. Returns (p, DEfactor)."""
    p = _pts(p)
    CSize, C = np.asarray(CSize, dtype=np.float64), np.asarray(C, dtype=np.float64)
    DEfactor = np.ones(len(p))
    ap = p + 1.0
    for _ in range(int(MI)):
        go = np.any(ap != p, axis=1)
        if not go.any():
            break
        ap = np.where(go[:, None], p, ap)
        q = 2.0 * np.clip(p, -CSize, CSize) - p
        k = np.maximum(Size / np.maximum(_dot(q), TINY), 1.0)
        q = q * k[:, None] + C
        p = np.where(go[:, None], q, p)
        DEfactor = np.where(go, DEfactor * k, DEfactor)
    return p, DEfactor


def knighty_pk_thingy(p, v):
    """The source's "basic shape" line: 0.5 * Thingy(p, TThickness) /
    DEfactor, Thingy(p, e) = (|length(p.xy) p.z| - e) / sqrt(p.p + |e|)
    (Offset 0), in the source's axes."""
    z, k = knighty_pk_state(p, v["box"], v["size"], v["shift"], v["iterations"])
    e = float(v["thickness"])
    rxy = np.hypot(z[:, 0], z[:, 1])
    return np.abs(0.5 * (np.abs(rxy * z[:, 2]) - e) / np.sqrt(_dot(z) + abs(e)) / k)


def ours_pseudo_kleinian(p, v):
    """Ours on Knighty's loop: (1) Blender's Z up: the source's axes are
    p.xzy of ours; (2) the final shape is max(rxy - T, |rxy z| / |z|) (a
    cylinder of radius T about the axis, cut by the source's |rxy z| / |z|
    with no 0.5 and no thickness inside), not the Thingy nor the plane."""
    p = _pts(p)[:, [0, 2, 1]]
    z, k = knighty_pk_state(p, v["box"], v["size"], v["shift"], v["iterations"])
    rxy = np.hypot(z[:, 0], z[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.maximum(rxy - float(v["thickness"]), np.abs(rxy * z[:, 2]) / np.maximum(np.linalg.norm(z, axis=1), TINY)) / k
    return np.where(np.isfinite(d), d, 0.0)


# --- OCTAHEDRON: Knighty's KIFS octahedron --------------------------------

def knighty_octahedron_state(z, Scale, Offset, Iterations):
    """Octahedron.frag's loop (Angle1 = Angle2 = 0: both rotations are the
    identity): four folds, then z*Scale - Offset*(Scale-1). Returns (z, n)."""
    z = _pts(z)
    Offset = np.asarray(Offset, dtype=np.float64)
    n = 0
    while n < int(Iterations):
        f = z[:, 0] + z[:, 1] < 0.0  # if (z.x+z.y<0.0) z.xy = -z.yx;
        z[f, 0], z[f, 1] = -z[f, 1], -z[f, 0].copy()
        f = z[:, 0] + z[:, 2] < 0.0  # if (z.x+z.z<0.0) z.xz = -z.zx;
        z[f, 0], z[f, 2] = -z[f, 2], -z[f, 0].copy()
        f = z[:, 0] - z[:, 1] < 0.0  # if (z.x-z.y<0.0) z.xy = z.yx;
        z[f, 0], z[f, 1] = z[f, 1], z[f, 0].copy()
        f = z[:, 0] - z[:, 2] < 0.0  # if (z.x-z.z<0.0) z.xz = z.zx;
        z[f, 0], z[f, 2] = z[f, 2], z[f, 0].copy()
        z = z * Scale - Offset * (Scale - 1.0)
        n += 1
    return z, n


def knighty_octahedron(p, v):
    """The published DE: (length(z)) * pow(Scale, -float(n))."""
    z, n = knighty_octahedron_state(p, v["scale"], v["offset"], v["iterations"])
    return np.linalg.norm(z, axis=1) * float(v["scale"]) ** (-n)


def ours_octahedron(p, v):
    """Ours: (|z| - |Offset|) * Scale^-n, the published estimate less the
    radius of the ball holding the set (as the Sierpinski's)."""
    z, n = knighty_octahedron_state(p, v["scale"], v["offset"], v["iterations"])
    return (np.linalg.norm(z, axis=1) - np.linalg.norm(v["offset"])) * float(v["scale"]) ** (-n)


# --- ICOSAHEDRON: Knighty's KIFS icosahedron ------------------------------

def _frag_normalize(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.sqrt(v @ v)


def knighty_icosahedron_state(z, Scale, Phi, Offset, iters, prefold=True):
    """Icosahedron.frag: n1, n2, n3 from Phi; the prefolds z = abs(z), then
    t = dot(z, n); if (t > 0) z -= 2 t n for n1, n2, n3, n2; the loop: abs,
    the n1 fold, z = (M * vec4(z, 1)).xyz with M = translate(Offset)
    scale4(Scale) translate(-Offset) (rotations 0). prefold=False (ours,
    for a hybrid's step): the loop alone. Returns (z, n)."""
    z = _pts(z)
    n1 = _frag_normalize([-Phi, Phi - 1.0, 1.0])
    n2 = _frag_normalize([1.0, -Phi, Phi + 1.0])
    n3 = _frag_normalize([0.0, 0.0, -1.0])
    Offset = np.asarray(Offset, dtype=np.float64)

    def fold(z, nn):
        t = z @ nn
        f = t > 0.0
        z[f] -= 2.0 * t[f, None] * nn
        return z
    if prefold:
        z = np.abs(z)
        for nn in (n1, n2, n3, n2):
            z = fold(z, nn)
    n = 0
    while n < int(iters):
        z = fold(np.abs(z), n1)
        z = (z - Offset) * Scale + Offset  # translate(-Offset), scale4(Scale), translate(Offset)
        n += 1
    return z, n


def knighty_icosahedron(p, v):
    """The published DE: (length(z)) * pow(Scale, float(-n))."""
    z, n = knighty_icosahedron_state(p, v["scale"], v["phi"], v["offset"], v["iterations"])
    return np.linalg.norm(z, axis=1) * float(v["scale"]) ** (-n)


def ours_icosahedron(p, v):
    """Ours: (|z| - |Offset|) * Scale^-n on the source's orbit."""
    z, n = knighty_icosahedron_state(p, v["scale"], v["phi"], v["offset"], v["iterations"])
    return (np.linalg.norm(z, axis=1) - np.linalg.norm(v["offset"])) * float(v["scale"]) ** (-n)


# --- AMAZING_SURF: Mandelbulber's AmazingSurfIteration in its loop ---------

def mandelbulber_amazing_surf_state(pos, scale, additionConstant111, minR05, maxN, bailout,
                                    scaleVary=0.0, scale1=1.0):
    """AmazingSurfIteration (double) as published, inside Compute()'s loop:
    aux.actualScale = mad(|actualScale| - 1, scaleVary, scale); the x and y
    folds z = |z + a| - |z - a| - z; rr = dot(z, z); dividend = rr < sqrt(minR)
    ? sqrt(minR) : min(rr, 1); m = actualScale / dividend; z *= m * scale1 +
    (1 - scale1); aux.DE = aux.DE |m| + 1; (addCpixelEnabledFalse, the
    cylinder fold and the rotation off); then the loop's z += (c.y, c.x, c.z)
    and `if (r > bailout) break`. Returns (z, aux.DE, r)."""
    c = _pts(pos)
    z = c.copy()
    a = np.asarray(additionConstant111, dtype=np.float64)
    DE = np.ones(len(z))
    actualScale = np.full(len(z), float(scale))
    r = np.linalg.norm(z, axis=1)
    alive = np.ones(len(z), dtype=bool)
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(int(maxN)):
            aS = (np.abs(actualScale) - 1.0) * scaleVary + scale
            q = z.copy()
            q[:, 0] = np.abs(q[:, 0] + a[0]) - np.abs(q[:, 0] - a[0]) - q[:, 0]
            q[:, 1] = np.abs(q[:, 1] + a[1]) - np.abs(q[:, 1] - a[1]) - q[:, 1]
            rr = _dot(q)
            sqrtMinR = np.sqrt(minR05)
            dividend = np.where(rr < sqrtMinR, sqrtMinR, np.minimum(rr, 1.0))
            m = aS / dividend
            q *= (m * scale1 + 1.0 * (1.0 - scale1))[:, None]
            nDE = DE * np.abs(m) + 1.0
            q += c[:, [1, 0, 2]]  # CVector4(const_c.y, const_c.x, const_c.z, 0)
            z[alive], DE[alive], actualScale[alive] = q[alive], nDE[alive], aS[alive]
            r = np.where(alive, np.linalg.norm(z, axis=1), r)
            alive &= ~(r > bailout)
    return z, DE, r


def mandelbulber_amazing_surf(p, v):
    """The published DE: r / fabs(aux.DE) (aux.DE > 0 always here)."""
    _z, DE, r = mandelbulber_amazing_surf_state(p, v["scale"], v["fold"], v["min_radius"], v["iterations"],
                                               v["escape_radius"])
    return r / np.abs(DE)


# --- ABOX_MOD_KALI: Mandelbulber's AboxModKaliIteration in its loop --------

def mandelbulber_loop(pos, iteration, maxN, bailout, swap_c=False):
    """Compute()'s loop for one formula (no hybrid, no Julia): z = c = the
    point, aux.DE = 1; each pass z = iteration(z, aux), then z += c (for
    aboxMod1 / amazingSurf c.y, c.x, c.z), r = z.Length(), `if (r > bailout)
    break`. Returns (z, aux.DE, r)."""
    c = _pts(pos)
    z = c.copy()
    DE = np.ones(len(z))
    r = np.linalg.norm(z, axis=1)
    alive = np.ones(len(z), dtype=bool)
    add = c[:, [1, 0, 2]] if swap_c else c
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(int(maxN)):
            q, nDE = iteration(z.copy(), DE.copy())
            q = q + add
            z[alive], DE[alive] = q[alive], nDE[alive]
            r = np.where(alive, np.linalg.norm(z, axis=1), r)
            alive &= ~(r > bailout)
    return z, DE, r


def abox_mod_kali_iteration(additionConstant0555, minR06, scale015):
    """AboxModKaliIteration (double) as published."""
    a = np.asarray(additionConstant0555, dtype=np.float64)

    def it(z, DE):
        z = a - np.abs(z)
        rr = _dot(z)
        MinR = minR06
        dividend = np.where(rr < MinR, MinR, np.minimum(rr, 1.0))
        m = scale015 / dividend
        z = z * m[:, None]
        return z, DE * np.abs(m) + 1.0
    return it


def mandelbulber_abox_mod_kali(p, v):
    """The published DE: r / fabs(aux.DE)."""
    it = abox_mod_kali_iteration(v["corner"], v["min_radius"], v["scale"])
    _z, DE, r = mandelbulber_loop(p, it, v["iterations"], v["escape_radius"])
    return r / np.abs(DE)


# --- BRISTORBROT: Mandelbulber's BristorbrotIteration in its loop -----------

def mandelbulber_bristorbrot_state(pos, maxN, bailout, plus_one=False):
    """BristorbrotIteration (double) as published: aux->r_dz = aux->r_dz *
    2 * aux->r (aux->r: |z| before the step); newx = mad(-z.z, z.z, mad(z.x,
    z.x, -z.y * z.y)); newy = z.y (2 z.x - z.z); newz = z.z (2 z.x + z.y); in
    Compute()'s loop (z += c, break at r > bailout). plus_one (ours): r_dz
    gets + 1 each step, the derivative with respect to c. Returns (z, r_dz, r)."""
    c = _pts(pos)
    z = c.copy()
    r_dz = np.ones(len(z))
    r = np.linalg.norm(z, axis=1)
    alive = np.ones(len(z), dtype=bool)
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(int(maxN)):
            nr_dz = r_dz * 2.0 * r + (1.0 if plus_one else 0.0)
            newx = -z[:, 2] * z[:, 2] + (z[:, 0] * z[:, 0] + (-z[:, 1] * z[:, 1]))
            newy = z[:, 1] * (2.0 * z[:, 0] - z[:, 2])
            newz = z[:, 2] * (2.0 * z[:, 0] + z[:, 1])
            q = np.stack([newx, newy, newz], 1) + c
            z[alive], r_dz[alive] = q[alive], nr_dz[alive]
            r = np.where(alive, np.linalg.norm(z, axis=1), r)
            alive &= ~(r > bailout)
    return z, r_dz, r


def mandelbulber_bristorbrot(p, v):
    """The published DE: 0.5 * r * log(r) / aux.r_dz."""
    _z, r_dz, r = mandelbulber_bristorbrot_state(p, v["iterations"], v["escape_radius"])
    with np.errstate(divide="ignore", invalid="ignore"):
        return 0.5 * r * np.log(r) / r_dz


def ours_bristorbrot(p, v):
    """Ours on the source's loop: r_dz' = 2 r r_dz + 1 (the source has no + 1)."""
    _z, r_dz, r = mandelbulber_bristorbrot_state(p, v["iterations"], v["escape_radius"], plus_one=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = 0.5 * r * np.log(np.maximum(r, TINY)) / r_dz
    return np.where(np.isfinite(d), d, 0.0)


# --- QUATERNION_MANDELBROT: Mandelbulber's QuaternionIteration in its loop --

def mandelbulber_quaternion_state(pos, initialWAxis, maxN, bailout, plus_one=False):
    """QuaternionIteration (double) as published: aux->r_dz = aux->r_dz *
    2 * aux->r; newx = mad(-z.z, z.z, mad(z.x, z.x, -z.y * z.y)) - z.w * z.w;
    newy, newz, neww = 2 z.x z.y, 2 z.x z.z, 2 z.x z.w; in Compute()'s loop
    with z = (point, initialWAxis), const_c = z, z += const_c, r = |z| (4D),
    break at r > bailout. plus_one (ours): + 1 in r_dz each step.
    Returns (z, r_dz, r)."""
    p = _pts(pos)
    z = np.concatenate([p, np.full((len(p), 1), float(initialWAxis))], 1)
    c = z.copy()
    r_dz = np.ones(len(z))
    r = np.linalg.norm(z, axis=1)
    alive = np.ones(len(z), dtype=bool)
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(int(maxN)):
            nr_dz = r_dz * 2.0 * r + (1.0 if plus_one else 0.0)
            x, y, w3, w = z[:, 0], z[:, 1], z[:, 2], z[:, 3]
            newx = (-w3 * w3 + (x * x + (-y * y))) - w * w
            q = np.stack([newx, 2.0 * x * y, 2.0 * x * w3, 2.0 * x * w], 1) + c
            z[alive], r_dz[alive] = q[alive], nr_dz[alive]
            r = np.where(alive, np.linalg.norm(z, axis=1), r)
            alive &= ~(r > bailout)
    return z, r_dz, r


def mandelbulber_quaternion(p, v):
    """The published DE: 0.5 * r * log(r) / aux.r_dz."""
    _z, r_dz, r = mandelbulber_quaternion_state(p, v["slice"], v["iterations"], v["escape_radius"])
    with np.errstate(divide="ignore", invalid="ignore"):
        return 0.5 * r * np.log(r) / r_dz


def ours_quaternion_mandelbrot(p, v):
    """Ours on the source's loop: r_dz' = 2 r r_dz + 1."""
    _z, r_dz, r = mandelbulber_quaternion_state(p, v["slice"], v["iterations"], v["escape_radius"], plus_one=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = 0.5 * r * np.log(np.maximum(r, TINY)) / r_dz
    return np.where(np.isfinite(d), d, 0.0)


# --- BURNING_SHIP, JULIA: Fragmentarium's 2DJulia.frag loop (2D) ------------

def _cMul(a, b):
    """Complex.frag: vec2(a.x*b.x - a.y*b.y, a.x*b.y + a.y*b.x)."""
    return np.stack([a[:, 0] * b[:, 0] - a[:, 1] * b[:, 1], a[:, 0] * b[:, 1] + a[:, 1] * b[:, 0]], 1)


def burning_ship_formula(z, c):
    """BurningShip.frag: z = abs(z); z = cMul(z, z); z.y = -z.y; z += c."""
    z = np.abs(z)
    z = _cMul(z, z)
    z[:, 1] = -z[:, 1]
    return z + c


def tutorial_formula(z, offset):
    """01 - Simple 2D Escape Time Fractal.frag: z = cMul(z, z) + offset."""
    return _cMul(z, z) + offset


def fragmentarium_2d_count(c, formula, Iterations, escape, julia=None):
    """2DJulia.frag's color() loop (ColoringType 2): z = c; for (i = 0; i <
    Iterations; i++) { z = formula(z, Julia ? c2 : c); if (dot(z, z) >
    escape) break; }. Returns the source's i per point (Iterations where
    none escaped)."""
    c = np.array(c, dtype=np.float64).reshape(-1, 2)
    z = c.copy()
    add = c if julia is None else np.broadcast_to(np.asarray(julia, dtype=np.float64), c.shape)
    i = np.full(len(c), int(Iterations))
    alive = np.ones(len(c), dtype=bool)
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(int(Iterations)):
            z = np.where(alive[:, None], formula(z, add), z)
            out = alive & (_dot(z) > escape)
            i[out] = k
            alive &= ~out
            if not alive.any():
                break
    return i


def _ours_count(i, Iterations):
    """Ours counts the steps taken: the source's i + 1 where an orbit
    escaped, Iterations where none did."""
    return np.where(i < int(Iterations), i + 1, int(Iterations))


def ours_burning_ship(c, v):
    return _ours_count(fragmentarium_2d_count(c, burning_ship_formula, v["iterations"], v["bailout"]),
                       v["iterations"])


def ours_julia(c, v):
    return _ours_count(fragmentarium_2d_count(c, tutorial_formula, v["iterations"], v["bailout"], julia=v["c"]),
                       v["iterations"])


# The 2D formulas' escape counts (the Steps pass of a render), each on its
# source's loop: fid -> f(points (N, 2) on the plane z = 0, values) -> counts.
ESCAPES = {
    "BURNING_SHIP": ours_burning_ship,
    "JULIA": ours_julia,
}
ESCAPE_DIFFERENCES = {
    "BURNING_SHIP": "count i + 1 at an escape (the source: i); bands by the count (the source: smooth colouring, "
                    "PreIterations); Bailout is the source's escape = 10^EscapeSize",
    "JULIA": "as the Burning Ship's; the Julia constant c is the source's (JuliaX, JuliaY), our default "
             "(-0.8, 0.156)",
}


# --- HYBRID: the members' published steps, alternated ----------------------

def _step_mandelbulb(z, dr, pos, m):
    r = np.linalg.norm(z, axis=1)
    return _bulb_power(z, r, m["power"]) + pos, np.maximum(r, TINY) ** (m["power"] - 1.0) * m["power"] * dr + 1.0


def _step_juliabulb(z, dr, pos, m):
    r = np.linalg.norm(z, axis=1)
    return _bulb_power(z, r, m["power"]) + np.asarray(m["julia"]), np.maximum(r, TINY) ** (m["power"] - 1.0) * m["power"] * dr


def _step_mandelbox(z, dr, pos, m):
    # Rrrola's one iteration on (z, dr) (fold constants of the source).
    minRad2 = 0.25
    z = np.clip(z, -1.0, 1.0) * 2.0 - z
    k = np.clip(np.maximum(minRad2 / np.maximum(_dot(z), TINY), minRad2), 0.0, 1.0) / minRad2
    return z * (k * m["scale"])[:, None] + pos, dr * k * abs(m["scale"]) + 1.0


def _step_menger(z, dr, pos, m):
    return knighty_menger_state(z, m["scale"], m["offset"], 1)[0], dr * m["scale"]


def _step_sierpinski(z, dr, pos, m):
    return knighty_tetrahedron_state(z, m["scale"], m["offset"], 1, m["angle1"], m["angle2"])[0], dr * m["scale"]


def _step_octahedron(z, dr, pos, m):
    return knighty_octahedron_state(z, m["scale"], m["offset"], 1)[0], dr * m["scale"]


def _step_icosahedron(z, dr, pos, m):
    # One pass of the source's loop body, without its prefolds.
    return knighty_icosahedron_state(z, m["scale"], m["phi"], m["offset"], 1, prefold=False)[0], dr * m["scale"]


def _step_amazing_surf(z, dr, pos, m):
    # One iteration on (z, dr): the state's loop from z, adding pos swapped.
    zz = _pts(z)
    a = np.asarray(m["fold"], dtype=np.float64)
    zz[:, 0] = np.abs(zz[:, 0] + a[0]) - np.abs(zz[:, 0] - a[0]) - zz[:, 0]
    zz[:, 1] = np.abs(zz[:, 1] + a[1]) - np.abs(zz[:, 1] - a[1]) - zz[:, 1]
    rr = _dot(zz)
    q = np.sqrt(m["min_radius"])
    k = m["scale"] / np.where(rr < q, q, np.minimum(rr, 1.0))
    return zz * k[:, None] + _pts(pos)[:, [1, 0, 2]], dr * np.abs(k) + 1.0


def _step_abox_mod_kali(z, dr, pos, m):
    zz, d = abox_mod_kali_iteration(m["corner"], m["min_radius"], m["scale"])(_pts(z), dr)
    return zz + pos, d


def _step_bristorbrot(z, dr, pos, m):
    # One pass of the source's step from z (its r_dz with our + 1), adding pos.
    zz = _pts(z)
    r = np.linalg.norm(zz, axis=1)
    newx = -zz[:, 2] * zz[:, 2] + (zz[:, 0] * zz[:, 0] + (-zz[:, 1] * zz[:, 1]))
    newy = zz[:, 1] * (2.0 * zz[:, 0] - zz[:, 2])
    newz = zz[:, 2] * (2.0 * zz[:, 0] + zz[:, 1])
    return np.stack([newx, newy, newz], 1) + pos, dr * 2.0 * r + 1.0


HYBRID_STEPS = {"MANDELBULB": _step_mandelbulb, "JULIABULB": _step_juliabulb, "MANDELBOX": _step_mandelbox,
                "MENGER": _step_menger, "SIERPINSKI": _step_sierpinski, "OCTAHEDRON": _step_octahedron,
                "ICOSAHEDRON": _step_icosahedron, "AMAZING_SURF": _step_amazing_surf,
                "ABOX_MOD_KALI": _step_abox_mod_kali, "BRISTORBROT": _step_bristorbrot}


def ours_hybrid(p, v):
    """Ours: formula_a iterations_a times, then b, then c, round after round,
    `iterations` steps in all, stopping where |z|^2 passes the bailout; the
    final distance |z| / dr (LINEAR) or 0.5 log|z| |z| / dr (LOG). Each
    step is its source's (above); v["members"][ID] are the members' values."""
    pos = _pts(p)
    seq = []
    for slot in "abc":
        seq += [v["formula_" + slot]] * max(int(v["iterations_" + slot]), 0)
    z, dr = pos.copy(), np.ones(len(pos))
    alive = np.ones(len(pos), dtype=bool)
    with np.errstate(all="ignore"):
        for i in range(int(v["iterations"]) if seq else 0):
            fid = seq[i % len(seq)]
            nz, ndr = HYBRID_STEPS[fid](z, dr, pos, v["members"][fid])
            z = np.where(alive[:, None], nz, z)
            dr = np.where(alive, ndr, dr)
            alive &= _dot(z) <= v["bailout"]
        r = np.linalg.norm(z, axis=1)
        adr = np.maximum(np.abs(dr), TINY)
        d = 0.5 * np.log(np.maximum(r, TINY)) * r / adr if v["distance_estimate"] == 'LOG' else r / adr
    return np.where(np.isfinite(d), d, 0.0)


# Our formula's DE, each built on its source's loop (the tests compare the
# shipped GLSL with these).
OURS = {
    "MANDELBOX": ours_mandelbox,
    "MENGER": ours_menger,
    "QUATERNION_JULIA": fragmentarium_quaternion_julia,
    "SIERPINSKI": ours_sierpinski,
    "JULIABULB": ours_juliabulb,
    "PSEUDO_KLEINIAN": ours_pseudo_kleinian,
    "HYBRID": ours_hybrid,
    "OCTAHEDRON": ours_octahedron,
    "ICOSAHEDRON": ours_icosahedron,
    "AMAZING_SURF": mandelbulber_amazing_surf,
    "ABOX_MOD_KALI": mandelbulber_abox_mod_kali,
    "BRISTORBROT": ours_bristorbrot,
    "QUATERNION_MANDELBROT": ours_quaternion_mandelbrot,
}

# The sources' own DEs, unchanged (where a parameter of ours matches the
# source's fixed value: `matches_source`).
PUBLISHED = {
    "MANDELBOX": rrrola_mandelbox,
    "MENGER": knighty_menger,
    "QUATERNION_JULIA": fragmentarium_quaternion_julia,
    "SIERPINSKI": knighty_tetrahedron,
    "JULIABULB": lambda p, v: hvidtfeldts_bulb(p, v["power"], v["iterations"], v["escape_radius"], julia=v["julia"]),
    "PSEUDO_KLEINIAN": lambda p, v: knighty_pk_thingy(_pts(p)[:, [0, 2, 1]], v),
    "OCTAHEDRON": knighty_octahedron,
    "ICOSAHEDRON": knighty_icosahedron,
    "AMAZING_SURF": mandelbulber_amazing_surf,
    "ABOX_MOD_KALI": mandelbulber_abox_mod_kali,
    "BRISTORBROT": mandelbulber_bristorbrot,
    "QUATERNION_MANDELBROT": mandelbulber_quaternion,
}

DIFFERENCES = {
    "MANDELBOX": "bailout (the source has none); final |z|/|dr| (the source: (|z| - |S-1|)/dr - |S|^(1-n)); "
                 "fold limit, minimum and fixed radius open (the source: 1, 0.5, 1)",
    "MENGER": "final: the unit box's distance (the source: length(z)); no rotation",
    "QUATERNION_JULIA": "the slice w open (the source: 0); scalar |q'| (the source: the full quaternion dp)",
    "SIERPINSKI": "final (|z| - |Offset|) * S^-n (the source: |z| * S^-n); rotations about Z after the folds "
                  "and X after the scale (the source: about Rot1 before the folds)",
    "JULIABULB": "the Julia seed in place of the point, no + 1 in dr; max(d, 0)",
    "PSEUDO_KLEINIAN": "axes p.xzy; final max(rxy - T, |rxy z|/|z|) (the source: 0.5 Thingy or the plane)",
    "HYBRID": "the sequence rule and the LINEAR / LOG final are ours",
    "OCTAHEDRON": "final (|z| - |Offset|) * S^-n (the source: |z| * S^-n); no rotations (the source's default)",
    "ICOSAHEDRON": "final (|z| - |Offset|) * S^-n (the source: |z| * S^-n); no rotations (the source's default); "
                   "a hybrid step is the loop's body without the prefolds",
    "AMAZING_SURF": "the source's DE unchanged; fixed: Scale Vary 0, the inversion blend (scale1) 1, no cylinder "
                    "fold, no rotation, no Julia, constant multiplier (1, 1, 1)",
    "ABOX_MOD_KALI": "the source's DE unchanged; our default Scale 2.5 (the source's 1.5 fills all space); no main "
                     "rotation (the source's default), no Julia",
    "BRISTORBROT": "+ 1 in the running derivative each step (the source's r_dz = 2 r r_dz has none)",
    "QUATERNION_MANDELBROT": "+ 1 in the running derivative each step (the source's r_dz = 2 r r_dz has none); "
                             "no hybrid member (the orbit is 4D)",
}


def _less_offset_ball(points, v, pub):
    """The KIFS' documented difference: ours is the source's DE less
    |Offset| * Scale^-n, at every point."""
    return np.ones(len(points), dtype=bool), pub - np.linalg.norm(v["offset"]) * float(v["scale"]) ** (
        -int(v["iterations"]))


# How ours follows from the source's unchanged DE where the difference is a
# formula of it: fid -> f(points, values, published) -> (mask of points where
# it holds exactly, ours there). tests/test_outside_reference.py checks it.
RELATIONS = {
    "OCTAHEDRON": _less_offset_ball,
    "ICOSAHEDRON": _less_offset_ball,
}


def matches_source(fid, v):
    """Whether our parameter values are ones the source itself can take."""
    if fid == "MANDELBOX":
        return (v["fold_limit"], v["min_radius"], v["fixed_radius"]) == (1.0, 0.5, 1.0)
    if fid == "SIERPINSKI":
        return v["angle1"] == 0.0 and v["angle2"] == 0.0
    if fid == "QUATERNION_JULIA":
        return v["slice"] == 0.0
    return True
