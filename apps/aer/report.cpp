#include "report.hpp"

#include <unistd.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>

#include <glm/geometric.hpp>

#include "aer/error.hpp"
#include "aer/io.hpp"

namespace aer::cli {

nlohmann::json levelsJson(const Hierarchy& hierarchy, uint32_t face_count) {
  nlohmann::json levels = nlohmann::json::array();
  for (size_t l = 0; l < hierarchy.levels.size(); ++l) {
    const Level& level = hierarchy.levels[l];
    const double patches = level.patchCount();
    levels.push_back({
        {"level", l + 1},
        {"patches", level.patchCount()},
        {"dominant_min", level.dominant_min},
        {"dominant_max", level.dominant_max},
        {"dominant_fraction", level.dominant_fraction},
        {"mean_faces", patches > 0 ? face_count / patches : 0.0},
    });
  }
  return levels;
}

void addHierarchyOptions(CLI::App* sub, HierarchyParams& params) {
  sub->add_option("--base-angle", params.base_angle_deg,
                  "base patch growth angle against the seed normal, degrees, in (0, 90)")
      ->capture_default_str();
  sub->add_option("--level-angle", params.level_angle_deg,
                  "clustering angle between patch normals, degrees, in (0, 90)")
      ->capture_default_str();
  sub->add_option("--smooth-angle", params.smooth_angle_deg,
                  "smooth region angle between neighbouring faces, degrees, in (0, 90)")
      ->capture_default_str();
  sub->add_option("--levels", params.levels, "hierarchy levels, 1..8")->capture_default_str();
  sub->add_option("--seed", params.seed, "seed order of the region growing")->capture_default_str();
}

Progress::Progress() : enabled_(isatty(fileno(stderr)) == 1) {}

void Progress::show(const std::string& text) {
  if (!enabled_) return;
  std::fprintf(stderr, "\r\033[K%s", text.c_str());
  std::fflush(stderr);
}

void Progress::clear() {
  if (enabled_) std::fprintf(stderr, "\r\033[K");
}

void addUpOption(CLI::App* sub, std::string& up) {
  sub->add_option("--up", up, "the model's up axis: x, y, z, -x, -y or -z (y for glTF and most scans)")
      ->capture_default_str();
}

void addWeightOptions(CLI::App* sub, WeightOptions& options) {
  sub->add_option("--weight", options.scale, "linear (SPEC eq. 2) | log (the parabola over log s)")
      ->capture_default_str();
  sub->add_option("--view-floor", options.view_floor, "the view light's share never below this")
      ->capture_default_str()
      ->check(CLI::Range(0.0f, 1.0f));
}

WeightParams weightParams(const WeightOptions& options) {
  WeightParams params;
  if (options.scale == "log") {
    params.scale = WeightScale::kLog;
  } else if (options.scale != "linear") {
    throw Error("--weight: \"" + options.scale + "\" is not linear or log");
  }
  params.view_floor = options.view_floor;
  return params;
}

void addInputJson(nlohmann::json& j, const std::string& input, bool from_aer, const Bake& bake) {
  j["input"] = input;
  j["input_kind"] = from_aer ? "aer" : "mesh";
  j["faces"] = bake.mesh.faceCount();
}

void addFrameWeightsJson(nlohmann::json& j, const FrameWeights& weights) {
  j["weights"] = {{"levels", weights.level_weight}, {"view", weights.view_weight}};
  j["blend"] = {{"levels", weights.level_blend}, {"view", weights.view_blend}, {"all_zero", weights.all_zero}};
  j["projected_area"] = {{"levels", weights.level_area}, {"view", weights.view_area}};
}

Bake loadOrBake(const std::string& input, const BakeParams& params) {
  if (isAerFile(input)) return readAer(input);
  const Mesh mesh = loadMesh(input);
  requireSurface(mesh, input);
  return bakeMesh(mesh, params);
}

void printLevelsTable(const nlohmann::json& levels) {
  const bool shaded = !levels.empty() && levels[0].contains("exposure");
  std::printf("  level  patches  dominant faces  dominant share  mean faces%s\n",
              shaded ? "  in shadow  exposure" : "");
  for (const auto& l : levels) {
    char range[32];
    std::snprintf(range, sizeof range, "%u-%u", l["dominant_min"].get<uint32_t>(),
                  l["dominant_max"].get<uint32_t>());
    std::printf("  %-5u  %-7u  %-14s  %13.1f%%  %10.1f", l["level"].get<uint32_t>(),
                l["patches"].get<uint32_t>(), range, 100.0 * l["dominant_fraction"].get<double>(),
                l["mean_faces"].get<double>());
    if (shaded)
      std::printf("  %8.1f%%  %8.4f", 100.0 * l["shadow_fraction"].get<double>(),
                  l["exposure"].get<double>());
    std::printf("\n");
  }
}

void requireSurface(const Mesh& mesh, const std::string& path) {
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
    const uint32_t* t = &mesh.indices[3 * size_t{f}];
    const glm::vec3 p0 = mesh.position(t[0]);
    const float len = glm::length(glm::cross(mesh.position(t[1]) - p0, mesh.position(t[2]) - p0));
    if (len > 0.0f && std::isfinite(len)) return;
  }
  throw Error(path + ": all " + std::to_string(mesh.faceCount()) +
              " faces are degenerate (zero area): nothing to shade or show");
}

void checkSource(const Bake& bake, const std::string& aer_path, const std::string& mesh_path) {
  const uint64_t now = hashMesh(loadMesh(mesh_path));
  if (now == bake.source_hash) return;
  const auto hex = [](uint64_t hash) {
    char text[24];
    std::snprintf(text, sizeof text, "%016" PRIx64, hash);
    return std::string(text);
  };
  throw Error(aer_path + ": stale: baked from another mesh (source hash " + hex(bake.source_hash) +
              ", " + mesh_path + " now hashes to " + hex(now) + "); bake it again");
}

}  // namespace aer::cli
