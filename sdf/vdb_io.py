"""The baked SDF as an OpenVDB file: a sparse level-set FloatGrid "sdf"
(narrow band, world transform, metadata saying what was baked and how the
underestimate is guaranteed), a coarse FloatGrid "sdf_coarse" of
per-brick lower bounds (raised by the distances), a BoolGrid "sdf_surface"
of the voxels that may hold surface by the bake's sub-voxel test
(sdf/refine.py) and a FloatGrid "sdf_distance" of the distances the tracer
steps by (sdf/distance.py; 1/16-voxel steps, exact in half floats). Files
without the last two load: their centre values decide, and the distances
are computed on load. A bake of several levels (Finer Near the Camera)
writes the same grids again for each coarser level K, named by
level_name ("sdf_levelK", "sdf_levelK_coarse", ...). Written and read
with Blender's bundled OpenVDB module (`openvdb`, `pyopenvdb` before
Blender 4.4)."""

import math
import os

import numpy as np

from .bake import BakeResult
from .region import BRICK, Region

FORMAT = "fractal_tracer_sdf_1"
GUARANTEE = ("values: the DE at voxel centres, a lower bound of the distance to the surface; lipschitz = "
             "largest measured DE change between neighbouring voxels per unit length x 1.25. A voxel whose value "
             "- lipschitz x its half diagonal exceeds a quarter voxel holds no point with a DE under a quarter "
             "voxel, lipschitz here the one measured in its brick, across the brick's faces and in the 26 "
             "bricks around it (x 1.25); of the others, sdf_surface keeps those that still may after halving "
             "the voxel twice (a cell is dropped when its centre's DE - lipschitz x its half diagonal exceeds a "
             "quarter voxel, lipschitz the brick's or, if steeper, that of the cell and its siblings). The "
             "tracer steps by the distance from the nearest voxel centre to the nearest voxel that may "
             "(sdf_distance, in voxels, 1/16 voxel steps rounded down) minus the distance to that centre. Bricks "
             "not stored: the DE at the brick's centre - lipschitz x its half diagonal; when lipschitz x voxel "
             "half diagonal < band only stored bricks hold surface (bricks are filled where the centre's DE is "
             "within ft_fill_reach >= lipschitz brick half diagonals + the band), so a baked brick with nothing "
             "in its band is crossed and steps at least by its gap to the nearest stored or unbaked brick "
             "(sdf_coarse > 0)")


class VDBError(ValueError):
    """A .vdb the engine cannot use; the message says why."""


def openvdb_module():
    """Blender's OpenVDB module (engine/compat.py finds it by version)."""
    from .. import compat
    module = compat.openvdb()
    if module is None:
        raise VDBError(compat.openvdb_missing_reason())
    return module


def _transform(vdb, region):
    # Index (i, j, k) -> world: voxel centre i at lo + (i + 0.5) * voxel.
    h = region.voxel
    lo = region.lo + 0.5 * h
    m = [[h, 0, 0, 0], [0, h, 0, 0], [0, 0, h, 0], [lo[0], lo[1], lo[2], 1]]
    return vdb.createLinearTransform(m)


def _copy_bricks(grid, bricks, convert=None, **kwargs):
    """Each (8, 8, 8) [z][y][x] array of {brick key: array} into the grid at
    its brick (OpenVDB arrays are [x][y][z]), through convert(array) if
    given: a brick at a time, never a converted copy of them all (at level
    10 the distance codes as floats would be 430 MB)."""
    for (bx, by, bz), v in bricks.items():
        if convert is not None:
            v = convert(v)
        grid.copyFromArray(np.ascontiguousarray(v.transpose(2, 1, 0)), ijk=(bx * BRICK, by * BRICK, bz * BRICK),
                           **kwargs)


def _blocks(grid, region, fill, dtype):
    """The grid over the region as [bx][by][bz][z][y][x] bricks (a view)."""
    nx, ny, nz = region.dims
    bx, by, bz = region.bricks
    dense = np.full((nx, ny, nz), fill, dtype=dtype)
    grid.copyToArray(dense, ijk=(0, 0, 0))
    return dense.transpose(2, 1, 0).reshape(bz, BRICK, by, BRICK, bx, BRICK).transpose(4, 2, 0, 1, 3, 5)


def _brick(grid, key, fill, dtype):
    """One brick of the grid as an (8, 8, 8) [z][y][x] array."""
    a = np.full((BRICK, BRICK, BRICK), fill, dtype=dtype)
    grid.copyToArray(a, ijk=(key[0] * BRICK, key[1] * BRICK, key[2] * BRICK))
    return np.ascontiguousarray(a.transpose(2, 1, 0))


def check_target(path, overwrite=False):
    """The absolute path a bake may be written to, or VDBError saying why
    not (checked before a bake starts, and again at the write)."""
    path = os.path.abspath(path)
    if os.path.exists(path) and not overwrite:
        raise VDBError("%s exists: choose another path or allow overwriting" % path)
    folder = os.path.dirname(path)
    if os.path.isfile(folder):
        raise VDBError("%s is a file, not a folder: choose an SDF File in a folder" % folder)
    if not os.path.isdir(folder):
        raise VDBError("folder %s does not exist" % folder)
    if not os.access(folder, os.W_OK):
        raise VDBError("folder %s is not writable" % folder)
    return path


