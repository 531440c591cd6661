#version 450 core
// SPEC §11's albedo pass: the mesh's own colours over a shaded frame. The position is computed as
// every mesh pass computes it, so that the pass meets the shaded surface's depth.
#define AER_ALBEDO 1
// Uniforms:
uniform mat4 u_view_projection;  // projection * view (the model is drawn in world space)

layout(location = 0) in vec3 a_position;
#include "surface_colour.vert.glsl"

void main() {
  passSurfaceColour();
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
