"""The baked grid as the surface (Grid as Surface, Voxels per Footprint):
where a pixel's footprint spans enough voxels the grid's interpolated values
end the ray without the DE, against a float64 trace of the DE and a float64
trilinear interpolation of the stored values; where it does not, the image
is the hand-over's, exactly."""

import importlib

import bpy
import numpy as np
import pytest

import cpu_reference as ref
from conftest import FT, needs_openvdb
from helpers import apply_preset, pixel_footprint, render_passes, seed_view

W, H = 64, 36


def _bake(scene, tmp_path, levels=6):
    """The Mandelbulb's seed view (4 iterations) at W x H, seed shading, its
    Bounds baked at `levels`; returns the bake as read back from the file."""
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.render.resolution_x, scene.render.resolution_y = W, H
    scene.view_layers[0].use_pass_z = True
    s = scene.fractal_tracer
    s.shading = 'SEED'
    s.sdf_levels = levels
    s.sdf_filepath = str(tmp_path / "bulb.vdb")
    assert bpy.ops.fractal_tracer.bake_sdf() == {'FINISHED'}
    return FT.sdf.vdb_io.read(s.sdf_filepath)[0]


def _render(scene, name, surface, vpf=1.0, finish=False):
    """Depth and Steps passes; finish: Finish with DE (off: the grid's own surface ends the rays)."""
    s = scene.fractal_tracer
    s.acceleration = 'SDF'
    s.sdf_surface = surface
    s.sdf_voxels_per_footprint = vpf
    s.sdf_de_finish = finish
    p = render_passes(scene, name)
    return p["Depth"][..., 0], p["Steps"][..., 0]


def _float64_depth(width, height):
    v = seed_view("mandelbulb", "default")
    o, d, front = ref.seed_rays(v["eye"], v["front"], width, height)
    t, hit, steps = ref.sphere_trace(ref.mandelbulb_de, o, d, max_steps=5000, epsilon=1e-6)
    return (t * (d @ front)).reshape(height, width), (hit & (steps <= 5000)).reshape(height, width)


@needs_openvdb
def test_grid_surface_agrees_with_a_float64_trace_and_spends_no_de(scene, tmp_path):
    """Final's rules. Voxels per Footprint 0.5 lets the grid end every ray
    here (a level 6 voxel is about a footprint): against the converged float64
    trace it keeps the hit/miss of 99 % of the pixels and the depth of most
    within a voxel, with no DE evaluations; it is less exact than the DE
    trace (the thresholds are the measured values, with a margin). At 64
    Voxels per Footprint no footprint here qualifies: the image is the
    hand-over's, bit for bit."""
    result = _bake(scene, tmp_path)
    apply_preset("Final")
    h = result.region.voxel
    depth_ref, hit_ref = _float64_depth(W, H)
    plain, plain_de = _render(scene, "handover", False)
    grid, grid_de = _render(scene, "grid", True, 0.5)
    never, _ = _render(scene, "never", True, 64.0)
    np.testing.assert_array_equal(never, plain)
    fp = pixel_footprint(scene)
    # Flips: silhouettes a footprint thin, where the grid's voxel-sized
    # reconstruction and the DE's epsilon shell part (measured 0.78 %, the
    # DE trace 0.48 %).
    for name, depth, most in (("DE", plain, 0.01), ("grid", grid, 0.012)):
        hit = depth < 1e9
        assert (hit != hit_ref).mean() <= most, "%s: %.2f%% hit/miss flips" % (name, 100 * (hit != hit_ref).mean())
    both = (grid < 1e9) & hit_ref
    err = np.abs(grid - depth_ref)[both]
    err_de = np.abs(plain - depth_ref)[(plain < 1e9) & hit_ref]
    within = (err <= depth_ref[both] * fp).mean()
    within_de = (err_de <= depth_ref[(plain < 1e9) & hit_ref] * fp).mean()
    # Measured: 83 % within a voxel, median 0.41 voxels, 91 % within a
    # footprint against the DE trace's 97 % (docs/engineering.md says why).
    assert (err <= h).mean() >= 0.75, "%.1f%% of the grid's hits within a voxel" % (100 * (err <= h).mean())
    assert np.median(err) <= 0.6 * h
    # Within a footprint: not far below the DE trace's own share.
    assert within >= within_de - 0.1, (within, within_de)
    hits = grid < 1e9
    assert grid_de[hits].mean() < 0.1 * plain_de[hits].mean(), (grid_de[hits].mean(), plain_de[hits].mean())


