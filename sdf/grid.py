"""What a bake was made of, and whether it still matches the scene; the
baked grid on the GPU (a brick atlas plus a brick index, 3D textures)."""

import math
import os

import numpy as np

from .. import fractals, gpu_textures
from . import distance
from .region import BRICK


def fractal_meta(settings):
    """The settings a bake depends on, as OpenVDB metadata: the fractal and
    every parameter of its spec (fractals.bake_meta)."""
    return fractals.bake_meta(settings)


def stale_reason(meta, settings):
    """None if the bake matches the current settings, else why not."""
    now = fractal_meta(settings)
    for key, value in now.items():
        baked = meta.get(key)
        if isinstance(value, list):
            if baked is None or len(baked) != len(value) or not all(
                    math.isclose(float(b), v, rel_tol=1e-6, abs_tol=1e-9) for b, v in zip(baked, value)):
                return "%s baked %s, now %s" % (fractals.label_of(key[3:]), baked, value)
        elif isinstance(value, float):
            if baked is None or not math.isclose(float(baked), value, rel_tol=1e-6, abs_tol=1e-9):
                return "%s baked %s, now %s" % (fractals.label_of(key[3:]), baked, value)
        elif baked != value:
            return "%s baked %s, now %s" % (fractals.label_of(key[3:]), baked, value)
    return None


# A brick of the value atlas: its 8^3 voxels and a one-voxel apron on every
# side, so that trilinear interpolation anywhere inside the brick reads that
# brick alone (no index fetch for a neighbour at every sample).
PADDED = BRICK + 2
# Largest 3D texture side every GL 4.5 driver must give, in bricks (of the
# larger, padded atlas: both atlases put a brick in the same slot).
_MAX_SIDE = 2048 // PADDED


def atlas_shape(n):
    """(ax, ay, az) bricks along the atlas axes holding n bricks with the
    fewest empty slots (each side within the GL 3D texture limit)."""
    n = max(int(n), 1)
    best = None
    for az in range(1, min(n, _MAX_SIDE) + 1):
        for ay in range(1, min(int(math.ceil(n / az)), _MAX_SIDE) + 1):
            ax = int(math.ceil(n / (az * ay)))
            if ax > _MAX_SIDE:
                continue
            waste = ax * ay * az - n
            key = (waste, max(ax, ay, az))
            if best is None or key < best[0]:
                best = (key, (ax, ay, az))
            if waste == 0:
                break
    if best is None:
        raise ValueError("%d bricks do not fit one 3D texture" % n)
    return best[1]


def padded_values(bricks, key):
    """(10, 10, 10) float32 [z][y][x]: the brick's stored values and a
    one-voxel apron from its 26 neighbours where they are stored, else the
    brick's own edge repeated (a constant across the apron adds no zero
    crossing the bake did not store; a ray that goes on into a brick not
    stored is handed to the DE there, shaders/sdf_lib.glsl)."""
    out = np.pad(bricks[key], 1, mode='edge')
    x, y, z = key
    for dz in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                if not (dx or dy or dz):
                    continue
                other = bricks.get((x + dx, y + dy, z + dz))
                if other is None:
                    continue
                # The apron cells this neighbour fills, and its voxels they take.
                dst = tuple(slice(0, 1) if d < 0 else slice(PADDED - 1, PADDED) if d > 0 else slice(1, PADDED - 1)
                            for d in (dz, dy, dx))
                src = tuple(slice(BRICK - 1, BRICK) if d < 0 else slice(0, 1) if d > 0 else slice(None)
                            for d in (dz, dy, dx))
                out[dst] = other[src]
    return out


def slope_bound(padded, voxel):
    """A bound of the trilinear field's gradient anywhere in the brick: each
    partial derivative is a mix of the differences along its axis, so the
    gradient is at most sqrt(3) x the largest of them per unit length. A
    step by value / bound never crosses the field's zero set."""
    largest = max(float(np.abs(np.diff(padded, axis=a)).max()) for a in range(3))
    return max(math.sqrt(3.0) * largest / voxel, 1e-6)


class GridLevel:
    """One level of a GPUGrid: its region (region.reach_t: the ray distance
    up to which the tracer reads it) and where its index starts along z."""

    def __init__(self, region, index_z):
        self.region = region
        self.index_z = index_z


