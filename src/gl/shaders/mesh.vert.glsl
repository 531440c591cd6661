#version 450 core
// Shared vertex stage of every mesh pass: world-space position and vertex normal to the fragments.
// Uniforms:
uniform mat4 u_view_projection;  // projection * view (the model is drawn in world space)

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;   // unit vertex normal (SPEC §1)

out vec3 v_position;
out vec3 v_normal;
#include "surface_colour.vert.glsl"

void main() {
  v_position = a_position;
  v_normal = a_normal;
  passSurfaceColour();
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
