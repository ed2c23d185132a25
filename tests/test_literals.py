"""The formula's integer parameters compiled into the trace's variant
(fractals.literals, options.literal_params): each formula renders with its
literals what the variant reading them from the parameter block renders,
and a keyed DE Iterations gets each frame the variant of its own value."""

import bpy
import numpy as np
import pytest

from helpers import apply_preset, render_animation_frames, render_passes


def _first_views():
    import importlib
    from tools import session
    reg = importlib.import_module(session.MODULE).fractals.registry()
    return ["%s" % f.view_keys()[0] for f in reg]


@pytest.mark.parametrize("view", _first_views())
def test_literal_variant_renders_what_the_block_variant_renders(scene, ft, view):
    scene.render.resolution_x, scene.render.resolution_y = 48, 27
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view=view)
    apply_preset("Final")
    literal = render_passes(scene, "literal")
    with ft.pipeline.options.using(literal_params=False):
        block = render_passes(scene, "block")
    assert np.array_equal(literal["Steps"], block["Steps"]), "DE counts differ"
    assert np.allclose(literal["Depth"], block["Depth"], rtol=1e-6, atol=0)
    assert np.allclose(literal["Combined"], block["Combined"], atol=1e-5)


def test_keyed_iterations_render_each_frame_with_its_own_count(scene, ft):
    """Frames 1-3 keyed at DE Iterations 2, 3 and 8 (constant): each frame
    of the animation job equals a still render at its count, and the
    counts give different fractals (the variant did change)."""
    scene.render.resolution_x, scene.render.resolution_y = 48, 27
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    for frame, count in ((1, 2), (2, 3), (3, 8)):
        s.mandelbulb_iterations = count
        s.keyframe_insert("mandelbulb_iterations", frame=frame)
    for fc in scene.animation_data.action.fcurves if hasattr(scene.animation_data.action, "fcurves") else ():
        for k in fc.keyframe_points:
            k.interpolation = 'CONSTANT'
    scene.frame_start, scene.frame_end = 1, 3
    frames = render_animation_frames(scene, ft)
    assert [f for f, _st, _p in frames] == [1, 2, 3]
    steps = []
    for frame, _stats, passes in frames:
        scene.frame_set(frame)
        assert s.mandelbulb_iterations == {1: 2, 2: 3, 3: 8}[frame]
        still = render_passes(scene, "still_%d" % frame)
        steps.append(passes["info"][..., 0])
        # The animation's info pass is bottom row first, the EXR top row first.
        assert np.array_equal(np.flipud(passes["info"][..., 0]), still["Steps"][..., 0])
    assert not np.array_equal(steps[0], steps[2])


def test_a_changed_iteration_count_recompiles_in_the_viewport(scene, ft):
    """The viewport's draw path (ViewportRender._trace) after DE Iterations
    changes: the new count's variant, the same DE counts as F12 renders
    at that count."""
    from types import SimpleNamespace
    from helpers import in_gpu_context
    scene.render.resolution_x, scene.render.resolution_y = 48, 27
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.viewport_samples = 1
    finals = {}
    for count in (2, 8):
        s.mandelbulb_iterations = count
        finals[count] = np.flipud(render_passes(scene, "f12_%d" % count)["Steps"][..., 0])

    def run(depsgraph):
        vp = ft.engine.viewport.ViewportRender()
        engine = SimpleNamespace(tag_redraw=lambda: None)
        out = {}
        try:
            for count in (2, 8):
                s.mandelbulb_iterations = count
                view = ft.sync.camera.view_from_scene_camera(scene, depsgraph, 48, 27)
                vp._trace(engine, scene, ft.sync.read(scene), view, vp.core, 1, False)
                out[count] = vp.core.read_pass('info')[..., 0].copy()
        finally:
            vp.free()
        return out

    drawn = in_gpu_context(scene, run)
    assert not np.array_equal(finals[2], finals[8])
    for count in (2, 8):
        assert np.array_equal(drawn[count], finals[count]), "DE Iterations %d" % count


def test_an_animation_compiles_its_keyed_counts_before_its_first_frame(scene, ft):
    """After frame 1 of a job keyed at DE Iterations 2, 3 and 8, the
    variants of 3 and 8 are compiled already (engine/final.py
    _compile_keyed): no later frame waits for a compile."""
    scene.render.resolution_x, scene.render.resolution_y = 16, 9
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.mandelbulb_power = 7.0  # variants no other test compiled
    for frame, count in ((1, 2), (2, 3), (3, 8)):
        s.mandelbulb_iterations = count
        s.keyframe_insert("mandelbulb_iterations", frame=frame)
    scene.frame_start, scene.frame_end = 1, 3
    ft.pipeline.gpu_resources.free()
    seen = []

    def after(scene_, *_args):
        if scene_.frame_current == 1:
            seen.extend(k[-1] for k in ft.pipeline.gpu_resources._shaders if k[0] == "_trace" and k[1] == 'MANDELBULB')

    bpy.app.handlers.render_post.append(after)
    try:
        ft.compat.set_image_format(scene.render.image_settings, 'PNG')
        bpy.ops.render.render(animation=True, scene=scene.name)
    finally:
        bpy.app.handlers.render_post.remove(after)
    assert {dict(lit)["MANDELBULB_ITERATIONS"] for lit in seen} >= {2, 3, 8}