def level_name(name, level):
    """A grid's name in level `level` of a bake (0: the finest, whose names
    have no level: the Volume object shows "sdf", and files of one level
    read as before)."""
    return name if level == 0 else name.replace("sdf", "sdf_level%d" % level, 1)


def grids_note(levels):
    """What each grid of a bake of `levels` levels holds, for the file's metadata."""
    parts = ["sdf: the narrow-band level set (the finest level)",
             "sdf_coarse: per 8^3 brick, a lower bound of the distance from anywhere in it to the surface",
             "sdf_bricks: true where a brick is stored",
             "sdf_distance: voxels from each voxel centre to the nearest voxel that may hold surface",
             "sdf_de: the DE at each voxel centre, clamped to the band (the grid as the surface interpolates it)",
             "sdf_surface: the voxels that may hold surface by the sub-voxel test"]
    if levels > 1:
        parts.append("sdf_levelK, sdf_levelK_coarse, ... (K = 1..%d): the same grids of level K, each voxel 2^K "
                     "times the finest's, holding what the camera path sees within its ft_reach of it; the "
                     "tracer reads level K for rays up to ft_reach from the eye, then level K + 1" % (levels - 1))
    return "; ".join(parts)


def write(path, result, fractal_meta, overwrite=False):
    """Write `result` (and its coarser levels) to `path`; returns the file size in bytes."""
    vdb = openvdb_module()
    path = check_target(path, overwrite)
    levels = result.levels
    grids = []
    for k, level in enumerate(levels):
        meta = {"ft_level": k}
        if k == 0:
            meta.update(fractal_meta)
            meta.update({"ft_format": FORMAT, "ft_guarantee": GUARANTEE, "ft_levels": len(levels),
                         "ft_grids": grids_note(len(levels))})
        grids += _level_grids(vdb, level, k, meta)
    try:
        vdb.write(path, grids=grids)
    except Exception as ex:
        raise VDBError("could not write %s: %s" % (path, ex)) from ex
    return os.path.getsize(path)


def _level_grids(vdb, result, k, meta):
    """The grids of one level (level_name(..., k)), its main grid carrying `meta`."""
    region = result.region
    g = vdb.FloatGrid(background=float(result.background))
    _copy_bricks(g, result.bricks, tolerance=0.0)
    g.signedFloodFill()
    g.prune()
    g.gridClass = vdb.GridClass.LEVEL_SET
    # Half floats on disk (OpenVDB's own option): band values need no more;
    # their rounding, at most band x 2^-11, is part of the sampler's margin.
    g.saveFloatAsHalf = True
    g.name = level_name("sdf", k)
    g.transform = _transform(vdb, region)
    meta = dict(meta)
    meta.update({
        "ft_voxel_size": float(region.voxel), "ft_band_voxels": float(result.band),
        "ft_lipschitz": float(result.lipschitz), "ft_fill_reach": float(result.reach),
        "ft_contains_fractal": int(region.contains_fractal),
        "ft_origin": tuple(float(x) for x in region.lo), "ft_dims": tuple(int(x) for x in region.dims),
        "ft_bake_seconds": float(result.seconds), "ft_bake_backend": result.backend,
    })
    if math.isfinite(region.reach_t):
        meta["ft_reach"] = float(region.reach_t)
    for key, v in meta.items():
        g[key] = v
    c = vdb.FloatGrid(background=0.0)
    c.copyFromArray(np.ascontiguousarray(result.coarse.transpose(2, 1, 0)), ijk=(0, 0, 0), tolerance=0.0)
    c.name = level_name("sdf_coarse", k)
    c.transform = vdb.createLinearTransform(voxelSize=region.voxel * BRICK)
    # Which bricks are stored, one value a brick: read() then copies those
    # bricks alone, never an array over the whole region (at level 10 one
    # float grid over it is 4 GB).
    stored = vdb.BoolGrid(background=False)
    mask = np.zeros(region.bricks, dtype=bool)
    for key in result.bricks:
        mask[key] = True
    stored.copyFromArray(mask, ijk=(0, 0, 0))
    stored.name = level_name("sdf_bricks", k)
    stored.transform = vdb.createLinearTransform(voxelSize=region.voxel * BRICK)
    stored["ft_units"] = "true where a brick of 8^3 voxels is stored (index: brick coordinates)"
    grids = [g, c, stored]
    if result.distance is not None:
        from . import distance
        d = vdb.FloatGrid(background=float(distance.CAP_VOXELS))
        _copy_bricks(d, result.distance, lambda c: c.astype(np.float32) / np.float32(distance.CODES_PER_VOXEL),
                     tolerance=0.0)
        d.saveFloatAsHalf = True
        d.name = level_name("sdf_distance", k)
        d.transform = _transform(vdb, region)
        d["ft_units"] = "voxels to the nearest voxel that may hold surface, from each voxel centre"
        grids.append(d)
    if result.de_values is not None:
        e = vdb.FloatGrid(background=float(result.background))
        _copy_bricks(e, result.de_values, tolerance=0.0)
        e.saveFloatAsHalf = True
        e.name = level_name("sdf_de", k)
        e.transform = _transform(vdb, region)
        e["ft_units"] = "the DE at each voxel centre, clamped to the band (the grid as the surface interpolates it)"
        grids.append(e)
    if result.surface is not None:
        m = vdb.BoolGrid(background=False)
        _copy_bricks(m, result.surface)
        m.name = level_name("sdf_surface", k)
        m.transform = _transform(vdb, region)
        grids.append(m)
    return grids


