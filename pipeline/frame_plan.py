"""What a frame traces, decided before anything is dispatched: the shader
variants, the passes (the temporal cache's scatter and cold pass, compute
rounds) and how many traces go before the fence. Pure: settings, a view,
the cache's state for this frame and whether a baked grid is in use; no bpy,
no gpu (tests/test_frame_plan.py). pipeline/core.py dispatches a plan."""

import dataclasses

from .. import fractals


@dataclasses.dataclass(frozen=True)
class ShaderKey:
    """One compiled trace variant (shaders.trace_source's arguments)."""
    fractal: str
    stage: str               # 'COMPUTE' or 'FRAGMENT'
    cache: str = None        # None, 'SEED', 'REPROJECT', 'REPROJECT_COLD'
    sdf: bool = False        # march the baked grid first
    rounds: str = None       # None (one pass), 'FIRST', 'LIST'
    secant: bool = False     # Secant Finish compiled into the inner loop
    eps_pixel: bool = False  # the pixel-footprint epsilon (else absolute)
    refine: bool = False     # Refine Steps after the hit test
    relax: bool = False      # over-relaxed steps (not with the secant, one pass)
    shadows: bool = False    # Lit: soft shadow marches towards the suns
    de_ao: bool = False      # Lit: DE ambient occlusion
    gradient: bool = False   # the Colour setting's orbit-trap gradient (not the heat map)
    fog: bool = False        # Lit: fog (Fog Density, or the World's Mist)
    light_pass: bool = False  # the AO, Shadow and Mist passes' image
    sdf_surface: bool = False  # the baked grid is the surface where the pixel footprint allows (with sdf)
    ao_taps: int = 4         # DE Occlusion's taps (with de_ao; 4 otherwise, so the keys do not split)
    base_colour: bool = False  # the material's Base Colour is the surface colour
    specular: bool = False   # Lit: GGX highlights of the suns
    rim: bool = False        # Lit: the rim (fresnel sheen)
    glow: bool = False       # Lit: the steps' glow
    emission: bool = False   # Lit: emission
    environment: bool = False  # Lit: the World's Environment Texture lights and is the background
    reflect: bool = False    # Lit: one reflected ray traced with the same loop
    literals: tuple = ()     # ((macro, int), ...): integer formula parameters compiled in (fractals.literals)


@dataclasses.dataclass(frozen=True)
class FramePlan:
    backend: str
    cache_mode: str          # None (no temporal cache), 'SEED' or 'REPROJECT'
    batch: int               # traces before the fence
    scatter: bool            # REPROJECT under motion: scatter, trace, then the deferred pixels
    budgets: tuple           # compute rounds' step budgets; () = one pass
    shaders: tuple           # ShaderKeys: the trace (rounds: first, later; scatter: then the cold pass)

    @property
    def rounds(self):
        return len(self.budgets) + 1 if self.budgets else 1


def cache_mode(settings):
    """The temporal-cache variant in use, or None. The cache needs the
    compute backend and a traced (3D) formula."""
    if settings.acceleration != 'TEMPORAL_CACHE' or settings.backend != 'COMPUTE':
        return None
    if not fractals.registry().of(settings).is_3d:
        return None
    return settings.cache_mode


