/* A full-screen quad from a 4-vertex strip in NDC. */
void main()
{
  uv = pos * 0.5 + 0.5;
  gl_Position = vec4(pos, 0.0, 1.0);
}
