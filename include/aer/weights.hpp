#pragma once
// The per-frame weights of SPEC §5 (eq. 2 with the corrected a): one weight per level from the
// on-screen size of its typical (dominant) patch, one for the view light from the on-screen size of
// a typical face, and the normalised blend factors the renderer multiplies the baked shading with.
// O(parts x levels) on the CPU per frame (parts: see WeightParts); no OpenGL here.
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/hierarchy.hpp"
#include "aer/mesh.hpp"

namespace aer {

// SPEC §5 eq. 2: w(s) = 0 if s < 1 or s > S_c, else 1 - a (s - b)^2 with b = (S_c + 1) / 2 and
// a = 4 / (S_c - 1)^2 (the paper prints 4 / (1 - S_c^2), an upward parabola; see SPEC).
// s and viewport_area (S_c) in pixels; S_c > 1. Result in [0, 1], w(1) = w(S_c) = 0, w(b) = 1.
float areaWeight(double s, double viewport_area);
// The same parabola over log s (option `--weight log`): 0 outside [1, S_c], 1 at sqrt(S_c).
float areaWeightLog(double s, double viewport_area);

enum class WeightScale { kLinear, kLog };

// Options beyond the paper, off by default.
struct WeightParams {
  WeightScale scale = WeightScale::kLinear;
  float view_floor = 0.0f;  // the view light's blend factor is never below this, in [0, 1]
};

// The projected area in pixels of a small planar element (area in model units^2, unit normal n,
// at point p) under a perspective camera with focal length focal_px (Camera::focalPixels):
// area * focal_px^2 * (n . (eye - p)) / z^3, z = depth of p along the view direction. This is the
// Jacobian of the perspective map, exact for an infinitesimal element; negative when the element
// faces away, 0 when p is not in front of the eye.
double projectedArea(double area, glm::vec3 n, glm::vec3 p, const Camera& camera, double focal_px);

// Result of one frame. Arrays have one entry per level (index 0 = the paper's level 1).
struct FrameWeights {
  std::vector<float> level_area;       // s_l: mean projected area of visible dominant patches (px)
  std::vector<uint32_t> level_visible; // how many dominant patches counted as visible
  std::vector<float> level_weight;     // w_l = w(s_l); 0 when none is visible
  float view_area = 0.0f;              // s_v: mean projected area of a visible face (px)
  float view_weight = 0.0f;            // w_v = w(s_v)
  // Normalised: level_blend[l] = w_l / W, view_blend = w_v / W with W = sum_l w_l + w_v, so the
  // frame is I = albedo * (sum_l level_blend[l] E_l + view_blend V). When W = 0 every level_blend
  // is 0 and view_blend is 1 (SPEC: I = albedo * V). view_floor is applied after normalising.
  std::vector<float> level_blend;
  float view_blend = 1.0f;
  bool all_zero = true;                // W == 0
};

// The per-frame estimate reads WeightParts (bake.hpp): the base patches as near-planar parts.
// Why not per-level summaries (each dominant patch as one part of vector area area * pn): pn is
// eq. 1's normal smoothed over two rings of neighbours, which on coarse curved patches (the relief
// sphere's top level) is far from the patch's own orientation, and that estimate erred by up to
// +70% there; the parts stay within 25% on every level (tests/test_render.cpp).
// geometry (computeGeometry) and hierarchy (buildHierarchy) of the same mesh; bakeMesh calls it.
WeightParts weightPartsFromHierarchy(const Geometry& geometry, const Hierarchy& hierarchy);

// SPEC §5 for one frame, O(parts x levels). s_v is the face-weighted mean projected area of the
// visible parts (sum of their projected areas / sum of their face counts);
// with none visible it falls back to mean_face_area projected at the sphere centre, facing the
// camera. width, height: the output viewport in pixels (S_c = width * height), not the
// supersampled one.
FrameWeights computeFrameWeights(const WeightParts& parts, float mean_face_area,
                                 const BoundingSphere& sphere, const Camera& camera,
                                 uint32_t width, uint32_t height, const WeightParams& params = {});
// The same from the Bake's weight_parts, mean_face_area and sphere (what the renderer does).
FrameWeights computeFrameWeights(const Bake& bake, const Camera& camera, uint32_t width,
                                 uint32_t height, const WeightParams& params = {});

// The blend of SPEC §5 for one pixel on the CPU, the reference the shader is tested against:
// sum_l level_blend[l] * level_value[l] / 255 + view_blend * max(0, n . v), times albedo.
glm::vec3 blendPixel(const FrameWeights& weights, std::span<const uint8_t> level_value,
                     float n_dot_v, glm::vec3 albedo);

// One frame of aer (SPEC §5) baked into colours, for viewers that know nothing of aer (`aer
// export`). The view light is evaluated per vertex, V_v = max(0, n_v . normalise(eye - p_v)) (the
// renderer evaluates it per pixel from the interpolated normal); everything else is the frame.
// Face colours (3 * faces bytes): round(255 clamp(blendPixel(weights, E(f), mean of f's three
// V_v, albedo))), i.e. the image's values at the face's vertices, averaged as the bake averages
// its vertex brightness (SPEC §4). Vertex colours (3 * vertices bytes): the area-weighted mean of
// the enhancement term over the incident faces, plus the vertex's own view term (a smooth
// approximation for viewers that interpolate colours; a vertex of no valid face gets the view
// term alone). weights: computeFrameWeights for the same bake and camera. albedo in [0, 1].
enum class ColourAt { kFace, kVertex };
std::vector<uint8_t> frameColours(const Bake& bake, const FrameWeights& weights, glm::vec3 eye,
                                  glm::vec3 albedo, ColourAt at);

}  // namespace aer
