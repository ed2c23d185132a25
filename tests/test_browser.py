"""The formula browser (ui/browser.py): every formula's thumbnail is the
engine's own picture of it, small; the grid filters by family and search;
picking a picture sets the scene's Fractal."""

import os

import bpy
import numpy as np
import pytest

from tools import thumbnails

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _pixels(path):
    image = bpy.data.images.load(path, check_existing=False)
    try:
        w, h = image.size
        a = np.empty(w * h * 4, dtype=np.float32)
        image.pixels.foreach_get(a)
        return a.reshape(h, w, 4)[..., :3]
    finally:
        bpy.data.images.remove(image)


def test_every_formula_ships_a_small_thumbnail(ft):
    reg = ft.fractals.registry()
    total = 0
    for f in reg:
        if thumbnails.thumbnail_view(f) is None:
            continue
        path = ft.ui.browser.thumbnail_path(f.id)
        assert os.path.isfile(path), "%s has no thumbnail: run tools/thumbnails.py --formulas %s" % (f.id, f.id)
        size = os.path.getsize(path)
        assert size <= 24 * 1024, (f.id, size)
        total += size
        px = _pixels(path)
        assert px.shape == (thumbnails.SIZE, thumbnails.SIZE, 3)
        assert px.std() > 0.02, "%s's thumbnail is flat" % f.id
    assert total <= 40 * 24 * 1024


@pytest.mark.parametrize("fid", ["MENGER", "MANDELBROT"])
def test_a_thumbnail_is_what_the_engine_renders(ft, tmp_path, fid):
    """Rendered again now (tools/thumbnails.py's own render) it matches the
    shipped PNG within what another GPU's float32 and 8-bit rounding move."""
    path = str(tmp_path / "thumb.png")
    thumbnails.render(bpy, ft, ft.fractals.registry()[fid], path)
    now, shipped = _pixels(path), _pixels(ft.ui.browser.thumbnail_path(fid))
    assert np.abs(now - shipped).mean() < 0.02
    assert (np.abs(now - shipped) > 0.2).mean() < 0.02


needs_browser = pytest.mark.skipif(bpy.app.version < (4, 3, 0),
                                   reason="no browser on Blender 4.2 (its module crashes at exit with it: ui/browser.py)")


def test_the_grid_filters_by_family_and_search(ft):
    b = ft.ui.browser
    reg = ft.fractals.registry()
    assert [f.id for f in b.shown(b.ALL, "")] == reg.ids()
    bulbs = {f.id for f in b.shown("Bulbs", "")}
    assert {"MANDELBULB", "JULIABULB"} <= bulbs and "MENGER" not in bulbs
    assert [f.id for f in b.shown(b.ALL, "SPONGE")] == ["MENGER"]
    assert [f.id for f in b.shown("Bulbs", "sponge")] == []
    assert b.families()[0] == "Bulbs" and set(b.families()) == {f.family for f in reg}


@needs_browser
def test_picking_a_picture_sets_the_scenes_fractal(ft, scene):
    browser = bpy.context.window_manager.fractal_tracer_browser
    browser.family, browser.search = 'ALL', ""
    items = {i[0]: i for i in ft.ui.browser._formula_items(browser, bpy.context)}
    assert set(items) == set(ft.fractals.registry().ids())
    assert items["MENGER"][1] == "Menger Sponge"
    # Its icon is the shipped thumbnail's preview (headless Blender makes no
    # icons: their ids are 0 there; the real-UI stage sees them).
    preview = ft.ui.browser._previews["MENGER"]
    assert items["MENGER"][3] == preview.icon_id and tuple(preview.image_size) == (96, 96)
    browser.formula = 'MENGER'
    assert scene.fractal_tracer.fractal == 'MENGER'
    scene.fractal_tracer.fractal = 'MANDELBOX'
    assert browser.formula == 'MANDELBOX'
    browser.family = "Bulbs"
    assert "MENGER" not in {i[0] for i in ft.ui.browser._formula_items(browser, bpy.context)}
