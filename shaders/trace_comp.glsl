/* Compute entry: one invocation per pixel, writing the pass images. */
void main()
{
  ivec2 px = ivec2(gl_GlobalInvocationID.xy);
  if (px.x >= int(P.resolution.x) || px.y >= int(P.resolution.y)) {
    return;
  }
  vec4 colour, geom, info;
  ft_trace_pixel(vec2(px) + 0.5, colour, geom, info);
  imageStore(out_colour, px, colour);
  imageStore(out_geom, px, geom);
  imageStore(out_info, px, info);
}
