"""The GPU side from plain data: the core, the rounds and the temporal cache
driven by a Description built here (sync.settings.defaults, the built-in
lights), never by a scene; the scene read (sync.read) is the only way a
scene gets in, and the rooms import one way (docs/architecture.md)."""

import ast
import os

import numpy as np
import pytest

import cpu_reference as ref
from helpers import in_gpu_context, seed_view

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
W, H = 64, 36


def _description(ft, **changes):
    """The Mandelbulb under the report's rules (absolute epsilon, no
    shortcuts), Step Occlusion shading, as plain data."""
    settings = ft.sync.settings.defaults(
        fractal='MANDELBULB', shading='SEED', acceleration='NONE', epsilon_mode='ABSOLUTE', hit_epsilon=1e-4,
        max_steps=999, view_distance=256.0, float32_guard=True, secant_finish=False, relaxation=1.0,
        refine_steps=0, step_scale=1.0, compact_rays=False)
    settings = settings.replace(**changes)
    return ft.pipeline.description.Description(settings=settings, lights=ft.pipeline.lighting.builtin(settings))


def _seed_camera(ft, name="default"):
    """(View, eye, front) of a report view: its camera model (image plane 2
    units ahead, half-height 1) as a View."""
    v = seed_view("mandelbulb", name)
    f = np.asarray(v["front"], float)
    f /= np.linalg.norm(f)
    r = np.cross(f, (0.0, 1.0, 0.0))
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    view = ft.pipeline.params.View(v["eye"], r, u, f, (0.5 * W / H, 0.5, 0.0, 0.0), 0.01, 1000.0, False, W, H)
    return view, v["eye"], f


def _trace(ft, scene, desc, view, times=1):
    """The info passes (H, W, 4; row 0 at the bottom) of `times` traces of
    desc by one DrawCore, in a GPU context: the scene only lends that (a
    render needs a camera), none of its settings is read."""
    import bpy
    if scene.camera is None:
        cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
        scene.collection.objects.link(cam)
        scene.camera = cam

    def run(_depsgraph):
        core = ft.pipeline.core.DrawCore()
        try:
            out = []
            for _ in range(times):
                stats = core.trace(desc, view)
                out.append((stats, core.info.copy()))
            return out
        finally:
            core.free()
    return in_gpu_context(scene, run)


def test_the_core_traces_a_description_built_without_a_scene(ft, scene):
    """Against the float64 CPU tracer (tests/cpu_reference.py, written from
    the report's formulas): the same hit mask and depth within a footprint."""
    desc = _description(ft)
    view, eye, f = _seed_camera(ft)
    (_stats, info), = _trace(ft, scene, desc, view)
    s = desc.settings
    origins, dirs, _f = ref.seed_rays(eye, f, W, H)
    t, hit, _steps = ref.sphere_trace(
        lambda p: ref.mandelbulb_de(p, s.mandelbulb_power, s.mandelbulb_iterations, s.mandelbulb_escape_radius),
        origins, dirs, view_distance=s.view_distance)
    cpu_hit = hit.reshape(H, W)[::-1]  # rows bottom first, as the pass
    cpu_t = t.reshape(H, W)[::-1]
    gpu_hit = info[..., 2] > 0
    assert cpu_hit.mean() > 0.1
    assert (gpu_hit == cpu_hit).mean() >= 0.97
    both = gpu_hit & cpu_hit
    tol = np.maximum(cpu_t * view.footprint(), 1e-3)
    assert (np.abs(info[..., 1] - cpu_t) <= tol)[both].mean() >= 0.95


def test_a_scene_read_traces_as_the_same_values_built_by_hand(ft, scene):
    """sync.read adds nothing of its own: a scene set to the values of a
    hand-built Description traces to the same passes, bit for bit (one
    shader, one GPU, the same block: exactness is the point)."""
    import bpy
    desc = _description(ft, mandelbulb_power=7.0)
    view, _eye, _f = _seed_camera(ft)
    group = scene.fractal_tracer
    for name, value in desc.settings.as_dict().items():
        if name != 'gradient_samples' and getattr(group, name) != value:
            setattr(group, name, value)
    read = ft.sync.read(scene)
    # The same values, as float32 keeps them (the group stores float32).
    mine, theirs = desc.settings.as_dict(), read.settings.as_dict()
    assert set(mine) == set(theirs)
    for name, value in mine.items():
        if isinstance(value, (float, tuple)) and name != 'gradient_samples':
            assert np.array_equal(np.float32(value), np.float32(theirs[name])), name
        else:
            assert value == theirs[name], name
    assert read.lights.suns[0][1] == desc.lights.suns[0][1] and read.unused_lights == ""
    (_s1, by_hand), = _trace(ft, scene, desc, view)
    (_s2, from_scene), = _trace(ft, scene, read, view)
    assert np.array_equal(by_hand, from_scene)
    assert bpy.context.scene.fractal_tracer.mandelbulb_power == 7.0


