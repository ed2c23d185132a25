"""Runs inside a real Blender with its UI (the chroot's Blender 4.3 under
Xvfb): Rendered shading draws the fractal through view_draw, follows
navigation and setting changes, the temporal cache keeps a still view
identical to NONE, a World HDRI shows in the viewport, and the SDF bake
(pyopenvdb) and an F12 render work.
Writes screenshots and results.json to tests/ui/out, then quits."""

import json
import os
import subprocess
import sys
import traceback

import bpy
from mathutils import Vector

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "out")
os.makedirs(OUT, exist_ok=True)
MODULE = "bl_ext.user_default.fractal_tracer"
results = {"checks": {}, "errors": []}


def ft():
    import importlib
    return importlib.import_module(MODULE)


def view3d():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == 'VIEW_3D':
                region = next(r for r in area.regions if r.type == 'WINDOW')
                return window, area, region
    raise RuntimeError("no 3D viewport")


def capture(name):
    """Screenshot of the viewport region through ImageMagick (Blender's own
    screenshot operator writes black frames under Xvfb)."""
    window, area, region = view3d()
    full = os.path.join(OUT, name + "_screen.png")
    subprocess.run(["import", "-display", os.environ["DISPLAY"], "-window", "root", full], check=True)
    img = bpy.data.images.load(full)
    w, h = img.size
    import numpy as np
    px = np.empty(w * h * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    bpy.data.images.remove(img)
    px = px.reshape(h, w, 4)  # bottom row first, like Blender's window coordinates
    x0, y0 = region.x, region.y
    crop = px[y0:y0 + region.height, x0:x0 + region.width, :3]
    out = bpy.data.images.new(name, region.width, region.height)
    rgba = np.concatenate([crop, np.ones(crop.shape[:2] + (1,), np.float32)], -1)
    out.pixels.foreach_set(rgba.ravel())
    out.filepath_raw = os.path.join(OUT, name + ".png")
    out.file_format = 'PNG'
    out.save()
    bpy.data.images.remove(out)
    return crop


def hit_mask(rgb):
    # SEED shading: misses are exactly white.
    return (rgb < 0.98).any(axis=-1)


def check(name, ok, detail=""):
    results["checks"][name] = {"ok": bool(ok), "detail": detail}
    print("UI CHECK %-28s %s %s" % (name, "ok" if ok else "FAILED", detail), flush=True)


def wait_draws(n, then, timeout=60.0, _t=[0.0]):
    """Call `then` once the viewport has drawn `n` more times."""
    vp = ft().engine.viewport
    target = vp.draw_count + n
    state = {"waited": 0.0}

    def tick():
        if vp.draw_count >= target:
            then()
            return None
        state["waited"] += 0.2
        if state["waited"] > timeout:
            results["errors"].append("viewport did not draw within %.0f s (draws %d)" % (timeout, vp.draw_count))
            finish()
            return None
        view3d()[1].tag_redraw()
        return 0.2
    bpy.app.timers.register(tick, first_interval=0.2)


def finish():
    with open(os.path.join(OUT, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    bpy.ops.wm.quit_blender()


def step(fn):
    def run():
        try:
            fn()
        except Exception:
            results["errors"].append(traceback.format_exc())
            finish()
    return run


STATE = {}


def poll_until(done, then, timeout, on_timeout):
    """Call `then` once done() holds, polled every 0.2 s without asking for
    a redraw; else on_timeout() after `timeout` seconds and go on to the
    bake (the checks after it still run)."""
    state = {"waited": 0.0}

    def poll():
        if done():
            step(then)()
            return None
        state["waited"] += 0.2
        if state["waited"] > timeout:
            on_timeout()
            step(bake_and_render)()
            return None
        return 0.2
    bpy.app.timers.register(poll, first_interval=0.2)


@step
def start():
    bpy.context.preferences.view.show_splash = False
    scene = bpy.context.scene
    scene.render.engine = 'FRACTAL_TRACER'
    scene.view_settings.view_transform = 'Standard'
    window, area, region = view3d()
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.shading = 'SEED'
    # One sample each until the progressive check: the checks before it
    # compare traces (viewport against F12, cache against none).
    s.viewport_samples = s.render_samples = 1
    scene.render.resolution_x, scene.render.resolution_y = region.width, region.height
    scene.render.resolution_percentage = 100
    space = area.spaces.active
    space.shading.type = 'RENDERED'
    space.overlay.show_overlays = False
    space.show_gizmo = False
    # Header, tool bar and side bar overlap the region: hide them.
    space.show_region_header = False
    space.show_region_tool_header = False
    space.show_region_toolbar = False
    space.show_region_ui = False
    r3d = space.region_3d
    r3d.view_perspective = 'CAMERA'
    # Camera frame = region exactly: Blender's zoom factor ((sqrt2 + zoom/50)^2)/4 = 1.
    r3d.view_camera_zoom = 50.0 * (2.0 - 2.0 ** 0.5)
    r3d.view_camera_offset = (0.0, 0.0)
    wait_draws(3, compare_with_f12)


@step
def compare_with_f12():
    import numpy as np
    vp_rgb = capture("viewport_camera")
    scene = bpy.context.scene
    scene.render.filepath = os.path.join(OUT, "f12.png")
    scene.render.image_settings.file_format = 'PNG'
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(scene.render.filepath)
    w, h = img.size
    px = np.empty(w * h * 4, np.float32)
    img.pixels.foreach_get(px)
    f12 = px.reshape(h, w, 4)[..., :3]
    same = f12.shape == vp_rgb.shape
    # The area's 1-pixel border is drawn over the region's edge.
    inner = (slice(2, -2), slice(2, -2))
    agree = float((hit_mask(f12)[inner] == hit_mask(vp_rgb)[inner]).mean()) if same else 0.0
    check("viewport_matches_f12", same and agree >= 0.95 and hit_mask(vp_rgb).mean() > 0.05,
          "hit masks agree on %.1f%% (viewport hits %.1f%%)" % (100 * agree, 100 * hit_mask(vp_rgb).mean()))
    STATE["camera_view"] = vp_rgb
    # Navigation: leave the camera and turn the view.
    window, area, region = view3d()
    r3d = area.spaces.active.region_3d
    r3d.view_perspective = 'PERSP'
    from mathutils import Quaternion
    r3d.view_location = (0.0, 0.0, 0.0)
    r3d.view_distance = 3.0
    r3d.view_rotation = Quaternion((1.0, 0.0, 0.0), 0.4)
    wait_draws(2, after_rotate)


@step
def after_rotate():
    import numpy as np
    a = capture("viewport_rotated")
    window, area, region = view3d()
    r3d = area.spaces.active.region_3d
    from mathutils import Quaternion
    r3d.view_rotation = Quaternion((0.0, 1.0, 0.0), 1.2)
    STATE["rotated"] = a
    check("rotation_redraws", np.abs(a - STATE["camera_view"]).mean() > 0.01 and hit_mask(a).mean() > 0.05,
          "mean change %.3f" % np.abs(a - STATE["camera_view"]).mean())
    wait_draws(2, after_rotate2)


@step
def after_rotate2():
    import numpy as np
    b = capture("viewport_rotated2")
    check("view_rotation_changes_image", np.abs(b - STATE["rotated"]).mean() > 0.01)
    STATE["rotated2"] = b
    bpy.context.scene.fractal_tracer.mandelbulb_power = 4.0
    wait_draws(1, after_setting)


@step
def after_setting():
    import numpy as np
    c = capture("viewport_power4")
    check("setting_change_redraws", np.abs(c - STATE["rotated2"]).mean() > 0.01)
    s = bpy.context.scene.fractal_tracer
    s.mandelbulb_power = 8.0
    s.acceleration = 'NONE'
    wait_draws(2, none_reference)


@step
def none_reference():
    STATE["none"] = capture("viewport_none")
    STATE["none_stats"] = ft().engine.viewport.last_stats.mean_evaluations
    bpy.context.scene.fractal_tracer.compact_rays = True
    wait_draws(2, compacted)


@step
def compacted():
    """Compact Rays in the viewport of a Blender with a UI: the rounds'
    shaders compile there and draw the one-pass image."""
    import numpy as np
    e = capture("viewport_compact_rays")
    stats = ft().engine.viewport.last_stats
    share = float((np.abs(e - STATE["none"]).max(axis=-1) > 0.0).mean())
    check("compact_rays_equals_one_pass", share == 0.0 and stats.rounds > 1,
          "%d rounds, %.3f%% of pixels differ" % (stats.rounds, 100 * share))
    s = bpy.context.scene.fractal_tracer
    s.compact_rays = False
    s.acceleration = 'TEMPORAL_CACHE'
    s.cache_mode = 'REPROJECT'
    wait_draws(4, cached)


@step
def cached():
    import numpy as np
    d = capture("viewport_cached")
    stats = ft().engine.viewport.last_stats
    delta = np.abs(d - STATE["none"]).max(axis=-1)
    diff = float(delta.max())
    share = float((delta > 2.0 / 255.0).mean())
    check("cache_still_view_equals_none", share == 0.0,
          "max difference %.4f, %.3f%% of pixels differ" % (diff, 100 * share))
    check("cache_saving_in_stats", stats.mean_evaluations < 0.5 * STATE["none_stats"] and "warm" in (stats.cache or ""),
          "%.2f DE/px cached vs %.2f NONE (%s)" % (stats.mean_evaluations, STATE["none_stats"], stats.cache))
    walk()


@step
def walk():
    """Blender's walk navigation in the Rendered viewport: simulated W key
    presses move the view and the engine keeps drawing (cache on)."""
    window, area, region = view3d()
    r3d = area.spaces.active.region_3d
    STATE["walk_from"] = r3d.view_matrix.inverted().translation.copy()
    STATE["walk_draws"] = ft().engine.viewport.draw_count
    STATE["walk_sizes"] = dict(ft().engine.viewport.pixel_sizes_drawn)
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.walk('INVOKE_DEFAULT')
    x, y = region.x + region.width // 2, region.y + region.height // 2
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    state = {"n": 0}

    def press():
        state["n"] += 1
        if state["n"] == 1:
            window.event_simulate(type='W', value='PRESS', x=x, y=y)
        elif state["n"] < 25:
            window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x + state["n"], y=y)
        elif state["n"] == 25:
            window.event_simulate(type='W', value='RELEASE', x=x, y=y)
            window.event_simulate(type='RET', value='PRESS', x=x, y=y)
        else:
            step(after_walk)()
            return None
        return 0.1
    bpy.app.timers.register(press, first_interval=0.3)


def after_walk():
    window, area, region = view3d()
    moved = (area.spaces.active.region_3d.view_matrix.inverted().translation - STATE["walk_from"]).length
    draws = ft().engine.viewport.draw_count - STATE["walk_draws"]
    capture("viewport_walked")
    check("walk_navigation_draws", moved > 1e-3 and draws >= 3, "moved %.4f, %d draws while walking" % (moved, draws))
    # Pixel Size (Automatic): llvmpipe's full frames are slow, so while
    # walking it draws coarser pixels, and full resolution once still.
    sizes = ft().engine.viewport.pixel_sizes_drawn
    coarse = sum(n for s, n in sizes.items() if s > 1) - sum(n for s, n in STATE["walk_sizes"].items() if s > 1)
    STATE["after_walk_draws"] = ft().engine.viewport.draw_count
    wait_draws(2, lambda: step(check_still_full)())
    STATE["walk_coarse"] = coarse


def check_still_full():
    stats = ft().engine.viewport.last_stats
    window, area, region = view3d()
    full = stats is not None and (stats.width, stats.height) == (region.width, region.height)
    check("pixel_size_while_moving", STATE["walk_coarse"] > 0 and full,
          "%d coarse draws while walking; still: %dx%d" % (STATE["walk_coarse"], stats.width, stats.height))
    fractal_fly()


def fractal_fly():
    """Fractal Fly from the Mandelbulb's default view: W held for a second,
    K keys the camera, Enter keeps the pose. It must move, slower than the
    distance to the surface per second, and stay outside."""
    window, area, region = view3d()
    scene = bpy.context.scene
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.camera.animation_data_clear()
    r3d = area.spaces.active.region_3d
    r3d.view_perspective = 'PERSP'
    cam = scene.camera.matrix_world
    r3d.view_rotation = cam.to_quaternion()
    r3d.view_location = cam.translation - cam.to_quaternion() @ Vector((0.0, 0.0, r3d.view_distance))
    de = ft().fractals.cpu_de(scene.fractal_tracer)
    STATE["fly_from"] = cam.translation.copy()
    STATE["fly_d0"] = float(de([tuple(cam.translation)])[0])
    x, y = region.x + region.width // 2, region.y + region.height // 2
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.fractal_tracer.fly('INVOKE_DEFAULT')
    state = {"n": 0, "t0": None}

    def press():
        import time
        state["n"] += 1
        if state["n"] == 1:
            state["t0"] = time.perf_counter()
            window.event_simulate(type='W', value='PRESS', x=x, y=y)
        elif state["n"] < 10:
            pass  # W held: the operator's timer moves the view
        elif state["n"] == 10:
            window.event_simulate(type='K', value='PRESS', x=x, y=y)
            window.event_simulate(type='K', value='RELEASE', x=x, y=y)
        elif state["n"] == 11:
            window.event_simulate(type='W', value='RELEASE', x=x, y=y)
            window.event_simulate(type='RET', value='PRESS', x=x, y=y)
            STATE["fly_seconds"] = time.perf_counter() - state["t0"]
        else:
            step(after_fly)()
            return None
        return 0.1
    bpy.app.timers.register(press, first_interval=0.3)


def after_fly():
    window, area, region = view3d()
    scene = bpy.context.scene
    r3d = area.spaces.active.region_3d
    eye = r3d.view_location + r3d.view_rotation @ Vector((0.0, 0.0, r3d.view_distance))
    moved = (eye - STATE["fly_from"]).length
    d_end = float(ft().fractals.cpu_de(scene.fractal_tracer)([tuple(eye)])[0])
    cam = scene.camera
    keyed = cam.animation_data is not None and cam.animation_data.action is not None
    capture("viewport_fractal_fly")
    check("fractal_fly_speed_follows_de",
          0.0 < moved <= STATE["fly_d0"] * STATE["fly_seconds"] * 1.05 and d_end > 0.0 and keyed,
          "moved %.4f in %.2f s from %.4f off the surface (now %.4f), camera keyed: %s"
          % (moved, STATE["fly_seconds"], STATE["fly_d0"], d_end, keyed))
    cam.animation_data_clear()
    key_view()


def key_view():
    window, area, region = view3d()
    # Key Current View: the scene camera keyed where the viewport is.
    scene = bpy.context.scene
    scene.frame_set(7)
    with bpy.context.temp_override(window=window, area=area, region=region):
        result = bpy.ops.fractal_tracer.key_current_view()
    eye = area.spaces.active.region_3d.view_matrix.inverted().translation
    cam = scene.camera
    keyed = cam.animation_data is not None and cam.animation_data.action is not None
    check("key_current_view", result == {'FINISHED'} and keyed and (cam.location - eye).length < 1e-4,
          "camera at %s, view at %s" % (tuple(round(x, 4) for x in cam.location), tuple(round(x, 4) for x in eye)))
    cam.animation_data_clear()
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    wait_draws(2, lambda: step(progressive)())


def progressive():
    """Viewport Samples: a still view adds one jittered sample a redraw
    until it has them all; silhouettes change, the rest stays."""
    STATE["one_sample"] = capture("viewport_one_sample")
    bpy.context.scene.fractal_tracer.viewport_samples = 8
    vp = ft().engine.viewport
    poll_until(lambda: vp.last_samples == (8, 8), after_progressive, 60.0,
               lambda: check("viewport_progressive_samples", False, "samples %s after 60 s" % (vp.last_samples,)))


def after_progressive():
    import numpy as np
    many = capture("viewport_eight_samples")
    delta = np.abs(many - STATE["one_sample"]).max(axis=-1)
    changed = float((delta > 2.0 / 255.0).mean())
    check("viewport_progressive_samples", 0.001 < changed < 0.25,
          "8/8 samples, %.2f%% of pixels changed (the silhouettes)" % (100 * changed))
    s = bpy.context.scene.fractal_tracer
    s.viewport_samples = 1
    bpy.ops.fractal_tracer.new_gradient()
    s.colour = 'TRAP_ORIGIN'
    wait_draws(2, lambda: step(gradient_edit)())


def gradient_edit():
    """An edit of the gradient's ColorRamp (as its widget makes it) shows in
    the viewport by itself: no view change, no redraw asked for here."""
    STATE["before_edit"] = capture("viewport_gradient")
    tree = bpy.context.scene.fractal_tracer.gradient
    ramp = next(n for n in tree.nodes if n.bl_idname == 'ShaderNodeValToRGB').color_ramp
    for element in ramp.elements:
        element.color = (1.0, 0.0, 0.0, 1.0)
    vp = ft().engine.viewport
    draws = vp.draw_count
    poll_until(lambda: vp.draw_count > draws, after_gradient_edit, 10.0,
               lambda: check("gradient_edit_redraws_viewport", False, "no redraw within 10 s of the ramp edit"))


def after_gradient_edit():
    import numpy as np
    after = capture("viewport_gradient_red")
    hit = hit_mask(STATE["before_edit"])
    red = (after[..., 0] > after[..., 1] + 0.2)[hit].mean()
    check("gradient_edit_redraws_viewport", red > 0.8, "%.0f%% of the hit pixels red after the edit" % (100 * red))
    bpy.context.scene.fractal_tracer.colour = 'FORMULA'
    bpy.context.scene.fractal_tracer.shading = 'LIT'
    wait_draws(2, lambda: step(world_hdri)())


def _magenta(rgb):
    return (rgb[..., 0] > rgb[..., 1] + 0.3) & (rgb[..., 2] > rgb[..., 1] + 0.3)


def world_hdri():
    """A World whose Background is an Environment Texture (a magenta
    image, a colour no default draws) shows in Rendered shading: the misses
    are the image, baked when the World changed (sync/world.py)."""
    import numpy as np
    scene = bpy.context.scene
    STATE["lit_plain"] = capture("viewport_lit_plain")
    img = bpy.data.images.new("ui_hdri", 64, 32, float_buffer=True)
    px = np.zeros((32, 64, 4), np.float32)
    px[..., 0] = px[..., 2] = px[..., 3] = 1.0
    img.pixels.foreach_set(px.ravel())
    world = bpy.data.worlds.new("UI HDRI")
    world.use_nodes = True
    nodes, links = world.node_tree.nodes, world.node_tree.links
    bg = next(n for n in nodes if n.type == 'BACKGROUND')
    tex = nodes.new('ShaderNodeTexEnvironment')
    tex.image = img
    links.new(tex.outputs["Color"], bg.inputs["Color"])
    scene.world = world
    wait_draws(3, lambda: step(after_world_hdri)())


def after_world_hdri():
    lit = capture("viewport_world_hdri")
    before, now = float(_magenta(STATE["lit_plain"]).mean()), float(_magenta(lit).mean())
    check("world_hdri_in_viewport", before < 0.01 and now > 0.2,
          "magenta pixels %.1f%% without the image, %.1f%% with it" % (100 * before, 100 * now))
    scene = bpy.context.scene
    scene.world = None
    scene.fractal_tracer.shading = 'SEED'
    bake_and_render()


def bake_and_render():
    import numpy as np
    scene = bpy.context.scene
    s = scene.fractal_tracer
    s.acceleration = 'NONE'
    s.sdf_levels = 6
    s.sdf_filepath = os.path.join(OUT, "ui_bake.vdb")
    if os.path.exists(s.sdf_filepath):
        os.remove(s.sdf_filepath)
    result = bpy.ops.fractal_tracer.bake_sdf(iso_mesh=True)
    ok = result == {'FINISHED'} and os.path.exists(s.sdf_filepath) and "Fractal SDF" in bpy.data.objects
    check("sdf_bake_exports_vdb", ok, "pyopenvdb on Blender %s" % bpy.app.version_string)
    s.acceleration = 'SDF'
    scene.render.filepath = os.path.join(OUT, "f12_sdf.png")
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(scene.render.filepath)
    px = np.empty(img.size[0] * img.size[1] * 4, np.float32)
    img.pixels.foreach_get(px)
    check("f12_render_with_sdf", hit_mask(px.reshape(img.size[1], img.size[0], 4)[..., :3]).mean() > 0.05)
    # A short flythrough saved for the command-line animation render (blender -b -s -e -a).
    s.acceleration = 'NONE'
    bpy.ops.fractal_tracer.seed_animation(animation='FLYTHROUGH', time_scale=0.01)
    scene.render.resolution_x, scene.render.resolution_y = 96, 54
    s.log_performance = True
    scene.render.filepath = os.path.join(OUT, "anim", "f_####")
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(OUT, "flight.blend"))
    tabs()


# Properties > Render, Light and World under this engine, then under
# Cycles, as screenshots (docs/ui/): what an artist meets, side by side.
TABS = [(engine, tab) for engine in ('FRACTAL_TRACER', 'CYCLES') for tab in ('RENDER', 'DATA', 'WORLD')]


def capture_area(name, area):
    """Screenshot of one area, as capture() takes the viewport region's."""
    import numpy as np
    full = os.path.join(OUT, name + "_screen.png")
    subprocess.run(["import", "-display", os.environ["DISPLAY"], "-window", "root", full], check=True)
    img = bpy.data.images.load(full)
    w, h = img.size
    px = np.empty(w * h * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    bpy.data.images.remove(img)
    os.remove(full)
    crop = px.reshape(h, w, 4)[area.y:area.y + area.height, area.x:area.x + area.width]
    out = bpy.data.images.new(name, crop.shape[1], crop.shape[0])
    out.pixels.foreach_set(np.ascontiguousarray(crop).ravel())
    out.filepath_raw = os.path.join(OUT, name + ".png")
    out.file_format = 'PNG'
    out.save()
    bpy.data.images.remove(out)


@step
def tabs():
    scene = bpy.context.scene
    if scene.world is None:
        scene.world = bpy.data.worlds.new("World")
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    scene.collection.objects.link(sun)
    bpy.context.view_layer.objects.active = sun
    scene.fractal_tracer.shading = 'LIT'
    window, area, _region = view3d()
    area.type = 'PROPERTIES'
    # The browser's thumbnails are icons once Blender has a UI.
    icon = ft().ui.browser.icon_of('MENGER')
    check("formula_browser_has_thumbnails", icon != 0, "Menger's icon id %d" % icon)
    STATE["tabs"] = list(TABS)
    STATE["props_area"] = area
    # The Properties editor lists its tabs once it has drawn: set one after.
    bpy.app.timers.register(lambda: step(next_tab)() or None, first_interval=1.0)


@step
def next_tab():
    area = STATE["props_area"]
    if not STATE["tabs"]:
        shots = sorted(f for f in os.listdir(OUT) if f.startswith("tab_") and f.endswith(".png"))
        check("tabs_screenshots", len(shots) == len(TABS), ", ".join(shots))
        finish()
        return
    engine, tab = STATE["tabs"].pop(0)
    bpy.context.scene.render.engine = engine
    area.tag_redraw()

    tries = [20]

    def show():
        try:
            area.spaces.active.context = tab
        except TypeError:  # the engine's switch redraws the tab list first
            tries[0] -= 1
            if not tries[0]:
                check("tabs_screenshots", False, "the %s tab never showed under %s" % (tab, engine))
                finish()
                return None
            area.tag_redraw()
            return 0.5
        area.tag_redraw()
        bpy.app.timers.register(shoot, first_interval=1.0)
        return None

    def shoot():
        step(lambda: capture_area("tab_%s_%s" % (engine.lower(), tab.lower()), area))()
        step(next_tab)()
        return None
    bpy.app.timers.register(show, first_interval=0.5)


# The splash would cover the viewport: off before Blender opens it.
bpy.context.preferences.view.show_splash = False
bpy.app.timers.register(start, first_interval=1.0)
