/* Temporal cache, REPROJECT, pass 1: scatter last frame's ray end points
 * (hits, and misses at the view distance), rebuilt from the previous
 * camera and the stored ray distance, into this frame's pixels, keeping the
 * nearest per pixel (atomic min of non-negative float bits). */
void main()
{
  ivec2 px = ivec2(gl_GlobalInvocationID.xy);
  ivec2 size = ivec2(P.resolution.xy);
  if (px.x >= size.x || px.y >= size.y) {
    return;
  }
  vec4 h = texelFetch(cache_in, px, 0);
  if (h.w < 0.5) {
    return; /* no ray end stored */
  }
  FtRay prev = ft_ray(P.prev_eye.xyz, P.prev_right.xyz, P.prev_up.xyz, P.prev_fwd.xyz, P.prev_frustum,
                      P.prev_eye.w, vec2(px) + 0.5);
  vec3 v = prev.origin + prev.dir * h.x - P.eye.xyz;
  float z = dot(v, P.cam_fwd.xyz);
  vec2 plane;
  float dist;
  if (P.iparams.w == 1) {
    plane = vec2(dot(v, P.cam_right.xyz), dot(v, P.cam_up.xyz));
    dist = z - P.clip.x;
  }
  else {
    if (z <= 0.0) {
      return; /* behind the camera now */
    }
    plane = vec2(dot(v, P.cam_right.xyz), dot(v, P.cam_up.xyz)) / z;
    dist = length(v);
  }
  vec2 ndc = (plane - P.frustum.zw) / P.frustum.xy;
  ivec2 q = ivec2(floor((ndc * 0.5 + 0.5) * P.resolution.xy));
  if (q.x < 0 || q.y < 0 || q.x >= size.x || q.y >= size.y) {
    return;
  }
  imageAtomicMin(reproj, q, floatBitsToUint(max(dist, 0.0)));
}
