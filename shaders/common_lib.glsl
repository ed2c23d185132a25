#ifndef FT_COMMON_LIB
#define FT_COMMON_LIB
/* Small helpers shared by the fractals and the tracer. */

#define FT_PI 3.14159265358979

/* NaN and Inf never leave a DE: a non-finite value becomes `fallback`. */
float ft_finite_or(float x, float fallback)
{
  return (isnan(x) || isinf(x)) ? fallback : x;
}

vec3 ft_palette(float t, vec3 a, vec3 b, vec3 c, vec3 d)
{
  /* Inigo Quilez's cosine palette: smooth bands from one scalar. */
  return a + b * cos(2.0 * FT_PI * (c * t + d));
}
#endif