def plan(settings, view, cache_frame, sdf, options, batch=1, rounds_fit=True, light_pass=False, environment=False):
    """The FramePlan of one frame.

    cache_frame: the temporal cache's CacheFrame (None with the cache off);
    sdf: whether a baked grid is traced; options: pipeline.options.TraceOptions;
    batch: traces wanted before the fence; rounds_fit: whether the compute
    rounds' lists fit the GPU's largest texture at this size; light_pass:
    whether the AO, Shadow and Mist passes are written; environment:
    whether the World's Environment Texture lights the frame (its
    Description's lights.environment)."""
    mode = cache_mode(settings)
    if mode is not None and not (cache_frame is not None and cache_frame.warm and cache_frame.static):
        # A cache must see each frame once, except a warm frame of a still
        # camera: every trace of the batch reads the same history and
        # writes the same result.
        batch = 1
    backend = settings.backend
    formula = fractals.registry().of(settings)
    # Over-relaxation keeps state (its factor) the rounds' lists do not carry:
    # a relaxed frame is traced in one pass; with the secant finish it is off.
    # Only where the estimate is signed (fractals SIGNED_DE): an over-relaxed
    # step that lands inside an unsigned estimate's solid reads a positive
    # "distance" there and goes on (measured: the Mandelbulb's bottleneck view,
    # 8 % of hits up to 17 footprints behind the surface).
    relax = (settings.relaxation > 1.0 and not settings.secant_finish
             and fractals.registry().of(settings).signed_de)
    scatter = mode == 'REPROJECT' and cache_frame is not None and cache_frame.warm and not cache_frame.static
    # Compact Rays: rounds without a cache, and a moving REPROJECT frame's
    # rounds in place of its cold pass (trace_comp.glsl FT_ROUNDS), unless
    # it writes the light passes (their image with the cache's and the
    # lists' would pass the eight image units a GPU must have).
    budgets = tuple(options.round_budgets) if (
        settings.compact_rays and backend == 'COMPUTE' and formula.is_3d and rounds_fit and not relax
        and (mode is None or (scatter and not light_pass))) else ()
    # The inner loop's switches are compiled variants, not per-step tests.
    lit = settings.shading == 'LIT' and formula.is_3d
    loop = dict(secant=bool(settings.secant_finish), eps_pixel=settings.epsilon_mode == 'PIXEL',
                refine=settings.refine_steps > 0, relax=relax, shadows=lit and bool(settings.soft_shadows),
                de_ao=lit and bool(settings.de_ao),
                gradient=settings.colour not in ('FORMULA', 'BASE') and settings.shading != 'HEATMAP',
                fog=lit and (settings.fog_density > 0.0 or bool(settings.fog_from_mist)), light_pass=light_pass,
                sdf_surface=bool(sdf) and bool(settings.sdf_surface),
                ao_taps=int(getattr(settings, 'de_ao_taps', 4)) if (lit and settings.de_ao) else 4,
                base_colour=settings.colour == 'BASE' and settings.shading != 'HEATMAP',
                specular=lit and bool(getattr(settings, 'use_specular', False)),
                rim=lit and bool(getattr(settings, 'use_rim', False)),
                glow=lit and bool(getattr(settings, 'use_glow', False)),
                emission=lit and bool(getattr(settings, 'use_emission', False)),
                environment=lit and bool(environment),
                reflect=lit and bool(getattr(settings, 'use_reflection', False)),
                literals=fractals.literals(fractals.registry(), formula, settings) if options.literal_params else ())
    fid = settings.fractal
    if budgets:
        rounds_cache = 'REPROJECT' if scatter else None
        keys = (ShaderKey(fid, backend, rounds_cache, sdf, 'FIRST', **loop),
                ShaderKey(fid, backend, rounds_cache, sdf, 'LIST', **loop))
    else:
        keys = (ShaderKey(fid, backend, mode, sdf, **loop),)
        if scatter:
            keys += (ShaderKey(fid, backend, 'REPROJECT_COLD', sdf, **loop),)
    return FramePlan(backend=backend, cache_mode=mode, batch=max(int(batch), 1), scatter=scatter,
                     budgets=budgets, shaders=keys)


def keyed_literals(settings, fcurves, frames):
    """The literal sets (fractals.literals) an animation's frames give the
    formula's integer parameters where they are keyed: settings, the scene's
    F-curves (data_path 'fractal_tracer.<prop>', evaluate(frame)) and the
    frames. Each value is taken truncated and rounded (an animated integer
    property is one of them): a variant too many costs one compile, one too
    few a compile mid-job, as without this."""
    reg = fractals.registry()
    formula = reg.of(settings)
    base = dict(fractals.literals(reg, formula, settings))
    macros = {"fractal_tracer." + f.prop(p): f.macro(p) for f in reg.uses(formula) for p in f.params
              if p.type == 'INT'}
    keyed = [(macros[fc.data_path], fc) for fc in fcurves if fc.data_path in macros]
    out = set()
    if not keyed:
        return out
    for frame in frames:
        for pick in (int, round):
            values = dict(base, **{m: int(pick(fc.evaluate(frame))) for m, fc in keyed})
            out.add(tuple((m, values[m]) for m, _v in base.items()))
    return out

