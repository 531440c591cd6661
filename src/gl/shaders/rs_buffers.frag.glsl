#version 450 core
// SPEC §6 Radiance Scaling, pass 1 (include/aer/baselines.hpp): per pixel of the mesh, into an
// RGBA16F target, (g_x, g_y, d, δ) with
//   δ = max(0, n_w . normalise(eye - p))            exactly lambert.frag.glsl's headlight
//   g = -(n.x, n.y) * (1 / max(n.z, 0.01))^f        n = the view-space normal, f = foreshortening
//   d = (-z_view - z_c) / (2 r)                     linear depth in bounding-sphere diameters,
//                                                   from the sphere centre's depth z_c (so |d| is
//                                                   about 1/2 or less and half floats keep 1e-4)
// The background is cleared to (0, 0, 1000, -1): δ < 0 marks it, and its d is a jump.
// Uniforms:
uniform vec4 u_eye;             // the camera, homogeneous: (eye, 1) perspective, (toward it, 0) ortho
uniform mat4 u_view;            // world -> view (rigid)
uniform float u_inv_diameter;   // 1 / (2 r), r the bounding-sphere radius
uniform float u_centre_depth;   // z_c: -z_view of the bounding-sphere centre
uniform float u_foreshortening; // f in [0, 1]

in vec3 v_position;
in vec3 v_normal;
layout(location = 0) out vec4 o_buffer;

void main() {
  vec3 n_w = normalize(v_normal);
  vec3 v = normalize(u_eye.xyz - v_position * u_eye.w);
  float delta = max(0.0, dot(n_w, v));
  vec3 n = mat3(u_view) * n_w;
  float gs = pow(1.0 / max(n.z, 0.01), u_foreshortening);
  float depth = (-(u_view * vec4(v_position, 1.0)).z - u_centre_depth) * u_inv_diameter;
  o_buffer = vec4(-n.x * gs, -n.y * gs, depth, delta);
}
