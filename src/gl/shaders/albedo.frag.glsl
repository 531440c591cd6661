#version 450 core
// SPEC §11: the surface colour the shaded grey is multiplied by (the blend multiplies: out =
// albedo * s on the encoded values, as MeshLab does), so a colour is scaled, never mixed toward
// grey, and white leaves the grey as it was. The texture holds the file's encoded bytes
// (GL_RGBA8, no sRGB decode), filtered as they are.
#define AER_ALBEDO 1
#include "surface_colour.frag.glsl"
layout(location = 0) out vec4 o_color;

void main() {
  o_color = vec4(surfaceColour(), 1.0);
}
