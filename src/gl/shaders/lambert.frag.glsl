#version 450 core
// SPEC §6 Lambert headlight: I = albedo * max(0, n . v), n the interpolated vertex normal,
// v the unit vector toward the camera.
// Uniforms:
uniform vec4 u_eye;     // the camera, homogeneous: (eye, 1) perspective, (toward it, 0) ortho
uniform vec3 u_albedo;  // linear RGB

in vec3 v_position;
in vec3 v_normal;
layout(location = 0) out vec4 o_color;
#ifdef AER_ALBEDO
// SPEC §11: the surface's own colour (albedo.frag.glsl's, in the same pass).
in vec4 v_color;
in vec2 v_uv;
uniform sampler2D u_texture;
uniform int u_textured;
vec3 surfaceColour() {
  vec3 c = v_color.rgb;
  if (u_textured != 0) c *= texture(u_texture, v_uv).rgb;
  return c;
}
#else
vec3 surfaceColour() { return vec3(1.0); }
#endif

void main() {
  vec3 n = normalize(v_normal);
  vec3 v = normalize(u_eye.xyz - v_position * u_eye.w);
  o_color = vec4(surfaceColour() * u_albedo * max(0.0, dot(n, v)), 1.0);
}
