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
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <string>
#include <utility>
#include <vector>

#include "aer/bake.hpp"
#include "aer/error.hpp"

namespace aer {

float areaWeight(double s, double viewport_area) {
  const double sc = viewport_area;
  if (!(sc > 1.0) || !(s >= 1.0) || s > sc) return 0.0f;
  // 1 - a (s - b)^2 = 4 (s - 1)(S_c - s) / (S_c - 1)^2 with b, a as above: the same parabola,
  // written so that both ends are exactly 0.
  return static_cast<float>(
      std::clamp(4.0 * (s - 1.0) * (sc - s) / ((sc - 1.0) * (sc - 1.0)), 0.0, 1.0));
}

float bandWeight(double d, double d_star, double width_octaves) {
  if (!(d > 0.0) || !(d_star > 0.0) || !(width_octaves > 0.0)) return 0.0f;
  const double octaves = std::log2(d / d_star);
  return static_cast<float>(std::exp(-octaves * octaves / (2.0 * width_octaves * width_octaves)));
}

const char* weightScaleName(WeightScale scale) {
  switch (scale) {
    case WeightScale::kDefault:
      return "default";
    case WeightScale::kLinear:
      return "linear";
    case WeightScale::kLog:
      return "log";
    case WeightScale::kBand:
      return "band";
    case WeightScale::kResolve:
      return "resolve";
  }
  return "?";
}

WeightScale parseWeightScale(std::string_view name) {
  for (WeightScale s : {WeightScale::kDefault, WeightScale::kLinear, WeightScale::kLog,
                        WeightScale::kBand, WeightScale::kResolve})
    if (name == weightScaleName(s)) return s;
  throw Error("\"" + std::string(name) + "\" is not default, linear, log, band or resolve");
}

namespace {
// GLSL's smoothstep(lo, hi, x).
double smoothstep(double lo, double hi, double x) {
  const double t = std::clamp((x - lo) / (hi - lo), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}
}  // namespace

float resolveGain(double d, uint32_t height, const WeightParams& params) {
  if (!(d > 0.0)) return 0.0f;
  const double h = double(height);
  return static_cast<float>(smoothstep(params.resolve_low, params.resolve_high, d) *
                            (1.0 - smoothstep(0.6 * h, 1.2 * h, d)));
}

float resolveLevelShare(uint32_t level) {
  if (level == kHaloLevel) return kHaloLevelShare;
  const float share = std::min(3.0f, 0.7f * std::pow(1.45f, float(std::max(int(level) - 2, 0))));
  return level > kHaloLevel ? kLargeLevelShare * share : share;
}

float toneLogit(float value, float floor, float mid) {
  constexpr float kHalfStep = 0.5f / 255.0f;
  const float e = std::clamp(value, floor + kHalfStep, 1.0f - kHalfStep);
  // logit((e - floor) / (1 - floor)) = log((e - floor) / (1 - e)).
  return std::log((e - floor) / (1.0f - e)) - std::log((mid - floor) / (1.0f - mid));
}

std::array<float, 256> toneLogitTable(float floor, float mid) {
  std::array<float, 256> table;
  for (size_t i = 0; i < table.size(); ++i) table[i] = toneLogit(float(i) / 255.0f, floor, mid);
  return table;
}

float tanhPade(float t) {
  const float c = std::clamp(t, -3.0f, 3.0f);
  return c * (27.0f + c * c) / (27.0f + 9.0f * c * c);
}

float modulationExponent(float e, float bound) {
  return bound * tanhPade(e / bound);
}

float brightBound(float view, float exposure, float bound, float bright_share) {
  if (!(bright_share > 0.0f)) return bound;
  const float white = std::clamp(std::log(kWhitePoint / std::max(exposure * view, 1e-3f)),
                                 std::min(kBrightBoundMin, bound), bound);
  return bound + (white - bound) * bright_share;
}

float coarseExponent(float coarse, float view, float exposure, float bound) {
  if (!(coarse > 0.0f)) return kCoarseDarken * coarse;
  const float b = std::clamp(std::log(kCoarseWhite / std::max(exposure * view, 1e-3f)),
                             kCoarseBoundMin, std::max(bound, kCoarseBoundMin));
  return b * tanhPade(coarse / b);
}

float modulationExponent(float e, float bound, float bright) {
  return modulationExponent(e, e > 0.0f ? bright : bound);
}

float resolveShareScale(uint32_t level, uint32_t levels) {
  if (level < kShareFineLevels || levels <= kShareLevels) return 1.0f;
  float sum = 0.0f, six = 0.0f;
  for (uint32_t l = kShareFineLevels; l < levels; ++l) sum += resolveLevelShare(l);
  for (uint32_t l = kShareFineLevels; l < kShareLevels; ++l) six += resolveLevelShare(l);
  return six / sum;
}

FrameExposure frameExposure(double mean_view) {
  FrameExposure out;
  if (!(mean_view > double(kHeadroom))) return out;
  const double t = std::min(1.0, (mean_view - double(kHeadroom)) / (1.0 - double(kHeadroom)));
  const double exposed = double(kHeadroom) + (double(kFacingBase) - double(kHeadroom)) * t;
  out.exposure = static_cast<float>(exposed / mean_view);
  out.bright_share =
      static_cast<float>(smoothstep(double(kHeadroom), double(kFacingFull), mean_view));
  return out;
}

float frameShoulder(float x) {
  if (!(x > kShoulderStart)) return x;
  const float t = std::min((x - kShoulderStart) / (1.0f - kShoulderStart), 2.0f);
  return kShoulderStart + (1.0f - kShoulderStart) * (t - 0.25f * t * t);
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
  // The six clip planes, each normalised (Gribb and Hartmann's extraction from the matrix), once
  // per frame: touches() runs for every part.
  explicit Frustum(const glm::mat4& vp) : view_projection(vp) {
    const glm::mat4 m = glm::transpose(view_projection);  // rows of view_projection
    const glm::vec4 rows[4] = {m[0], m[1], m[2], m[3]};
    const glm::vec4 raw[6] = {rows[3] + rows[0], rows[3] - rows[0], rows[3] + rows[1],
                              rows[3] - rows[1], rows[3] + rows[2], rows[3] - rows[2]};
    for (int i = 0; i < 6; ++i) {
      planes[i] = raw[i];
      plane_length[i] = glm::length(glm::vec3(raw[i]));
    }
  }
  glm::mat4 view_projection;
  glm::vec4 planes[6];
  float plane_length[6];

  bool contains(glm::vec3 p) const {
    const glm::vec4 c = view_projection * glm::vec4(p, 1.0f);
    return c.w > 0.0f && std::abs(c.x) <= c.w && std::abs(c.y) <= c.w && std::abs(c.z) <= c.w;
  }
  // Whether the sphere (p, r) reaches inside.
  bool touches(glm::vec3 p, float r) const {
    for (int i = 0; i < 6; ++i) {
      if (!(plane_length[i] > 0.0f)) continue;
      if ((glm::dot(glm::vec3(planes[i]), p) + planes[i].w) / plane_length[i] < -r) return false;
    }
    return true;
  }
};

glm::vec3 at(const std::vector<float>& a, size_t i) {
  return {a[3 * i], a[3 * i + 1], a[3 * i + 2]};
}

constexpr double kPi = 3.14159265358979323846;

}  // namespace

void WeightParts::validate(uint32_t mesh_face_count) const {
  const auto fail = [](const std::string& what) { throw Error("weight parts: " + what); };
  const size_t parts = face_count.size();
  if (parts == 0) fail("none");
  if (centroid.size() != 3 * parts || vector_area.size() != 3 * parts)
    fail(std::to_string(centroid.size()) + " centroid and " + std::to_string(vector_area.size()) +
         " vector area values for " + std::to_string(parts) + " parts");
  const bool membership = !level_patch.empty() || !dominant_count.empty();
  if (membership == magnificationForm())
    fail(membership ? "both the level membership and the level areas"
                    : "neither the level membership nor the level areas");
  if (membership) {
    if (dominant_count.size() != level_count || level_patch.size() != size_t(level_count) * parts)
      fail("level tables do not match " + std::to_string(level_count) + " levels of " +
           std::to_string(parts) + " parts");
  } else if (level_area.size() != level_count || area.size() != parts) {
    fail(std::to_string(level_area.size()) + " level areas and " + std::to_string(area.size()) +
         " part areas for " + std::to_string(level_count) + " levels of " + std::to_string(parts) +
         " parts");
  }
  uint64_t faces = 0;
  for (uint32_t n : face_count) {
    if (n == 0) fail("a part without faces");
    faces += n;
  }
  if (faces != mesh_face_count)
    fail("parts hold " + std::to_string(faces) + " faces, the mesh " +
         std::to_string(mesh_face_count));
  const auto finite = [](const std::vector<float>& v) {
    return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
  };
  if (!finite(centroid) || !finite(vector_area)) fail("non-finite centroid or vector area");
  if (!membership) {
    const auto nonNegative = [](const std::vector<float>& v) {
      return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x) && x >= 0.0f; });
    };
    if (!nonNegative(area) || !nonNegative(level_area)) fail("a negative or non-finite area");
    return;
  }
  for (uint32_t l = 0; l < level_count; ++l) {
    if (dominant_count[l] > parts)
      fail("level " + std::to_string(l + 1) + " has " + std::to_string(dominant_count[l]) +
           " dominant patches for " + std::to_string(parts) + " parts");
    for (size_t p = 0; p < parts; ++p) {
      const uint32_t q = level_patch[l * parts + p];
      if (q != kInvalid && q >= dominant_count[l])
        fail("level " + std::to_string(l + 1) + " patch index " + std::to_string(q) +
             " out of range (" + std::to_string(dominant_count[l]) + " dominant patches)");
    }
  }
}

