/* Fragmentarium's MathUtils.frag for imported formulas (fractals/frag_import.py).
 * Written for Fractal Tracer to the same conventions as Fragmentarium's
 * functions (Syntopia/Fragmentarium, Fragmentarium-Source/Examples/Include/
 * MathUtils.frag at commit 0fffa4be9d0b3b6eead1a7950019a328e9534795): angles
 * in degrees, and the matrix of rotationMatrix3(v, a) is the transpose of
 * the right-handed rotation by a about the unit axis v, so M * p turns p by
 * -a about v (p * M by +a), as a .frag written for Fragmentarium expects.
 * The importer prefixes every name here, as it does the .frag's own. */

mat3 rotationMatrix3(vec3 v, float angle)
{
  float a = radians(angle);
  float c = cos(a);
  vec3 w = sin(a) * v;
  /* (1 - c) v v^T + c I - [w]x: the cross-product matrix enters with a minus (the transpose). */
  return (1.0 - c) * outerProduct(v, v) + mat3(c, -w.z, w.y, w.z, c, -w.x, -w.y, w.x, c);
}

mat3 rotationMatrixXYZ(vec3 v)
{
  return rotationMatrix3(vec3(1.0, 0.0, 0.0), v.x) * rotationMatrix3(vec3(0.0, 1.0, 0.0), v.y) *
         rotationMatrix3(vec3(0.0, 0.0, 1.0), v.z);
}

mat4 rotationMatrix(vec3 v, float angle)
{
  return mat4(rotationMatrix3(v, angle));
}

mat4 translate(vec3 v)
{
  mat4 m = mat4(1.0);
  m[3] = vec4(v, 1.0);
  return m;
}

mat4 scale4(float s)
{
  return mat4(vec4(s, 0.0, 0.0, 0.0), vec4(0.0, s, 0.0, 0.0), vec4(0.0, 0.0, s, 0.0), vec4(0.0, 0.0, 0.0, 1.0));
}