def test_rounds_from_plain_data_trace_what_one_pass_traces(ft, scene):
    desc = _description(ft)
    view, _eye, _f = _seed_camera(ft)
    (one_stats, one), = _trace(ft, scene, desc, view)
    (round_stats, rounds), = _trace(ft, scene, desc.replace(compact_rays=True), view)
    assert one_stats.rounds == 1 and round_stats.rounds > 1
    assert np.array_equal(one, rounds)


def test_a_still_cache_from_plain_data_starts_at_the_surface(ft, scene):
    """The temporal cache (Reproject) over a still view: the warm frame
    costs a fraction of the cold frame's DE evaluations and finds the same
    surface within a footprint."""
    desc = _description(ft, acceleration='TEMPORAL_CACHE', cache_mode='REPROJECT')
    view, _eye, _f = _seed_camera(ft)
    (cold_stats, cold), (warm_stats, warm) = _trace(ft, scene, desc, view, times=2)
    assert cold_stats.cache.endswith("cold") and warm_stats.cache.endswith("warm")
    assert warm_stats.mean_evaluations < 0.5 * cold_stats.mean_evaluations
    both = (cold[..., 2] > 0) & (warm[..., 2] > 0)
    assert ((cold[..., 2] > 0) == (warm[..., 2] > 0)).mean() >= 0.99
    tol = np.maximum(cold[..., 1] * view.footprint(), 1e-3)
    assert (np.abs(warm[..., 1] - cold[..., 1]) <= tol)[both].mean() >= 0.99


def test_the_gpu_side_refuses_a_property_group(ft, scene):
    view, _eye, _f = _seed_camera(ft)
    core = ft.pipeline.core.DrawCore()
    with pytest.raises(TypeError, match="Description"):
        core.trace(scene.fractal_tracer, view)
    with pytest.raises(TypeError, match="PropertyGroup"):
        ft.pipeline.params.build(scene.fractal_tracer, view)


def test_settings_are_read_only_and_replace_knows_their_names(ft):
    s = ft.sync.settings.defaults()
    with pytest.raises(AttributeError, match="read-only"):
        s.max_steps = 3
    with pytest.raises(AttributeError, match="max_stepz"):
        s.replace(max_stepz=3)
    assert s.replace(max_steps=3).max_steps == 3 and s.max_steps != 3


def _imports(path):
    """The first parts of the extension's modules a module imports
    (relative imports resolved against its folder)."""
    here = os.path.relpath(os.path.dirname(path), ROOT).split(os.sep)
    out = set()
    for node in ast.walk(ast.parse(open(path).read())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = here[:len(here) - (node.level - 1)]
            full = base + (node.module.split('.') if node.module else [])
            if full:
                out.add(full[0])
            else:
                out.update(alias.name for alias in node.names)
    return out


ROOMS = ('engine', 'ui', 'sync', 'pipeline')
# What each room may import of the others: ui on top (operators drive the
# engine's settings), engine below it, the scene read below that, the GPU
# side at the bottom: no circle.
MAY_IMPORT = {'engine': {'sync', 'pipeline'}, 'ui': {'engine', 'sync', 'pipeline'},
              'sync': {'pipeline'}, 'pipeline': set()}


@pytest.mark.parametrize("room", ROOMS)
def test_rooms_import_one_way(room):
    for name in sorted(os.listdir(os.path.join(ROOT, room))):
        if not name.endswith(".py"):
            continue
        found = _imports(os.path.join(ROOT, room, name)) & set(ROOMS) - {room}
        assert found <= MAY_IMPORT[room], "%s/%s imports %s" % (room, name, sorted(found - MAY_IMPORT[room]))


def test_only_the_scene_read_touches_blender_on_the_gpu_side():
    """pipeline/ never imports bpy nor reads the PropertyGroup, its scene
    (id_data) or a depsgraph: its code, not its words."""
    for name in sorted(os.listdir(os.path.join(ROOT, "pipeline"))):
        if not name.endswith(".py"):
            continue
        for node in ast.walk(ast.parse(open(os.path.join(ROOT, "pipeline", name)).read())):
            if isinstance(node, ast.Import):
                assert not any(a.name.split('.')[0] == 'bpy' for a in node.names), name
            elif isinstance(node, ast.ImportFrom):
                assert (node.module or '').split('.')[0] != 'bpy' or node.level, name
            elif isinstance(node, ast.Attribute):
                assert node.attr not in ('fractal_tracer', 'id_data', 'evaluated_depsgraph_get'), (name, node.attr)
            elif isinstance(node, (ast.Name, ast.arg)):
                assert getattr(node, 'id', getattr(node, 'arg', None)) != 'depsgraph', name
