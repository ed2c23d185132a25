"""Image-based lighting from the World (sync/world.py, FT_ENV): an
Environment Texture into the World's Background lights the fractal by its
irradiance and is the background; without one, the World's colour and the
built-in sky as before. Expectations from outside the shader: test images
whose bright parts lie in known directions (Cycles' equirectangular map),
the unit sphere (the one-iteration Mandelbulb: its hit points are its
normals) and the camera's own frame for the misses' directions."""

import math

import bpy
import numpy as np
import pytest

from helpers import render_passes

W, H = 64, 36
IW, IH = 64, 32


def _pixels(fill, patch=None, patch_colour=(8.0, 8.0, 8.0)):
    """(IH, IW, 4) float32 equirectangular pixels, row 0 at the bottom (-Z);
    patch: the direction whose neighbourhood (within 25 degrees) is
    patch_colour."""
    u = (np.arange(IW) + 0.5) / IW
    v = (np.arange(IH) + 0.5) / IH
    phi, lat = (0.5 - u) * 2 * math.pi, (v - 0.5) * math.pi
    d = np.stack([np.cos(lat)[:, None] * np.cos(phi)[None], np.cos(lat)[:, None] * np.sin(phi)[None],
                  np.sin(lat)[:, None] * np.ones((1, IW))], -1)
    px = np.empty((IH, IW, 4), np.float32)
    px[..., :3] = fill(d) if callable(fill) else fill
    px[..., 3] = 1.0
    if patch is not None:
        p = np.asarray(patch, float) / np.linalg.norm(patch)
        px[(d @ p) > math.cos(math.radians(25))] = tuple(patch_colour) + (1.0,)
    return px


def _image(name, fill, patch=None, patch_colour=(8.0, 8.0, 8.0)):
    """An equirectangular float image of _pixels."""
    img = bpy.data.images.new(name, IW, IH, alpha=True, float_buffer=True)
    img.pixels.foreach_set(_pixels(fill, patch, patch_colour).ravel())
    return img


def _world(scene, image, strength=1.0):
    world = bpy.data.worlds.new("HDRI")
    if bpy.app.version < (5, 0, 0):
        world.use_nodes = True  # always on from 5.0 (compat.world_uses_nodes)
    nodes, links = world.node_tree.nodes, world.node_tree.links
    bg = next(n for n in nodes if n.type == 'BACKGROUND')
    tex = nodes.new('ShaderNodeTexEnvironment')
    tex.image = image
    links.new(tex.outputs["Color"], bg.inputs["Color"])
    bg.inputs["Strength"].default_value = strength
    scene.world = world
    return world


def _sphere(scene, **settings):
    scene.render.resolution_x, scene.render.resolution_y = W, H
    layer = scene.view_layers[0]
    layer.use_pass_z = layer.use_pass_normal = True
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.shading = 'LIT'
    s.mandelbulb_iterations = 1
    s.soft_shadows = s.de_ao = False
    for k, v in settings.items():
        setattr(s, k, v)


def _miss_directions(scene):
    """(H, W, 3) world directions of the pixel centres, top row first."""
    cam = scene.camera
    frame = [np.array(c) for c in cam.data.view_frame(scene=scene)]  # tr, br, bl, tl (camera space)
    tr, br, bl, tl = frame
    x = (np.arange(W) + 0.5) / W
    y = (np.arange(H) + 0.5) / H
    top = tl[None] + (tr - tl)[None] * x[:, None]
    bottom = bl[None] + (br - bl)[None] * x[:, None]
    p = top[None] + (bottom - top)[None] * y[:, None, None]
    m = np.array(cam.matrix_world.to_3x3())
    d = p @ m.T
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


@pytest.mark.parametrize("side", [(1.0, 0.0), (0.0, 1.0), (-0.6, -0.8)], ids=["right", "up", "down_left"])
def test_one_bright_patch_lights_the_side_facing_it(scene, side):
    """The patch to the camera's right, above it, below left (the sphere's
    side the camera sees both of)."""
    _sphere(scene)
    m = scene.camera.matrix_world
    towards = side[0] * np.array(m.col[0].xyz) + side[1] * np.array(m.col[1].xyz)
    _world(scene, _image("patch", 0.02, patch=towards))
    p = render_passes(scene, "patch")
    hit = p["Depth"][..., 0] < 1e9
    n = p["Normal"][..., :3]
    facing = n @ (np.asarray(towards) / np.linalg.norm(towards))
    lum = p["Combined"][..., :3].mean(-1)
    front, back = hit & (facing > 0.6), hit & (facing < -0.3)
    assert front.sum() > 10 and back.sum() > 10
    assert lum[front].mean() > 5.0 * lum[back].mean(), (lum[front].mean(), lum[back].mean())
    # Brighter the more the normal turns towards the patch.
    edges = np.linspace(facing[hit].min(), facing[hit].max(), 6)
    means = [lum[hit & (facing >= a) & (facing <= b)].mean() for a, b in zip(edges[:-1], edges[1:])]
    assert all(b > a for a, b in zip(means, means[1:])), means