namespace {

// Centroid, vector area and face count of every patch of level l, as parts. A level without its
// faces (Hierarchy::dropUpperLevelFaces) finds them through the base level, in the same
// ascending order per patch, so the sums are the same.
void partsOfLevel(const Geometry& geometry, const Hierarchy& hierarchy, uint32_t l,
                  WeightParts& out) {
  const Level& level = hierarchy.levels[l];
  const uint32_t parts = level.patchCount();
  out.centroid = level.patch_centroid;
  out.vector_area.assign(size_t(3) * parts, 0.0f);
  out.face_count = level.patch_size;
  std::vector<glm::dvec3> va(parts, glm::dvec3(0.0));
  const auto add = [&](uint32_t p, uint32_t f) {
    va[p] += double(geometry.face_areas[f]) * glm::dvec3(geometry.faceNormal(f));
  };
  if (level.hasFaces()) {
    for (uint32_t p = 0; p < parts; ++p)
      for (uint32_t f : level.faces(p)) add(p, f);
  } else {
    const std::vector<uint32_t> ancestor = hierarchy.baseAncestors(l);
    const std::vector<uint32_t>& base = hierarchy.levels[0].face_patch;
    for (uint32_t f = 0; f < base.size(); ++f) add(ancestor[base[f]], f);
  }
  for (uint32_t p = 0; p < parts; ++p)
    for (int k = 0; k < 3; ++k) out.vector_area[3 * size_t(p) + k] = static_cast<float>(va[p][k]);
}

// SPEC §8.4: the magnification form (weights.hpp WeightParts).
WeightParts magnificationParts(const Geometry& geometry, const Hierarchy& hierarchy) {
  WeightParts out;
  const uint32_t faces = static_cast<uint32_t>(geometry.face_areas.size());
  const uint32_t budget = std::max<uint32_t>(256, faces / 64);
  size_t part_level = hierarchy.levels.size() - 1;
  for (size_t l = 0; l < hierarchy.levels.size(); ++l)
    if (hierarchy.levels[l].patchCount() <= budget) {
      part_level = l;
      break;
    }
  const Level& parts = hierarchy.levels[part_level];
  partsOfLevel(geometry, hierarchy, static_cast<uint32_t>(part_level), out);
  out.area = parts.patch_area;
  out.level_count = static_cast<uint32_t>(hierarchy.levels.size());
  out.level_area.assign(out.level_count, 0.0f);
  for (uint32_t l = 0; l < out.level_count; ++l) {
    const Level& level = hierarchy.levels[l];
    double sum = 0.0;
    uint32_t count = 0;
    for (uint32_t q = 0; q < level.patchCount(); ++q)
      if (level.isDominant(q)) {
        sum += level.patch_area[q];
        ++count;
      }
    out.level_area[l] = count > 0 ? static_cast<float>(sum / count) : 0.0f;
  }
  return out;
}

}  // namespace

