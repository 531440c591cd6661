#version 450 core
// SPEC §6 Lambert headlight: I = albedo * max(0, n . v), n the interpolated vertex normal,
// v the unit vector toward the camera.
// Uniforms:
uniform vec4 u_eye;     // the camera, homogeneous: (eye, 1) perspective, (toward it, 0) ortho
uniform vec3 u_albedo;  // linear RGB

in vec3 v_position;
in vec3 v_normal;
layout(location = 0) out vec4 o_color;
#include "surface_colour.frag.glsl"

void main() {
  vec3 n = normalize(v_normal);
  vec3 v = normalize(u_eye.xyz - v_position * u_eye.w);
  o_color = vec4(surfaceColour() * u_albedo * max(0.0, dot(n, v)), 1.0);
}
