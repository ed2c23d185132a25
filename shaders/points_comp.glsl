/* The DE and the inside flag at a batch of points, one a texel of `points`
 * (xyz): the bake's sub-voxel test (sdf/refine.py) samples voxels of the
 * shell at points no brick lattice holds. Writes r = DE, g = 1 inside the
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
