"""Rendering through Blender and reading the result back from a real
multilayer EXR (OpenImageIO, bundled with Blender)."""

import importlib
import os

import bpy
import numpy as np

from tools import session

# The installed extension's version shims (compat.py): one place for what
# differs between Blender 4.2, 4.5 and 5.0.
compat = importlib.import_module(session.MODULE + ".compat")


_CHANNEL_ORDER = "RGBAXYZW"


def _read_with_openexr(path):
    """The same through the OpenEXR package (PyPI): Blender builds without
    OpenImageIO (the bpy 4.2 wheel). Channels come sorted by name; put each
    pass's back in R, G, B, A / X, Y, Z order, as OpenImageIO gives them."""
    import OpenEXR
    passes = {}
    with OpenEXR.File(path, separate_channels=True) as f:
        for part in f.parts:
            for name, channel in part.channels.items():
                parts = name.split(".")
                pass_name = parts[-2] if len(parts) >= 2 else name
                passes.setdefault(pass_name, []).append((parts[-1], np.asarray(channel.pixels, dtype=np.float32)))
    out = {}
    for pass_name, channels in passes.items():
        channels.sort(key=lambda c: _CHANNEL_ORDER.index(c[0]) if c[0] in _CHANNEL_ORDER else 99)
        out[pass_name] = np.stack([px for _n, px in channels], axis=-1)
    return out


def read_exr_passes(path):
    """{pass name: (H, W, C) float32}, top row first, from a multilayer EXR."""
    oiio = compat.openimageio()
    if oiio is None:
        return _read_with_openexr(path)
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise IOError("cannot open %s: %s" % (path, oiio.geterror()))
    out = {}
    try:
        sub = 0
        while inp.seek_subimage(sub, 0):
            names = inp.spec().channelnames
            px = inp.read_image("float")
            for i, name in enumerate(names):
                parts = name.split(".")
                pass_name = parts[-2] if len(parts) >= 2 else name
                out.setdefault(pass_name, []).append(px[..., i])
            sub += 1
    finally:
        inp.close()
    return {k: np.stack(v, axis=-1) for k, v in out.items()}


def apply_preset(name):
    """A shipped quality preset (presets/quality/NAME.py of the installed
    extension), applied as the Quality panel's preset menu applies it."""
    root = os.path.dirname(importlib.import_module(session.MODULE).__file__)
    return bpy.ops.script.execute_preset(filepath=os.path.join(root, "presets", "quality", name + ".py"),
                                         menu_idname="FRACTAL_TRACER_MT_quality_presets")


def render_passes(scene, name="frame"):
    """Render the scene (F12 path, write_still) to a 32-bit multilayer EXR
    and read every pass back."""
    s = scene.render.image_settings
    compat.set_image_format(s, 'OPEN_EXR_MULTILAYER')
    s.color_depth = '32'
    s.exr_codec = 'ZIP'
    base = os.path.dirname(bpy.path.abspath(scene.render.filepath)) or "."
    path = os.path.join(base, name + ".exr")
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True, scene=scene.name)
    return read_exr_passes(path)


def hit_mask(passes):
    return passes["Depth"][..., 0] < 1e9


def render_animation_frames(scene, ft):
    """Render the scene's frame range as one animation job (one engine
    instance: a temporal cache persists across its frames) and return
    [(frame, FrameStats, passes)] from the engine's last-frame record.
    passes: {'colour', 'geom', 'info'} (H, W, 4), bottom row first."""
    frames = []

    def grab(_scene, *_args):
        frame, stats, passes = ft.engine.final.last_frame
        frames.append((frame, stats, {k: v.copy() for k, v in passes.items()}))

    bpy.app.handlers.render_post.append(grab)
    try:
        compat.set_image_format(scene.render.image_settings, 'PNG')
        bpy.ops.render.render(animation=True, scene=scene.name)
    finally:
        bpy.app.handlers.render_post.remove(grab)
    return frames


