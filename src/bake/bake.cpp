// The whole precompute after loading (DESIGN "Architecture"): adjacency -> geometry -> hierarchy
// (SPEC §2) -> lights (SPEC §3) -> shading (SPEC §4) -> per-level summaries, and the base-patch
// parts the per-frame weights (§5) are estimated from.
#include "aer/bake.hpp"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <future>
#include <string>
#include <system_error>

#include "adaptive.hpp"
#include "aer/adjacency.hpp"
#include "aer/error.hpp"
#include "aer/weights.hpp"
#include "common/release_memory.hpp"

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

void checkAngle(float value, const char* name) {
  if (!(value > 0.0f && value < 90.0f))
    throw Error(std::string("bake parameters: ") + name + " must be in (0, 90) degrees, got " +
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

void hashU32(uint64_t& h, uint32_t v) {
  uint8_t b[4] = {static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8),
                  static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 24)};
  h = fnv1a64(b, 4, h);
}

// SPEC §4 with the options of params (the paper style), reporting each level's start.
template <typename Report>
std::vector<LevelShading> paperShading(const Mesh& mesh, const Geometry& geometry,
                                       const Hierarchy& hierarchy, const Lights& lights,
                                       const BakeParams& params, const Report& report, float from,
                                       float to) {
  ShadingOptions shading_options;
  shading_options.cast_shadows = params.cast_shadows;
  shading_options.smooth_rule = params.smooth_rule != SmoothRule::kOff;  // SPEC §4
  shading_options.local_rule = params.smooth_rule == SmoothRule::kLocal;
  const uint32_t levels = static_cast<uint32_t>(hierarchy.levels.size());
  shading_options.on_level = [&](uint32_t l) {
    report("shading level " + std::to_string(l + 1) + " of " + std::to_string(levels),
           from + (to - from) * float(l) / float(levels));
  };
  return bakeShading(mesh, geometry, hierarchy, lights, shading_options);
}

}  // namespace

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

const char* styleName(Style style) {
  for (const StyleInfo& info : kStyles)
    if (info.style == style) return info.name;
  return "unknown";
}

Style parseStyle(std::string_view name) {
  std::string choices;
  for (const StyleInfo& info : kStyles) {
    if (name == info.name) return info.style;
    choices += (choices.empty() ? "" : " or ") + std::string(info.name);
  }
  throw Error("unknown style \"" + std::string(name) + "\" (" + choices + ")");
}

BakeParams defaultBakeParams(Style style) {
  BakeParams params;
  params.style = style;
  if (style == Style::kPaper) params.hierarchy = HierarchyParams{};
  return params;
}

const char* smoothRuleName(SmoothRule rule) {
  switch (rule) {
    case SmoothRule::kRegion:
      return "region";
    case SmoothRule::kLocal:
      return "local";
    case SmoothRule::kOff:
      return "off";
  }
  return "unknown";
}

SmoothRule parseSmoothRule(const std::string& name) {
  for (SmoothRule r : {SmoothRule::kRegion, SmoothRule::kLocal, SmoothRule::kOff}) {
    if (name == smoothRuleName(r)) return r;
  }
  throw Error("smooth rule \"" + name + "\" is not region, local or off");
}

