/* SDF bake, one batch of 8^3 bricks: x = voxel within the brick (x fastest,
 * then y, then z), y = brick of the batch (its corner in `bricks`).
 * Writes r = DE at the voxel centre, g = 1 inside the set (bounded orbit). */
void main()
{
  ivec2 id = ivec2(gl_GlobalInvocationID.xy);
  if (id.x >= 512 || id.y >= int(P.resolution.y)) {
    return;
  }
  vec3 corner = texelFetch(bricks, ivec2(id.y, 0), 0).xyz;
  ivec3 v = ivec3(id.x & 7, (id.x >> 3) & 7, id.x >> 6);
  vec3 p = corner + (vec3(v) + 0.5) * P.resolution.z;
  float d = fractal_de(p);
  imageStore(out_bake, id, vec4(d, fractal_bounded(p) ? 1.0 : 0.0, 0.0, 0.0));
}