class GPUGrid:
    """Atlas (R8, active bricks side by side: distance codes), value atlas
    (R16F, the same bricks with their apron: the DE values the grid's
    surface trace interpolates) and index (RGBA32F per brick: xyz its first
    voxel in the atlas, or x = -1 where it is not stored; w its lower bound
    where it is not stored, its values' slope_bound where it is, once the
    value atlas is made) for the tracer: textures() hands them out. The
    index holds the atlas position itself, not a slot number: the shader
    would otherwise split a slot into three coordinates with integer
    divisions at every brick a ray enters. A bake of several levels (Finer
    Near the Camera: result and result.coarser) shares the atlases, and
    stacks the levels' indexes along z (shaders/sdf_lib.glsl ft_sdf_level_at)."""

    def __init__(self, result, meta):
        import gpu
        results = result.levels
        keys = [sorted(r.bricks) for r in results]
        ax, ay, az = atlas_shape(sum(len(k) for k in keys))
        width = max(r.region.bricks[0] for r in results)
        height = max(r.region.bricks[1] for r in results)
        depth = sum(r.region.bricks[2] for r in results)
        atlas = np.zeros((az * BRICK, ay * BRICK, ax * BRICK), dtype=np.uint8)
        index = np.zeros((depth, height, width, 4), dtype=np.float32)
        index[..., 0] = -1.0
        self.levels = []
        slot, z0 = 0, 0
        for r, level_keys in zip(results, keys):
            bx, by, bz = r.region.bricks
            codes_of, bounds = distance.distance_bricks(r)
            index[z0:z0 + bz, :by, :bx, 3] = bounds
            for key in level_keys:
                sx, sy, sz = slot % ax, (slot // ax) % ay, slot // (ax * ay)
                atlas[sz * BRICK:(sz + 1) * BRICK, sy * BRICK:(sy + 1) * BRICK, sx * BRICK:(sx + 1) * BRICK] = \
                    codes_of[key]
                index[z0 + key[2], key[1], key[0], :3] = (sx * BRICK, sy * BRICK, sz * BRICK)
                slot += 1
            self.levels.append(GridLevel(r.region, z0))
            z0 += bz
        # 8 bits a voxel (sdf/distance.py's codes), a quarter of float32, in
        # line with OpenVDB's own quantised codecs. Blender's Python takes
        # float buffers only: the driver's unorm conversion rounds code / 255
        # back to the code (tests/test_sdf.py).
        codes = atlas.ravel().astype(np.float32) / np.float32(255)
        self.atlas = gpu_textures.new((ax * BRICK, ay * BRICK, az * BRICK), 'R8',
                                      data=gpu.types.Buffer('FLOAT', codes.size, codes))
        self.index = gpu_textures.new((width, height, depth), 'RGBA32F',
                                      data=gpu.types.Buffer('FLOAT', index.size, index.ravel()))
        self.atlas_bricks = (ax, ay)
        self.region = result.region
        # The steepest level's: the DE's slope over every level's bake.
        self.lipschitz = max(float(r.lipschitz) for r in results)
        self.meta = meta
        self.band = result.background
        self.gpu_bytes = atlas.nbytes + index.nbytes
        self.active_bricks = slot
        # What the grid as the surface interpolates, for the value atlas made
        # at its first trace (off by default: no GPU memory or seconds for it
        # until then): the DE's own values (sdf/bake.py de_values), or the
        # level set's in a file from before them.
        self._bricks = [r.de_values if r.de_values is not None else r.bricks for r in results]
        self._keys = keys
        self._slots = (ax, ay, az)
        self._index = index
        self._values = None

    def textures(self, surface=False):
        """{sampler name: texture} for the tracer; with surface (the grid as
        the surface) also the value atlas, made at first use (needs a GPU
        context), and the index made again then with each stored brick's
        slope_bound."""
        out = {}
        if surface:
            out['sdf_values'] = self._value_atlas()
        out.update(sdf_atlas=self.atlas, sdf_index=self.index)
        return out

    def _value_atlas(self):
        """The value atlas (R16F, half floats as the file stores them;
        sdf/vdb_io.py)."""
        if self._values is None:
            import gpu
            ax, ay, az = self._slots
            values = np.zeros((az * PADDED, ay * PADDED, ax * PADDED), dtype=np.float32)
            index = self._index
            slot = 0
            for level, bricks, level_keys in zip(self.levels, self._bricks, self._keys):
                for key in level_keys:
                    sx, sy, sz = slot % ax, (slot // ax) % ay, slot // (ax * ay)
                    padded = padded_values(bricks, key)
                    values[sz * PADDED:(sz + 1) * PADDED, sy * PADDED:(sy + 1) * PADDED,
                           sx * PADDED:(sx + 1) * PADDED] = padded
                    index[level.index_z + key[2], key[1], key[0], 3] = slope_bound(padded, level.region.voxel)
                    slot += 1
            self._values = gpu_textures.new((ax * PADDED, ay * PADDED, az * PADDED), 'R16F',
                                            data=gpu.types.Buffer('FLOAT', values.size, values.ravel()))
            self.index = gpu_textures.new(index.shape[2::-1], 'RGBA32F',
                                          data=gpu.types.Buffer('FLOAT', index.size, index.ravel()))
            self.gpu_bytes += values.size * 2
        return self._values


class Stored:
    """A bake read into memory (result and metadata), or why it could not
    be; its GPUGrid is uploaded at the first frame that traces it, and the
    rest of the bake in memory is dropped then (the values the grid as the
    surface interpolates stay with the GPUGrid, for its value atlas)."""

    def __init__(self, result=None, meta=None, error=None):
        self.result = result
        self.meta = meta
        self.error = error
        self.gpu = None

    def gpu_grid(self):
        """The GPUGrid (needs a GPU context; no file I/O)."""
        if self.gpu is None:
            self.gpu = GPUGrid(self.result, self.meta)
            self.result = None
        return self.gpu


# Bakes in memory by absolute path: filled by load() when a setting changes,
# by the Load and Bake operators and at a render job's start, never while
# drawing (which reads stored() only).
_store = {}
_meta = {}


def load(path):
    """Read a bake into memory (file I/O); a failure is stored with its message."""
    from . import vdb_io
    path = os.path.abspath(path)
    try:
        result, meta = vdb_io.read(path)
        entry = Stored(result, meta)
    except vdb_io.VDBError as ex:
        entry = Stored(error=str(ex))
    _store[path] = entry
    return entry


def stored(path):
    """The bake in memory for this path, or None: no file I/O."""
    return _store.get(os.path.abspath(path))


def evict(keep):
    """Drop the bakes (and their GPU copies) whose paths are not in keep."""
    keep = {os.path.abspath(p) for p in keep}
    for path in list(_store):
        if path not in keep:
            del _store[path]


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


def free():
    _store.clear()
    _meta.clear()