void validateBakeParams(const BakeParams& params) {
  const auto fail = [](const std::string& why) { throw Error("bake parameters: " + why); };
  const HierarchyParams& h = params.hierarchy;
  if (static_cast<uint8_t>(params.style) > static_cast<uint8_t>(Style::kAdaptive))
    fail("style " + std::to_string(unsigned(params.style)) + " is not one of aer's");
  checkAngle(params.zenith_deg, "zenith_deg");
  checkAngle(h.base_angle_deg, "base_angle_deg");
  checkAngle(h.level_angle_deg, "level_angle_deg");
  checkAngle(h.smooth_angle_deg, "smooth_angle_deg");
  if (!(h.dominant_fraction > 0.0f && h.dominant_fraction <= 1.0f))
    fail("dominant_fraction must be in (0, 1], got " + number(h.dominant_fraction));
  if (h.levels < 1 || h.levels > kMaxLevels)
    fail("levels must be 1.." + std::to_string(kMaxLevels) + ", got " + std::to_string(h.levels));
  const glm::vec3 k = params.key_light;
  if (!std::isfinite(k.x) || !std::isfinite(k.y) || !std::isfinite(k.z) ||
      !(k.x != 0.0f || k.y != 0.0f || k.z != 0.0f))
    fail("key_light must be a finite non-zero vector");
  const glm::vec3 u = params.up;
  if (!std::isfinite(u.x) || !std::isfinite(u.y) || !std::isfinite(u.z) ||
      !(std::abs(glm::length(u) - 1.0f) <= 1e-4f))
    fail("up must be a finite unit vector");
  if (static_cast<uint8_t>(params.smooth_rule) > static_cast<uint8_t>(SmoothRule::kOff))
    fail("smooth_rule " + std::to_string(static_cast<unsigned>(params.smooth_rule)) +
         " is not region, local or off");
  const LevelRule rule = params.style == Style::kAdaptive ? LevelRule::kSpan : LevelRule::kPaper;
  if (h.rule != rule)
    fail(std::string("the ") + styleName(params.style) + " style builds its levels by the " +
         (rule == LevelRule::kSpan ? "spanning" : "paper's") + " rule");
  if (params.style == Style::kAdaptive) {
    if (h.span_base_faces < 1) fail("span_base_faces must be at least 1");
    if (h.span_top_patches < 4 || h.span_top_patches > 64)
      fail("span_top_patches must be 4..64, got " + std::to_string(h.span_top_patches));
    const AdaptiveParams& a = params.adaptive;
    if (!(a.floor >= 0.0f && a.floor < a.mid && a.mid < 1.0f))
      fail("the adaptive tone needs 0 <= floor < mid < 1, got floor " + number(a.floor) + ", mid " +
           number(a.mid));
    if (!(a.contrast > 0.0f && a.contrast <= 20.0f) ||
        !(a.contrast_top > 0.0f && a.contrast_top <= 20.0f))
      fail("contrast must be in (0, 20], got " + number(a.contrast) + " and " +
           number(a.contrast_top));
    if (!(a.gain_max > 0.0f && a.gain_max <= 1000.0f))
      fail("gain_max must be in (0, 1000], got " + number(a.gain_max));
    if (a.detail_lag < 1 || a.detail_lag > kMaxLevels)
      fail("detail_lag must be 1.." + std::to_string(kMaxLevels) + ", got " +
           std::to_string(a.detail_lag));
    if (params.cast_shadows) fail("cast shadows belong to the paper style");
  }
  if (params.cast_shadows && !castShadowsBuiltIn())
    fail("cast shadows are not built in (this aer was built without Embree 3)");
}

