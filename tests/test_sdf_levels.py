"""Finer Near the Camera (the Camera View bakes up to 4 octree levels, the
finest near the camera path, each coarser one further out; a ray reads the
finest level up to its reach, then the next): the levels a known camera
path gets, the file that holds them, and the frame traced through them
against a float64 trace."""

import importlib
import math

import bpy
import numpy as np
import pytest

import cpu_reference as ref
from conftest import FT, needs_openvdb
from helpers import apply_preset, pixel_footprint, render_passes, seed_view

W, H = 64, 36


def _scene_region():
    return importlib.import_module(FT.__name__ + ".sdf.scene_region")


def _setup(scene, tmp_path, levels=7, vpf=1.0):
    """The Mandelbulb's seed view (4 iterations, the float64 DE's) at W x H,
    its Camera View out to 8, Finer Near the Camera from `levels`."""
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.render.resolution_x, scene.render.resolution_y = W, H
    scene.view_layers[0].use_pass_z = True
    scene.frame_start = scene.frame_end = scene.frame_current
    s = scene.fractal_tracer
    assert s.mandelbulb_iterations == 4
    s.shading = 'SEED'
    s.sdf_region = 'CAMERA'
    s.sdf_distance_limit = 8.0
    s.sdf_visible_only = False
    s.sdf_finer_near_camera = True
    s.sdf_levels_from_camera = False
    s.sdf_levels = levels
    s.sdf_voxels_per_footprint = vpf
    s.sdf_band = 3.0
    s.sdf_filepath = str(tmp_path / "levels.vdb")
    return s


@pytest.fixture
def levels_scene(scene):
    yield scene
    s = scene.fractal_tracer
    s.sdf_finer_near_camera = False
    s.sdf_region = 'BOUNDS'
    s.acceleration = 'NONE'
    cam = scene.camera
    if cam.animation_data:
        cam.animation_data_clear()


def test_levels_from_a_known_camera_path_are_as_specified(levels_scene, tmp_path):
    """A camera that flies in over frames 1-5: each level's voxel is twice
    the last's, its reach is where the next level's voxel becomes a pixel's
    footprint / Voxels per Footprint (vpf x 2 voxel / pixel angle), its box
    holds every point of the Camera View's box within that reach (+ the
    largest move between sampled frames) of an eye on the path and is no
    larger than that, and the last level is the whole box, read beyond any
    distance."""
    scene = levels_scene
    s = _setup(scene, tmp_path, levels=9, vpf=1.5)
    cam = scene.camera
    start = np.array(cam.location)
    scene.frame_start, scene.frame_end = 1, 5
    cam.keyframe_insert("location", frame=1)
    cam.location = tuple(0.7 * start)
    cam.keyframe_insert("location", frame=5)
    scene.frame_set(1)
    eyes = []
    for f in range(1, 6):
        scene.frame_set(f)
        eyes.append(np.array(cam.matrix_world.translation))
    scene.frame_set(1)
    forward = -np.array(cam.matrix_world.col[2][:3])
    eyes = np.array(eyes)
    step = float(np.max(np.linalg.norm(np.diff(eyes, axis=0), axis=1)))
    region = _scene_region().region_for_scene(scene)
    levels = region.levels
    assert 2 <= len(levels) <= 4, [r.voxel for r in levels]
    # The Camera View's box (the frusta's corners and eyes), at Octree Levels 9.
    box_lo, box_hi, _frusta = _scene_region().camera_bounds(scene, s.sdf_distance_limit)
    side = float(np.max(box_hi - box_lo))
    assert levels[0].voxel == pytest.approx(side / 2 ** 9, rel=1e-9)
    base_lo = box_lo
    base_hi = box_lo + np.ceil((box_hi - box_lo) / (8 * levels[0].voxel)) * 8 * levels[0].voxel
    angle = pixel_footprint(scene)
    checked = 0
    for k, r in enumerate(levels):
        assert r.voxel == pytest.approx(levels[0].voxel * 2 ** k, rel=1e-12)
        if k == len(levels) - 1:
            assert math.isinf(r.reach_t)
            continue
        assert r.reach_t == pytest.approx(1.5 * 2 * r.voxel / angle, rel=1e-6)
        cap = r.reach_t + step
        want_lo = np.maximum(base_lo, eyes.min(0) - cap)
        want_hi = np.minimum(base_hi, eyes.max(0) + cap)
        # The box starts there and reaches at least there, by less than a brick.
        np.testing.assert_allclose(r.lo, want_lo, rtol=0, atol=1e-6)
        assert np.all(r.hi >= want_hi - 1e-6) and np.all(r.hi - want_hi < 8 * r.voxel + 1e-6)
        # Its seen test, along the last frame's view (inside the frusta, and
        # the other eyes behind): a brick within the cap of an eye is
        # baked, one further than that (and a brick's radius) is not.
        along = np.array([cap * 0.5, cap + 2.0 * 8 * r.voxel])
        if along[1] < s.sdf_distance_limit:
            points = eyes[-1] + along[:, None] * forward
            assert list(r.seen(points, 0.5 * math.sqrt(3) * 8 * r.voxel)) == [True, False]
            checked += 1
    assert checked >= 1
    assert "levels near the camera" in region.note


