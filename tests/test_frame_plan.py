"""The frame plan (pipeline/frame_plan.py) without a GPU: which variants and
passes a frame gets, and when a batch may go before one fence."""

from types import SimpleNamespace

import pytest


def _settings(**kw):
    base = dict(fractal='MANDELBULB', acceleration='NONE', backend='COMPUTE', cache_mode='REPROJECT',
                compact_rays=False, secant_finish=False, epsilon_mode='ABSOLUTE', refine_steps=0,
                relaxation=1.0, shading='SEED', soft_shadows=True, de_ao=True, colour='FORMULA',
                fog_density=0.0, fog_from_mist=False, sdf_surface=False, mandelbulb_iterations=4,
                mandelbrot_iterations=500)
    base.update(kw)
    return SimpleNamespace(**base)


def _frame(ft, warm, static):
    return ft.pipeline.temporal_cache.CacheFrame('REPROJECT', warm, None, 0.0, static=static)


def _plan(ft, settings, frame=None, sdf=False, batch=4, fit=True, options=None):
    fp = ft.pipeline.frame_plan
    return fp.plan(settings, None, frame, sdf, options or ft.pipeline.options.TraceOptions(), batch, rounds_fit=fit)


def test_plain_frame_is_one_variant_batched(ft):
    p = _plan(ft, _settings())
    key = ft.pipeline.frame_plan.ShaderKey('MANDELBULB', 'COMPUTE', literals=(('MANDELBULB_ITERATIONS', 4),))
    assert p.shaders == (key,) and p.batch == 4 and not p.scatter and p.budgets == () and p.rounds == 1


@pytest.mark.parametrize("shading,colour,gradient", [
    ('SEED', 'FORMULA', False), ('LIT', 'TRAP_POINT', True), ('SEED', 'ITERATIONS', True),
    ('HEATMAP', 'TRAP_POINT', False),  # the heat map shows no surface colour
])
def test_the_gradient_is_compiled_in_only_when_it_colours(ft, shading, colour, gradient):
    p = _plan(ft, _settings(shading=shading, colour=colour))
    assert p.shaders[0].gradient == gradient


@pytest.mark.parametrize("shading,density,mist,fog", [
    ('LIT', 0.0, False, False), ('LIT', 0.1, False, True), ('LIT', 0.0, True, True), ('SEED', 0.1, True, False),
])
def test_fog_is_compiled_in_only_when_on(ft, shading, density, mist, fog):
    p = _plan(ft, _settings(shading=shading, fog_density=density, fog_from_mist=mist))
    assert p.shaders[0].fog == fog


@pytest.mark.parametrize("warm,static,batch,scatter,keys", [
    (False, False, 1, False, ('REPROJECT',)),              # cold: traced once
    (True, True, 4, False, ('REPROJECT',)),                # warm and still: the batch reads one history
    (True, False, 1, True, ('REPROJECT', 'REPROJECT_COLD')),  # moving: scatter, trace, deferred pixels
])
def test_temporal_cache_passes(ft, warm, static, batch, scatter, keys):
    p = _plan(ft, _settings(acceleration='TEMPORAL_CACHE'), _frame(ft, warm, static))
    assert p.cache_mode == 'REPROJECT' and p.batch == batch and p.scatter == scatter
    assert tuple(k.cache for k in p.shaders) == keys


def test_cache_needs_compute_and_a_3d_formula(ft):
    assert _plan(ft, _settings(acceleration='TEMPORAL_CACHE', backend='FRAGMENT')).cache_mode is None
    assert _plan(ft, _settings(acceleration='TEMPORAL_CACHE', fractal='MANDELBROT')).cache_mode is None


def test_compact_rays_where_they_apply(ft):
    options = ft.pipeline.options.TraceOptions(round_budgets=(4, 8))
    p = _plan(ft, _settings(compact_rays=True), sdf=True, options=options)
    assert p.budgets == (4, 8) and p.rounds == 3
    assert [(k.rounds, k.sdf) for k in p.shaders] == [('FIRST', True), ('LIST', True)]
    for change in (dict(backend='FRAGMENT'), dict(fractal='MANDELBROT'), dict(acceleration='TEMPORAL_CACHE')):
        assert _plan(ft, _settings(compact_rays=True, **change), _frame(ft, False, False),
                     options=options).budgets == (), change
    assert _plan(ft, _settings(compact_rays=True), fit=False).budgets == ()  # lists too large: one pass


def test_options_are_frozen_and_checked(ft):
    opts = ft.pipeline.options
    with pytest.raises(Exception):
        opts.current.bound_ball = False
    with pytest.raises(ValueError, match="positive"):
        opts.TraceOptions(round_budgets=(4, 0))
    with opts.using(bound_ball=False) as inner:
        assert inner.bound_ball is False and opts.current is inner
    assert opts.current.bound_ball is True


