"""Where a temporal cache's frame goes, in warp DE per pass, beside no cache.

    .venv/bin/python -m bench cache-passes --resolution 320 180 --frames 40
    .venv/bin/python -m bench cache-passes --scenarios flythrough slide still

Each frame of a scenario is traced twice through one drawing core each,
outside render() (as the viewport does): with the Temporal Cache
(Reproject) and without acceleration (NONE), same rules (the view's own:
the MSc report's). A GPU warp (8x4 pixels of an 8x8 group) pays its
slowest lane, so each pass's cost is its warps' largest DE counts summed,
over the frame's 8x4 blocks (pipeline/metrics.warp_de; the passes add up):
- warm: the cached pass over the frame's pixels, a deferred pixel costing
  what it spent there (0, or the one step that hit at once);
- cold: the deferred pixels, packed in list order into the dispatch's
  8x8 groups (shaders/trace_comp.glsl FT_COLD_PASS: entry k at
  (k % (groups x 8), k / (groups x 8)));
- the scatter takes no DE estimate (texture work only);
- rounds: the same rays in Compact Rays' rounds (pipeline/options.py
  round_budgets; a moving cache takes them in place of its cold pass and
  traces the same steps, tests/test_rounds.py), modelled on the frame's
  Steps: the first round in place over the 8x8 groups, each later one over
  the list of rays still going, 32 consecutive entries a warp, the groups'
  runs of entries in dispatch order (a GPU's atomics give about that
  order). NONE's rays in rounds beside.
Scenarios: the MSc report's flythrough and artefact slide (their first
frames) and a still camera (hall_of_pillars/default). Prints a table (means
over the frames after the first) and writes CSV; llvmpipe ms beside."""

import argparse
import statistics

import numpy as np

import measure

SCENARIOS = ("flythrough", "slide", "still")


