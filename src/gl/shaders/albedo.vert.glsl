#version 450 core
// SPEC §11's albedo pass: the mesh's own colours over a shaded frame. The position is computed as
// every mesh pass computes it, so that the pass meets the shaded surface's depth.
// Uniforms:
uniform mat4 u_view_projection;  // projection * view (the model is drawn in world space)

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec4 a_color;  // the corner's colour, sRGB-encoded RGBA8 normalised
layout(location = 2) in vec2 a_uv;     // texture coordinate, v = 0 at the image's top row

out vec4 v_color;
out vec2 v_uv;

void main() {
  v_color = a_color;
  v_uv = a_uv;
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
