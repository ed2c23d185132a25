/* Sums of the info pass's DE evaluations over 16x16 tiles, so the viewport
 * reads back a few thousand floats for its stats instead of the whole pass. */
void main()
{
  ivec2 tile = ivec2(gl_GlobalInvocationID.xy);
  ivec2 size = textureSize(info_pass, 0);
  ivec2 origin = tile * 16;
  if (origin.x >= size.x || origin.y >= size.y) {
    return;
  }
  float sum = 0.0;
  for (int y = 0; y < 16; y++) {
    for (int x = 0; x < 16; x++) {
      ivec2 p = origin + ivec2(x, y);
      if (p.x < size.x && p.y < size.y) {
        sum += texelFetch(info_pass, p, 0).x;
      }
    }
  }
  imageStore(out_sums, tile, vec4(sum));
}