def read(path):
    """(BakeResult, metadata dict) from a .vdb this engine wrote: the finest
    level, with the coarser ones (if any) in its `coarser`."""
    vdb = openvdb_module()
    if not os.path.isfile(path):
        raise VDBError("SDF file %s does not exist" % path)
    try:
        grids, _file_meta = vdb.readAll(path)
    except Exception as ex:
        raise VDBError("%s is not a readable OpenVDB file: %s" % (path, ex)) from ex
    by_name = {g.name: g for g in grids}
    result, meta = _read_level(vdb, by_name, 0, path)
    if meta.get("ft_format") != FORMAT:
        raise VDBError("%s was not baked by Fractal Tracer (no %s metadata)" % (path, FORMAT))
    levels = int(meta.get("ft_levels", 1))
    result.coarser = [_read_level(vdb, by_name, k, path)[0] for k in range(1, levels)]
    return result, meta


def _read_level(vdb, by_name, k, path):
    """(BakeResult, its main grid's metadata) of level k."""
    name = level_name("sdf", k)
    g = by_name.get(name)
    if g is None:
        raise VDBError("%s has no grid named '%s' (grids: %s)" % (path, name, sorted(by_name)))
    if g.gridClass != vdb.GridClass.LEVEL_SET:
        raise VDBError("grid '%s' in %s is not a level set" % (name, path))
    meta = dict(g.metadata)
    if "ft_origin" not in meta:
        raise VDBError("%s was not baked by Fractal Tracer (no %s metadata)" % (path, FORMAT))
    region = Region(meta["ft_origin"], meta["ft_voxel_size"], meta["ft_dims"], bool(meta["ft_contains_fractal"]))
    background = g.background
    bx, by, bz = region.bricks
    stored_grid = by_name.get(level_name("sdf_bricks", k))
    if stored_grid is not None:
        mask = np.zeros((bx, by, bz), dtype=bool)
        stored_grid.copyToArray(mask, ijk=(0, 0, 0))
        keys = [tuple(int(x) for x in b) for b in zip(*np.nonzero(mask))]
        bricks = {key: _brick(g, key, background, np.float32) for key in keys}
    else:
        # A file from before the brick list: through one array over the region.
        blocks = _blocks(g, region, background, np.float32)
        band_hit = (np.abs(blocks) < background).any(axis=(3, 4, 5))
        bricks = {tuple(int(x) for x in b): np.ascontiguousarray(blocks[b]) for b in zip(*np.nonzero(band_hit))}
        keys = None

    def per_brick(grid, fill, dtype, convert=lambda a: a):
        """{stored brick: its (8, 8, 8) [z][y][x] values} of another grid."""
        if keys is not None:
            return {key: convert(_brick(grid, key, fill, dtype)) for key in bricks}
        blocks = _blocks(grid, region, fill, dtype)
        return {key: convert(np.ascontiguousarray(blocks[key])) for key in bricks}
    coarse_grid = by_name.get(level_name("sdf_coarse", k))
    if coarse_grid is None:
        raise VDBError("%s has no '%s' grid" % (path, level_name("sdf_coarse", k)))
    coarse = np.zeros((bx, by, bz), dtype=np.float32)
    coarse_grid.copyToArray(coarse, ijk=(0, 0, 0))
    distance_grid = by_name.get(level_name("sdf_distance", k))
    stored_distance = None
    if distance_grid is not None:
        from . import distance
        stored_distance = per_brick(distance_grid, distance_grid.background, np.float32,
                                    lambda a: np.rint(a * distance.CODES_PER_VOXEL).astype(np.uint8))
    surface = None
    surface_grid = by_name.get(level_name("sdf_surface", k))
    if surface_grid is not None:
        surface = per_brick(surface_grid, False, bool)
    result = BakeResult(region, meta["ft_band_voxels"], bricks, coarse.transpose(2, 1, 0).copy(),
                        meta["ft_lipschitz"], meta.get("ft_bake_seconds", 0.0), meta.get("ft_bake_backend", ""),
                        surface, meta.get("ft_fill_reach", 1.5), stored_distance)
    de_grid = by_name.get(level_name("sdf_de", k))
    if de_grid is not None:
        result.de_values = per_brick(de_grid, de_grid.background, np.float32)
    region.reach_t = float(meta.get("ft_reach", math.inf))
    return result, meta
