"""The GPU evaluator of the bake: a compute shader gives the DE and the
inside flag at a batch of points (float32, like the tracer): the bricks'
voxel centres and the sub-voxel test's points alike. Needs a GPU context:
Blender with a UI, or inside RenderEngine.render()."""

import numpy as np

from .. import gpu_textures


def gpu_available():
    try:
        import gpu
        gpu.types.Buffer('FLOAT', 1)
        return True
    except Exception:  # SystemError in background mode outside render()
        return False


# Points a dispatch: rows of _POINTS_WIDTH texels.
_POINTS_WIDTH = 4096
_POINTS_ROWS = 256


def gpu_point_evaluator(settings):
    """points (n, 3) -> (DE, inside) on the GPU (shaders/points_comp.glsl)."""
    import gpu
    from . import gpu_resources, params
    shader = gpu_resources.points_shader(settings.fractal)
    per_batch = _POINTS_WIDTH * _POINTS_ROWS

    def batch(points):
        n = len(points)
        rows = -(-n // _POINTS_WIDTH)
        data = np.zeros((rows * _POINTS_WIDTH, 4), dtype=np.float32)
        data[:n, :3] = points
        tex = gpu_textures.new((_POINTS_WIDTH, rows), 'RGBA32F',
                               data=gpu.types.Buffer('FLOAT', data.size, data.ravel()))
        out = gpu_textures.new((_POINTS_WIDTH, rows), 'RG32F')
        view = params.View((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, -1), (1, 1, 0, 0), 0.0, 1.0, False,
                           _POINTS_WIDTH, rows)
        # bake_voxel > 0: the block as the bake sets it (no bounding ball).
        ubo = gpu.types.GPUUniformBuf(params.build(settings, view, bake_voxel=1.0))
        shader.bind()
        shader.uniform_block('P', ubo)
        gpu_textures.bind_sampler(shader, 'points', tex)
        shader.image('out_points', out)
        gpu.compute.dispatch(shader, _POINTS_WIDTH // 64, rows, 1)
        res = np.empty((rows * _POINTS_WIDTH, 2), dtype=np.float32)
        fb = gpu.types.GPUFrameBuffer(color_slots=(out,))
        with fb.bind():
            fb.read_color(0, 0, _POINTS_WIDTH, rows, 2, 0, 'FLOAT',
                          data=gpu.types.Buffer('FLOAT', res.size, res.reshape(-1)))
        return res[:n, 0].astype(np.float64), res[:n, 1] > 0.5

    def evaluate(points):
        points = np.asarray(points, dtype=np.float64)
        parts = [batch(points[i:i + per_batch]) for i in range(0, len(points), per_batch)]
        if not parts:
            return np.zeros(0), np.zeros(0, dtype=bool)
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

    return evaluate