namespace {

// Above this many faces, on more than one thread, the source hash is made beside the hierarchy
// (bakeWithoutMesh): at 65,536 faces it is some 2 ms, the thread's start some 0.1 ms.
constexpr uint32_t kHashBesideFaces = 65536;

// bakeMesh but for bake.mesh, which the caller copies or moves in.
Bake bakeWithoutMesh(const Mesh& mesh, const BakeParams& params, BakeTimings* timings,
                     Hierarchy* hierarchy_out, const BakeProgress& progress) {
  validateBakeParams(params);
  mesh.validate();
  Clock clock;
  BakeTimings t;
  if (params.style == Style::kAdaptive && mesh.grid.present()) {
    // SPEC §10: a DEM bakes on its grid, which has no hierarchy.
    Bake bake;
    if (bakeOnGrid(mesh, params, bake, t, progress)) {
      if (timings != nullptr) *timings = t;
      if (hierarchy_out != nullptr) *hierarchy_out = Hierarchy{};
      if (progress) progress("done", 1.0f);
      return bake;
    }
  }
  // Shares of bakeMesh's time before each stage, from BakeTimings of the generated models at
  // their default sizes (terrain / relief sphere: adjacency 10 / 8%, geometry 4 / 1%, hierarchy
  // 17 / 13%, lights 1 / 2%, shading 55 / 70%, the rest 13 / 6%).
  constexpr float kBefore[] = {0.0f, 0.09f, 0.12f, 0.27f, 0.28f, 0.90f};
  auto report = [&](const std::string& stage, float done) {
    if (progress) progress(stage, done);
  };

  report("adjacency", kBefore[0]);
  FaceAdjacency adjacency = buildFaceAdjacency(mesh);
  t.adjacency = clock.lap();
  report("geometry", kBefore[1]);
  // The vertex normals are made once the hierarchy is (below): while it grows, its face arrays,
  // the adjacency and the mesh are the bake's peak (60 MB of vertex normals at 10M faces).
  Geometry geometry = computeFaceGeometry(mesh, adjacency);
  t.geometry = clock.lap();
  report("hierarchy", kBefore[2]);
  // Memory (issue 15: a 10M-face bake within 1 GB): the levels above the base need not hold
  // their faces unless the caller wants the hierarchy, and nothing after it needs the adjacency,
  // which the hierarchy frees as soon as its levels no longer read it.
  HierarchyParams hierarchy_params = params.hierarchy;
  hierarchy_params.keep_upper_level_faces = hierarchy_out != nullptr;
  // The source hash is one chain of FNV-1a steps (0.2 s at 10M faces, on one core whatever the
  // threads), and growing the base patches (SPEC §2.1) runs on one: the hash is made on a thread
  // of its own meanwhile. The same value; with one thread asked for, in turn as before.
  // A thread that cannot start (a process at its limit) leaves the hash to the end.
  std::future<uint64_t> source_hash;
  if (mesh.faceCount() > kHashBesideFaces && omp_get_max_threads() > 1) {
    try {
      source_hash = std::async(std::launch::async, [&mesh] { return hashMesh(mesh); });
    } catch (const std::system_error&) {
    }
  }
  Hierarchy hierarchy = buildHierarchy(mesh, geometry, std::move(adjacency), hierarchy_params);
  releaseFreedMemory();
  t.hierarchy = clock.lap();
  computeVertexNormals(mesh, geometry);
  t.geometry += clock.lap();
  report("lights", kBefore[3]);
  Lights lights = computeLights(mesh, hierarchy, params);
  t.lights = clock.lap();
  // The adaptive style reads the bounding sphere only: the patches' lights (18 MB at 10M faces)
  // go before its fields.
  if (params.style == Style::kAdaptive) lights.levels = std::vector<LevelLights>();

  Bake bake;
  // Before the shading, after which the adaptive style has freed the geometry's face arrays.
  bake.weight_parts = weightPartsFromHierarchy(geometry, hierarchy);
  double area = 0.0;
  for (float a : geometry.face_areas) area += a;
  bake.mean_face_area = static_cast<float>(area / static_cast<double>(mesh.faceCount()));
  if (params.style == Style::kAdaptive) {
    // The fields read the geometry's vertex normals only: its face arrays go (170 MB at 10M
    // faces).
    geometry.face_normals = std::vector<float>();
    geometry.face_areas = std::vector<float>();
    geometry.degenerate = std::vector<uint8_t>();
    // SPEC §8.2-8.3: per-vertex values from the level normal fields.
    report("shading", kBefore[4]);
    // The fields are nearly all of the shading's time.
    const auto field_report = [&](const std::string& stage, float done) {
      report("shading: " + stage, kBefore[4] + done * (kBefore[5] - kBefore[4]));
    };
    // Unless the caller keeps the hierarchy, what the fields do not read of level 0 goes too
    // (summarise, after them, reads its sizes only).
    std::vector<uint32_t> vertex_base;
    if (hierarchy_out == nullptr && !hierarchy.levels.empty())
      vertex_base = releaseBaseForFields(mesh, hierarchy.levels[0]);
    bake.shading = bakeAdaptive(mesh, geometry, hierarchy, params,
                                progress ? ProgressCallback(field_report) : ProgressCallback(),
                                std::move(vertex_base));
  } else {
    bake.shading =
        paperShading(mesh, geometry, hierarchy, lights, params, report, kBefore[4], kBefore[5]);
  }
  t.shading = clock.lap();
  report("summaries", kBefore[5]);

  bake.params = params;
  bake.source_hash = source_hash.valid() ? source_hash.get() : hashMesh(mesh);
  bake.summary.reserve(hierarchy.levels.size());
  for (const Level& level : hierarchy.levels) bake.summary.push_back(summarise(level));
  bake.sphere = BoundingSphere{lights.sphere_center, lights.sphere_radius};
  bake.vertex_normals = std::move(geometry.vertex_normals);  // the geometry's last use
  t.total = clock.since_start();
  if (timings != nullptr) *timings = t;
  if (hierarchy_out != nullptr) *hierarchy_out = std::move(hierarchy);
  report("done", 1.0f);
  return bake;
}

}  // namespace

Bake bakeMesh(const Mesh& mesh, const BakeParams& params, BakeTimings* timings,
              Hierarchy* hierarchy_out, const BakeProgress& progress) {
  Bake bake = bakeWithoutMesh(mesh, params, timings, hierarchy_out, progress);
  bake.mesh = mesh;
  return bake;
}

Bake bakeMesh(Mesh&& mesh, const BakeParams& params, BakeTimings* timings, Hierarchy* hierarchy_out,
              const BakeProgress& progress) {
  Bake bake = bakeWithoutMesh(mesh, params, timings, hierarchy_out, progress);
  bake.mesh = std::move(mesh);
  return bake;
}

}  // namespace aer
