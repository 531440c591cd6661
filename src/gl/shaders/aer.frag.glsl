#version 450 core
// The frame of method aer, with the weights already normalised on the CPU (all-zero weights give
// view blend 1 and level blends 0); e comes from aer.vert.glsl. V = max(0, n . v) with the
// interpolated vertex normal n and v toward the camera, as in lambert.frag.glsl.
//   AER_PER_VERTEX 0, the paper style (SPEC §5): I = albedo * (e + w_v V), e = sum_l w_l E_l
//     flat per face.
//   AER_PER_VERTEX 1, the adaptive style (SPEC §8.4): I = albedo * min(1, V * (w_v + e)),
//     e = sum_l w_l E_l / mid interpolated: the view light gives the form, and each level
//     modulates it by its value relative to its reference surface's (the renderer divides the
//     blend factors by mid).
#ifndef AER_PER_VERTEX
#define AER_PER_VERTEX 0
#endif
// Uniforms:
uniform vec4 u_eye;          // the camera, homogeneous: (eye, 1) perspective, (toward it, 0) ortho
uniform vec3 u_albedo;       // linear RGB
uniform float u_view_blend;  // blend factor of the view light V

in vec3 v_position;
in vec3 v_normal;
#if AER_PER_VERTEX
in float v_enhancement;
#else
flat in float v_enhancement;
#endif
layout(location = 0) out vec4 o_color;

void main() {
  vec3 n = normalize(v_normal);
  vec3 v = normalize(u_eye.xyz - v_position * u_eye.w);
  float view = max(0.0, dot(n, v));
#if AER_PER_VERTEX
  o_color = vec4(u_albedo * min(1.0, view * (u_view_blend + v_enhancement)), 1.0);
#else
  o_color = vec4(u_albedo * (v_enhancement + u_view_blend * view), 1.0);
#endif
}