def cold_warps(costs, stride, blocks):
    """Sum over the cold pass's warps of the largest cost, over the frame's
    8x4 block count: the deferred list laid out as the dispatch takes it."""
    n = len(costs)
    if n == 0:
        return 0.0
    rows = (n + stride - 1) // stride
    grid = np.full((rows, stride), -np.inf)
    grid.ravel()[:n] = costs
    pad = np.full(((rows + 3) // 4 * 4, stride), -np.inf)
    pad[:rows] = grid
    m = pad.reshape(pad.shape[0] // 4, 4, stride // 8, 8).max(axis=(1, 3))
    return float(m[np.isfinite(m)].sum() / blocks)


# The deferred list and its count as floats (exact below 2^24: pixel
# indices and step counts): read back as integer images they came out
# wrong (GPUTexture.read() and a frame buffer's UINT read alike).
_COPY = """
void main()
{
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (p.x >= imageSize(out_list).x || p.y >= imageSize(out_list).y) {
    return;
  }
  uvec4 e = imageLoad(cold_list, p);
  uint n = imageLoad(cold_count, ivec2(0)).x;
  imageStore(out_list, p, vec4(float(e.x), float(e.y), float(n), 0.0));
}
"""
_copy = []


def rounds_warp(steps, budgets):
    """Warp DE of a frame's rays (Steps, (H, W)) traced in rounds of these
    budgets, the last to the end: each round's warps' largest steps taken in
    that round, summed, over the frame's 8x4 block count."""
    h, w = steps.shape
    blocks = ((h + 3) // 4) * ((w + 7) // 8)
    first = np.minimum(steps, budgets[0])
    cost = warp_sum(first)
    y, x = np.mgrid[0:h, 0:w]
    order = np.lexsort((x % 8, y % 8, x // 8, y // 8))
    rest = (steps - first).ravel()[order]
    rest = rest[rest > 0]
    for b in tuple(budgets[1:]) + (np.inf,):
        if rest.size == 0:
            break
        take = np.minimum(rest, b)
        padded = np.zeros((take.size + 31) // 32 * 32)
        padded[:take.size] = take
        cost += padded.reshape(-1, 32).max(axis=1).sum()
        rest = rest - take
        rest = rest[rest > 0]
    return cost / blocks


def warp_sum(steps):
    """The sum over a frame's 8x4 blocks of each block's largest count."""
    h, w = steps.shape
    pad = np.zeros(((h + 3) // 4 * 4, (w + 7) // 8 * 8))
    pad[:h, :w] = steps
    return float(pad.reshape(pad.shape[0] // 4, 4, pad.shape[1] // 8, 8).max(axis=(1, 3)).sum())


def read_list(ft, cache, w, h):
    """(count, entries (count, 2) int64: pixel index, DE evaluations spent)."""
    import gpu
    if not _copy:
        info = gpu.types.GPUShaderCreateInfo()
        info.image(0, 'RG32UI', 'UINT_2D', 'cold_list', qualifiers={'READ'})
        info.image(1, 'R32UI', 'UINT_2D', 'cold_count', qualifiers={'READ'})
        info.image(2, 'RGBA32F', 'FLOAT_2D', 'out_list', qualifiers={'WRITE'})
        info.local_group_size(8, 8)
        info.compute_source(_COPY)
        _copy.append(gpu.shader.create_from_info(info))
    sh = _copy[0]
    out = ft.gpu_textures.new((w, h), 'RGBA32F')
    sh.bind()
    sh.image('cold_list', cache.cold_list)
    sh.image('cold_count', cache.cold_count)
    sh.image('out_list', out)
    gpu.compute.dispatch(sh, (w + 7) // 8, (h + 7) // 8, 1)
    a = np.asarray(out.read().to_list(), dtype=np.float64).reshape(-1, 4)
    count = int(a[0, 2])
    return count, a[:count, :2].astype(np.int64)


def frame_passes(ft, core, frame_ms, moving, budgets):
    """{warm, cold, total, de, deferred, ms} of the cache's last trace;
    moving: a warm frame whose camera moved (the scatter and the cold pass ran)."""
    info = core.info
    h, w = info.shape[:2]
    steps = info[..., 0].astype(np.float64)
    warm = steps.copy()
    cold = np.zeros(0)
    cache = core.cache
    count, entries = read_list(ft, cache, w, h) if moving else (0, None)
    if count:
        pix, spent = entries[:, 0], entries[:, 1].astype(np.float64)
        flat = warm.reshape(-1)
        cold = steps.reshape(-1)[pix] - spent
        flat[pix] = spent
    blocks = ((h + 3) // 4) * ((w + 7) // 8)
    warm_warp = ft.pipeline.metrics.warp_de(warm)
    cold_warp = cold_warps(cold, ((w + 7) // 8) * 8, blocks)
    return dict(warm=warm_warp, cold=cold_warp, total=warm_warp + cold_warp, de=float(steps.mean()),
                deferred=len(cold) / float(w * h), ms=frame_ms, rounds=rounds_warp(steps, budgets))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    measure.add_common(ap, "cache_passes.csv", frames=40)
    ap.set_defaults(resolution=(320, 180))
    ap.add_argument("--scenarios", nargs="+", default=list(SCENARIOS), choices=SCENARIOS)
    ap.add_argument("--preset", default=None, help="a shipped quality preset instead of the view's own rules")
    ap.add_argument("--compact-rays", action="store_true",
                    help="trace both with Compact Rays (the cache's moving frames then take the rounds in place of "
                         "the cold pass): the ms columns are the rounds' own")
    ap.add_argument("--steps-npz", default=None,
                    help="also write each frame's Steps (NONE's and the cache's, bottom row first) to this .npz")
    args = ap.parse_args(argv)
    measure.check_common(ap, args)
    bpy, ft, scene, _user = measure.start("ft-cache-passes-")
    measure.init_gpu(bpy, scene)
    w, h = args.resolution
    rows = []
    saved = {}
    print("%-11s %6s %9s %9s | %9s %9s %9s %9s %9s %8s | %8s | %11s %12s %8s | %9s %9s" % (
        "scenario", "frames", "NONE DE", "NONE warp", "cache DE", "warm warp", "cold warp", "warp", "deferred",
        "x warp", "x DE", "NONE rounds", "cache rounds", "x NONE", "NONE ms", "cache ms"))
    for name in args.scenarios:
        scene.animation_data_clear()
        if scene.camera is not None:
            scene.camera.animation_data_clear()
        if name == "still":
            bpy.ops.fractal_tracer.gallery_view(view="hall_of_pillars/default")
        else:
            bpy.ops.fractal_tracer.seed_animation(
                animation='FLYTHROUGH' if name == "flythrough" else 'ARTEFACT_SLIDE')
        if args.preset:
            measure.apply_candidate(bpy, scene, args.preset)
        s = scene.fractal_tracer
        s.shading = 'SEED'
        s.acceleration, s.cache_mode = 'TEMPORAL_CACHE', 'REPROJECT'
        s.compact_rays = args.compact_rays
        cached, plain = ft.pipeline.core.DrawCore(), ft.pipeline.core.DrawCore()
        start = scene.frame_current if name == "still" else scene.frame_start
        frames = []
        last = None
        try:
            for f in range(start, start + args.frames):
                scene.frame_set(f)
                view = ft.sync.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(), w, h)
                desc = ft.sync.read(scene)
                st = cached.trace(desc, view)
                moving = last is not None and not ft.pipeline.temporal_cache.same_view(last, view)
                last = view
                budgets = ft.pipeline.options.current.round_budgets
                row = frame_passes(ft, cached, st.ms, moving, budgets)
                none = plain.trace(ft.pipeline.metrics.without_acceleration(desc), view)
                row.update(none_de=none.mean_evaluations, none_warp=ft.pipeline.metrics.warp_de(plain.info[..., 0]),
                           none_ms=none.ms, none_rounds=rounds_warp(plain.info[..., 0].astype(np.float64), budgets))
                if args.steps_npz:
                    saved["%s|%d|none" % (name, f)] = plain.info[..., 0].copy()
                    saved["%s|%d|cache" % (name, f)] = cached.info[..., 0].copy()
                frames.append(row)
        finally:
            cached.free()
            plain.free()
        kept = frames[1:]  # the first frame is cold
        mean = lambda k: statistics.mean(r[k] for r in kept)  # noqa: E731
        row = dict(scenario=name, frames=len(kept), width=w, height=h, rules=args.preset or "the view's",
                   compact_rays=args.compact_rays,
                   none_de_per_px=round(mean("none_de"), 3), none_warp_de=round(mean("none_warp"), 3),
                   cache_de_per_px=round(mean("de"), 3), warm_warp_de=round(mean("warm"), 3),
                   cold_warp_de=round(mean("cold"), 3), cache_warp_de=round(mean("total"), 3),
                   deferred_share=round(mean("deferred"), 4),
                   none_rounds_warp_de=round(mean("none_rounds"), 3), cache_rounds_warp_de=round(mean("rounds"), 3),
                   rounds_warp_ratio=round(mean("none_warp") / max(mean("rounds"), 1e-9), 3),
                   rounds_vs_none_rounds=round(mean("none_rounds") / max(mean("rounds"), 1e-9), 3),
                   warp_ratio=round(mean("none_warp") / max(mean("total"), 1e-9), 3),
                   de_ratio=round(mean("none_de") / max(mean("de"), 1e-9), 3),
                   none_ms=round(statistics.median(r["none_ms"] for r in kept), 3),
                   cache_ms=round(statistics.median(r["ms"] for r in kept), 3), renderer=measure.renderer())
        rows.append(row)
        print("%-11s %6d %9.2f %9.2f | %9.2f %9.2f %9.2f %9.2f %8.1f%% %7.2fx | %7.2fx | %11.2f %12.2f %7.2fx | "
              "%9.2f %9.2f" % (
                  name, row["frames"], row["none_de_per_px"], row["none_warp_de"], row["cache_de_per_px"],
                  row["warm_warp_de"], row["cold_warp_de"], row["cache_warp_de"], 100 * row["deferred_share"],
                  row["warp_ratio"], row["de_ratio"], row["none_rounds_warp_de"], row["cache_rounds_warp_de"],
                  row["rounds_warp_ratio"], row["none_ms"], row["cache_ms"]), flush=True)
    measure.write_csv(args.csv, rows)
    if args.steps_npz:
        np.savez_compressed(args.steps_npz, **saved)
    print("renderer: %s\nwrote %s" % (measure.renderer(), args.csv))


if __name__ == "__main__":
    main()