def test_the_irradiance_of_a_uniform_sky_is_its_radiance(scene):
    """A white surface under a uniform sky of radiance L reads L (the
    cosine-weighted mean over its hemisphere), everywhere on the sphere."""
    _sphere(scene, colour='BASE', base_colour=(1.0, 1.0, 1.0), ao_strength=0.0)
    _world(scene, _image("uniform", 0.5))
    p = render_passes(scene, "uniform")
    hit = p["Depth"][..., 0] < 1e9
    assert np.allclose(p["Combined"][..., :3][hit], 0.5, atol=0.02)


def test_the_background_is_the_image(scene):
    """Above the horizon one colour, below another, at Strength 2."""
    _sphere(scene)
    _world(scene, _image("halves", lambda d: np.where(d[..., 2:3] > 0, (0.2, 0.3, 0.4), (0.4, 0.1, 0.0))), 2.0)
    p = render_passes(scene, "halves")
    miss = p["Depth"][..., 0] > 1e9
    d = _miss_directions(scene)
    # Away from the horizon, where a bilinear texel could mix the halves.
    up, down = miss & (d[..., 2] > 0.15), miss & (d[..., 2] < -0.15)
    c = p["Combined"][..., :3]
    if up.any():
        assert np.allclose(c[up], (0.4, 0.6, 0.8), atol=1e-3)
    if down.any():
        assert np.allclose(c[down], (0.8, 0.2, 0.0), atol=1e-3)
    assert up.sum() + down.sum() > 100


def test_suns_still_cast_their_marched_shadows_under_an_image(scene):
    _sphere(scene)
    _world(scene, _image("dim", 0.05))
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    scene.collection.objects.link(sun)
    sun.rotation_euler = (0.6, 0.3, 0.0)
    without = render_passes(scene, "sunlit")["Combined"]
    scene.fractal_tracer.soft_shadows = True
    scene.view_layers[0].use_pass_shadow = True
    shadowed = render_passes(scene, "shadowed")
    assert "Shadow" in shadowed and np.isfinite(shadowed["Combined"]).all()
    assert shadowed["Combined"].mean() <= without.mean() + 1e-4
    # The Sun is a light besides the image: the sunlit frame is brighter than the image alone.
    sun.hide_render = True
    alone = render_passes(scene, "alone")["Combined"]
    assert without[..., :3].mean() > alone[..., :3].mean() + 0.02


def test_no_image_is_the_world_colour_as_before(scene, ft):
    _sphere(scene)
    before = render_passes(scene, "before")
    world = _world(scene, _image("unused", 1.0))
    links = world.node_tree.links
    links.remove(next(l for l in links if l.to_node.type == 'BACKGROUND' and l.to_socket.name == "Color"))
    assert ft.sync.world.environment_node(world) is None
    scene.world = None
    after = render_passes(scene, "after")
    assert np.array_equal(before["Combined"], after["Combined"])


def test_a_world_without_pixels_is_refused_naming_it(scene):
    _sphere(scene)
    img = bpy.data.images.new("empty", 1, 1, float_buffer=True)
    _world(scene, img)
    with pytest.raises(RuntimeError, match=r"Environment Texture 'empty'"):
        render_passes(scene, "empty")


def test_the_viewport_shows_the_image_as_f12_does(scene, ft):
    """Rendered shading's own path (engine/viewport.py: sample 0, then the
    jittered samples accumulated on the GPU, the images bound again for each
    trace) gives the F12 frame of the same samples under an HDRI World."""
    from helpers import in_gpu_context
    _sphere(scene, render_samples=3, viewport_samples=3)
    _world(scene, _image("halves_vp", lambda d: np.where(d[..., 2:3] > 0, (0.2, 0.3, 0.4), (0.4, 0.1, 0.0)),
                         patch=(1.0, 0.0, 0.0)))
    f12 = render_passes(scene, "f12")["Combined"][::-1]  # bottom row first, as the GPU's image

    class Redraws:
        def tag_redraw(self):
            pass

    def draw(depsgraph):
        vp = ft.engine.viewport.ViewportRender()
        view = ft.sync.camera.view_from_scene_camera(scene, depsgraph, W, H)
        try:
            for _ in range(3):
                texture, _stats, _note = vp._trace(Redraws(), scene, ft.sync.read(scene), view, vp.core, 1, False)
            return np.array(texture.read().to_list(), dtype=np.float32).reshape(H, W, 4)
        finally:
            vp.free()

    shown = in_gpu_context(scene, draw)
    # The image is there: the sky's colour behind the sphere, the lit sphere.
    sky = [np.abs(shown[..., :3] - c).max(-1) < 1e-3 for c in ((0.2, 0.3, 0.4), (0.4, 0.1, 0.0))]
    assert (sky[0] | sky[1]).mean() > 0.2 and shown[..., :3].std() > 0.02
    assert np.allclose(shown[..., :3], f12[..., :3], atol=1e-3), np.abs(shown[..., :3] - f12[..., :3]).max()


