/* Fragmentarium's Complex.frag for imported formulas (fractals/frag_import.py):
 * complex numbers as vec2 (x real, y imaginary). Written for Fractal Tracer
 * to the same definitions as Fragmentarium's (Syntopia/Fragmentarium,
 * Fragmentarium-Source/Examples/Include/Complex.frag at commit
 * 00b8fd173d766008209432bbef1eb1a78037d43c), its branch choices included:
 * cPower takes atan(y / x), cLog's angle lies in (-2 pi, 0]. Its cosh, sinh
 * and tanh for GLSL below 1.30 are GLSL's own here. */

vec2 cMul(vec2 a, vec2 b)
{
  return vec2(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x);
}

vec2 cPower(vec2 z, float n)
{
  float angle = n * atan(z.y / z.x);
  return pow(dot(z, z), 0.5 * n) * vec2(cos(angle), sin(angle));
}

vec2 cInverse(vec2 a)
{
  return vec2(a.x, -a.y) / dot(a, a);
}

vec2 cLog(vec2 a)
{
  float angle = atan(a.y, a.x);
  if (angle > 0.0) {
    angle -= 2.0 * 3.1415; /* Fragmentarium's constant, kept for the same branch cut */
  }
  return vec2(log(length(a)), angle);
}

vec2 cSin(vec2 z)
{
  return vec2(sin(z.x) * cosh(z.y), cos(z.x) * sinh(z.y));
}

vec2 cCos(vec2 z)
{
  return vec2(cos(z.x) * cosh(z.y), -sin(z.x) * sinh(z.y));
}
