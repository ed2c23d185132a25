"""Trace options that are not scene settings: the knobs a benchmark or a
test turns to compare against the product's choice. One frozen object, one
place; code reads `options.current` and never patches a module.

    with options.using(bound_ball=False):
        ...  # renders in here trace without the bounding ball
"""

import contextlib
import dataclasses


@dataclasses.dataclass(frozen=True)
class TraceOptions:
    # Cut rays to the formula's bounding ball (pipeline/params.py bounding_radius).
    bound_ball: bool = True
    # The baked grid hands over to the DE once its bound is below this many
    # voxels. 0: at the shell of voxels that may hold surface itself, since
    # the grid crosses every other voxel whole (shaders/sdf_lib.glsl), so
    # its steps no longer shrink geometrically towards the shell; on an H100
    # that beat half a voxel on every view (docs/results/gpu_h100_sdf_exit_*.csv).
    sdf_handover_voxels: float = 0.0
    # The grid as the surface ends rays where the interpolated DE values
    # fall to this many voxels (shaders/sdf_lib.glsl ft_sdf_value): a little
    # above 0, where the DE trace ends, not where the DE changes sign
    # (docs/engineering.md: 0.06-0.1 measured best at 4 and 12 iterations).
    sdf_surface_level: float = 0.08
    # Finish with DE hands the ray to the DE this many voxels before the
    # grid's surface (shaders/trace_lib.glsl, ft_march's FT_FINISHING): the field's
    # crossing lies within 1.4 voxels of the converged surface on 90 % of
    # pixels; at level 8, 0.5 / 1 / 1.5 voxels gave 93.6 / 94.0 / 94.1 % of
    # hits within a footprint of it (the DE trace: 94.6 %) for 5.8 / 6.3 /
    # 6.6 DE evaluations a pixel (docs/engineering.md).
    sdf_finish_reach: float = 1.0
    # Finish with DE starts the DE that reach before where the grid's values
    # first came within this many voxels of its surface, when that lies in
    # front of the crossing (shaders/trace_lib.glsl ft_sdf_near), and hands a
    # ray that came so near without crossing to the DE too: there it may pass
    # a sliver thinner than a voxel that the trilinear values smooth away.
    # Mandelbulb, 12 iterations, 320x180, levels 8 / 9: flips against the
    # converged trace 0.064 / 0.052 -> 0.019 / 0.012 % (the DE trace's 0.012),
    # hits within a footprint of it 97.9 / 97.7 -> 99.4 / 99.4 % (99.6), for
    # 13.9 / 11.9 -> 15.1 / 13.4 DE a pixel (the DE trace's 22.5;
    # docs/engineering.md).
    sdf_finish_graze: float = 0.1
    # DE steps per ray in each round but the last when Compact Rays is on
    # (pipeline/rounds.py says why these).
    round_budgets: tuple = (16, 16, 32, 64)
    # Keep the last final-render frame's passes in engine/final.py last_frame
    # (the benchmarks and tests read them); off, no frame outlives its render.
    keep_last_frame: bool = False
    # A final frame wider or taller than this is traced and written in tiles
    # of this side (no temporal cache, no performance log): the GPU images and
    # each pass read back are a tile's, not the frame's (8192^2: 1 GB a pass).
    tile_size: int = 2048
    # Compile the formula's integer parameters (DE Iterations, the hybrid's
    # sequence) into the trace's shader variant instead of reading them from
    # the parameter block (fractals.literals); off for the block variant the
    # tests and benchmarks compare against.
    literal_params: bool = True

    def __post_init__(self):
        if any(int(b) < 1 for b in self.round_budgets):
            raise ValueError("round budgets must be positive step counts, got %r" % (self.round_budgets,))
        if self.sdf_handover_voxels < 0:
            raise ValueError("the SDF hand-over cannot be negative")


current = TraceOptions()


@contextlib.contextmanager
def using(**changes):
    """Trace with these options changed inside the block."""
    global current
    saved = current
    current = dataclasses.replace(current, **changes)
    try:
        yield current
    finally:
        current = saved
