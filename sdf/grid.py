"""What a bake was made of, and whether it still matches the scene; the
baked grid on the GPU (a brick atlas plus a brick index, 3D textures)."""

import math
import os

import numpy as np

from .bake import BRICK


def fractal_meta(settings):
    """The settings a bake depends on, as OpenVDB metadata."""
    s = settings
    meta = {"ft_fractal": s.fractal}
    if s.fractal == 'MANDELBULB':
        meta.update(ft_power=float(s.mandelbulb_power), ft_de_iterations=int(s.mandelbulb_iterations),
                    ft_escape_radius=float(s.mandelbulb_escape_radius))
    elif s.fractal == 'HALL_OF_PILLARS':
        meta.update(ft_fold=float(s.pillars_fold), ft_de_iterations=int(s.pillars_iterations))
    return meta


def stale_reason(meta, settings):
    """None if the bake matches the current settings, else why not."""
    now = fractal_meta(settings)
    for key, value in now.items():
        baked = meta.get(key)
        if isinstance(value, float):
            if baked is None or not math.isclose(float(baked), value, rel_tol=1e-6, abs_tol=1e-9):
                return "%s baked %s, now %s" % (key[3:], baked, value)
        elif baked != value:
            return "%s baked %s, now %s" % (key[3:], baked, value)
    return None


class GPUGrid:
    """Atlas (R16F, active bricks side by side) and index (RG32F per brick:
    atlas slot or -1, and the brick's lower bound) for the tracer."""

    def __init__(self, result, meta):
        import gpu
        region = result.region
        bx, by, bz = region.bricks
        keys = sorted(result.bricks)
        n = max(len(keys), 1)
        ax = int(math.ceil(n ** (1.0 / 3.0)))
        ay = ax
        az = int(math.ceil(n / (ax * ay)))
        atlas = np.zeros((az * BRICK, ay * BRICK, ax * BRICK), dtype=np.float32)
        index = np.zeros((bz, by, bx, 2), dtype=np.float32)
        index[..., 0] = -1.0
        index[..., 1] = result.coarse
        for slot, key in enumerate(keys):
            sx, sy, sz = slot % ax, (slot // ax) % ay, slot // (ax * ay)
            atlas[sz * BRICK:(sz + 1) * BRICK, sy * BRICK:(sy + 1) * BRICK, sx * BRICK:(sx + 1) * BRICK] = \
                result.bricks[key]
            index[key[2], key[1], key[0], 0] = slot
        # Half floats: the band's values need no more (their rounding, at
        # most |v| x 2^-11, is subtracted by the sampler), at half the memory.
        self.atlas = gpu.types.GPUTexture((ax * BRICK, ay * BRICK, az * BRICK), format='R16F',
                                          data=gpu.types.Buffer('FLOAT', atlas.size, atlas.ravel()))
        self.index = gpu.types.GPUTexture((bx, by, bz), format='RG32F',
                                          data=gpu.types.Buffer('FLOAT', index.size, index.ravel()))
        self.atlas_bricks = (ax, ay)
        self.region = region
        self.lipschitz = float(result.lipschitz)
        self.meta = meta
        self.gpu_bytes = atlas.size * 2 + index.nbytes
        self.active_bricks = len(keys)


_loaded = {}
_meta = {}


def file_meta(path):
    """Metadata of a bake's 'sdf' grid, read without the voxels (cached per
    file version); raises vdb_io.VDBError."""
    from . import vdb_io
    path = os.path.abspath(path)
    if not os.path.isfile(path):
        raise vdb_io.VDBError("SDF file %s does not exist" % path)
    key = (path, os.path.getmtime(path))
    hit = _meta.get(path)
    if hit is not None and hit[0] == key:
        return hit[1]
    vdb = vdb_io.openvdb_module()
    try:
        meta = dict(vdb.readGridMetadata(path, "sdf").metadata)
    except Exception as ex:
        raise vdb_io.VDBError("%s: no readable 'sdf' grid (%s)" % (path, ex)) from ex
    _meta[path] = (key, meta)
    return meta


def load(path):
    """The GPUGrid of a .vdb, read once per file version (path, mtime)."""
    from . import vdb_io
    path = os.path.abspath(path)
    key = (path, os.path.getmtime(path) if os.path.exists(path) else None)
    grid = _loaded.get(path)
    if grid is not None and grid[0] == key:
        return grid[1]
    result, meta = vdb_io.read(path)
    g = GPUGrid(result, meta)
    _loaded[path] = (key, g)
    return g


def free():
    _loaded.clear()
    _meta.clear()