@needs_openvdb
def test_finish_with_de_ends_the_grids_rays_as_the_de_does(scene, tmp_path):
    """Final's rules, the grid ending every ray (as above), then Finish with
    DE: the rays end on the DE's surface by the DE trace's own rules, so
    against the converged float64 trace the hit/miss and the depths are the
    DE trace's (within a footprint as often, give or take a point; as many
    flips, the grid's passing misses included), where the grid's own surface
    kept fewer; and it costs a share of the DE trace's evaluations, not all
    of them."""
    _bake(scene, tmp_path)
    apply_preset("Final")
    depth_ref, hit_ref = _float64_depth(W, H)
    fp = pixel_footprint(scene)
    s = scene.fractal_tracer
    s.acceleration = 'NONE'
    p = render_passes(scene, "none")
    none, none_de = p["Depth"][..., 0], p["Steps"][..., 0]
    grid, _ = _render(scene, "grid", True, 0.5)
    finished, finished_de = _render(scene, "finished", True, 0.5, finish=True)

    def within(depth):
        both = (depth < 1e9) & hit_ref
        return (np.abs(depth - depth_ref)[both] <= depth_ref[both] * fp).mean()

    def flips(depth):
        return ((depth < 1e9) != hit_ref).mean()
    # Measured at 64x36, level 6 (a voxel about a footprint), 4 iterations,
    # Final since session 19 (256 Refine Steps to 0.002): within a footprint
    # 0.976 (DE trace), 0.918 (grid), 0.977 (finished); flips 0.39 %, 0.74 %,
    # 0.39 % (9 pixels of 2304, the DE trace's own 9). Before the finish
    # started where the grid's values first come within a tenth of a voxel
    # of its surface (shaders/trace_lib.glsl ft_sdf_near), 0.968 and 14
    # flips: 5 slivers the DE hits and the grid passed, 5 hits up to 6
    # footprints behind one. 12.3 DE evaluations a hit against the DE
    # trace's 19.9 (level 8 and 12 iterations at 320x180: 15.1 against 22.5
    # a pixel, docs/engineering.md).
    assert within(finished) >= within(none) - 0.005, (within(finished), within(none), within(grid))
    assert within(finished) > within(grid), (within(finished), within(grid))
    assert flips(finished) <= flips(none) + 0.001, (flips(finished), flips(none))
    hits = finished < 1e9
    assert 0 < finished_de[hits].mean() < 0.8 * none_de[hits].mean(), (finished_de[hits].mean(), none_de[hits].mean())


def _trilinear(result, level):
    """p (n, 3) -> (values, known): a float64 trilinear interpolation of the
    stored DE values between the voxel centres, less the level the surface
    is at; known where all 8 centres lie in stored bricks."""
    r = result.region
    dx, dy, dz = r.dims
    dense = np.full((dz, dy, dx), np.nan)
    assert result.de_values is not None  # the bake stores them
    for (bx, by, bz), v in result.de_values.items():
        dense[bz * 8:(bz + 1) * 8, by * 8:(by + 1) * 8, bx * 8:(bx + 1) * 8] = v
    dense = np.pad(dense, 1, constant_values=np.nan)

    def sample(p):
        q = (p - r.lo) / r.voxel - 0.5 + 1.0  # +1: the padding
        base = np.floor(q).astype(int)
        f = q - base
        base = np.clip(base, 0, np.array([dx, dy, dz]))
        out = np.zeros(len(p))
        for cx in (0, 1):
            for cy in (0, 1):
                for cz in (0, 1):
                    w = (f[:, 0] if cx else 1 - f[:, 0]) * (f[:, 1] if cy else 1 - f[:, 1]) * \
                        (f[:, 2] if cz else 1 - f[:, 2])
                    out += w * dense[base[:, 2] + cz, base[:, 1] + cy, base[:, 0] + cx]
        return out - level * r.voxel, np.isfinite(out)
    return sample