@needs_openvdb
def test_levels_file_names_each_grid_and_shows_the_finest(levels_scene, tmp_path):
    """The .vdb holds one set of grids a level (sdf, sdf_level1, ...), each
    with its voxel and reach, and says in the finest's metadata what every
    grid is; reading it back gives the same levels; the Volume object shows
    the finest level set."""
    scene = levels_scene
    s = _setup(scene, tmp_path, levels=6)
    assert bpy.ops.fractal_tracer.bake_sdf(overwrite=True) == {'FINISHED'}
    result, meta = FT.sdf.vdb_io.read(s.sdf_filepath)
    levels = result.levels
    assert len(levels) >= 2 and meta["ft_levels"] == len(levels)
    # The finest's metadata says what each grid is, the levels' names too.
    assert all(n in meta["ft_grids"] for n in ("sdf:", "sdf_coarse:", "sdf_distance:", "sdf_levelK"))
    vdb = FT.sdf.vdb_io.openvdb_module()
    grids, _ = vdb.readAll(s.sdf_filepath)
    names = {g.name: g for g in grids}
    for k, r in enumerate(levels):
        name = "sdf" if k == 0 else "sdf_level%d" % k
        assert name in names
        m = dict(names[name].metadata)
        assert m["ft_voxel_size"] == pytest.approx(r.region.voxel)
        assert m["ft_level"] == k
        if k < len(levels) - 1:
            assert m["ft_reach"] == pytest.approx(r.region.reach_t)
            assert levels[k + 1].region.voxel == pytest.approx(2 * r.region.voxel)
        else:
            assert "ft_reach" not in m and math.isinf(r.region.reach_t)
        assert len(r.bricks) > 0
        for base in ("coarse", "bricks", "distance", "de", "surface"):
            assert ("sdf_%s" % base if k == 0 else "sdf_level%d_%s" % (k, base)) in names
    vol = bpy.data.objects["Fractal SDF"].data
    assert vol.grids[vol.grids.active_index].name == "sdf"


def _float64_trace():
    v = seed_view("mandelbulb", "default")
    o, d, front = ref.seed_rays(v["eye"], v["front"], W, H)
    t, hit, steps = ref.sphere_trace(ref.mandelbulb_de, o, d, max_steps=5000, epsilon=1e-6)
    hit &= steps <= 5000
    return t.reshape(H, W), hit.reshape(H, W), (d @ front).reshape(H, W)


