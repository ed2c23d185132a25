/* SDF bake: the DE and the inside flag at a batch of points, one a texel
 * of `points` (xyz): the bricks' voxel centres (sdf/bake.py) and the
 * sub-voxel test's points (sdf/refine.py). Writes r = DE, g = 1 inside the
 * set (bounded orbit: the DE is no distance there). */
void main()
{
  ivec2 id = ivec2(gl_GlobalInvocationID.xy);
  if (id.x >= int(P.resolution.x) || id.y >= int(P.resolution.y)) {
    return;
  }
  vec3 p = texelFetch(points, id, 0).xyz;
  imageStore(out_points, id, vec4(fractal_de(p), fractal_bounded(p) ? 1.0 : 0.0, 0.0, 0.0));
}
