#version 450 core
// SPEC §5 / §8: e = sum_l w_l E_l with the weights normalised on the CPU. The baked bytes come as
// one integer attribute, four levels per word, level 4 w + c in byte c of word w (least
// significant first); e travels to the fragments as one varying, so the fragment stage costs
// Lambert plus one multiply-add (no per-fragment buffer reads, no gl_PrimitiveID).
//   AER_PER_VERTEX 0 (the paper style): the bytes are the face's, on its provoking (last) vertex
//     (the renderer gives each face its own), and e is flat across the face.
//   AER_PER_VERTEX 1 (the adaptive style): the bytes are the vertex's own, and e is interpolated.
//     The view light's normal moves from the vertex normal toward a smoothed one (attribute 3)
//     where faces shrink on screen below the view light's target: features the pixels cannot
//     resolve leave the image instead of aliasing (SPEC §8.4).
//     With gains (SPEC §9, u_gains) each level enters as its tone's logit (weights.hpp
//     toneLogit), e = sum_l g_l toneLogit(E_l): independent gains, not shares; the vertex
//     passes m - 1, m = exp(B tanh(e / B)) the bounded modulation (weights.hpp
//     modulationExponent), which the fragments fade toward contours as they fade the band's.
// The renderer defines AER_WORDS = ceil(levels / 4), 1..2 (kMaxLevels = 8), so that only the
// words in use are read.
#ifndef AER_WORDS
#define AER_WORDS 2
#endif
#ifndef AER_PER_VERTEX
#define AER_PER_VERTEX 0
#endif
// Uniforms:
uniform mat4 u_view_projection;  // projection * view (the model is drawn in world space)
uniform vec4 u_level_blend[2];   // blend factor of level 4 i + c in component c; 0 past the levels
#if AER_PER_VERTEX
uniform vec4 u_depth_axis;  // z = dot(p, xyz) + w: depth (perspective); (0, 0, 0, 1) orthographic
uniform float u_face_depth; // the z at which a face spans the view normal mix target
uniform bool u_gains;       // SPEC §9: the blend factors are gains of the levels' logits
uniform vec2 u_tone;        // (floor, logit((mid - floor) / (1 - floor))) of the bake's tone
uniform float u_bound;      // B of SPEC §9's bound
#endif

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;         // unit vertex normal (SPEC §1)
#if AER_WORDS == 1
layout(location = 2) in uint a_shading;        // the baked bytes (see above)
#else
layout(location = 2) in uvec2 a_shading;
#endif
#if AER_PER_VERTEX
layout(location = 3) in vec3 a_smooth_normal;  // unit, smoothVertexNormals
#endif

out vec3 v_position;
out vec3 v_normal;
#if AER_PER_VERTEX
out float v_enhancement;
#else
flat out float v_enhancement;
#endif

#if AER_PER_VERTEX
// weights.cpp toneLogit, four levels at once.
vec4 toneLogit(vec4 value) {
  const float kHalfStep = 0.5 / 255.0;
  vec4 e = clamp(value, u_tone.x + kHalfStep, 1.0 - kHalfStep);
  return log((e - u_tone.x) / (1.0 - e)) - u_tone.y;
}
#endif

void main() {
  v_position = a_position;
#if AER_PER_VERTEX
  float z = max(dot(a_position, u_depth_axis.xyz) + u_depth_axis.w, 1e-20);
  v_normal = mix(a_normal, a_smooth_normal, clamp(1.0 - u_face_depth / z, 0.0, 1.0));
#else
  v_normal = a_normal;
#endif
#if AER_PER_VERTEX && AER_WORDS == 1
  vec4 level0 = unpackUnorm4x8(a_shading);
  if (u_gains) level0 = toneLogit(level0);
  v_enhancement = dot(level0, u_level_blend[0]);
  if (u_gains) v_enhancement = exp(u_bound * tanh(v_enhancement / u_bound)) - 1.0;
#elif AER_PER_VERTEX
  vec4 level0 = unpackUnorm4x8(a_shading.x), level1 = unpackUnorm4x8(a_shading.y);
  if (u_gains) {
    level0 = toneLogit(level0);
    level1 = toneLogit(level1);
  }
  v_enhancement = dot(level0, u_level_blend[0]) + dot(level1, u_level_blend[1]);
  if (u_gains) v_enhancement = exp(u_bound * tanh(v_enhancement / u_bound)) - 1.0;
#elif AER_WORDS == 1
  v_enhancement = dot(unpackUnorm4x8(a_shading), u_level_blend[0]);
#else
  v_enhancement = dot(unpackUnorm4x8(a_shading.x), u_level_blend[0]) +
                  dot(unpackUnorm4x8(a_shading.y), u_level_blend[1]);
#endif
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
