"""Error of a render against a reference render of the same view: what the
speed-for-accuracy trade costs. Pure numpy."""

import numpy as np


def error_rates(reference_info, info, footprint, ortho=False):
    """(hit/miss flip share, share of both-hit pixels' distances off by more
    than one footprint, as a share of all pixels)."""
    ref_hit = reference_info[..., 2] > 0
    hit = info[..., 2] > 0
    t_ref, t = reference_info[..., 1], info[..., 1]
    tol = np.full(t_ref.shape, footprint) if ortho else np.maximum(t_ref * footprint, 1e-7)
    off = ref_hit & hit & (np.abs(t - t_ref) > tol)
    return float((ref_hit != hit).mean()), float(off.mean())


def depth_agreement(reference_info, info, footprint, ortho=False):
    """(share of both-hit pixels whose ray distance lies within one pixel
    footprint of the reference's, 99th percentile of that error in
    footprints): the accuracy issue's depth measure."""
    both = (reference_info[..., 2] > 0) & (info[..., 2] > 0)
    if not both.any():
        return 1.0, 0.0
    t_ref, t = reference_info[..., 1][both], info[..., 1][both]
    tol = np.full(t_ref.shape, footprint) if ortho else np.maximum(t_ref * footprint, 1e-7)
    err = np.abs(t - t_ref) / tol
    return float((err <= 1.0).mean()), float(np.percentile(err, 99))


def artefact_rate(reference_info, info, footprint, ortho=False):
    """Share of pixels whose hit/miss differs from the reference or whose ray
    distance is off by more than one pixel footprint.

    *_info: (H, W, 4) info pass (y: ray distance t, z: status, 0 = miss).
    footprint: radians per pixel (perspective) or world units (ortho)."""
    ref_hit = reference_info[..., 2] > 0
    hit = info[..., 2] > 0
    t_ref, t = reference_info[..., 1], info[..., 1]
    tol = np.full(t_ref.shape, footprint) if ortho else np.maximum(t_ref * footprint, 1e-7)
    off = ref_hit & hit & (np.abs(t - t_ref) > tol)
    return float(((ref_hit != hit) | off).mean())


# A GPU warp: 32 lanes of an 8x8 work group, one after another along x,
# so 8 pixels wide and 4 rows tall (gl_LocalInvocationIndex = x + 8 y).
WARP_BLOCK = (4, 8)


def warp_de(steps):
    """Warp DE: the mean over the frame's 8x4 pixel blocks of each block's
    largest DE count. A warp runs its lanes in lockstep, so a one-loop trace
    costs a block its slowest pixel: GPU time follows this within about 15 %
    where mean DE per pixel misses by up to 15x. steps: (H, W) DE counts
    (the Steps pass, info x), row 0 the bottom row as the GPU's y = 0; a
    block cut by the frame's edge counts its pixels inside."""
    steps = np.asarray(steps, dtype=np.float64)
    h, w = steps.shape
    bh, bw = WARP_BLOCK
    padded = np.full(((h + bh - 1) // bh * bh, (w + bw - 1) // bw * bw), -np.inf)
    padded[:h, :w] = steps
    blocks = padded.reshape(padded.shape[0] // bh, bh, padded.shape[1] // bw, bw)
    return float(blocks.max(axis=(1, 3)).mean())


def status_counts(info):
    """(pixels, hits, out of steps) of an info pass (z: status 0 miss, 1 hit,
    2 out of steps): what frame_warnings needs, summed over tiles."""
    status = info[..., 2]
    return int(status.size), int((status > 0).sum()), int((status == 2).sum())


def frame_warnings(settings, counts, eye_inside, label):
    """What a user must hear about a frame that looks fine but is not, or
    looks wrong for a reason of the settings (a render report's warnings).

    counts: status_counts of the frame; eye_inside: the float64 DE says the
    camera is inside the set; label: the formula's name."""
    out = []
    pixels, hits, out_of_steps = counts
    if eye_inside:
        out.append("the camera is inside the %s: every ray hits at once (move the camera out)" % label)
    if pixels and out_of_steps > 0.5 * pixels:
        out.append("%d%% of rays ran out of Max Steps (%d) before a hit or the View Distance: raise Max Steps "
                   "or the Epsilon" % (round(100.0 * out_of_steps / pixels), settings.max_steps))
    if pixels and not hits and not eye_inside:
        out.append("no ray hit the %s within View Distance %g: the frame shows only the background"
                   % (label, settings.view_distance))
    return out


def without_acceleration(desc):
    """A frame's Description as given, but traced plainly (the reference):
    acceleration 'NONE' and no secant finish, so every shortcut is measured
    against the plain sphere trace of the same termination rule."""
    return desc.replace(acceleration='NONE', secant_finish=False)
