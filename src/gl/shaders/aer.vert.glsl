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
//     With gains (SPEC §9, AER_GAINS 1) each level enters as its tone's logit (weights.hpp
//     toneLogit), e = sum_l g_l toneLogit(E_l): independent gains, not shares; the bounded
//     modulation is m = exp(b tanhPade(e / b)) (weights.hpp modulationExponent), b = B where
//     the levels darken and the vertex's bright bound where they lighten (brightBound); the
//     coarse levels' part of e enters through coarseExponent (lightening at most to near white).
//     The modulation fades toward occluding contours by the vertex's fade = smoothstep(0, edge,
//     |n . v|) (n the mixed normal, edge kGrazingFade, with gains kGrazingFadeGains), and the
//     vertex passes what the fragments add to the view light's 1:
//       band:  (w_v + e - 1) fade               (the fragments: V (1 + that))
//       gains: exposure (m - 1) fade            (the fragments: V (exposure + that))
//     Per vertex, not per pixel: the fade varies slowly across a face, and per pixel it cost
//     llvmpipe a tenth of the frame's budget over Lambert's.
// AER_FACE_FLOOR 0 (aer.frag.glsl's program without the floor, AER_PER_VERTEX 1): the fragments
// get the vector toward the eye instead of the position (linear in it, so interpolated alike), and
// the view light's factor with the exposure (or the band's 1) already added: the fragments then
// multiply V by v_enhancement alone.
#ifndef AER_FACE_FLOOR
#define AER_FACE_FLOOR 1
#endif
#define AER_TO_EYE (AER_PER_VERTEX && !AER_FACE_FLOOR)
// The renderer defines AER_WORDS = ceil(levels / 4), 1..2 (kMaxLevels = 8), so that only the
// words in use are read.
#ifndef AER_WORDS
#define AER_WORDS 2
#endif
#ifndef AER_PER_VERTEX
#define AER_PER_VERTEX 0
#endif
// AER_GAINS 1 (with AER_PER_VERTEX 1): SPEC §9's gains; 0: the band's shares (SPEC §8.4).
#ifndef AER_GAINS
#define AER_GAINS 0
#endif
// Uniforms:
uniform mat4 u_view_projection;  // projection * view (the model is drawn in world space)
uniform vec4 u_level_blend[2];   // blend factor of level 4 i + c in component c; 0 past the levels
#if AER_PER_VERTEX
uniform vec4 u_depth_axis;  // z = dot(p, xyz) + w: depth (perspective); (0, 0, 0, 1) orthographic
uniform float u_face_depth; // the z at which a face spans the view normal mix target
uniform vec4 u_eye;         // as aer.frag.glsl's
#endif
#if AER_PER_VERTEX && AER_GAINS
uniform float u_logit[256]; // weights.hpp toneLogit of each byte value, for the bake's tone
uniform float u_bound;      // B of SPEC §9's bound
uniform float u_exposure;   // weights.hpp FrameWeights::exposure
const float kFadeEdge = 0.9;  // weights.hpp kGrazingFadeGains
uniform float u_bright_share;  // weights.hpp FrameWeights::bright_share
const float kLogWhitePoint = log(1.1);  // weights.hpp kWhitePoint
const float kBrightBoundMin = 0.1;  // weights.hpp kBrightBoundMin
const float kLogCoarseWhite = log(1.05);  // weights.hpp kCoarseWhite
const float kCoarseBoundMin = 1e-3;  // weights.hpp kCoarseBoundMin
const float kCoarseDarken = 1.15;    // weights.hpp kCoarseDarken
#elif AER_PER_VERTEX
uniform float u_view_blend; // as aer.frag.glsl's
const float kFadeEdge = 0.7;  // weights.hpp kGrazingFade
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

#if AER_TO_EYE
out vec3 v_to_eye;
#else
out vec3 v_position;
#endif
out vec3 v_normal;
#include "surface_colour.vert.glsl"
#if AER_PER_VERTEX
out float v_enhancement;
#else
flat out float v_enhancement;
#endif

#if AER_PER_VERTEX && AER_GAINS
// The logits of a word's four level bytes (least significant first), from the table.
vec4 toneLogit(uint word) {
  return vec4(u_logit[word & 255u], u_logit[(word >> 8) & 255u], u_logit[(word >> 16) & 255u],
              u_logit[word >> 24]);
}
// weights.hpp tanhPade.
float tanhPade(float t) {
  float c = clamp(t, -3.0, 3.0);
  return c * (27.0 + c * c) / (27.0 + 9.0 * c * c);
}
#endif

void main() {
#if AER_TO_EYE
  v_to_eye = u_eye.xyz - a_position * u_eye.w;
#else
  v_position = a_position;
#endif
  passSurfaceColour();
#if AER_PER_VERTEX
  float z = max(dot(a_position, u_depth_axis.xyz) + u_depth_axis.w, 1e-20);
  v_normal = mix(a_normal, a_smooth_normal, clamp(1.0 - u_face_depth / z, 0.0, 1.0));
  float view = abs(dot(normalize(v_normal), normalize(u_eye.xyz - a_position * u_eye.w)));
  float fade = smoothstep(0.0, kFadeEdge, view);
#else
  v_normal = a_normal;
#endif
#if AER_PER_VERTEX
#if AER_GAINS
  // The fine levels (1-3: weights.hpp kShareFineLevels) and the coarse ones apart; the coarse
  // part's lightening bounded below white by the view light (weights.hpp coarseExponent).
#if AER_WORDS == 1
  vec4 gained = toneLogit(a_shading) * u_level_blend[0];
  float coarse = gained.w;
#else
  vec4 gained = toneLogit(a_shading.x) * u_level_blend[0];
  float coarse = gained.w + dot(toneLogit(a_shading.y), u_level_blend[1]);
#endif
  // -log of the exposed view light, once for both bounds: log(w / x) = log(w) + that.
  float headroom = -log(max(u_exposure * view, 1e-3));
  if (coarse > 0.0) {
    float b = clamp(kLogCoarseWhite + headroom, kCoarseBoundMin, max(u_bound, kCoarseBoundMin));
    coarse = b * tanhPade(coarse / b);
  } else {
    coarse *= kCoarseDarken;
  }
  float e = gained.x + gained.y + gained.z + coarse;
#elif AER_WORDS == 1
  float e = dot(unpackUnorm4x8(a_shading), u_level_blend[0]);
#else
  float e = dot(unpackUnorm4x8(a_shading.x), u_level_blend[0]) +
            dot(unpackUnorm4x8(a_shading.y), u_level_blend[1]);
#endif
#if AER_GAINS
  // weights.hpp brightBound: lightening bounded by what the vertex's light leaves below white,
  // where the frame's surface faces the camera.
  float white = clamp(kLogWhitePoint + headroom,
                      min(kBrightBoundMin, u_bound), u_bound);
  float bound = e > 0.0 ? mix(u_bound, white, u_bright_share) : u_bound;
  v_enhancement = u_exposure * (exp(bound * tanhPade(e / bound)) - 1.0) * fade;
#if AER_TO_EYE
  v_enhancement += u_exposure;
#endif
#else
  v_enhancement = (u_view_blend + e - 1.0) * fade;
#if AER_TO_EYE
  v_enhancement += 1.0;
#endif
#endif
#elif AER_WORDS == 1
  v_enhancement = dot(unpackUnorm4x8(a_shading), u_level_blend[0]);
#else
  v_enhancement = dot(unpackUnorm4x8(a_shading.x), u_level_blend[0]) +
                  dot(unpackUnorm4x8(a_shading.y), u_level_blend[1]);
#endif
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
