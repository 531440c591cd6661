// SPEC §11: the corner's colour and texture coordinate, passed to surface_colour.frag.glsl
// (AER_ALBEDO; nothing otherwise). Included (gl_program.cpp) by mesh, aer and albedo.vert.glsl,
// whose main calls passSurfaceColour().
#ifdef AER_ALBEDO
layout(location = 5) in vec4 a_color;  // sRGB-encoded RGBA8, normalised
layout(location = 6) in vec2 a_uv;     // v = 0 at the image's top row
out vec4 v_color;
out vec2 v_uv;
void passSurfaceColour() {
  v_color = a_color;
  v_uv = a_uv;
}
#else
void passSurfaceColour() {}
#endif