def test_inner_loop_switches_are_compiled_variants(ft):
    p = _plan(ft, _settings(secant_finish=True, epsilon_mode='PIXEL', acceleration='TEMPORAL_CACHE'),
              ft.pipeline.temporal_cache.CacheFrame('REPROJECT', True, None, 0.0, static=False))
    assert all(k.secant and k.eps_pixel for k in p.shaders) and len(p.shaders) == 2
    plain = _plan(ft, _settings())
    assert not plain.shaders[0].secant and not plain.shaders[0].eps_pixel
    src = ft.shaders.trace_source('MANDELBULB', 'COMPUTE', secant=True, eps_pixel=True)
    assert {"FT_SECANT", "FT_EPS_PIXEL"} <= set(src.defines)
    assert not {"FT_SECANT", "FT_EPS_PIXEL"} & set(ft.shaders.trace_source('MANDELBULB', 'COMPUTE').defines)


def test_viewport_pixel_size(ft):
    """Full resolution when still; while moving the setting's size, or the
    smallest that brings the last full frame's time under a 60th of a second."""
    size = ft.engine.viewport.pixel_size
    assert size('AUTO', False, 500.0) == 1 and size('4', False, 500.0) == 1
    assert size('4', True, 1.0) == 4 and size('1', True, 500.0) == 1
    assert size('AUTO', True, 10.0) == 1          # fast enough at full resolution
    assert size('AUTO', True, 40.0) == 2          # 40 / 4 = 10 ms
    assert size('AUTO', True, 200.0) == 4         # 200 / 16 = 12.5 ms
    assert size('AUTO', True, 5000.0) == 8        # as coarse as it goes
    assert size('AUTO', True, None) == 1          # no full frame yet


def test_lit_shading_compiles_shadows_and_occlusion_only_when_on(ft):
    keys = lambda **kw: _plan(ft, _settings(**kw)).shaders[0]  # noqa: E731
    assert not keys(shading='SEED').shadows and not keys(shading='SEED').de_ao
    lit = keys(shading='LIT')
    assert lit.shadows and lit.de_ao
    off = keys(shading='LIT', soft_shadows=False, de_ao=False)
    assert not off.shadows and not off.de_ao


def test_grid_as_surface_only_with_a_grid():
    """Grid as Surface compiles its variant only where a baked grid is traced."""
    from conftest import FT
    options = FT.pipeline.options.TraceOptions()
    on = _settings(sdf_surface=True)
    keys = FT.pipeline.frame_plan.plan(on, None, None, True, options).shaders
    assert keys and all(k.sdf and k.sdf_surface for k in keys)
    assert not any(k.sdf_surface for k in FT.pipeline.frame_plan.plan(on, None, None, False, options).shaders)
    assert not any(k.sdf_surface for k in FT.pipeline.frame_plan.plan(_settings(), None, None, True, options).shaders)


def test_integer_parameters_are_compiled_in_unless_asked_not_to(ft):
    """DE Iterations is a literal of the variant, so each count is a variant
    of its own; the block variant (literal_params off) reads it."""
    fp = ft.pipeline.frame_plan
    four, twelve = _plan(ft, _settings()), _plan(ft, _settings(mandelbulb_iterations=12))
    assert four.shaders[0].literals == (('MANDELBULB_ITERATIONS', 4),)
    assert twelve.shaders[0].literals == (('MANDELBULB_ITERATIONS', 12),)
    block = _plan(ft, _settings(), options=ft.pipeline.options.TraceOptions(literal_params=False))
    assert block.shaders[0] == fp.ShaderKey('MANDELBULB', 'COMPUTE')


@pytest.mark.parametrize("warm,static,light,rounds", [
    (True, False, False, True),    # moving: the rounds replace the cold pass
    (True, False, True, False),    # the light passes' image: the two passes
    (True, True, False, False),    # still: one pass, about one estimate a pixel
    (False, False, False, False),  # cold: one pass from the camera
])
def test_a_moving_cache_takes_compact_rays_rounds(ft, warm, static, light, rounds):
    fp = ft.pipeline.frame_plan
    p = fp.plan(_settings(acceleration='TEMPORAL_CACHE', compact_rays=True), None, _frame(ft, warm, static), False,
                ft.pipeline.options.TraceOptions(), 1, rounds_fit=True, light_pass=light)
    assert bool(p.budgets) == rounds
    if rounds:
        assert p.scatter and [(k.cache, k.rounds) for k in p.shaders] == [('REPROJECT', 'FIRST'), ('REPROJECT', 'LIST')]
    else:
        assert all(k.rounds is None for k in p.shaders)


def test_keyed_literals_are_the_counts_the_frames_take(ft):
    """An F-curve on DE Iterations from 2 to 4 over frames 1-5 (linear):
    each frame's count, truncated and rounded; one on a float, none."""
    fp = ft.pipeline.frame_plan
    iterations = SimpleNamespace(data_path="fractal_tracer.mandelbulb_iterations",
                                 evaluate=lambda f: 2.0 + (f - 1) * 0.5)
    power = SimpleNamespace(data_path="fractal_tracer.mandelbulb_power", evaluate=lambda f: 8.0 + f)
    sets = fp.keyed_literals(_settings(), [iterations, power], range(1, 6))
    assert sets == {(('MANDELBULB_ITERATIONS', n),) for n in (2, 3, 4)}
    assert fp.keyed_literals(_settings(), [power], range(1, 6)) == set()
