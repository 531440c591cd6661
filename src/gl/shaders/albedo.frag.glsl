#version 450 core
// SPEC §11: the surface colour the shaded grey is multiplied by (the blend multiplies: out =
// albedo * s on the encoded values, as MeshLab does), so a colour is scaled, never mixed toward
// grey, and white leaves the grey as it was. The texture holds the file's encoded bytes
// (GL_RGBA8, no sRGB decode), filtered as they are.
// Uniforms:
uniform sampler2D u_texture;
uniform int u_textured;  // 1: this draw's faces sample u_texture; 0: colour alone

in vec4 v_color;
in vec2 v_uv;
layout(location = 0) out vec4 o_color;

void main() {
  vec3 albedo = v_color.rgb;
  if (u_textured != 0) albedo *= texture(u_texture, v_uv).rgb;
  o_color = vec4(albedo, 1.0);
}
