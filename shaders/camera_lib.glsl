#ifndef FT_CAMERA_LIB
#define FT_CAMERA_LIB
/* Camera rays: from the camera basis and the frustum slopes, never by
 * unprojecting through a single-precision inverse matrix (that loses ~1e-2
 * in the direction hundreds of units from the origin). */

struct FtRay {
  vec3 origin;
  vec3 dir;
  float t_min;     /* along dir: clip start */
  float t_max;     /* along dir: min(view distance, clip end) */
  float depth_scale; /* view-space depth per unit of t */
  float depth_offset;
};

FtRay ft_ray(vec3 eye, vec3 right, vec3 up, vec3 fwd, vec4 frustum, float near, vec2 pixel_centre)
{
  vec2 ndc = pixel_centre / P.resolution.xy * 2.0 - 1.0;
  vec2 plane = ndc * frustum.xy + frustum.zw;
  FtRay ray;
  if (P.iparams.w == 1) {
    ray.origin = eye + plane.x * right + plane.y * up + near * fwd;
    ray.dir = fwd;
    ray.t_min = 0.0;
    ray.t_max = min(P.clip.z, P.clip.y - P.clip.x);
    ray.depth_scale = 1.0;
    ray.depth_offset = near;
  }
  else {
    vec3 d = fwd + plane.x * right + plane.y * up;
    float inv_len = inversesqrt(dot(d, d));
    ray.origin = eye;
    ray.dir = d * inv_len;
    /* inv_len = cos(angle to the view axis): clip planes are planes of z. */
    ray.t_min = near / inv_len;
    ray.t_max = min(P.clip.z, P.clip.y / inv_len);
    ray.depth_scale = inv_len;
    ray.depth_offset = 0.0;
  }
  return ray;
}

FtRay ft_camera_ray(vec2 pixel_centre)
{
  return ft_ray(P.eye.xyz, P.cam_right.xyz, P.cam_up.xyz, P.cam_fwd.xyz, P.frustum, P.clip.x, pixel_centre);
}

/* Width of one pixel at distance t along the ray. */
float ft_footprint(float t)
{
  return (P.iparams.w == 1) ? P.clip.w : P.clip.w * t;
}

#endif
