#version 450 core
// The frame of method aer, with the weights already normalised on the CPU (all-zero weights give
// view blend 1 and level blends 0); e comes from aer.vert.glsl. V = max(0, n . v) with the
// interpolated vertex normal n and v toward the camera, as in lambert.frag.glsl (the adaptive
// style: |n . v|).
//   AER_PER_VERTEX 0, the paper style (SPEC §5): I = albedo * (e + w_v V), e = sum_l w_l E_l
//     flat per face.
//   AER_PER_VERTEX 1, the adaptive style (SPEC §8.4): I = albedo * min(1, V * M),
//     V = max(|n . v|, |n_face . v| / 2) (two-sided, and never far below the face's own),
//     M = 1 + (w_v + e - 1) fade, e = sum_l w_l E_l / mid, fade = smoothstep(0, 0.7, |n . v|)
//     at the vertices, interpolated (aer.vert.glsl passes M - 1): the view light gives the form,
//     and each level modulates it by its value relative to its reference surface's (the
//     renderer divides the blend factors by mid), less where the surface turns edge-on, toward
//     an occluding contour, where the view light says it all.
//     With gains (SPEC §9, AER_GAINS 1): I = albedo * shoulder(exposure V M), M = 1 + (m - 1) fade,
//     m = exp(B tanhPade(e / B)) from the levels' gained logits, fade = smoothstep(0, 0.9,
//     |n . v|) (aer.vert.glsl passes exposure (M - 1)), shoulder (weights.hpp frameShoulder)
//     soft above 0.75 instead of a clip, of V M times the frame's exposure (u_exposure: below 1
//     where the view looks at the surface face-on).
#ifndef AER_PER_VERTEX
#define AER_PER_VERTEX 0
#endif
// AER_FACE_FLOOR 0 (with AER_PER_VERTEX 1): the vector toward the eye and the factor with its 1 or
// exposure come from aer.vert.glsl (three and one fewer operations a pixel: at 1024² llvmpipe drew
// aer 3-8% faster), and V = |n . v| alone, for the faces whose vertex and
// smoothed normals lie within 10 degrees of their own (weights.hpp viewFloorFaces), where the
// floor could add at most 0.087 at an occluding contour and its screen derivatives cost a CPU
// rasteriser a twentieth of the frame.
#ifndef AER_FACE_FLOOR
#define AER_FACE_FLOOR 1
#endif
// Uniforms:
uniform vec4 u_eye;          // the camera, homogeneous: (eye, 1) perspective, (toward it, 0) ortho
uniform vec3 u_albedo;       // linear RGB
#if !AER_PER_VERTEX
uniform float u_view_blend;  // blend factor of the view light V
#endif
#ifndef AER_GAINS
#define AER_GAINS 0
#endif
#if AER_PER_VERTEX && AER_GAINS
uniform float u_exposure;    // SPEC §9: weights.hpp FrameWeights::exposure
#endif

#if AER_PER_VERTEX && !AER_FACE_FLOOR
in vec3 v_to_eye;  // aer.vert.glsl: toward the eye; v_enhancement with the view's 1 or exposure
#else
in vec3 v_position;
#endif
in vec3 v_normal;
#if AER_PER_VERTEX
in float v_enhancement;
#else
flat in float v_enhancement;
#endif
layout(location = 0) out vec4 o_color;
#include "surface_colour.frag.glsl"

#if AER_PER_VERTEX
const float kFaceLightShare = 0.5;   // weights.cpp kFaceLightShare
#if AER_GAINS
const float kShoulder = 0.75;  // weights.hpp kShoulderStart
#endif
#endif

void main() {
#if AER_PER_VERTEX
  // Two-sided: the back of an open surface (a scan's inside through a hole, a sheet) and the
  // pixels at a silhouette whose interpolated normal turns away are lit as seen, never black.
  // And never below half the face's own light: where vertex normals average faces far apart
  // (a welded cube's corners, a coarse tetrahedron) the interpolated normal turns edge-on in
  // the middle of a face that looks at the camera, and a black band would cross it.
  // The three vectors unnormalised, their lengths divided out of the dot products at once.
#if AER_FACE_FLOOR
  vec3 to_eye = u_eye.xyz - v_position * u_eye.w;
  vec3 face_normal = cross(dFdx(v_position), dFdy(v_position));
  float view = max(abs(dot(v_normal, to_eye)) * inversesqrt(dot(v_normal, v_normal)),
                   abs(dot(face_normal, to_eye)) *
                       (kFaceLightShare * inversesqrt(dot(face_normal, face_normal)))) *
               inversesqrt(dot(to_eye, to_eye));
#else
  vec3 to_eye = v_to_eye;
  float view = abs(dot(v_normal, to_eye)) * inversesqrt(dot(v_normal, v_normal)) *
               inversesqrt(dot(to_eye, to_eye));
#endif
#if AER_GAINS
  // SPEC §9: a soft shoulder instead of a clip, so that lightened parts keep their shape
  // (weights.hpp frameShoulder).
  // With s = 0.75 the knee s + (1 - s)(t - t^2 / 4), t = (x - s) / (1 - s) <= 2, is x - d^2,
  // d = x - s <= 0.5: five operations a pixel.
#if AER_FACE_FLOOR
  float value = view * (u_exposure + v_enhancement);
#else
  float value = view * v_enhancement;
#endif
  float over = clamp(value - kShoulder, 0.0, 2.0 * (1.0 - kShoulder));
  o_color = vec4(surfaceColour() * u_albedo *
                    min(1.0, value - over * over / (4.0 * (1.0 - kShoulder))),
                1.0);
#else
#if AER_FACE_FLOOR
  o_color = vec4(surfaceColour() * u_albedo * min(1.0, view * (1.0 + v_enhancement)), 1.0);
#else
  o_color = vec4(surfaceColour() * u_albedo * min(1.0, view * v_enhancement), 1.0);
#endif
#endif
#else
  vec3 n = normalize(v_normal);
  vec3 v = normalize(u_eye.xyz - v_position * u_eye.w);
  float view = max(0.0, dot(n, v));
  o_color = vec4(u_albedo * (v_enhancement + u_view_blend * view), 1.0);
#endif
}