def artefact_rate(reference, test, pixel_angle):
    """Share of pixels whose hit/miss differs from the reference or whose
    ray distance is off by more than one pixel footprint (t x pixel angle)."""
    ref_hit = reference["info"][..., 2] > 0
    hit = test["info"][..., 2] > 0
    t_ref, t = reference["info"][..., 1], test["info"][..., 1]
    off = ref_hit & hit & (np.abs(t - t_ref) > np.maximum(t_ref * pixel_angle, 1e-6))
    return float(((ref_hit != hit) | off).mean())


class _CoreProbe(bpy.types.RenderEngine):
    """Runs a test's callback inside render(), where a GPU context exists,
    to drive the extension's drawing core directly."""
    bl_idname = 'FT_TEST_CORE_PROBE'
    bl_label = "Core probe (tests)"
    bl_use_gpu_context = True
    callback = None
    result = None

    def render(self, depsgraph):
        try:
            type(self).result = type(self).callback(depsgraph)
        except Exception as ex:  # report in the test, never crash Blender
            type(self).result = ex


def in_gpu_context(scene, fn):
    """fn(depsgraph) run inside a RenderEngine.render() (a GPU context)."""
    bpy.utils.register_class(_CoreProbe)
    try:
        _CoreProbe.callback = fn
        engine = scene.render.engine
        scene.render.engine = _CoreProbe.bl_idname
        bpy.ops.render.render(scene=scene.name)
        scene.render.engine = engine
    finally:
        bpy.utils.unregister_class(_CoreProbe)
    # Handed over, not kept: a GPU object the callback returned (a test's
    # GPUGrid) held by the class would live until Python's exit, and be
    # freed after Blender's GPU module has gone (a segfault at exit, in the
    # orders that made it the last one).
    result, _CoreProbe.result, _CoreProbe.callback = _CoreProbe.result, None, None
    if isinstance(result, Exception):
        raise result
    return result


def seed_view(fractal, name):
    """A view of the MSc report's scenes (data/seed-scenes.json)."""
    import json
    with open(os.path.join(session.ROOT, "data", "seed-scenes.json")) as f:
        return next(x for x in json.load(f)["views"][fractal] if x["name"] == name)


def pixel_footprint(scene):
    """One pixel's angle (radians per unit of distance) of the scene camera,
    from Blender's own camera data (perspective, vertical sensor fit as the
    gallery sets it): 2 tan(angle_y / 2) / height."""
    import math
    cam = scene.camera.data
    assert cam.type == 'PERSP' and cam.sensor_fit == 'VERTICAL', "pixel_footprint expects the gallery camera"
    height = scene.render.resolution_y * scene.render.resolution_percentage / 100.0
    return 2.0 * math.tan(cam.angle_y / 2.0) / height


def still_camera_frames(scene, ft, frames=3):
    """(passes of the uncached frame, [(frame, FrameStats, passes)] of a
    REPROJECT job of `frames` frames of the same still camera): what a
    still camera's warm frames are compared with."""
    s = scene.fractal_tracer
    s.acceleration = 'NONE'
    scene.frame_start = scene.frame_end = 1
    plain = render_animation_frames(scene, ft)[0][2]
    s.acceleration, s.cache_mode = 'TEMPORAL_CACHE', 'REPROJECT'
    scene.frame_start, scene.frame_end = 1, frames
    return plain, render_animation_frames(scene, ft)


def draw_panels(scene, root, developer=False, sub_panels=True):
    """A LayoutRecorder of everything the panel `root` (its class name) and
    its sub-panels that poll lay out (headers included), with the scene's
    settings as they are: what an artist sees with every sub-panel open.
    developer: Preferences > Interface > Developer Extras."""
    from bl_ext.user_default.fractal_tracer.ui import panels
    prefs = type("Prefs", (), {"view": type("View", (), {"show_developer_ui": developer})()})()
    ctx = type("Ctx", (), {"scene": scene, "engine": panels.ENGINE, "preferences": prefs,
                           "window_manager": bpy.context.window_manager})()
    layout = LayoutRecorder()
    todo = [getattr(panels, root)]
    while todo:
        cls = todo.pop(0)
        if not cls.poll(ctx):
            continue
        for part in ("draw_header", "draw"):
            if hasattr(cls, part):
                getattr(cls, part)(type("P", (), {"layout": layout, "switch": getattr(cls, "switch", ""),
                                                  "rows": getattr(cls, "rows", ())})(), ctx)
        if sub_panels:
            todo += [c for c in panels.classes if getattr(c, "bl_parent_id", None) == cls.__name__]
    return layout


