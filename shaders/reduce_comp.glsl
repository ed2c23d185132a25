/* Per 16x16 tile of the info pass: x the sum of its DE evaluations (info x),
 * y the pixels whose ray hit or ran out of steps (status, info z, > 0), z
 * those out of steps (status 2), so a frame's stats and warnings read back a
 * few thousand texels instead of the whole pass. A tile's sums are whole
 * numbers below 2^24 (256 pixels of at most a few thousand steps): exact in
 * float32. */
void main()
{
  ivec2 tile = ivec2(gl_GlobalInvocationID.xy);
  ivec2 size = textureSize(info_pass, 0);
  ivec2 origin = tile * 16;
  if (origin.x >= size.x || origin.y >= size.y) {
    return;
  }
  vec3 sums = vec3(0.0);
  for (int y = 0; y < 16; y++) {
    for (int x = 0; x < 16; x++) {
      ivec2 p = origin + ivec2(x, y);
      if (p.x < size.x && p.y < size.y) {
        vec4 info = texelFetch(info_pass, p, 0);
        sums += vec3(info.x, info.z > 0.0 ? 1.0 : 0.0, info.z == 2.0 ? 1.0 : 0.0);
      }
    }
  }
  imageStore(out_sums, tile, vec4(sums, 0.0));
}