@needs_openvdb
@pytest.mark.parametrize("size", [(W, H), (57, 31)])
def test_grid_march_never_passes_a_surface_the_band_holds(scene, tmp_path, size):
    """The MSc report's rules (no Refine Steps), the grid ending every ray
    (a quarter voxel a footprint): along each pixel's ray (two lattices of
    rays), no point before the hit, less a voxel (where the hit is settled
    onto the crossing), and no point of a missing ray, has an interpolated
    DE value in the stored bricks under the level the surface is at."""
    result = _bake(scene, tmp_path)
    scene.render.resolution_x, scene.render.resolution_y = size
    depth, _de = _render(scene, "grid", True, 0.25)
    w, hgt = size
    v = seed_view("mandelbulb", "default")
    o, d, front = ref.seed_rays(v["eye"], v["front"], w, hgt)
    t_hit = depth.reshape(-1) / (d @ front)
    hit = depth.reshape(-1) < 1e9
    assert 0.2 < hit.mean() < 0.9
    h = result.region.voxel
    sample = _trilinear(result, FT.pipeline.options.current.sdf_surface_level)
    end = np.where(hit, t_hit - h, 4.0)
    ts = np.arange(0.0, 4.0, h / 8)
    crossed = np.zeros(len(o), dtype=bool)
    for t in ts:
        live = t < end
        values, known = sample(o[live] + d[live] * t)
        idx = np.nonzero(live)[0]
        crossed[idx[known & (values < 0.0)]] = True
    assert crossed.sum() == 0, "%d rays passed through the grid's surface" % crossed.sum()
    # Not vacuous: the hits lie on the grid's surface, within a voxel of a crossing.
    values, known = sample(o[hit] + d[hit] * (t_hit[hit] + h)[:, None])
    assert (known & (values < 0.0)).mean() > 0.5


def _scene_region():
    """The installed extension's sdf.scene_region (its __init__ does not import it)."""
    return importlib.import_module(FT.__name__ + ".sdf.scene_region")