class LayoutRecorder:
    """A stand-in for UILayout that records what a panel's draw() lays out
    (the panel's own code runs)."""

    def __init__(self):
        self.props, self.labels, self.operators, self.templates = [], [], [], []
        self.operator_props = []  # what operator() returned, with what the draw set on it
        self.use_property_split = False

    def prop(self, _data, name, **_kw):
        self.props.append(name)

    def row(self, **_kw):
        return self

    def column(self, **_kw):
        return self

    def operator(self, idname, text="", **_kw):
        self.operators.append(idname)
        props = type("Props", (), {"idname": idname, "text": text})()
        self.operator_props.append(props)
        return props

    def label(self, text="", **_kw):
        self.labels.append(text)

    def template_ID(self, data, name, new="", **_kw):
        self.templates.append(("ID", data, name, new))

    def template_color_ramp(self, data, name, **_kw):
        self.templates.append(("COLOR_RAMP", data, name))

    def menu(self, idname, **_kw):
        self.operators.append(idname)

    def operator_menu_enum(self, idname, prop, **_kw):
        self.operators.append(idname)

    def template_icon_view(self, data, name, **_kw):
        self.templates.append(("ICON_VIEW", data, name))

    def template_node_view(self, ntree, node, socket):
        self.templates.append(("NODE_VIEW", ntree, node, socket))

    def separator(self, **_kw):
        pass

    def __setattr__(self, name, value):
        if name == "enabled":
            self.__dict__.setdefault("enabled_values", []).append(value)
        object.__setattr__(self, name, value)


def on_llvmpipe():
    """Whether Blender draws through Mesa's llvmpipe, the GPU the stored
    baselines (tests/data/*.npz) were rendered on: there a render repeats
    them bit for bit. Call after a render (the GPU is set up by then)."""
    import gpu
    return "llvmpipe" in gpu.platform.renderer_get().lower()


def _near(mask, r=1):
    """Pixels within r pixels (Chebyshev) of a set pixel of mask."""
    out = mask.copy()
    h, w = mask.shape
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            shifted = np.zeros_like(mask)
            shifted[max(dy, 0):h + min(dy, 0), max(dx, 0):w + min(dx, 0)] = \
                mask[max(-dy, 0):h + min(-dy, 0), max(-dx, 0):w + min(-dx, 0)]
            out |= shifted
    return out


