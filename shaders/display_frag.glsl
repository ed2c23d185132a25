/* Shows the traced Combined image in the viewport region, pixel for pixel. */
void main()
{
  ivec2 size = textureSize(image, 0);
  ivec2 px = clamp(ivec2(uv * vec2(size)), ivec2(0), size - 1);
  vec4 c = texelFetch(image, px, 0);
  frag_colour = vec4(c.rgb * c.a, c.a);
}