def _lit_side(scene, towards, name):
    """(mean Combined on the sphere's side facing `towards`, on the side away)."""
    p = render_passes(scene, name)
    hit = p["Depth"][..., 0] < 1e9
    facing = p["Normal"][..., :3] @ (np.asarray(towards) / np.linalg.norm(towards))
    lum = p["Combined"][..., :3].mean(-1)
    return lum[hit & (facing > 0.6)].mean(), lum[hit & (facing < -0.3)].mean()


def test_a_new_image_of_the_same_name_and_size_lights_as_itself(scene):
    """The bake is keyed on what the light is made of: an image removed and
    made again under its name and size (Blender may hand it the freed one's
    memory, so as_pointer() repeats), in a new World of the same name, lights
    by its own pixels, not the first one's."""
    _sphere(scene)
    m = scene.camera.matrix_world
    right = np.array(m.col[0].xyz)
    world = _world(scene, _image("patch", 0.02, patch=right))
    front, back = _lit_side(scene, right, "first")
    assert front > 5.0 * back
    image = world.node_tree.nodes["Environment Texture"].image
    bpy.data.worlds.remove(world)
    bpy.data.images.remove(image)
    _world(scene, _image("patch", 0.02, patch=-right))
    front, back = _lit_side(scene, right, "second")
    assert back > 5.0 * front, (front, back)


def test_a_reloaded_image_lights_as_the_file_now_is(scene, tmp_path):
    """An HDRI whose file changes and is reloaded (Image > Reload: same
    image, name, path and size) lights by the file's new pixels."""
    _sphere(scene)
    m = scene.camera.matrix_world
    right = np.array(m.col[0].xyz)
    path = str(tmp_path / "sky.exr")

    def save(patch):
        # Written by the OpenEXR package, as a file from elsewhere would be
        # (Blender's own save applies its colour management on some
        # versions); EXR rows run top down.
        import OpenEXR
        rgb = np.ascontiguousarray(_pixels(0.02, patch)[::-1, :, :3])
        with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage},
                          {"RGB": rgb}) as f:
            f.write(path)

    save(right)
    loaded = bpy.data.images.load(path)
    _world(scene, loaded)
    front, back = _lit_side(scene, right, "before")
    assert front > 5.0 * back
    save(-right)
    loaded.reload()
    front, back = _lit_side(scene, right, "after")
    assert back > 5.0 * front, (front, back)


def test_the_world_tab_draws_the_worlds_surface_nodes(ft, scene):
    """Properties > World under this engine: Blender's own Surface panel
    (EEVEE's, as Cycles' draws the same) shows the node view of the World
    Output's Surface, the Background and Environment Texture the engine
    reads; and the Shader Editor shows World nodes (no custom node system)."""
    from helpers import LayoutRecorder
    panel = bpy.types.EEVEE_WORLD_PT_surface
    assert ft.ui.panels.ENGINE in panel.COMPAT_ENGINES
    assert ft.engine.render_engine.FractalTracerEngine.bl_use_shading_nodes_custom is False
    world = bpy.data.worlds.new("Sky")
    if bpy.app.version < (5, 0, 0):
        world.use_nodes = True  # 5.0 always uses them (and deprecates the switch)
    scene.world = world
    ctx = type("Ctx", (), {"world": world, "engine": ft.ui.panels.ENGINE, "scene": scene})()
    assert panel.poll(ctx)
    layout = LayoutRecorder()
    panel.draw(type("P", (), {"layout": layout})(), ctx)
    views = [t for t in layout.templates if t[0] == "NODE_VIEW"]
    assert len(views) == 1
    _kind, tree, node, socket = views[0]
    assert tree == world.node_tree and node.type == 'OUTPUT_WORLD' and socket.name == "Surface"
    assert socket.links[0].from_node.type == 'BACKGROUND'