def assert_same_trace(now, base, steps, depth, colours=(), label="", exact=None):
    """A render `now` traces what the stored `base` traced. now, base: dicts
    of (H, W[, C]) arrays; steps, depth: their DE-count and depth keys;
    colours: keys of colour-like passes (Combined, Normal).
    On llvmpipe, where the baselines were rendered, bit for bit in Steps and
    within float32 rounding elsewhere, as always. On another GPU a float32
    implementation of its own (fused multiply-adds, other sqrt, pow and
    trigonometry roundings) moves a ray's steps a little, and a long march
    (the pillars' 80-500 steps) ends a step earlier or later on many
    pixels, so per-pixel equality is not kept; what is kept, with the
    margin over what an H200 measured on every stored case
    (docs/results/gpu_h200_2026_12_24_baselines.jsonl, in brackets):
    - the hit masks differ only on silhouettes (a pixel whose hit differs
      has one of the other kind within a pixel in the baseline), on at
      most 1 % of the pixels [none differ];
    - the mean DE count within 0.5 % [0.1 %], the 99th percentile of a
      pixel's relative change in DE count at most 5 % [3.1 %];
    - where both hit, the depths' relative difference: median at most 1e-4
      [2.6e-5], 99th percentile at most 1e-3 [1.0e-4];
    - where both hit, the 99th percentile of each colour pass's largest
      channel difference at most 0.05 [0.021: Seed shading shades by the
      DE count, which moves by one on some pixels].
    exact: which of the two (default: on_llvmpipe())."""
    def plane(a):
        return a[..., 0] if a.ndim == 3 else a
    n_steps, b_steps = plane(now[steps]), plane(base[steps])
    n_depth, b_depth = plane(now[depth]), plane(base[depth])
    if exact is None:
        exact = on_llvmpipe()
    if os.environ.get("FT_TRACE_REPORT"):
        _report_trace(now, base, n_steps, b_steps, n_depth, b_depth, colours, label)
    if exact:
        assert np.array_equal(now[steps], base[steps]), "%s: DE counts changed" % label
        assert np.allclose(now[depth], base[depth], rtol=1e-6, atol=0), "%s: depths changed" % label
        for key in colours:
            assert np.allclose(now[key], base[key], atol=1e-5), "%s: %s changed" % (label, key)
        return
    pixels = n_steps.size
    n_hit, b_hit = n_depth < 1e9, b_depth < 1e9
    differ = n_hit != b_hit
    assert differ.sum() <= 0.01 * pixels, "%s: %d of %d pixels hit otherwise" % (label, differ.sum(), pixels)
    inside = differ & ~_edge(b_hit)
    assert not inside.any(), "%s: hits differ away from a silhouette at %s" % (label, np.argwhere(inside)[:5])
    mean_now, mean_base = float(n_steps.mean()), float(b_steps.mean())
    assert abs(mean_now - mean_base) <= 0.005 * mean_base, "%s: mean DE count %.3f, was %.3f" % (
        label, mean_now, mean_base)
    moved = np.quantile(np.abs(n_steps - b_steps) / np.maximum(b_steps, 1.0), 0.99)
    assert moved <= 0.05, "%s: DE counts moved by %.1f %% at the 99th percentile" % (label, 100 * moved)
    both = n_hit & b_hit
    if both.any():
        rel = np.abs(n_depth[both] / b_depth[both] - 1.0)
        assert np.median(rel) <= 1e-4 and np.quantile(rel, 0.99) <= 1e-3, \
            "%s: depths changed (median %.2g, 99th percentile %.2g)" % (label, np.median(rel), np.quantile(rel, 0.99))
        for key in colours:
            d = np.quantile(np.abs(now[key] - base[key])[both].max(axis=-1), 0.99)
            assert d <= 0.05, "%s: %s changed by %.3g at the 99th percentile" % (label, key, d)


def _edge(hit):
    """Pixels on a silhouette: hit pixels with a missed neighbour and missed
    pixels with a hit one."""
    return (_near(hit) & _near(~hit))


def _report_trace(now, base, n_steps, b_steps, n_depth, b_depth, colours, label):
    """One JSON line of how `now` differs from `base`, appended to
    $FT_TRACE_REPORT (what a GPU's run of the stored baselines measured:
    docs/results)."""
    import json
    n_hit, b_hit = n_depth < 1e9, b_depth < 1e9
    both = n_hit & b_hit
    differ = n_hit != b_hit
    rel = np.abs(n_depth[both] / b_depth[both] - 1.0) if both.any() else np.zeros(1)
    moved = np.abs(n_steps - b_steps) / np.maximum(b_steps, 1.0)
    row = dict(label=label, pixels=int(n_steps.size), hits=int(b_hit.sum()), hit_differ=int(differ.sum()),
               hit_differ_off_silhouette=int((differ & ~_edge(b_hit)).sum()),
               steps_equal=float((n_steps == b_steps).mean()),
               mean_steps=[float(n_steps.mean()), float(b_steps.mean())],
               steps_moved_p99=float(np.quantile(moved, 0.99)), steps_moved_max=float(moved.max()),
               depth_rel_p50=float(np.quantile(rel, 0.5)), depth_rel_p99=float(np.quantile(rel, 0.99)),
               depth_rel_max=float(rel.max()))
    for key in colours:
        d = np.abs(now[key] - base[key])[both].max(axis=-1) if both.any() else np.zeros(1)
        row[key + "_p99"] = float(np.quantile(d, 0.99))
        row[key + "_max"] = float(d.max())
    with open(os.environ["FT_TRACE_REPORT"], "a") as f:
        f.write(json.dumps(row) + "\n")