@needs_openvdb
def test_rays_read_the_coarser_levels_and_agree_with_a_float64_trace(levels_scene, tmp_path):
    """Level 9 at Voxels per Footprint 1: four levels, the finest read up
    to 1.9 units from the eye, the Mandelbulb's hits from 1.65 to 2.95.
    Grid as Surface with the finish off, so the grid's own surface ends
    the rays it can: hits beyond the finest level's reach are made with no
    DE evaluation (only a coarser level is read there), with at most 1 %
    more hit/miss flips against the converged float64 trace than the DE
    trace and 90 % of the depths within two voxels of the level read;
    with Finish with DE the flips and depths are the DE trace's for under
    half its DE evaluations."""
    scene = levels_scene
    s = _setup(scene, tmp_path, levels=9, vpf=1.0)
    assert bpy.ops.fractal_tracer.bake_sdf(overwrite=True) == {'FINISHED'}
    result, _meta = FT.sdf.vdb_io.read(s.sdf_filepath)
    levels = result.levels
    assert len(levels) >= 2
    apply_preset("Final")
    t_ref, hit_ref, cos = _float64_trace()
    fp = pixel_footprint(scene)

    def render(name, accel, surface=False, finish=False):
        s.acceleration = accel
        s.sdf_surface = surface
        s.sdf_de_finish = finish
        p = render_passes(scene, name)
        depth = p["Depth"][..., 0]
        return depth, depth < 1e9, p["Steps"][..., 0]

    none_depth, none_hit, none_de = render("none", 'NONE')
    depth, hit, de = render("grid", 'SDF', True, False)
    finished, fhit, fde = render("finish", 'SDF', True, True)
    flips = lambda h: (h != hit_ref).mean()  # noqa: E731
    # Measured: 0.95 % against the DE trace's 0.52 % (voxels of 1-2 footprints).
    assert flips(hit) <= flips(none_hit) + 0.01, (flips(hit), flips(none_hit))
    both = hit & hit_ref
    t = depth / cos                      # ray distance of the grid's hits
    reach0 = levels[0].region.reach_t
    beyond = both & (t > reach0 * 1.05)
    assert beyond.sum() >= 20, "too few hits beyond the finest level's reach (%d)" % beyond.sum()
    assert (de[beyond] == 0).mean() >= 0.95, "hits beyond reach %.3g took the DE: %.1f %% of %d without, DE counts %s" % (
        reach0, 100 * (de[beyond] == 0).mean(), beyond.sum(), np.unique(de[beyond], return_counts=True))
    # Each hit's error in voxels of the level its distance reads.
    voxel = np.full(t.shape, levels[-1].region.voxel)
    for r in reversed(levels[:-1]):
        voxel = np.where(t < r.region.reach_t, r.region.voxel, voxel)
    err = np.abs(t - t_ref)[both] / voxel[both]
    assert (err <= 2.0).mean() >= 0.9, "%.1f%% within two voxels" % (100 * (err <= 2.0).mean())
    # With the finish: the DE trace's flips and depths (measured 0.56 % flips
    # against 0.52 %) for 3.1 DE evaluations a pixel against NONE's 9.7.
    within = lambda dep, h: np.mean(np.abs(dep / cos - t_ref)[h & hit_ref] <= fp * t_ref[h & hit_ref])  # noqa: E731
    assert within(finished, fhit) >= within(none_depth, none_hit) - 0.02, (within(finished, fhit),
                                                                          within(none_depth, none_hit))
    assert flips(fhit) <= flips(none_hit) + 0.002, (flips(fhit), flips(none_hit))
    assert fde.mean() < 0.5 * none_de.mean(), (fde.mean(), none_de.mean())


def test_levels_from_camera_go_finer_with_levels_near_the_camera(levels_scene, tmp_path):
    """Levels from Camera sizes the finest level as for one level (a pixel's
    footprint at the camera's nearest approach / Voxels per Footprint), but
    with Finer Near the Camera it may go past level 10 (to 12): only the
    bricks near the camera path are that fine. A small GPU Memory Budget,
    counted over every level and its index, makes it coarser."""
    scene = levels_scene
    s = _setup(scene, tmp_path, levels=6, vpf=4.0)
    s.sdf_levels_from_camera = True
    s.sdf_memory_budget = 65536.0
    mod = _scene_region()
    region = mod.region_for_scene(scene)
    v = seed_view("mandelbulb", "default")
    nearest = float(ref.mandelbulb_de(np.array([v["eye"]]))[0])
    target = pixel_footprint(scene) * nearest / 4.0
    assert region.voxel <= target * (1 + 1e-6) and 2 * region.voxel > target, (region.voxel, target)
    box_lo, box_hi, _frusta = mod.camera_bounds(scene, s.sdf_distance_limit)
    finest = int(round(math.log2(float(np.max(box_hi - box_lo)) / region.voxel)))
    assert finest > 10 and len(region.levels) >= 2
    s.sdf_finer_near_camera = False
    single = mod.region_for_scene(scene)
    assert single.voxel == pytest.approx(region.voxel * 2 ** (finest - 10))  # capped at 10 alone
    s.sdf_finer_near_camera = True
    s.sdf_memory_budget = 16.0
    small = mod.region_for_scene(scene)
    assert small.voxel > region.voxel and "Memory Budget" in small.note


def test_octree_levels_above_10_need_levels_near_the_camera(levels_scene, tmp_path):
    scene = levels_scene
    s = _setup(scene, tmp_path, levels=11)
    s.sdf_finer_near_camera = False
    with pytest.raises(ValueError, match="Finer Near the Camera"):
        _scene_region().region_for_scene(scene)
    s.sdf_finer_near_camera = True
    assert _scene_region().region_for_scene(scene).voxel > 0


def test_levels_near_an_orthographic_camera_are_refused(levels_scene, tmp_path):
    """An orthographic camera's footprint does not grow with distance: no
    level is finer near it, and the error names the setting."""
    scene = levels_scene
    _setup(scene, tmp_path)
    scene.camera.data.type = 'ORTHO'  # the scene fixture reads a fresh file for the next test
    with pytest.raises(ValueError, match="Finer Near the Camera needs a perspective camera"):
        _scene_region().region_for_scene(scene)
