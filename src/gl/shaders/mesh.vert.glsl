#version 450 core
// Shared vertex stage of every mesh pass: world-space position and vertex normal to the fragments.
// Uniforms:
uniform mat4 u_view_projection;  // projection * view (the model is drawn in world space)

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;   // unit vertex normal (SPEC §1)

out vec3 v_position;
out vec3 v_normal;
#ifdef AER_ALBEDO
// SPEC §11, drawn in the same pass (renderer.cpp): the corner's colour and texture coordinate.
layout(location = 5) in vec4 a_color;
layout(location = 6) in vec2 a_uv;
out vec4 v_color;
out vec2 v_uv;
#endif

void main() {
  v_position = a_position;
  v_normal = a_normal;
#ifdef AER_ALBEDO
  v_color = a_color;
  v_uv = a_uv;
#endif
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
