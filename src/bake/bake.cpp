// The whole precompute after loading (DESIGN "Architecture"): adjacency -> geometry -> hierarchy
// (SPEC §2) -> lights (SPEC §3) -> shading (SPEC §4) -> per-level summaries, and the base-patch
// parts the per-frame weights (§5) are estimated from.
#include "aer/bake.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "aer/adjacency.hpp"
#include "aer/error.hpp"
#include "aer/weights.hpp"

namespace aer {

namespace {

class Clock {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }
  double since_start() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_ = start_;
};

std::string number(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
  return buf;
}

void checkAngle(float value, const char* what, const char* option) {
  if (!(value > 0.0f && value < 90.0f))
    throw Error(std::string(what) + " (" + option + ") must be in (0, 90) degrees, got " +
                number(value));
}

LevelSummary summarise(const Level& level) {
  LevelSummary s;
  s.patch_count = level.patchCount();
  s.dominant_min = level.dominant_min;
  s.dominant_max = level.dominant_max;
  for (uint32_t p = 0; p < level.patchCount(); ++p) s.dominant_count += level.isDominant(p) ? 1 : 0;
  return s;
}

bool finite3(const std::vector<float>& v) {
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

void hashU32(uint64_t& h, uint32_t v) {
  uint8_t b[4] = {static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8),
                  static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 24)};
  h = fnv1a64(b, 4, h);
}

}  // namespace

void WeightParts::validate(uint32_t mesh_face_count) const {
  const auto fail = [](const std::string& what) { throw Error("weight parts: " + what); };
  const size_t parts = face_count.size();
  if (parts == 0) fail("none");
  if (centroid.size() != 3 * parts || vector_area.size() != 3 * parts)
    fail(std::to_string(centroid.size()) + " centroid and " + std::to_string(vector_area.size()) +
         " vector area values for " + std::to_string(parts) + " parts");
  if (dominant_count.size() != level_count || level_patch.size() != size_t(level_count) * parts)
    fail("level tables do not match " + std::to_string(level_count) + " levels of " +
         std::to_string(parts) + " parts");
  uint64_t faces = 0;
  for (uint32_t n : face_count) {
    if (n == 0) fail("a part without faces");
    faces += n;
  }
  if (faces != mesh_face_count)
    fail("parts hold " + std::to_string(faces) + " faces, the mesh " +
         std::to_string(mesh_face_count));
  if (!finite3(centroid) || !finite3(vector_area)) fail("non-finite centroid or vector area");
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

uint64_t fnv1a64(const void* data, size_t size, uint64_t state) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < size; ++i) {
    state ^= p[i];
    state *= 0x100000001b3ull;
  }
  return state;
}

uint64_t hashMesh(const Mesh& mesh) {
  uint64_t h = 0xcbf29ce484222325ull;
  hashU32(h, mesh.vertexCount());
  hashU32(h, mesh.faceCount());
  for (float f : mesh.positions) {
    uint32_t bits;
    std::memcpy(&bits, &f, 4);
    hashU32(h, bits);
  }
  for (uint32_t i : mesh.indices) hashU32(h, i);
  return h;
}

const char* smoothRuleName(SmoothRule rule) {
  switch (rule) {
    case SmoothRule::kRegion: return "region";
    case SmoothRule::kLocal: return "local";
    case SmoothRule::kOff: return "off";
  }
  return "unknown";
}

SmoothRule parseSmoothRule(const std::string& name) {
  for (SmoothRule r : {SmoothRule::kRegion, SmoothRule::kLocal, SmoothRule::kOff}) {
    if (name == smoothRuleName(r)) return r;
  }
  throw Error("--smooth-rule: \"" + name + "\" is not region, local or off");
}

