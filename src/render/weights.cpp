// SPEC §5: eq. 2 (with the corrected a) and the per-frame estimate of on-screen sizes from
// near-planar parts of the surface (weights.hpp WeightParts), O(parts) per frame.
//
// Projected area of a part: the perspective Jacobian at its centroid applied to its vector area,
// f^2 * (va . (eye - c)) / z^3 (f the focal length in pixels, z the depth of c). For a near-planar
// part this is its on-screen area without clipping (SPEC: "full (unclipped)"), so a patch larger
// than the window can exceed S_c. tests/test_render.cpp bounds the error of these
// estimates against the exact per-face measure (ID render + projected triangles).
#include "aer/weights.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace aer {

float areaWeight(double s, double viewport_area) {
  const double sc = viewport_area;
  if (!(sc > 1.0) || !(s >= 1.0) || s > sc) return 0.0f;
  // 1 - a (s - b)^2 = 4 (s - 1)(S_c - s) / (S_c - 1)^2 with b, a as above: the same parabola,
  // written so that both ends are exactly 0.
  return static_cast<float>(std::clamp(4.0 * (s - 1.0) * (sc - s) / ((sc - 1.0) * (sc - 1.0)), 0.0, 1.0));
}

float areaWeightLog(double s, double viewport_area) {
  const double sc = viewport_area;
  if (!(sc > 1.0) || !(s >= 1.0) || s > sc) return 0.0f;
  // The parabola of eq. 2 over t = log s, t in [0, log S_c]: zero at both ends, 1 in the middle.
  const double t = std::log(s), top = std::log(sc);
  return static_cast<float>(std::clamp(4.0 * t * (top - t) / (top * top), 0.0, 1.0));
}

double projectedArea(double area, glm::vec3 n, glm::vec3 p, const Camera& camera, double focal_px) {
  const glm::vec3 eye = camera.pose.eye;
  const double z = glm::dot(p - eye, camera.forward());
  if (!(z > 0.0)) return 0.0;
  const double facing = glm::dot(n, eye - p);
  return area * focal_px * focal_px * facing / (z * z * z);
}

namespace {

struct Frustum {
  glm::mat4 view_projection;
  bool contains(glm::vec3 p) const {
    const glm::vec4 c = view_projection * glm::vec4(p, 1.0f);
    return c.w > 0.0f && std::abs(c.x) <= c.w && std::abs(c.y) <= c.w && std::abs(c.z) <= c.w;
  }
};

glm::vec3 at(const std::vector<float>& a, size_t i) { return {a[3 * i], a[3 * i + 1], a[3 * i + 2]}; }

}  // namespace

WeightParts weightPartsFromHierarchy(const Geometry& geometry, const Hierarchy& hierarchy) {
  WeightParts out;
  if (hierarchy.levels.empty()) return out;
  const Level& base = hierarchy.levels[0];
  const uint32_t parts = base.patchCount();
  out.centroid = base.patch_centroid;
  out.vector_area.assign(size_t(3) * parts, 0.0f);
  out.face_count = base.patch_size;
  for (uint32_t p = 0; p < parts; ++p) {
    glm::dvec3 va(0.0);
    for (uint32_t f : base.faces(p)) va += double(geometry.face_areas[f]) * glm::dvec3(geometry.faceNormal(f));
    for (int k = 0; k < 3; ++k) out.vector_area[3 * size_t(p) + k] = static_cast<float>(va[k]);
  }
  out.level_count = static_cast<uint32_t>(hierarchy.levels.size());
  out.level_patch.assign(size_t(out.level_count) * parts, kInvalid);
  out.dominant_count.assign(out.level_count, 0);
  std::vector<uint32_t> ancestor(parts);
  for (uint32_t p = 0; p < parts; ++p) ancestor[p] = p;
  for (uint32_t l = 0; l < out.level_count; ++l) {
    const Level& level = hierarchy.levels[l];
    if (l > 0) {
      const std::vector<uint32_t>& parent = hierarchy.levels[l - 1].patch_parent;
      for (uint32_t& a : ancestor) a = parent[a];
    }
    // Dominant patches numbered in patch id order.
    std::vector<uint32_t> dominant_index(level.patchCount(), kInvalid);
    uint32_t count = 0;
    for (uint32_t q = 0; q < level.patchCount(); ++q)
      if (level.isDominant(q)) dominant_index[q] = count++;
    out.dominant_count[l] = count;
    for (uint32_t p = 0; p < parts; ++p) out.level_patch[size_t(l) * parts + p] = dominant_index[ancestor[p]];
  }
  return out;
}

