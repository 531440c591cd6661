// SPEC §11: the surface's own colour, which the fragment stage multiplies its grey by: the
// corner colour times the base-colour texture, or 1 (the grey programs: AER_ALBEDO undefined).
// Included (gl_program.cpp) by lambert, hillshade, aer and albedo.frag.glsl.
#ifdef AER_ALBEDO
in vec4 v_color;
in vec2 v_uv;
uniform sampler2D u_texture;  // unit 0
uniform int u_textured;       // 1: this draw's faces sample u_texture; 0: colour alone
vec3 surfaceColour() {
  vec3 c = v_color.rgb;
  if (u_textured != 0) c *= texture(u_texture, v_uv).rgb;
  return c;
}
#else
vec3 surfaceColour() { return vec3(1.0); }
#endif
