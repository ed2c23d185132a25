"""Baked SDF: a real OpenVDB level set, steps that never reach the surface,
loadable as a Volume, traced to the same image as the DE alone, refused when stale or bad."""

import importlib
import os

import bpy
import numpy as np
import pytest

import cpu_reference as ref
from helpers import LayoutRecorder, render_passes
from conftest import FT, needs_openvdb

FT_HAS_OPENVDB = FT.compat.openvdb() is not None

W, H = 64, 36
PIXEL_ANGLE = 1.0 / H


def _openvdb():
    bpy.utils.expose_bundled_modules()
    try:
        import openvdb
    except ImportError:
        import pyopenvdb as openvdb
    return openvdb


def _bake(scene, tmp_path, levels=6, **kw):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.sdf_levels = levels
    s.sdf_filepath = str(tmp_path / "bulb.vdb")
    assert bpy.ops.fractal_tracer.bake_sdf(**kw) == {'FINISHED'}
    return s.sdf_filepath


@needs_openvdb
def test_bake_writes_level_set_with_transform_and_metadata(scene, tmp_path):
    path = _bake(scene, tmp_path)
    vdb = _openvdb()
    grids, _meta = vdb.readAll(path)
    g = {x.name: x for x in grids}["sdf"]
    assert g.gridClass == vdb.GridClass.LEVEL_SET
    meta = g.metadata
    assert meta["ft_fractal"] == "MANDELBULB" and meta["ft_mandelbulb_power"] == pytest.approx(8.0)
    assert meta["ft_mandelbulb_iterations"] == 4 and meta["ft_mandelbulb_escape_radius"] == pytest.approx(2.0)
    h = meta["ft_voxel_size"]
    assert h == pytest.approx(2 * 1.25 / 2 ** 6)
    assert "lipschitz" in meta["ft_guarantee"] and meta["ft_lipschitz"] >= 1.0
    # Index (0,0,0) is the centre of the corner voxel of the region.
    lo = np.array(meta["ft_origin"])
    assert np.allclose(g.transform.indexToWorld((0, 0, 0)), lo + h / 2, atol=1e-6)
    assert np.allclose(g.transform.voxelSize(), (h, h, h))
    # Sparse: far fewer voxels than the dense box.
    assert g.activeVoxelCount() < 0.5 * np.prod(meta["ft_dims"])
    # The voxels that may hold surface, on the same index space.
    m = {x.name: x for x in grids}["sdf_surface"]
    assert isinstance(m, vdb.BoolGrid) and np.allclose(m.transform.indexToWorld((0, 0, 0)), lo + h / 2, atol=1e-6)
    assert 0 < m.activeVoxelCount() < g.activeVoxelCount()


@needs_openvdb
def test_stored_distances_are_what_a_load_would_compute(scene, tmp_path, ft):
    """The bake stores the distance grid (the load then runs no transform):
    read back, it equals the transform of the stored "may hold" voxels, and
    a file without it (from before) still loads and computes the same."""
    path = _bake(scene, tmp_path)
    result, meta = ft.sdf.vdb_io.read(path)
    distance = _sdf_module(ft, "distance")
    assert result.distance is not None and set(result.distance) == set(result.bricks)
    stored, stored_bounds = distance.distance_bricks(result)
    result.distance = None
    computed, bounds = distance.distance_bricks(result)
    assert all((stored[k] == computed[k]).all() for k in computed)
    assert np.array_equal(stored_bounds, bounds) and (bounds > 0).mean() > 0.3
    old = str(tmp_path / "old.vdb")
    result.surface = None
    ft.sdf.vdb_io.write(old, result, {k: v for k, v in meta.items() if not k.startswith("ft_") or k in (
        "ft_fractal", "ft_mandelbulb_power", "ft_mandelbulb_iterations", "ft_mandelbulb_escape_radius")})
    again, _meta = ft.sdf.vdb_io.read(old)
    assert again.distance is None and again.surface is None
    codes, _bounds = distance.distance_bricks(again)
    # The centre values alone keep more voxels: the distances are never longer.
    assert all((codes[k] <= stored[k]).all() for k in codes)
    assert any((codes[k] < stored[k]).any() for k in codes)