FrameWeights computeFrameWeights(const WeightParts& parts, float mean_face_area,
                                 const BoundingSphere& sphere, const Camera& camera,
                                 uint32_t width, uint32_t height, const WeightParams& params) {
  const uint32_t levels = parts.level_count;
  const uint32_t n = parts.partCount();
  FrameWeights out;
  out.level_area.assign(levels, 0.0f);
  out.level_visible.assign(levels, 0);
  out.level_weight.assign(levels, 0.0f);
  out.level_blend.assign(levels, 0.0f);
  const double sc = double(width) * double(height);
  auto weight = [&](double s) {
    return params.scale == WeightScale::kLog ? areaWeightLog(s, sc) : areaWeight(s, sc);
  };
  const double focal = camera.focalPixels(static_cast<float>(height));
  const Frustum frustum{camera.projection(float(width) / float(height)) * camera.view()};
  const glm::vec3 eye = camera.pose.eye;
  const glm::vec3 forward = camera.forward();

  // Each part once: its front-facing projected area and whether it is seen.
  std::vector<float> part_area(n);
  std::vector<uint8_t> part_visible(n);
  double view_area_sum = 0.0, view_face_sum = 0.0;
  for (uint32_t p = 0; p < n; ++p) {
    const glm::vec3 c = at(parts.centroid, p), va = at(parts.vector_area, p);
    const double z = glm::dot(c - eye, forward);
    const double facing = glm::dot(va, eye - c);
    const double a = z > 0.0 ? focal * focal * facing / (z * z * z) : 0.0;  // projectedArea()
    part_area[p] = static_cast<float>(std::max(0.0, a));
    part_visible[p] = a > 0.0 && frustum.contains(c);
    if (part_visible[p]) {
      view_area_sum += a;
      view_face_sum += parts.face_count[p];
    }
  }
  std::vector<double> patch_area;
  std::vector<uint8_t> patch_visible;
  for (uint32_t l = 0; l < levels; ++l) {
    patch_area.assign(parts.dominant_count[l], 0.0);
    patch_visible.assign(parts.dominant_count[l], 0);
    const uint32_t* member = parts.level_patch.data() + size_t(l) * n;
    for (uint32_t p = 0; p < n; ++p) {
      const uint32_t q = member[p];
      if (q == kInvalid) continue;
      patch_area[q] += part_area[p];
      patch_visible[q] |= part_visible[p];
    }
    double sum = 0.0;
    uint32_t visible = 0;
    for (size_t q = 0; q < patch_area.size(); ++q) {
      if (!patch_visible[q]) continue;
      sum += patch_area[q];
      ++visible;
    }
    out.level_visible[l] = visible;
    out.level_area[l] = visible > 0 ? static_cast<float>(sum / visible) : 0.0f;
    out.level_weight[l] = weight(out.level_area[l]);
  }
  if (view_face_sum > 0.0) {
    out.view_area = static_cast<float>(view_area_sum / view_face_sum);
  } else {
    // Nothing visible to measure a face by: a typical face at the sphere centre, facing us.
    const double z = glm::dot(sphere.center - eye, forward);
    out.view_area = z > 0.0 ? static_cast<float>(mean_face_area * focal * focal / (z * z)) : 0.0f;
  }
  out.view_weight = weight(out.view_area);

  double total = out.view_weight;
  for (float w : out.level_weight) total += w;
  out.all_zero = !(total > 0.0);
  if (out.all_zero) {
    out.view_blend = 1.0f;
    return out;
  }
  for (uint32_t l = 0; l < levels; ++l) out.level_blend[l] = static_cast<float>(out.level_weight[l] / total);
  out.view_blend = static_cast<float>(out.view_weight / total);
  const float floor = std::clamp(params.view_floor, 0.0f, 1.0f);
  if (out.view_blend < floor) {
    const float level_share = 1.0f - out.view_blend;  // > 0 here
    const float scale = (1.0f - floor) / level_share;
    for (float& b : out.level_blend) b *= scale;
    out.view_blend = floor;
  }
  return out;
}