WeightParts weightPartsFromHierarchy(const Geometry& geometry, const Hierarchy& hierarchy) {
  WeightParts out;
  if (hierarchy.levels.empty()) return out;
  if (hierarchy.rule == LevelRule::kSpan) return magnificationParts(geometry, hierarchy);
  const Level& base = hierarchy.levels[0];
  const uint32_t parts = base.patchCount();
  partsOfLevel(geometry, hierarchy, 0, out);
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
    for (uint32_t p = 0; p < parts; ++p)
      out.level_patch[size_t(l) * parts + p] = dominant_index[ancestor[p]];
  }
  return out;
}

WeightScale resolvedWeightScale(WeightScale scale, const WeightParts& parts) {
  if (scale != WeightScale::kDefault) return scale;
  return parts.magnificationForm() ? WeightScale::kResolve : WeightScale::kLinear;
}

FrameWeights computeFrameWeights(const WeightParts& parts, float mean_face_area,
                                 const BoundingSphere& sphere, const Camera& camera, uint32_t width,
                                 uint32_t height, const WeightParams& params) {
  const uint32_t levels = parts.level_count;
  const uint32_t n = parts.partCount();
  FrameWeights out;
  out.level_area.assign(levels, 0.0f);
  out.level_visible.assign(levels, 0);
  out.level_weight.assign(levels, 0.0f);
  out.level_blend.assign(levels, 0.0f);
  const double sc = double(width) * double(height);
  const WeightScale scale = resolvedWeightScale(params.scale, parts);
  // SPEC §8.4: diameters of discs of the projected areas, against a target that is a share of the
  // viewport's height, so that resizing the window with the same framing keeps the blend.
  auto weightAt = [&](double s, float band_target) {
    switch (scale) {
      case WeightScale::kLog:
        return areaWeightLog(s, sc);
      case WeightScale::kBand:
        return bandWeight(2.0 * std::sqrt(std::max(s, 0.0) / kPi),
                          double(band_target) * double(height), params.band_width);
      case WeightScale::kResolve:
        return resolveGain(2.0 * std::sqrt(std::max(s, 0.0) / kPi), height, params);
      default:
        return areaWeight(s, sc);
    }
  };
  auto weight = [&](double s) { return weightAt(s, params.band_target); };
  const Frustum frustum{camera.projection(float(width) / float(height)) * camera.view()};

  // Each part once: its front-facing projected area and whether it is seen.
  std::vector<float> part_area(n);
  std::vector<uint8_t> part_visible(n);
  double view_area_sum = 0.0, view_face_sum = 0.0, world_area_sum = 0.0;
  double view_light_sum = 0.0;  // magnification form: sum over visible parts of va . v
  const glm::vec4 eye = camera.eyeHomogeneous();
  uint32_t visible_parts = 0;
  for (uint32_t p = 0; p < n; ++p) {
    const glm::vec3 c = at(parts.centroid, p), va = at(parts.vector_area, p);
    const double a = camera.projectedArea(va, c, static_cast<float>(height), float(width));
    part_area[p] = static_cast<float>(std::max(0.0, a));
    // SPEC §5: a part is seen when its centroid is in the frustum. The §8.4 form's parts are
    // larger, so close up none may have its centroid in view: there a part counts when a sphere
    // of its radius reaches into the frustum.
    part_visible[p] = a > 0.0 && (parts.magnificationForm()
                                      ? frustum.touches(c, std::sqrt(parts.area[p] / float(kPi)))
                                      : frustum.contains(c));
    if (part_visible[p]) {
      if (parts.magnificationForm()) {
        // The view light's mean over the part, (sum_f a_f n_f . v) of its faces.
        const glm::vec3 to_eye = glm::vec3(eye) - c * eye.w;
        const float len = glm::length(to_eye);
        if (len > 0.0f) view_light_sum += std::max(0.0, double(glm::dot(va, to_eye / len)));
      }
      view_area_sum += a;
      view_face_sum += parts.face_count[p];
      if (parts.magnificationForm()) world_area_sum += parts.area[p];
      ++visible_parts;
    }
  }
  if (parts.magnificationForm()) {
    // SPEC §8.4: a level's typical patch at the visible surface's mean magnification.
    const double magnification = world_area_sum > 0.0 ? view_area_sum / world_area_sum : 0.0;
    for (uint32_t l = 0; l < levels; ++l) {
      out.level_visible[l] = visible_parts;
      out.level_area[l] = static_cast<float>(double(parts.level_area[l]) * magnification);
      out.level_weight[l] = visible_parts > 0 ? weight(out.level_area[l]) : 0.0f;
    }
  } else {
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
  }
  if (view_face_sum > 0.0) {
    out.view_area = static_cast<float>(view_area_sum / view_face_sum);
  } else {
    // Nothing visible to measure a face by: a typical face at the sphere centre, facing us.
    const double a = camera.projectedArea(-mean_face_area * camera.forward(), sphere.center,
                                          float(height), float(width));
    out.view_area = static_cast<float>(std::max(0.0, a));
  }
  if (scale == WeightScale::kBand) {
    // SPEC §8.4: the view light stands for the scales no level has, at both ends. Below level 1:
    // a face; once a face spans band_view_target it holds the weight of a level at its peak, and
    // more as it grows, with the square root of the face's size (close up, where the per-vertex
    // bake no longer resolves the surface, it takes over); smaller, it falls off as a band. Above
    // the top level: the whole object (a disc of the bounding radius at the visible surface's
    // magnification), as a level.
    const double view_target = double(params.band_view_target) * double(height);
    const double face_diameter = 2.0 * std::sqrt(std::max(double(out.view_area), 0.0) / kPi);
    out.view_weight = face_diameter >= view_target
                          ? float(std::sqrt(face_diameter / view_target))
                          : weightAt(out.view_area, params.band_view_target);
    if (parts.magnificationForm() && world_area_sum > 0.0) {
      out.object_area = static_cast<float>(kPi * double(sphere.radius) * double(sphere.radius) *
                                           view_area_sum / world_area_sum);
      out.view_weight += weight(out.object_area);
    }
  } else if (scale != WeightScale::kResolve) {
    out.view_weight = weight(out.view_area);
  }
  out.view_mix_px = viewNormalMixTargetPx(params, height);
  if (scale == WeightScale::kResolve) {
    // SPEC §9: independent gains, not shares; the view light is the frame's base, always whole.
    out.gains = true;
    out.bound = params.resolve_bound;
    // Headroom: where the visible surface faces the view on average more than kHeadroom (terrain
    // from above, a relief face-on), the view light would leave the levels room only to darken;
    // the frame is exposed down, toward a hillshade's ground, and the levels' lightening bounded
    // below white (frameExposure).
    const double mean_view = world_area_sum > 0.0 ? view_light_sum / world_area_sum : 0.0;
    const FrameExposure exposure = frameExposure(mean_view);
    out.exposure = exposure.exposure;
    out.bright_share = exposure.bright_share;
    out.view_weight = 1.0f;
    out.view_blend = 1.0f;
    out.all_zero = true;
    // Close up, where a face spans many pixels, the per-vertex values no longer resolve the
    // surface (a level's interpolation shows the triangles): the view light takes over, as the
    // paper §3.2 says it should.
    const double face_px = 2.0 * std::sqrt(std::max(double(out.view_area), 0.0) / kPi);
    const double close_up = 1.0 / (1.0 + (face_px / kCloseUpFacePx) * (face_px / kCloseUpFacePx));
    for (uint32_t l = 0; l < levels; ++l) {
      out.level_weight[l] = static_cast<float>(out.level_weight[l] * close_up);
      out.level_blend[l] = resolveShareScale(l, levels) * resolveLevelShare(l) *
                           params.resolve_contrast * out.level_weight[l];
      if (out.level_weight[l] > 0.0f) out.all_zero = false;
    }
    return out;
  }

  double total = out.view_weight;
  for (float w : out.level_weight) total += w;
  out.all_zero = !(total > 0.0);
  if (out.all_zero) {
    out.view_blend = 1.0f;
    return out;
  }
  for (uint32_t l = 0; l < levels; ++l)
    out.level_blend[l] = static_cast<float>(out.level_weight[l] / total);
  out.view_blend = static_cast<float>(out.view_weight / total);
  const float floor = std::clamp(params.view_floor, 0.0f, 1.0f);
  if (out.view_blend < floor) {
    const float level_share = 1.0f - out.view_blend;  // > 0 here
    const float scale_down = (1.0f - floor) / level_share;
    for (float& b : out.level_blend) b *= scale_down;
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

float viewNormalMixTargetPx(const WeightParams& params, uint32_t height) {
  if (params.scale == WeightScale::kDefault || params.scale == WeightScale::kResolve) {
    return params.view_mix_px;
  }
  return kViewNormalMixTarget * params.band_view_target * float(height);
}

float viewNormalMix(const Camera& camera, glm::vec3 p, float mean_face_area, uint32_t height,
                    const WeightParams& params) {
  const double target = double(viewNormalMixTargetPx(params, height));
  const double face_world = 2.0 * std::sqrt(std::max(double(mean_face_area), 0.0) / kPi);
  double face_px = face_world * camera.focalPixels(float(height));
  if (!camera.orthographic())
    face_px /= std::max(double(glm::dot(p - camera.pose.eye, camera.forward())), 1e-20);
  return static_cast<float>(std::clamp(1.0 - face_px / target, 0.0, 1.0));
}

// The adaptive view light never falls below this share of the face's own (aer.frag.glsl).
constexpr float kFaceLightShare = 0.5f;

std::vector<uint8_t> viewFloorFaces(const Mesh& mesh, const std::vector<float>& vertex_normals,
                                    const std::vector<float>& smooth_normals,
                                    std::span<const uint32_t> triangles) {
  if (triangles.empty()) triangles = mesh.indices;
  const size_t faces = triangles.size() / 3;
  const size_t normal_floats = 3 * size_t(mesh.vertexCount());
  if (vertex_normals.size() != normal_floats || smooth_normals.size() != normal_floats)
    throw std::invalid_argument("viewFloorFaces: normals of another mesh");
  const double min_cosine = std::cos(kViewFloorAngleDeg * kPi / 180.0);
  std::vector<uint8_t> floor(faces, 1);
  for (size_t f = 0; f < faces; ++f) {
    const uint32_t* t = triangles.data() + 3 * f;
    const glm::dvec3 a(mesh.position(t[0]));
    const glm::dvec3 n =
        glm::cross(glm::dvec3(mesh.position(t[1])) - a, glm::dvec3(mesh.position(t[2])) - a);
    const double length = glm::length(n);
    if (!(length > 0.0) || !std::isfinite(length)) continue;
    bool near = true;
    for (const std::vector<float>* normals : {&vertex_normals, &smooth_normals})
      for (int k = 0; k < 3; ++k) {
        const float* m = normals->data() + 3 * size_t(t[k]);
        near = near && (n.x * m[0] + n.y * m[1] + n.z * m[2]) >= min_cosine * length;
      }
    floor[f] = near ? 0 : 1;
  }
  return floor;
}

namespace {
// GLSL's smoothstep(0, edge, x).
float smoothstep0(float edge, float x) {
  const float t = std::clamp(x / edge, 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}
}  // namespace

std::vector<uint8_t> frameColours(const Bake& bake, const FrameWeights& weights,
                                  const Camera& camera, uint32_t height, glm::vec3 albedo,
                                  ColourAt at, const WeightParams& params) {
  const Mesh& mesh = bake.mesh;
  const uint32_t vertices = mesh.vertexCount(), faces = mesh.faceCount();
  const uint32_t levels =
      std::min<uint32_t>(bake.levelCount(), uint32_t(weights.level_blend.size()));
  const glm::vec4 eye = camera.eyeHomogeneous();
  const bool adaptive = bake.perVertex();
  const std::vector<float> smooth =
      adaptive ? smoothVertexNormals(mesh, bake.vertex_normals, kViewLightSmoothingPasses)
               : std::vector<float>{};
  std::vector<float> view(vertices);
  for (uint32_t v = 0; v < vertices; ++v) {
    const glm::vec3 p = mesh.position(v);
    glm::vec3 n(bake.vertex_normals[3 * v], bake.vertex_normals[3 * v + 1],
                bake.vertex_normals[3 * v + 2]);
    if (adaptive) {
      const glm::vec3 s(smooth[3 * v], smooth[3 * v + 1], smooth[3 * v + 2]);
      n = glm::mix(n, s, viewNormalMix(camera, p, bake.mean_face_area, height, params));
      const float len = glm::length(n);
      if (len > 0.0f) n /= len;
    }
    const glm::vec3 to_eye = glm::vec3(eye) - p * eye.w;
    const float len = glm::length(to_eye);
    const float n_dot_v = len > 0.0f ? glm::dot(n, to_eye / len) : 0.0f;
    view[v] = adaptive ? std::abs(n_dot_v) : std::max(0.0f, n_dot_v);  // aer.frag.glsl
  }
  // The enhancement term e = sum_l blend_l E_l / 255 of a face (paper) or vertex (adaptive), as
  // aer.vert.glsl forms it.
  // With gains (SPEC §9) each level's value enters as its tone's logit instead.
  const std::array<float, 256> logit =
      toneLogitTable(bake.params.adaptive.floor, bake.params.adaptive.mid);
  // With gains the fine levels' part and the coarse levels' (coarseExponent) apart: {fine,
  // coarse}; else {e, 0}.
  auto enhancement = [&](uint32_t element) {
    float e[2] = {0.0f, 0.0f};
    for (uint32_t l = 0; l < levels; ++l) {
      const uint8_t byte = bake.shading[l].value[element];
      e[weights.gains && l >= kShareFineLevels ? 1 : 0] +=
          weights.level_blend[l] * (weights.gains ? logit[byte] : float(byte) / 255.0f);
    }
    return std::pair<float, float>(e[0], e[1]);
  };
  if (adaptive) {
    // The renderer interpolates the vertices' own values: a vertex's colour is the frame there;
    // a face's the mean of its three vertices' (the image at its centroid).
    const float inv_mid = 1.0f / bake.params.adaptive.mid;
    std::vector<float> value(vertices);
    // aer.vert.glsl's modulation, faded toward occluding contours by the vertex's |n . v|.
    auto modulation = [&](float n_dot_v, std::pair<float, float> parts) {
      // With gains m = exp(B tanh(e / B)), e the fine levels' part and the coarse levels' bounded
      // part, its bright side bounded by the vertex's view light.
      if (weights.gains) {
        const float e =
            parts.first + coarseExponent(parts.second, n_dot_v, weights.exposure, weights.bound);
        const float bright =
            brightBound(n_dot_v, weights.exposure, weights.bound, weights.bright_share);
        const float m = std::exp(modulationExponent(e, weights.bound, bright));
        return 1.0f + (m - 1.0f) * smoothstep0(kGrazingFadeGains, n_dot_v);
      }
      return 1.0f + (weights.view_blend + parts.first * inv_mid - 1.0f) *
                        smoothstep0(kGrazingFade, n_dot_v);
    };
    // The frame's value of the view light times the modulation: clipped, or with gains through
    // the soft shoulder.
    auto frame = [&](float x) {
      if (weights.gains) x = frameShoulder(weights.exposure * x);
      return std::min(1.0f, x);
    };
    std::vector<float> vertex_modulation(vertices);
    for (uint32_t v = 0; v < vertices; ++v) {
      vertex_modulation[v] = modulation(view[v], enhancement(v));
      value[v] = frame(view[v] * vertex_modulation[v]);
    }
    if (at == ColourAt::kVertex) {
      std::vector<uint8_t> rgb(3 * size_t(vertices));
      for (uint32_t v = 0; v < vertices; ++v)
        for (int c = 0; c < 3; ++c) rgb[3 * size_t(v) + c] = toByte(albedo[c] * value[v]);
      return rgb;
    }
    // aer.frag.glsl's floor of half the face's own light, at the centroid: the frame with it where
    // it beats the vertices' mean view light, else 0.
    auto floor_value = [&](const uint32_t* idx) {
      const glm::vec3 p0 = mesh.position(idx[0]), p1 = mesh.position(idx[1]),
                      p2 = mesh.position(idx[2]);
      const glm::vec3 cross = glm::cross(p1 - p0, p2 - p0);
      const glm::vec3 to_eye = glm::vec3(eye) - (p0 + p1 + p2) / 3.0f * eye.w;
      const float lc = glm::length(cross), le = glm::length(to_eye);
      if (!(lc > 0.0f && le > 0.0f)) return 0.0f;
      const float face_view = kFaceLightShare * std::abs(glm::dot(cross / lc, to_eye / le));
      const float mean_view = (view[idx[0]] + view[idx[1]] + view[idx[2]]) / 3.0f;
      if (!(face_view > mean_view)) return 0.0f;
      // The modulation the fragments interpolate, at the centroid.
      const float m =
          (vertex_modulation[idx[0]] + vertex_modulation[idx[1]] + vertex_modulation[idx[2]]) /
          3.0f;
      return frame(face_view * m);
    };
    const std::vector<uint8_t> view_floor = viewFloorFaces(mesh, bake.vertex_normals, smooth);
    std::vector<uint8_t> rgb(3 * size_t(faces));
    for (uint32_t f = 0; f < faces; ++f) {
      const uint32_t* idx = mesh.indices.data() + 3 * size_t(f);
      float v = (value[idx[0]] + value[idx[1]] + value[idx[2]]) / 3.0f;
      if (view_floor[f]) v = std::max(v, floor_value(idx));  // on the faces that have it
      for (int c = 0; c < 3; ++c) rgb[3 * size_t(f) + c] = toByte(albedo[c] * v);
    }
    return rgb;
  }
  if (at == ColourAt::kFace) {
    std::vector<uint8_t> rgb(3 * size_t(faces));
    for (uint32_t f = 0; f < faces; ++f) {
      const uint32_t* idx = mesh.indices.data() + 3 * size_t(f);
      const float v = (view[idx[0]] + view[idx[1]] + view[idx[2]]) / 3.0f;
      const float value = enhancement(f).first + weights.view_blend * v;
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
    const double e = enhancement(f).first;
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