@needs_openvdb
def test_sub_voxel_test_keeps_every_voxel_near_a_hit(scene, tmp_path, ft):
    """The bake's finer test drops voxels the centre values left open, but
    never one that holds a point with a DE under a fifth of a voxel: random
    points, no lattice the test samples."""
    path = _bake(scene, tmp_path)
    result, _meta = ft.sdf.vdb_io.read(path)
    refine = _sdf_module(ft, "refine")
    r = result.region
    keys = sorted(result.bricks)
    kept = np.stack([result.surface[k] for k in keys])
    centre = refine.centre_rule(np.stack([result.bricks[k] for k in keys]), result.lipschitz, r.voxel)
    assert not (kept & ~centre).any()
    assert kept.sum() < 0.9 * centre.sum(), (kept.sum(), centre.sum())  # it drops a share worth having
    p = _hits(result, 0.2)
    v = ((p - r.lo) / r.voxel).astype(int)
    slot = {k: i for i, k in enumerate(keys)}
    i = np.array([slot.get(tuple(b), -1) for b in v // 8])
    p, v, i = p[i >= 0], v[i >= 0], i[i >= 0]
    c = v % 8
    assert len(p) > 10000
    missed = ~kept[i, c[:, 2], c[:, 1], c[:, 0]]
    assert not missed.any(), "%d points near the surface in voxels said empty" % missed.sum()


def _sdf_module(ft, name):
    """A module of the installed extension's sdf package that its __init__
    does not import."""
    import importlib
    return importlib.import_module(ft.__name__ + ".sdf." + name)


def _sample(ft, result, p):
    """The engine's sampling rule (shaders/sdf_lib.glsl), from the read-back
    bake: in a stored brick, the nearest voxel centre's distance code less
    the distance to that centre; the brick bound elsewhere."""
    distance = _sdf_module(ft, "distance")
    codes, bounds = distance.distance_bricks(result)
    r = result.region
    q = (p - r.lo) / r.voxel
    v = q.astype(int)
    b = v // 8
    out = np.empty(len(p))
    for i, (qi, vi, bi) in enumerate(zip(q, v, b)):
        brick = codes.get(tuple(bi))
        if brick is None:
            out[i] = bounds[bi[2], bi[1], bi[0]]
            continue
        c = vi - bi * 8
        out[i] = distance.decoded_lower_bound(brick[c[2], c[1], c[0]], np.linalg.norm(qi - (vi + 0.5)), r.voxel)
    return out


def _hits(result, below):
    """Points where the DE is under `below` voxels (the surface, and hits for
    any epsilon up to that): of a lattice twice as fine as the grid's, and,
    since the bake's sub-voxel test samples that lattice's points too, of 2
    million random ones."""
    r = result.region
    n = 2 * np.array(r.dims)
    axes = [r.lo[i] + (np.arange(n[i]) + 0.5) * r.voxel / 2 for i in range(3)]
    lattice = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    scattered = r.lo + np.random.default_rng(5).random((2_000_000, 3)) * (r.hi - r.lo)
    points = np.concatenate([lattice, scattered])
    return points[ref.mandelbulb_de(points) < below * r.voxel]


def _nearest(p, points):
    """Distance from each of p to the nearest of points (Blender's KD-tree)."""
    from mathutils.kdtree import KDTree
    tree = KDTree(len(points))
    for i, q in enumerate(points):
        tree.insert(q, i)
    tree.balance()
    return np.array([tree.find(q)[2] for q in p])


_GRID_STEP_MAIN = """
void main()
{
  int k = int(gl_GlobalInvocationID.x);
  if (k >= imageSize(out_steps).x) {
    return;
  }
  FtRay ray;
  ray.origin = texelFetch(points, ivec2(k, 0), 0).xyz;
  ray.dir = texelFetch(dirs, ivec2(k, 0), 0).xyz;
  ray.t_min = 0.0;
  ray.t_max = 1e30;
  ray.depth_scale = 1.0;
  ray.depth_offset = 0.0;
  FtSdfBrick last = ft_sdf_no_brick();
  ft_sdf_level_at(0.0);
  FtSdfRay r = ft_sdf_ray(ray);
  imageStore(out_steps, ivec2(k, 0), vec4(ft_sdf_lower_bound(ray, r, 0.0, last), 0.0, 0.0, 0.0));
}
"""


def _gpu_grid_steps(ft, scene, path, points, dirs):
    """The step the tracer's grid sampler (shaders/sdf_lib.glsl
    ft_sdf_lower_bound) allows from each point along its direction, on the
    GPU, from the grid as the engine uploads it (sdf/grid.py GPUGrid)."""
    import gpu
    from helpers import in_gpu_context
    grid_mod = _sdf_module(ft, "grid")
    params = importlib.import_module(ft.__name__ + ".pipeline.params")
    shaders = ft.shaders
    result, meta = ft.sdf.vdb_io.read(path)
    n = len(points)

    def texture(v):
        data = np.zeros((n, 4), dtype=np.float32)
        data[:, :3] = v
        return ft.gpu_textures.new((n, 1), 'RGBA32F', data=gpu.types.Buffer('FLOAT', data.size, data.ravel()))

    def run(_depsgraph):
        grid = grid_mod.GPUGrid(result, meta)
        a = shaders.Assembled()
        shaders.add_formula(a, ft.fractals.registry()["MANDELBULB"])
        a.add("sdf_lib.glsl")
        a.add("grid_step_main", _GRID_STEP_MAIN, "<test: grid step>")
        info = gpu.types.GPUShaderCreateInfo()
        info.typedef_source(shaders.params_struct())
        info.uniform_buf(0, 'FractalParams', 'P')
        info.sampler(0, 'FLOAT_2D', 'points')
        info.sampler(1, 'FLOAT_2D', 'dirs')
        info.sampler(2, 'FLOAT_3D', 'sdf_atlas')
        info.sampler(3, 'FLOAT_3D', 'sdf_index')
        info.image(0, 'RGBA32F', 'FLOAT_2D', 'out_steps', qualifiers={'WRITE'})
        info.local_group_size(64, 1)
        info.compute_source(a.source)
        shader = gpu.shader.create_from_info(info)
        view = params.View((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, -1), (1, 1, 0, 0), 0.0, 1.0, False, n, 1)
        ubo = gpu.types.GPUUniformBuf(params.build(ft.sync.read(scene).settings, view, sdf=grid))
        out = ft.gpu_textures.new((n, 1), 'RGBA32F')
        shader.bind()
        shader.uniform_block('P', ubo)
        # Held until the dispatch: a texture freed after binding reads as 0.
        held = texture(points), texture(dirs)
        ft.gpu_textures.bind_sampler(shader, 'points', held[0])
        ft.gpu_textures.bind_sampler(shader, 'dirs', held[1])
        for name, tex in grid.textures().items():
            ft.gpu_textures.bind_sampler(shader, name, tex)
        shader.image('out_steps', out)
        gpu.compute.dispatch(shader, -(-n // 64), 1, 1)
        res = np.empty((n, 4), dtype=np.float32)
        fb = gpu.types.GPUFrameBuffer(color_slots=(out,))
        with fb.bind():
            fb.read_color(0, 0, n, 1, 4, 0, 'FLOAT', data=gpu.types.Buffer('FLOAT', res.size, res.reshape(-1)))
        return res[:, 0].astype(np.float64), result

    return in_gpu_context(scene, run)


@needs_openvdb
def test_sampled_distance_never_reaches_the_surface(scene, tmp_path, ft):
    """A step by the grid's sample never reaches the surface, sampled by the
    tracer's own GPU sampler (not a rewrite of it): along each random point's
    random direction, no point of the step has a float64 DE under a fifth of
    a voxel (the distances are made for any hit epsilon up to a quarter).
    The DE is a lower bound of the distance too, a looser one, and the
    grid's step is meant to exceed it."""
    path = _bake(scene, tmp_path)
    scene.fractal_tracer.acceleration = 'SDF'
    result, _meta = ft.sdf.vdb_io.read(path)
    rng = np.random.default_rng(7)
    r = result.region
    p = r.lo + rng.random((6000, 3)) * (r.hi - r.lo) * 0.999
    stored = np.array([tuple(b) in result.bricks for b in ((p - r.lo) / r.voxel).astype(int) // 8])
    p = np.concatenate([p[stored][:2000], p[~stored][:1000]])
    d = rng.normal(size=p.shape)
    d /= np.linalg.norm(d, axis=1)[:, None]
    step, result = _gpu_grid_steps(ft, scene, path, p, d)
    # Below 0 only in a voxel that may hold surface (its code 0, less the
    # distance to its centre): the tracer hands over to the DE, no step.
    assert (step >= -0.87 * r.voxel).all(), "samples below any voxel's own: %s" % step[step < -0.87 * r.voxel][:4]
    step = np.maximum(step, 0.0)
    f = np.linspace(0.0, 1.0, 65)
    along = p[:, None, :] + d[:, None, :] * (step[:, None] * f[None, :])[..., None]
    de_along = ref.mandelbulb_de(along.reshape(-1, 3)).reshape(len(p), len(f))
    # Where the DE is already under the margin at the point the step is 0 or
    # lands short of the margin's set; elsewhere the whole step stays outside.
    start_clear = de_along[:, 0] >= 0.2 * r.voxel
    reached = start_clear & (de_along.min(axis=1) < 0.2 * r.voxel)
    assert not reached.any(), "a step reaches the surface from %d points (e.g. %s by %s)" % (
        reached.sum(), p[reached][:2], step[reached][:2])
    de = de_along[:, 0]
    # Not trivially small: longer than the DE's own step at a good share.
    assert (step > 0).mean() > 0.3 and (step > de).mean() > 0.2, ((step > 0).mean(), (step > de).mean())


@needs_openvdb
def test_empty_brick_step_never_reaches_a_hit(scene, tmp_path, ft):
    """Outside the stored bricks the tracer steps by the brick's bound, which
    may exceed the DE (it is the gap to the nearest stored brick): no point
    the DE calls a hit may lie within it."""
    path = _bake(scene, tmp_path)
    result, _meta = ft.sdf.vdb_io.read(path)
    r = result.region
    hits = _hits(result, 0.1)
    rng = np.random.default_rng(11)
    p = r.lo + rng.random((20000, 3)) * (r.hi - r.lo) * 0.999
    b = ((p - r.lo) / r.voxel).astype(int) // 8
    bound = result.coarse[b[:, 2], b[:, 1], b[:, 0]]
    empty = np.array([tuple(x) not in result.bricks for x in b]) & (bound > 0)
    p, bound = p[empty][:1000], bound[empty][:1000]
    assert len(p) == 1000 and len(hits) > 1000 and (bound >= 2 * r.voxel).mean() > 0.1  # not trivially small
    # A bound > 0 also lets the tracer cross the brick to its far side: no hit inside.
    hit_bricks = set(map(tuple, ((hits - r.lo) / r.voxel).astype(int) // 8))
    crossed = set(map(tuple, b[empty]))
    assert crossed and not (crossed & hit_bricks), "%d bricks crossed hold a hit" % len(crossed & hit_bricks)
    nearest = _nearest(p, hits)
    assert (bound <= nearest).all(), "%d steps reach a hit" % (bound > nearest).sum()
    # The bounds the tracer gets (raised by the distances) keep to it too.
    raised = _sample(ft, result, p)
    assert (raised >= bound).all() and (raised <= nearest).all(), "%d raised steps reach a hit" % (
        raised > nearest).sum()


@needs_openvdb
def test_volume_object_loads_its_grid(scene, tmp_path):
    _bake(scene, tmp_path, iso_mesh=True)
    ob = bpy.data.objects["Fractal SDF"]
    assert ob.type == 'VOLUME'
    ob.data.grids.load()
    assert "sdf" in [g.name for g in ob.data.grids]
    mesh = bpy.data.objects["Fractal SDF Surface"]
    assert mesh.modifiers["Volume to Mesh"].object == ob
    ev = mesh.evaluated_get(bpy.context.evaluated_depsgraph_get())
    assert len(ev.data.vertices) > 100  # the zero iso-surface as a mesh


@needs_openvdb
@pytest.mark.parametrize("iterations", [4, 12])
def test_sdf_render_equals_de_render(scene, tmp_path, iterations):
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.fractal_tracer.mandelbulb_iterations = iterations
    _bake_current(scene, tmp_path)
    scene.fractal_tracer.acceleration = 'NONE'
    a = render_passes(scene, "none")
    scene.fractal_tracer.acceleration = 'SDF'
    b = render_passes(scene, "sdf")
    ha, hb = a["Depth"][..., 0] < 1e9, b["Depth"][..., 0] < 1e9
    assert (ha == hb).mean() >= 0.995
    both = ha & hb
    da, db = a["Depth"][..., 0][both], b["Depth"][..., 0][both]
    assert (np.abs(da - db) <= da * PIXEL_ANGLE).mean() >= 0.99
    assert b["Steps"].mean() < a["Steps"].mean()  # fewer DE evaluations



@needs_openvdb
@pytest.mark.parametrize("view", ["mandelbulb/default", "hall_of_pillars/intricate_geometry"])
def test_sdf_render_equals_de_render_at_finer_pixels(scene, tmp_path, view):
    """At 256x144 a pixel is a quarter of the small renders' above, and the
    grid's voxels (level 7) several pixels wide: a march that crossed into a
    voxel that may hold surface and past the surface in it shows here. With
    each crossing step 2 voxels past the crossed voxel's face the Mandelbulb
    view fails (the 64x36 renders above need 3); the Hall of Pillars view
    covers the Camera View box, whose face ends each step."""
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view=view)
    scene.render.resolution_x, scene.render.resolution_y = 256, 144
    s = scene.fractal_tracer
    if s.fractal == 'HALL_OF_PILLARS':
        s.sdf_region = 'CAMERA'
        s.sdf_distance_limit = 60.0
        scene.frame_start = scene.frame_end = scene.frame_current
    _bake_current(scene, tmp_path)
    s.acceleration = 'NONE'
    a = render_passes(scene, "none")
    s.acceleration = 'SDF'
    b = render_passes(scene, "sdf")
    ha, hb = a["Depth"][..., 0] < 1e9, b["Depth"][..., 0] < 1e9
    assert ha.mean() > 0.2 and (ha == hb).mean() >= 0.995
    both = ha & hb
    da, db = a["Depth"][..., 0][both], b["Depth"][..., 0][both]
    assert (np.abs(da - db) <= da / 144.0).mean() >= 0.99
    assert b["Steps"].mean() < 0.95 * a["Steps"].mean()


@needs_openvdb
def test_too_narrow_band_is_widened_and_said(scene, tmp_path, capfd):
    """A band under lipschitz x half a voxel diagonal would leave the tracer
    no bricks it may cross: the bake widens it, says so, and the file holds
    the band baked."""
    scene.fractal_tracer.sdf_band = 1.0
    path = _bake(scene, tmp_path, overwrite=True)
    out = capfd.readouterr()
    assert "Narrow Band widened to" in out.out + out.err and "too narrow" not in out.out + out.err
    meta = _openvdb().readGridMetadata(path, "sdf").metadata
    assert 1.0 < float(meta["ft_band_voxels"]) <= 16.0, meta
    scene.fractal_tracer.sdf_band = 4.0
    _bake(scene, tmp_path, overwrite=True)
    out = capfd.readouterr()
    assert "Baked" in out.out + out.err and "widened" not in out.out + out.err


def test_a_widened_band_bakes_what_that_band_bakes(ft):
    """Widening starts the fill again: the result is the bake asked for the
    widened band at once (no brick, value or bound left from the narrow
    fill), the tracer may cross its empty bricks, and without widening the
    narrow band leaves it none. Where even the widest band is too narrow (a
    DE thirty times as steep as the Mandelbulb's) the bake stops at it and
    says so through gaps_hold."""
    bake, distance = ft.sdf.bake, ft.sdf.distance
    de = ft.fractals.registry()["MANDELBULB"].module.mandelbulb

    def bulb(p):
        return de(p, 8.0, 4, 2.0, bounded=True)

    region = bake.Region.from_box((-1.25,) * 3, (1.25,) * 3, levels=5, contains_fractal=True)
    narrow = bake.bake(bulb, region, 1.0, widen=False)
    assert narrow.band == 1.0 and not distance.gaps_hold(narrow)
    widened = bake.bake(bulb, region, 1.0)
    assert widened.band_asked == 1.0 and widened.band > distance.narrowest_band(widened) > 1.0
    assert distance.gaps_hold(widened) and (widened.coarse > 0).any()
    direct = bake.bake(bulb, region, widened.band, widen=False)
    assert sorted(direct.bricks) == sorted(widened.bricks) and direct.lipschitz == widened.lipschitz
    for key in direct.bricks:
        assert np.array_equal(direct.bricks[key], widened.bricks[key])
        assert np.array_equal(direct.surface[key], widened.surface[key])
    assert np.array_equal(direct.coarse, widened.coarse)

    def steep(p):
        d, inside = bulb(p)
        return 30.0 * d, inside

    steepest = bake.bake(steep, region, 2.0)
    assert steepest.band == bake.MAX_BAND and not distance.gaps_hold(steepest)


def _bake_current(scene, tmp_path):
    s = scene.fractal_tracer
    s.sdf_levels = 7
    s.sdf_filepath = str(tmp_path / "bulb.vdb")
    assert bpy.ops.fractal_tracer.bake_sdf(overwrite=True) == {'FINISHED'}


@needs_openvdb
def test_stale_bake_is_not_used(scene, tmp_path, ft):
    _bake(scene, tmp_path)
    s = scene.fractal_tracer
    s.acceleration = 'SDF'
    s.mandelbulb_power = 7.0
    bpy.ops.render.render()
    _f, stats, _p = ft.engine.final.last_frame
    assert stats.sdf.startswith("stale") and "power" in stats.sdf
    s.mandelbulb_power = 8.0
    bpy.ops.render.render()
    assert ft.engine.final.last_frame[1].sdf == "on"


def test_existing_file_is_not_overwritten_without_asking(scene, tmp_path):
    path = tmp_path / "bulb.vdb"
    path.write_bytes(b"precious")
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.fractal_tracer.sdf_filepath = str(path)
    with pytest.raises(RuntimeError, match="exists"):
        bpy.ops.fractal_tracer.bake_sdf()
    assert path.read_bytes() == b"precious"


@needs_openvdb
def test_unwritable_folder_is_a_clear_error(scene, tmp_path):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.fractal_tracer.sdf_levels = 5
    scene.fractal_tracer.sdf_filepath = str(tmp_path / "no" / "such" / "dir" / "x.vdb")
    with pytest.raises(RuntimeError, match="does not exist"):
        bpy.ops.fractal_tracer.bake_sdf()


def test_hall_of_pillars_bounds_region_is_refused(scene, tmp_path):
    bpy.ops.fractal_tracer.gallery_view(view="hall_of_pillars/default")
    scene.fractal_tracer.sdf_filepath = str(tmp_path / "h.vdb")
    with pytest.raises(RuntimeError, match="goes on for ever"):
        bpy.ops.fractal_tracer.bake_sdf()


@needs_openvdb
def test_corrupt_missing_and_foreign_vdb_are_clear_errors(scene, tmp_path, ft):
    bad = tmp_path / "corrupt.vdb"
    bad.write_bytes(os.urandom(2048))
    with pytest.raises(RuntimeError, match="not a readable OpenVDB"):
        bpy.ops.fractal_tracer.load_sdf(filepath=str(bad))
    with pytest.raises(RuntimeError, match="does not exist"):
        bpy.ops.fractal_tracer.load_sdf(filepath=str(tmp_path / "missing.vdb"))
    vdb = _openvdb()
    fog = vdb.FloatGrid()
    fog.name = "sdf"
    fog.gridClass = vdb.GridClass.FOG_VOLUME
    foreign = tmp_path / "fog.vdb"
    vdb.write(str(foreign), grids=[fog])
    with pytest.raises(RuntimeError, match="not a level set"):
        bpy.ops.fractal_tracer.load_sdf(filepath=str(foreign))
    # A render with a missing bake falls back to the DE and says so.
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.fractal_tracer.acceleration = 'SDF'
    scene.fractal_tracer.sdf_filepath = str(tmp_path / "missing.vdb")
    bpy.ops.render.render()
    assert "unavailable" in ft.engine.final.last_frame[1].sdf


@needs_openvdb
def test_load_without_rebaking(scene, tmp_path, ft):
    path = _bake(scene, tmp_path)
    bpy.ops.wm.read_homefile(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = 'FRACTAL_TRACER'
    sc.render.resolution_x, sc.render.resolution_y = W, H
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    assert bpy.ops.fractal_tracer.load_sdf(filepath=path) == {'FINISHED'}
    assert sc.fractal_tracer.acceleration == 'SDF'
    bpy.ops.render.render()
    assert ft.engine.final.last_frame[1].sdf == "on"


def test_gpu_bake_matches_cpu_bake(scene, ft):
    from helpers import in_gpu_context
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.sdf_levels = 5
    scene_region = _sdf_module(ft, "scene_region")
    region = scene_region.region_for_scene(scene)
    de = ft.fractals.cpu_de_inside(s)
    cpu = ft.sdf.bake.bake(de, region)

    def run(_depsgraph):
        return ft.sdf.bake.bake(de, region, backend="GPU", evaluate_points=ft.pipeline.gpu_bake.gpu_point_evaluator(ft.sync.settings.snapshot(s)))

    gpu = in_gpu_context(scene, run)
    assert gpu.backend == "GPU" and set(gpu.bricks) == set(cpu.bricks)
    keys = sorted(cpu.bricks)
    a = np.stack([cpu.bricks[k] for k in keys])
    b = np.stack([gpu.bricks[k] for k in keys])
    # float32 on the GPU: a few voxels on the set's boundary classify differently.
    assert (np.abs(a - b) <= 1e-4).mean() > 0.995
    # The sub-voxel test too (the same shader at the finer points).
    sa = np.stack([cpu.surface[k] for k in keys])
    sb = np.stack([gpu.surface[k] for k in keys])
    assert (sa == sb).mean() > 0.995 and sa.sum() < 0.9 * np.prod(sa.shape)


@needs_openvdb
def test_atlas_codes_survive_the_upload(scene, tmp_path, ft):
    """The GPU atlas holds exactly the 8-bit codes the sampler's margin was
    computed for: read the real texture back."""
    from helpers import in_gpu_context
    path = _bake(scene, tmp_path)
    result, meta = ft.sdf.vdb_io.read(path)

    def run(_depsgraph):
        g = ft.sdf.grid.GPUGrid(result, meta)
        return np.array(g.atlas.read().to_list(), dtype=np.float64).ravel(), g

    back, g = in_gpu_context(scene, run)
    stored, _bounds = _sdf_module(ft, "distance").distance_bricks(result)
    ax, ay, az = ft.sdf.grid.atlas_shape(len(result.bricks))
    assert g.atlas_bricks == (ax, ay)
    # read() gives the first z layer of a 3D texture up to Blender 5.0 and
    # every layer from 5.2 (z outermost): layer 0 of every brick in the
    # atlas's first slab of slots is the first ax * ay * 64 values of both.
    assert back.size in (ax * ay * 64, ax * ay * 64 * az * 8), (back.size, ax, ay, az)
    back = back[:ax * ay * 64]
    codes = back.reshape(ay * 8, ax * 8)  # read() of an R8 texture gives the bytes
    keys = sorted(result.bricks)
    for slot in range(min(ax * ay, len(keys))):
        sx, sy = slot % ax, slot // ax
        expected = stored[keys[slot]][0]
        assert (codes[sy * 8:sy * 8 + 8, sx * 8:sx * 8 + 8] == expected).all(), "slot %d" % slot
    # 8 bits a voxel plus the brick index: well under a dense float32 grid.
    assert g.gpu_bytes < 0.25 * ft.sdf.bake.dense_bytes(result.region)


def test_box_distance_is_exact_within_its_window_and_never_above(ft):
    """The transform the grid's distances come from, against brute force:
    from every voxel centre to the nearest set voxel's box."""
    distance = _sdf_module(ft, "distance")
    rng = np.random.default_rng(5)
    occ = rng.random((14, 12, 16)) < 0.01
    window = 4
    got = distance.box_distance(occ, window)
    cells = np.argwhere(occ)
    centres = np.argwhere(np.ones(occ.shape, dtype=bool))
    gap = np.maximum(np.abs(centres[:, None, :] - cells[None]) - 0.5, 0.0)
    exact = np.sqrt((gap ** 2).sum(-1)).min(1).reshape(occ.shape)
    assert (got <= exact + 1e-9).all()
    near = exact <= window - 0.5
    assert near.mean() > 0.3 and (~near).any()
    assert np.allclose(got[near], exact[near])
    assert np.allclose(got[~near], window - 0.5)
    # The codes round down, and lose less than a code.
    decoded = distance.decoded_lower_bound(distance.encode(got), 0.0, 1.0)
    assert (decoded <= exact + 1e-9).all()
    assert (exact[near] - decoded[near] < 1.0 / distance.CODES_PER_VOXEL + 1e-9).all()


@pytest.mark.parametrize("n", [1, 7, 64, 257, 1601, 40000])
def test_atlas_shape_fits_and_wastes_little(ft, n):
    ax, ay, az = ft.sdf.grid.atlas_shape(n)
    assert ax * ay * az >= n and max(ax, ay, az) <= 256
    assert ax * ay * az - n <= max(2, 0.02 * n)


@needs_openvdb
def test_camera_region_bakes_only_what_the_camera_sees(scene, tmp_path, ft):
    """The Camera View region is the box around the frusta; inside it only
    the bricks a frustum meets are baked, and the render is still the DE's."""
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view="hall_of_pillars/default")
    s = scene.fractal_tracer
    s.sdf_region = 'CAMERA'
    s.sdf_distance_limit = 60.0
    s.sdf_levels = 7
    scene.frame_start = scene.frame_end = scene.frame_current
    scene_region = _sdf_module(ft, "scene_region")
    region = scene_region.region_for_scene(scene)
    de = ft.fractals.cpu_de_inside(s)
    seen = ft.sdf.bake.bake(de, region)
    region.seen = None
    every = ft.sdf.bake.bake(de, region)
    assert set(seen.bricks) < set(every.bricks) and len(seen.bricks) < 0.7 * len(every.bricks), (
        len(seen.bricks), len(every.bricks))
    s.sdf_filepath = str(tmp_path / "hall.vdb")
    assert bpy.ops.fractal_tracer.bake_sdf(overwrite=True) == {'FINISHED'}
    s.acceleration = 'NONE'
    a = render_passes(scene, "none")
    s.acceleration = 'SDF'
    b = render_passes(scene, "sdf")
    assert ft.engine.final.last_frame[1].sdf == "on"
    ha, hb = a["Depth"][..., 0] < 1e9, b["Depth"][..., 0] < 1e9
    assert ha.mean() > 0.5 and (ha == hb).mean() >= 0.995
    both = ha & hb
    da, db = a["Depth"][..., 0][both], b["Depth"][..., 0][both]
    assert (np.abs(da - db) <= da * PIXEL_ANGLE).mean() >= 0.99
    assert b["Steps"].mean() < 0.95 * a["Steps"].mean()  # the grid is used: fewer DE evaluations


def test_bake_fills_every_brick_in_band_where_the_de_is_steep(ft):
    """The bake picks the bricks to fill from their centres' DE, assuming a
    lipschitz constant; where it measures a steeper one it widens its reach
    and fills the bricks it had passed over: every voxel centre with a value
    in the band lies in a stored brick. A DE three times as steep as the
    Mandelbulb's (a stand-in for the steepening seen on finer lattices)."""
    bake = ft.sdf.bake
    de = ft.fractals.registry()["MANDELBULB"].module.mandelbulb

    def steep(p):
        d, inside = de(p, 8.0, 4, 2.0, bounded=True)
        return 3.0 * d, inside

    region = bake.Region.from_box((-1.25,) * 3, (1.25,) * 3, levels=5, contains_fractal=True)
    result = bake.bake(steep, region)
    assert result.lipschitz > 2.0 and result.reach >= result.lipschitz, (result.lipschitz, result.reach)
    h = region.voxel
    n = np.array(region.dims)
    axes = [region.lo[i] + (np.arange(n[i]) + 0.5) * h for i in range(3)]
    centres = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    d, inside = steep(centres)
    in_band = ~inside & (np.abs(d) < result.band * h)
    bricks = set(map(tuple, ((centres[in_band] - region.lo) / h).astype(int) // 8))
    missing = bricks - set(result.bricks)
    assert not missing, "%d bricks with band values not stored" % len(missing)


def test_brick_lipschitz_is_the_steepest_change_near_each_brick(ft):
    """Each stored brick's Lipschitz is the steepest change measured in it,
    across its faces or in the 26 bricks around it, at least 1, x the safety
    factor; a change next to a point inside the set (stored as -band x h)
    is no change of the DE. Hand-built bricks, hand-worked slopes."""
    bake = ft.sdf.bake
    h, band = 0.1, 2.0
    flat = np.full((8, 8, 8), 0.05, dtype=np.float32)
    a = flat.copy()
    b = flat.copy()
    b[:, :, 0] = 0.35  # a step of 0.3 across the x face between (0,0,0) and (1,0,0): slope 3
    inside = flat.copy()
    inside[0, 0, 7] = -band * h  # on the face towards (10, 9, 9): a jump to an inside point, not a slope
    bricks = {(0, 0, 0): a, (1, 0, 0): b, (5, 0, 0): flat, (9, 9, 9): inside, (10, 9, 9): flat}
    slopes = {key: 0.0 for key in bricks}
    out = bake.local_lipschitz(bricks, slopes, h, band)
    safety = bake.LIPSCHITZ_SAFETY
    assert set(out) == set(bricks)
    assert out[(0, 0, 0)] == pytest.approx(3.0 * safety, rel=1e-5)
    assert out[(1, 0, 0)] == pytest.approx(3.0 * safety, rel=1e-5)
    assert out[(5, 0, 0)] == pytest.approx(1.0 * safety)  # nothing steep within a brick of it
    assert out[(9, 9, 9)] == pytest.approx(1.0 * safety)
    assert out[(10, 9, 9)] == pytest.approx(1.0 * safety)
    # A neighbour's own slope counts, stored or not (a filled brick whose band was empty).
    slopes[(4, 1, 0)] = 2.5
    assert bake.local_lipschitz(bricks, slopes, h, band)[(5, 0, 0)] == pytest.approx(2.5 * safety)


@needs_openvdb
def test_bake_is_read_when_the_setting_changes_never_while_drawing(scene, tmp_path, ft):
    """The bake is in memory from the bake (or a setting change) on: frames
    trace it with the file gone; switching the acceleration off evicts it,
    and a path set to a missing file says why once, at the change."""
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    _bake_current(scene, tmp_path)
    s = scene.fractal_tracer
    s.acceleration = 'SDF'
    path = bpy.path.abspath(s.sdf_filepath)
    os.remove(path)
    bpy.ops.render.render()
    assert ft.engine.final.last_frame[1].sdf == "on"
    s.acceleration = 'NONE'
    assert ft.sdf.grid.stored(path) is None
    s.acceleration = 'SDF'  # the file is gone now: read at the change, and the frame says so
    assert "does not exist" in ft.sdf.grid.stored(path).error
    bpy.ops.render.render()
    assert ft.engine.final.last_frame[1].sdf.startswith("unavailable")


@pytest.mark.skipif(FT_HAS_OPENVDB, reason="needs a Blender without OpenVDB (the bpy 4.2 wheel): the 4.2 leg of "
                    "the CI matrix runs it")
def test_sdf_unavailable_is_said_before_trying(scene, ft, tmp_path):
    """Where Blender has no OpenVDB module the Baked SDF panel says so and
    greys out Bake and Load; the operators, called anyway, fail with that
    message, and a render traces with the DE, saying why."""
    from bl_ext.user_default.fractal_tracer.ui import panels
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    layout = LayoutRecorder()
    ctx = type("Ctx", (), {"scene": scene})()
    panels.RENDER_PT_fractal_tracer_sdf.draw(type("P", (), {"layout": layout})(), ctx)
    assert any("no OpenVDB Python module" in t for t in layout.labels), layout.labels
    assert False in layout.__dict__.get("enabled_values", [])
    s = scene.fractal_tracer
    s.sdf_filepath = str(tmp_path / "bulb.vdb")
    with pytest.raises(RuntimeError, match="no OpenVDB Python module"):
        bpy.ops.fractal_tracer.bake_sdf(backend='CPU')
    assert not os.path.exists(s.sdf_filepath)
    s.acceleration = 'SDF'
    bpy.ops.render.render()
    assert ft.engine.final.last_frame[1].sdf.startswith("unavailable")


@needs_openvdb
def test_relative_path_with_an_unsaved_blend_is_refused(scene, tmp_path, monkeypatch):
    """The default //fractal_sdf.vdb with no saved .blend would land in the
    process's working folder: refused with a message, nothing written."""
    monkeypatch.chdir(tmp_path)
    assert not bpy.data.filepath and scene.fractal_tracer.sdf_filepath.startswith("//")
    with pytest.raises(RuntimeError, match="relative to the .blend file, which is not saved yet"):
        bpy.ops.fractal_tracer.bake_sdf(backend='CPU')
    assert os.listdir(tmp_path) == []


@needs_openvdb
def test_read_copies_the_stored_bricks_alone_and_exactly(scene, tmp_path, ft):
    """The file lists its stored bricks (grid 'sdf_bricks'), so a read copies
    those and never an array over the whole region: every grid's bricks as
    a whole-region copy through OpenVDB itself gives them."""
    path = _bake(scene, tmp_path)
    result, _meta = ft.sdf.vdb_io.read(path)
    vdb = _openvdb()
    grids = {g.name: g for g in vdb.readAll(path)[0]}
    assert "sdf_bricks" in grids
    dims = result.region.dims

    def whole(name, fill, dtype):
        a = np.full(dims, fill, dtype=dtype)
        grids[name].copyToArray(a, ijk=(0, 0, 0))
        return a.transpose(2, 1, 0)  # [z][y][x]

    sdf, de = whole("sdf", grids["sdf"].background, np.float32), whole("sdf_de", grids["sdf_de"].background, np.float32)
    band = (np.abs(sdf) < grids["sdf"].background).reshape(
        dims[2] // 8, 8, dims[1] // 8, 8, dims[0] // 8, 8).any(axis=(1, 3, 5))
    assert set(result.bricks) == {(int(x), int(y), int(z)) for z, y, x in zip(*np.nonzero(band))}
    for (x, y, z), values in result.bricks.items():
        box = (slice(z * 8, z * 8 + 8), slice(y * 8, y * 8 + 8), slice(x * 8, x * 8 + 8))
        np.testing.assert_array_equal(values, sdf[box])
        np.testing.assert_array_equal(result.de_values[(x, y, z)], de[box])


@needs_openvdb
@pytest.mark.parametrize("slab, tile", [(1, 2), (2, 3), (4, 32)])
def test_distances_in_tiles_equal_the_whole_region_transform(scene, tmp_path, ft, monkeypatch, slab, tile):
    """The bake's distance transform runs a tile of bricks at a time (some
    skipped: nothing near them may hold surface); its codes and bounds are
    those of one transform over the whole region."""
    distance = _sdf_module(ft, "distance")
    path = _bake(scene, tmp_path)
    result, _meta = ft.sdf.vdb_io.read(path)
    monkeypatch.setattr(distance, "SLAB_BRICKS", slab)
    monkeypatch.setattr(distance, "TILE_BRICKS", tile)
    codes, bounds = ft.sdf.region.run(distance.distance_steps(result))
    pad = distance.WINDOW
    whole = distance.box_distance(distance.may_hold_surface(result, pad))
    dx, dy, dz = result.region.dims
    inner = whole[pad:pad + dz, pad:pad + dy, pad:pad + dx]
    assert set(codes) == set(result.bricks)
    for (x, y, z), c in codes.items():
        expected = distance.encode(inner[z * 8:z * 8 + 8, y * 8:y * 8 + 8, x * 8:x * 8 + 8])
        np.testing.assert_array_equal(c, expected)
    nz, ny, nx = result.coarse.shape
    per_brick = np.minimum(inner.reshape(nz, 8, ny, 8, nx, 8).min(axis=(1, 3, 5)), distance.CAP_VOXELS)
    expected = np.where(result.coarse > 0.0, np.maximum(
        result.coarse, np.maximum(per_brick - distance.HALF_DIAGONAL, 0.0) * result.region.voxel), 0.0)
    np.testing.assert_allclose(bounds, expected, rtol=1e-6)


@needs_openvdb
def test_sub_voxel_test_in_groups_of_bricks_equals_one_pass(scene, tmp_path, ft):
    """The sub-voxel test takes a group of bricks at a time (one index
    array over every open voxel of a level-10 bake was about 1 GB): any
    group size tests the same cells and keeps the same voxels."""
    refine = _sdf_module(ft, "refine")
    path = _bake(scene, tmp_path)
    result, _meta = ft.sdf.vdb_io.read(path)
    de = ft.fractals.cpu_de_inside(scene.fractal_tracer)
    whole = ft.sdf.region.run(refine.refine_steps(result, de, group=10 ** 9))
    grouped = ft.sdf.region.run(refine.refine_steps(result, de, chunk=1000, group=3))
    assert set(whole) == set(grouped) == set(result.bricks)
    for key in whole:
        np.testing.assert_array_equal(grouped[key], whole[key])
    kept = sum(int(v.sum()) for v in whole.values())
    assert 0 < kept < 512 * len(whole)


@pytest.mark.parametrize("voxel", [0.03370271250605583, 0.033704])
def test_no_stored_brick_has_an_empty_band(scene, ft, voxel):
    """A brick is stored only if one of its values lies inside the band, as
    stored (float32): compared with the float64 band, bricks all inside the
    set (all -band) were stored or not by how band x voxel rounded (this
    region: 1048 bricks at the first voxel, 495 at the second)."""
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    de = ft.fractals.cpu_de_inside(scene.fractal_tracer)
    region = _sdf_module(ft, "region").Region((-2.402151584625244, -2.331251621246338, -1.6279199123382568),
                                               voxel, (128, 128, 128), False)
    result = _sdf_module(ft, "bake").bake(de, region, 3.0)
    band = np.float32(3.0 * voxel)
    assert 400 < len(result.bricks) < 600
    assert all(np.abs(v).min() < band for v in result.bricks.values())


@needs_openvdb
def test_camera_inside_the_solid_hits_at_once_as_without_the_grid(scene, tmp_path):
    """The seed's flythrough passes through a pillar (around frames 1740-1800): from
    a camera inside the solid every ray of the DE trace hits at once. The
    grid knows the surface's shell, not the inside, and used to step from
    the camera to the shell's inner side (hits 26 units on at level 9, every
    pixel an artefact): such a frame is traced without it."""
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.seed_animation(animation='FLYTHROUGH', time_scale=1.0)
    scene.render.resolution_x, scene.render.resolution_y = 32, 18
    scene.frame_set(1760)
    scene.frame_start = scene.frame_end = 1760
    s = scene.fractal_tracer
    s.sdf_region = 'CAMERA'
    s.sdf_distance_limit = 50.0
    s.sdf_levels = 7
    _bake_current(scene, tmp_path)
    assert ref.pillars_de(np.array([tuple(scene.camera.matrix_world.translation)]))[0] < 0  # inside
    s.acceleration = 'NONE'
    a = render_passes(scene, "none")["Depth"][..., 0]
    s.acceleration = 'SDF'
    b = render_passes(scene, "sdf")["Depth"][..., 0]
    assert (a < 1e-3).all()
    np.testing.assert_array_equal(b, a)


def test_bake_memory_does_not_grow_with_the_regions_empty_volume(scene, ft):
    """The Mandelbulb's box and one twice as wide (8x the volume, the rest
    empty) at the same voxel: the same bricks and codes, and about the same
    peak memory (tracemalloc sees numpy's arrays). Measured at level 7: 59.7
    and 64.1 MB (one value a brick is over the whole region); before the
    distance transform went by tiles and the brick centres in parts, 75.1."""
    import tracemalloc
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    de = ft.fractals.cpu_de_inside(scene.fractal_tracer)
    bake, region = _sdf_module(ft, "bake"), _sdf_module(ft, "region")
    voxel = 2.4 / 2 ** 7
    peaks, results = [], []
    for side in (2.4, 4.8):
        r = region.Region.from_box((-1.2,) * 3, (-1.2 + side,) * 3, voxel=voxel)
        tracemalloc.start()
        try:
            results.append(bake.bake(de, r, 2.0))
            peaks.append(tracemalloc.get_traced_memory()[1])
        finally:
            tracemalloc.stop()
    small, large = results
    assert np.prod(large.region.bricks) == 8 * np.prod(small.region.bricks)
    assert set(large.bricks) == set(small.bricks) and len(small.bricks) > 1000
    for key, codes in small.distance.items():
        np.testing.assert_array_equal(large.distance[key], codes)
    assert peaks[1] <= 1.15 * peaks[0], "%.1f MB against %.1f MB" % (peaks[1] / 1e6, peaks[0] / 1e6)
