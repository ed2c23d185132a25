"""A bare sphere trace for the views benchmark to measure the engine's
trace against (issue: the plain trace as lean as a bare loop).

Same DE source (the formula's GLSL with its generated parameter macros), the
same parameter block and the same termination rules (the epsilon mode, the
float32 guard, the view distance, Max Steps) as the engine, and nothing
else: one RGBA32F image (t, DE evaluations, hit), the camera basis in
float32, 8x8 groups. Bench-only: it never reaches the product.

literal=True: the formula's parameters compiled in as literals, floats and
vectors too (fractals.all_literals), so ours / bare-literal names what the
product's block reads, passes and states cost against a bare loop (issue
41's 40-line yardstick compiles its constants in)."""

import numpy as np

BARE_MAIN = """
void main()
{
  ivec2 px = ivec2(gl_GlobalInvocationID.xy);
  if (px.x >= int(P.resolution.x) || px.y >= int(P.resolution.y)) {
    return;
  }
  vec2 ndc = (vec2(px) + 0.5) / P.resolution.xy * 2.0 - 1.0;
  vec2 plane = ndc * P.frustum.xy + P.frustum.zw;
  vec3 d = P.cam_fwd.xyz + plane.x * P.cam_right.xyz + plane.y * P.cam_up.xyz;
  float inv_len = inversesqrt(dot(d, d));
  vec3 dir = d * inv_len;
  float t = P.clip.x / inv_len;
  float t_max = min(P.clip.z, P.clip.y / inv_len);
  float steps = 0.0;
  float hit = 0.0;
  for (int i = 0; i <= P.iparams.x; i++) {
    vec3 p = P.eye.xyz + dir * t;
    float de = fractal_de(p);
    steps += 1.0;
    t += de * P.trace.z;
    float eps = (P.iparams.z == 1) ? P.trace.y * P.clip.w * t : P.trace.x;
    eps = max(eps, P.trace.w * max(max(abs(p.x), abs(p.y)), abs(p.z)));
    if (de < eps) {
      hit = 1.0;
      break;
    }
    if (t >= t_max) {
      break;
    }
  }
  imageStore(out_image, px, vec4(t, steps, hit, 0.0));
}
"""

_shaders = {}


def shader(ft, fractal, constants=()):
    """The bare trace of a formula, compiled once per formula and constants
    ((macro, value), ...: the parameters compiled in)."""
    import gpu
    key = (fractal, constants)
    if key not in _shaders:
        a = ft.shaders.Assembled()
        ft.shaders.add_formula(a, ft.fractals.registry()[fractal], constants)
        a.add("bare_main", BARE_MAIN, "<bare trace>")
        info = gpu.types.GPUShaderCreateInfo()
        info.typedef_source(ft.shaders.params_struct())
        info.uniform_buf(0, 'FractalParams', 'P')
        info.image(0, 'RGBA32F', 'FLOAT_2D', 'out_image', qualifiers={'WRITE'})
        info.local_group_size(8, 8)
        info.compute_source(a.source)
        _shaders[key] = gpu.shader.create_from_info(info)
    return _shaders[key]


def time_view(bpy, ft, scene, width, height, frames, batch, literal=False):
    """(ms_min, ms_median, ms_max, DE evaluations per pixel) of the bare
    trace of the scene's current view and settings: `frames` fences, each
    after `batch` dispatches, the time one dispatch's share. Needs the gpu
    module outside render() (measure.init_gpu)."""
    import time
    import gpu
    settings = ft.sync.read(scene).settings
    view = ft.sync.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(), width, height)
    ubo = gpu.types.GPUUniformBuf(ft.pipeline.params.build(settings, view))
    image = ft.gpu_textures.new((width, height), 'RGBA32F')
    fb = gpu.types.GPUFrameBuffer(color_slots=(image,))
    reg = ft.fractals.registry()
    sh = shader(ft, settings.fractal,
                ft.fractals.all_literals(reg, reg.of(settings), settings) if literal else ())
    groups = ((width + 7) // 8, (height + 7) // 8, 1)

    def run(n):
        sh.bind()
        sh.uniform_block('P', ubo)
        sh.image('out_image', image)
        for _ in range(n):
            gpu.compute.dispatch(sh, *groups)
        with fb.bind():
            fb.read_color(0, 0, 1, 1, 4, 0, 'FLOAT')

    run(batch)  # warm: compile, upload
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        run(batch)
        times.append((time.perf_counter() - t0) * 1000.0 / batch)
    out = np.empty((height, width, 4), dtype=np.float32)
    with fb.bind():
        fb.read_color(0, 0, width, height, 4, 0, 'FLOAT', data=gpu.types.Buffer('FLOAT', out.size, out.reshape(-1)))
    return min(times), float(np.median(times)), max(times), float(out[..., 1].mean())
