/* Progressive samples (the viewport): fold one more sample into the running
 * mean, accum += (sample - accum) * weight with weight 1 / (samples so far):
 * the mean stays exact at every step, so the image can be shown after each. */
void main()
{
  ivec2 px = ivec2(gl_GlobalInvocationID.xy);
  ivec2 size = imageSize(accum);
  if (px.x >= size.x || px.y >= size.y) {
    return;
  }
  vec4 s = texelFetch(sample_in, px, 0);
  /* Weight 1 is the first sample: copied, the image's texels before it (a
   * previous frame's, or memory never written) are not read. */
  if (weight < 1.0) {
    vec4 a = imageLoad(accum, px);
    s = a + (s - a) * weight;
  }
  imageStore(accum, px, s);
}