void validateBakeParams(const BakeParams& params) {
  checkAngle(params.zenith_deg, "zenith angle", "--zenith");
  checkAngle(params.hierarchy.base_angle_deg, "base patch angle", "--base-angle");
  checkAngle(params.hierarchy.level_angle_deg, "level clustering angle", "--level-angle");
  checkAngle(params.hierarchy.smooth_angle_deg, "smooth region angle", "--smooth-angle");
  if (!(params.hierarchy.dominant_fraction > 0.0f && params.hierarchy.dominant_fraction <= 1.0f))
    throw Error("dominant fraction must be in (0, 1], got " +
                number(params.hierarchy.dominant_fraction));
  if (params.hierarchy.levels < 1 || params.hierarchy.levels > 8)
    throw Error("levels (--levels) must be 1..8, got " + std::to_string(params.hierarchy.levels));
  const glm::vec3 k = params.key_light;
  if (!std::isfinite(k.x) || !std::isfinite(k.y) || !std::isfinite(k.z) ||
      !(k.x != 0.0f || k.y != 0.0f || k.z != 0.0f))
    throw Error("key light (--key-light) must be a finite non-zero vector x,y,z");
  if (static_cast<uint8_t>(params.smooth_rule) > static_cast<uint8_t>(SmoothRule::kOff))
    throw Error("smooth rule (--smooth-rule) must be region, local or off, got " +
                std::to_string(static_cast<unsigned>(params.smooth_rule)));
  if (params.cast_shadows && !castShadowsBuiltIn())
    throw Error("cast shadows are not built in (this aer was built without Embree 3)");
}

Bake bakeMesh(const Mesh& mesh, const BakeParams& params, BakeTimings* timings,
              Hierarchy* hierarchy_out, const BakeProgress& progress) {
  validateBakeParams(params);
  mesh.validate();
  Clock clock;
  BakeTimings t;
  // Shares of bakeMesh's time before each stage, from BakeTimings of the generated models at
  // their default sizes (terrain / relief sphere: adjacency 10 / 8%, geometry 4 / 1%, hierarchy
  // 17 / 13%, lights 1 / 2%, shading 55 / 70%, the rest 13 / 6%).
  constexpr float kBefore[] = {0.0f, 0.09f, 0.12f, 0.27f, 0.28f, 0.90f};
  auto report = [&](const std::string& stage, float done) {
    if (progress) progress(stage, done);
  };

  report("adjacency", kBefore[0]);
  const FaceAdjacency adjacency = buildFaceAdjacency(mesh);
  t.adjacency = clock.lap();
  report("geometry", kBefore[1]);
  const Geometry geometry = computeGeometry(mesh, adjacency);
  t.geometry = clock.lap();
  report("hierarchy", kBefore[2]);
  Hierarchy hierarchy = buildHierarchy(mesh, geometry, adjacency, params.hierarchy);
  t.hierarchy = clock.lap();
  report("lights", kBefore[3]);
  const Lights lights = computeLights(mesh, hierarchy, params);
  t.lights = clock.lap();

  Bake bake;
  ShadingOptions shading_options;
  shading_options.cast_shadows = params.cast_shadows;
  shading_options.smooth_rule = params.smooth_rule != SmoothRule::kOff;  // SPEC §4
  shading_options.local_rule = params.smooth_rule == SmoothRule::kLocal;
  const uint32_t levels = static_cast<uint32_t>(hierarchy.levels.size());
  if (progress) {
    shading_options.on_level = [&](uint32_t l) {
      report("shading level " + std::to_string(l + 1) + " of " + std::to_string(levels),
             kBefore[4] + (kBefore[5] - kBefore[4]) * float(l) / float(levels));
    };
  }
  bake.shading = bakeShading(mesh, geometry, hierarchy, lights, shading_options);
  t.shading = clock.lap();
  report("summaries", kBefore[5]);

  bake.params = params;
  bake.source_hash = hashMesh(mesh);
  bake.mesh = mesh;
  bake.vertex_normals = geometry.vertex_normals;
  bake.summary.reserve(hierarchy.levels.size());
  for (const Level& level : hierarchy.levels) bake.summary.push_back(summarise(level));
  bake.weight_parts = weightPartsFromHierarchy(geometry, hierarchy);
  double area = 0.0;
  for (float a : geometry.face_areas) area += a;
  bake.mean_face_area = static_cast<float>(area / static_cast<double>(mesh.faceCount()));
  bake.sphere = BoundingSphere{lights.sphere_center, lights.sphere_radius};
  t.total = clock.since_start();
  if (timings != nullptr) *timings = t;
  if (hierarchy_out != nullptr) *hierarchy_out = std::move(hierarchy);
  report("done", 1.0f);
  return bake;
}

}  // namespace aer
