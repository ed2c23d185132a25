/* Fragment entry: the same trace as a full-screen pass into three targets (four with the light passes),
 * kept so compute and fragment can be measured against each other. */
void main()
{
  float t_last, settled;
  ft_trace_pixel(ft_trace_ray(floor(gl_FragCoord.xy) + 0.5), -1.0, 0, 0.0, out_colour, out_geom, out_info, t_last,
                 settled);
#ifdef FT_LIGHT_PASS
  out_light = ft_light;
#endif
}