def test_levels_from_camera_size_voxels_to_the_nearest_footprint(scene):
    """Levels from Camera over a known camera path: the camera flies in
    towards the Mandelbulb over frames 1-10; the voxel is the coarsest
    power-of-two division of the box no larger than the pixel footprint at
    the path's nearest point (its float64 DE) / Voxels per Footprint; a
    small GPU Memory Budget makes it coarser, within the budget."""
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    # Small enough that both sizes lie within the levels offered (4-10).
    scene.render.resolution_x, scene.render.resolution_y = 80, 45
    s = scene.fractal_tracer
    assert s.mandelbulb_iterations == 4  # the float64 DE's
    s.sdf_region = 'BOUNDS'
    s.sdf_levels_from_camera = True
    s.sdf_memory_budget = 65536.0
    cam = scene.camera
    start = np.array(cam.location)
    scene.frame_start, scene.frame_end = 1, 10
    cam.keyframe_insert("location", frame=1)
    cam.location = tuple(0.8 * start)
    cam.keyframe_insert("location", frame=10)
    scene.frame_set(1)
    try:
        nearest = float(ref.mandelbulb_de(np.array([0.8 * start]))[0])
        assert nearest < float(ref.mandelbulb_de(np.array([start]))[0])
        voxels = {}
        for vpf in (1.0, 2.0):
            s.sdf_voxels_per_footprint = vpf
            region = _scene_region().region_for_scene(scene)
            target = pixel_footprint(scene) * nearest / vpf
            assert region.voxel <= target * (1 + 1e-9) and 2 * region.voxel > target, (region.voxel, target)
            assert "nearest approach" in region.note
            voxels[vpf] = region.voxel
        assert voxels[2.0] == pytest.approx(voxels[1.0] / 2)
        s.sdf_memory_budget = 16.0
        mod = _scene_region()
        small = mod.region_for_scene(scene)
        assert small.voxel > voxels[2.0] and "Memory Budget" in small.note
        # The finest level whose estimated bricks fit: the next finer does not.
        levels = int(round(np.log2((small.hi - small.lo).max() / small.voxel)))
        de = FT.fractals.cpu_de_inside(s)
        budget = 16.0 * 2 ** 20
        box = (small.lo, small.hi, small.seen)
        assert mod.estimated_bricks(de, *box, levels) * mod.BRICK_GPU_BYTES <= budget
        assert mod.estimated_bricks(de, *box, levels + 1) * mod.BRICK_GPU_BYTES > budget
    finally:
        cam.animation_data_clear()
        cam.location = tuple(start)
        s.sdf_levels_from_camera = False


def test_levels_from_an_orthographic_camera_are_refused(scene):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.sdf_levels_from_camera = True
    scene.camera.data.type = 'ORTHO'  # the scene fixture reads a fresh file for the next test
    with pytest.raises(ValueError, match="Octree Levels"):
        _scene_region().region_for_scene(scene)


@needs_openvdb
def test_bake_with_levels_from_camera_says_what_it_chose(scene, tmp_path, capfd):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.render.resolution_x, scene.render.resolution_y = 32, 18
    s = scene.fractal_tracer
    s.sdf_levels_from_camera = True
    s.sdf_filepath = str(tmp_path / "camera.vdb")
    try:
        assert bpy.ops.fractal_tracer.bake_sdf() == {'FINISHED'}
    finally:
        s.sdf_levels_from_camera = False
    out = capfd.readouterr().out
    assert "levels: voxels of a footprint / 1 at" in out, out


@needs_openvdb
def test_a_grid_render_after_another_is_as_it_was_alone(scene, tmp_path):
    """Renders one after the other in one process, as in an artist's long
    session: the Mandelbulb's grid at level 6 as the surface, then another
    bake (level 5) in the same sampler units, then both dropped from memory
    outside any render (Python frees their textures; the render context
    keeps its record of their GL names), then the first bake loaded again
    from its file. Its frame is the frame it rendered alone, bit for bit.
    On an NVIDIA GPU, binding a sampler by a GL name the driver had handed
    on from a freed texture was skipped, and the frame sampled the freed
    grid (gpu_textures.bind_sampler, docs/engineering.md)."""
    import gc
    _bake(scene, tmp_path)
    first = scene.fractal_tracer.sdf_filepath
    apply_preset("Final")
    s = scene.fractal_tracer
    s.acceleration = 'SDF'
    s.sdf_surface = True
    s.sdf_voxels_per_footprint = 0.5
    alone = render_passes(scene, "alone")
    s.sdf_levels = 5
    s.sdf_filepath = str(tmp_path / "bulb5.vdb")
    assert bpy.ops.fractal_tracer.bake_sdf() == {'FINISHED'}
    other = render_passes(scene, "other")
    assert not np.array_equal(other["Depth"], alone["Depth"])  # another grid, truly
    FT.sdf.grid.evict([])
    gc.collect()
    s.sdf_levels = 6
    s.sdf_filepath = first
    again = render_passes(scene, "again")
    for name in ("Depth", "Steps", "Combined"):
        np.testing.assert_array_equal(again[name], alone[name], err_msg=name)