FrameWeights computeFrameWeights(const Bake& bake, const Camera& camera, uint32_t width,
                                 uint32_t height, const WeightParams& params) {
  return computeFrameWeights(bake.weight_parts, bake.mean_face_area, bake.sphere, camera, width,
                             height, params);
}

namespace {
uint8_t toByte(float v) {
  return static_cast<uint8_t>(std::lround(255.0f * std::clamp(v, 0.0f, 1.0f)));
}
}  // namespace

std::vector<uint8_t> frameColours(const Bake& bake, const FrameWeights& weights, glm::vec3 eye,
                                  glm::vec3 albedo, ColourAt at) {
  const Mesh& mesh = bake.mesh;
  const uint32_t vertices = mesh.vertexCount(), faces = mesh.faceCount();
  const uint32_t levels = std::min<uint32_t>(bake.levelCount(), uint32_t(weights.level_blend.size()));
  std::vector<float> view(vertices);
  for (uint32_t v = 0; v < vertices; ++v) {
    const glm::vec3 p = mesh.position(v);
    const glm::vec3 n(bake.vertex_normals[3 * v], bake.vertex_normals[3 * v + 1], bake.vertex_normals[3 * v + 2]);
    const glm::vec3 to_eye = eye - p;
    const float len = glm::length(to_eye);
    view[v] = len > 0.0f ? std::max(0.0f, glm::dot(n, to_eye / len)) : 0.0f;
  }
  // The enhancement term e(f) = sum_l blend_l E_l(f) / 255, as aer.vert.glsl forms it.
  auto enhancement = [&](uint32_t f) {
    float e = 0.0f;
    for (uint32_t l = 0; l < levels; ++l)
      e += weights.level_blend[l] * (float(bake.shading[l].face_value[f]) / 255.0f);
    return e;
  };
  if (at == ColourAt::kFace) {
    std::vector<uint8_t> rgb(3 * size_t(faces));
    for (uint32_t f = 0; f < faces; ++f) {
      const uint32_t* idx = mesh.indices.data() + 3 * size_t(f);
      const float v = (view[idx[0]] + view[idx[1]] + view[idx[2]]) / 3.0f;
      const float value = enhancement(f) + weights.view_blend * v;
      for (int c = 0; c < 3; ++c) rgb[3 * size_t(f) + c] = toByte(albedo[c] * value);
    }
    return rgb;
  }
  std::vector<double> sum(vertices, 0.0), area(vertices, 0.0);
  for (uint32_t f = 0; f < faces; ++f) {
    const uint32_t* idx = mesh.indices.data() + 3 * size_t(f);
    const glm::dvec3 a(mesh.position(idx[0])), b(mesh.position(idx[1])), c(mesh.position(idx[2]));
    const double w = 0.5 * glm::length(glm::cross(b - a, c - a));
    if (!(w > 0.0) || !std::isfinite(w)) continue;  // degenerate: no area to weigh by
    const double e = enhancement(f);
    for (int k = 0; k < 3; ++k) {
      sum[idx[k]] += w * e;
      area[idx[k]] += w;
    }
  }
  std::vector<uint8_t> rgb(3 * size_t(vertices));
  for (uint32_t v = 0; v < vertices; ++v) {
    const float e = area[v] > 0.0 ? float(sum[v] / area[v]) : 0.0f;
    const float value = e + weights.view_blend * view[v];
    for (int c = 0; c < 3; ++c) rgb[3 * size_t(v) + c] = toByte(albedo[c] * value);
  }
  return rgb;
}

glm::vec3 blendPixel(const FrameWeights& weights, std::span<const uint8_t> level_value,
                     float n_dot_v, glm::vec3 albedo) {
  float e = 0.0f;
  const size_t n = std::min(level_value.size(), weights.level_blend.size());
  for (size_t l = 0; l < n; ++l) e += weights.level_blend[l] * (float(level_value[l]) / 255.0f);
  e += weights.view_blend * std::max(0.0f, n_dot_v);
  return albedo * e;
}

}  // namespace aer
