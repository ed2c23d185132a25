"""Views (pipeline.params.View) from Blender cameras: the scene camera of a
render, or the 3D viewport's region (perspective, orthographic, camera
view); and the scene camera's thin lens (pipeline.samples.Lens)."""

from ..pipeline.params import View
from ..pipeline.samples import Lens


class CameraError(ValueError):
    """A camera the tracer cannot use; the message is shown to the user."""


def render_size(scene):
    r = scene.render
    w = max(1, int(r.resolution_x * r.resolution_percentage / 100))
    h = max(1, int(r.resolution_y * r.resolution_percentage / 100))
    return w, h


def view_from_scene_camera(scene, depsgraph, width, height):
    """The scene camera as a View at width x height (render resolution)."""
    if scene.camera is None:
        raise CameraError("Scene '%s' has no active camera: add one or set Scene > Camera" % scene.name)
    cam_ob = scene.camera.evaluated_get(depsgraph)
    if cam_ob.type != 'CAMERA':
        raise CameraError("Active camera '%s' is not a camera object" % cam_ob.name)
    cam = cam_ob.data
    if cam.type == 'PANO':
        raise CameraError("Panoramic cameras are not supported by Fractal Tracer ('%s')" % cam_ob.name)
    r = scene.render
    # calc_matrix_camera applies sensor fit, lens shift and pixel aspect.
    proj = cam_ob.calc_matrix_camera(depsgraph, x=width, y=height,
                                     scale_x=r.pixel_aspect_x, scale_y=r.pixel_aspect_y)
    return View.from_matrices(cam_ob.matrix_world, proj, cam.clip_start, cam.clip_end,
                              cam.type == 'ORTHO', width, height)


def view_from_region(context, depsgraph, width, height):
    """The viewport's view; the region's window matrix covers it exactly."""
    rv3d = context.region_data
    space = context.space_data
    world = rv3d.view_matrix.inverted()
    ortho = not rv3d.is_perspective
    if rv3d.view_perspective == 'CAMERA' and context.scene.camera is not None:
        cam = context.scene.camera.evaluated_get(depsgraph).data
        clip_start, clip_end = cam.clip_start, cam.clip_end
        ortho = cam.type == 'ORTHO'
    else:
        clip_start, clip_end = space.clip_start, space.clip_end
    if ortho and rv3d.view_perspective != 'CAMERA':
        # The orthographic viewport is clipped symmetrically about its eye.
        clip_start, clip_end = -0.5 * clip_end, 0.5 * clip_end
    return View.from_matrices(world, rv3d.window_matrix, clip_start, clip_end, ortho, width, height)


def lens_from_camera(cam_ob):
    """The thin lens of a Blender camera object with Depth of Field on, or
    None. As Cycles: aperture radius = focal length / (2 F-stop), the focus
    the focus object's distance along the view (else Focus Distance)."""
    cam = cam_ob.data
    dof = getattr(cam, "dof", None)
    if dof is None or not dof.use_dof or cam.type != 'PERSP':
        return None
    if dof.aperture_fstop <= 0.0:
        raise ValueError("Depth of Field F-Stop must be above 0, got %g" % dof.aperture_fstop)
    radius = 0.5 * (cam.lens / 1000.0) / dof.aperture_fstop
    if dof.focus_object is not None:
        m = cam_ob.matrix_world
        forward = -m.col[2].xyz.normalized()
        focus = (dof.focus_object.matrix_world.translation - m.translation).dot(forward)
    else:
        focus = dof.focus_distance
    if not focus > 0.0:
        raise ValueError("Depth of Field focus must lie in front of the camera (distance %g)" % focus)
    return Lens(radius, float(focus), int(dof.aperture_blades), float(dof.aperture_rotation),
                float(dof.aperture_ratio))
