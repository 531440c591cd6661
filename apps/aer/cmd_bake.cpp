// aer bake MESH -o FILE.aer: the whole precompute (SPEC §2-4) into a .aer file; and what
// `aer info` prints for a .aer file.
#include <cerrno>
#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "../common/load_mesh.hpp"
#include "../common/output_guard.hpp"
#include "aer/bake.hpp"
#include "aer/error.hpp"
#include "aer/io.hpp"
#include "commands.hpp"
#include "report.hpp"

namespace aer::cli {

// This file's own names: the aer binary is built from unity sources (CMakeLists.txt).
namespace bake_cmd {
namespace {

struct BakeOptions {
  std::string input;
  std::string output;
  BakeCliOptions bake;
  std::string up;  // "": z
  bool json = false;
};

// A float parameter as the double that prints as the float's shortest decimal (0.1, not
// 0.10000000149011612), so that the JSON shows the value the user typed.
double num(float value) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, value).ptr;
  *end = '\0';
  return std::strtod(text, nullptr);
}

nlohmann::json vec(glm::vec3 v) {
  return {num(v.x), num(v.y), num(v.z)};
}

nlohmann::json paramsJson(const BakeParams& p) {
  if (p.style == Style::kAdaptive) {
    const AdaptiveParams& a = p.adaptive;
    return {
        {"style", styleName(p.style)},
        {"zenith_deg", num(p.zenith_deg)},
        {"base_angle_deg", num(p.hierarchy.base_angle_deg)},
        {"dominant_fraction", num(p.hierarchy.dominant_fraction)},
        {"levels", p.hierarchy.levels},
        {"seed", p.hierarchy.seed},
        {"base_faces", p.hierarchy.span_base_faces},
        {"top_patches", p.hierarchy.span_top_patches},
        {"key_light", vec(p.key_light)},
        {"up", upAxisText(p.up)},
        {"tone_floor", num(a.floor)},
        {"tone_mid", num(a.mid)},
        {"contrast", num(a.contrast)},
        {"contrast_top", num(a.contrast_top)},
        {"gain_max", num(a.gain_max)},
        {"detail_lag", a.detail_lag},
    };
  }
  return {
      {"style", styleName(p.style)},
      {"zenith_deg", num(p.zenith_deg)},
      {"base_angle_deg", num(p.hierarchy.base_angle_deg)},
      {"level_angle_deg", num(p.hierarchy.level_angle_deg)},
      {"smooth_angle_deg", num(p.hierarchy.smooth_angle_deg)},
      {"dominant_fraction", num(p.hierarchy.dominant_fraction)},
      {"levels", p.hierarchy.levels},
      {"seed", p.hierarchy.seed},
      {"key_light", vec(p.key_light)},
      {"up", upAxisText(p.up)},
      {"cast_shadows", p.cast_shadows},
      {"smooth_rule", smoothRuleName(p.smooth_rule)},
  };
}

// Per level: patches, dominant interval [min, max] of face counts and the share of patches in it,
// mean faces per patch (all patches), share of faces in shadow, exposure x_l.
nlohmann::json levelsJson(const Bake& bake) {
  nlohmann::json levels = nlohmann::json::array();
  const double faces = bake.mesh.faceCount();
  for (uint32_t l = 0; l < bake.levelCount(); ++l) {
    const LevelSummary& s = bake.summary[l];
    const double patches = s.patch_count;
    levels.push_back({
        {"level", l + 1},
        {"patches", s.patch_count},
        {"dominant_min", s.dominant_min},
        {"dominant_max", s.dominant_max},
        {"dominant_fraction", patches > 0 ? static_cast<double>(s.dominant_count) / patches : 0.0},
        {"mean_faces", patches > 0 ? faces / patches : 0.0},
        {"shadow_fraction", bake.shading[l].shadow_fraction},
        {"exposure", bake.shading[l].exposure},
    });
  }
  return levels;
}

// Sizes: the shading is one byte per level per face (paper, SPEC §4) or per vertex (adaptive,
// §8.3); the summaries are the weight parts and the level summaries; the file holds the mesh too.
// b: enhancementBytes(bake), or what writeAer reported (format 6 packs the values to know).
nlohmann::json sizesJson(const Bake& bake, const EnhancementBytes& b, uint64_t file_bytes) {
  const double faces = bake.mesh.faceCount();
  return {
      {"values_per", bake.perVertex() ? "vertex" : "face"},
      {"bytes_per_face", double(b.shading) / faces},
      {"shading_bytes", b.shading},
      {"summary_bytes", b.summaries},
      {"enhancement_bytes_per_face", double(b.shading + b.summaries) / faces},
      {"file_bytes", file_bytes},
  };
}

void printParams(const BakeParams& p) {
  if (p.style == Style::kAdaptive) {
    const AdaptiveParams& a = p.adaptive;
    std::printf(
        "  parameters          style adaptive, zenith %g deg, base angle %g deg, levels at most "
        "%u, seed %" PRIu64 "\n",
        p.zenith_deg, p.hierarchy.base_angle_deg, p.hierarchy.levels, p.hierarchy.seed);
    std::printf(
        "                      base faces %u, top patches %u, key light (%g, %g, %g), up %s\n",
        p.hierarchy.span_base_faces, p.hierarchy.span_top_patches, p.key_light.x, p.key_light.y,
        p.key_light.z, upAxisText(p.up).c_str());
    std::printf(
        "                      tone floor %g, mid %g, contrast %g (top level %g), gain at most %g, "
        "detail lag %u\n",
        a.floor, a.mid, a.contrast, a.contrast_top, a.gain_max, a.detail_lag);
    return;
  }
  std::printf(
      "  parameters          style paper, zenith %g deg, base angle %g deg, level angle %g deg, "
      "smooth angle %g deg\n",
      p.zenith_deg, p.hierarchy.base_angle_deg, p.hierarchy.level_angle_deg,
      p.hierarchy.smooth_angle_deg);
  std::printf("                      levels %u, dominant fraction %g, seed %" PRIu64
              ", key light (%g, %g, %g), up %s, cast shadows %s, smooth rule %s\n",
              p.hierarchy.levels, p.hierarchy.dominant_fraction, p.hierarchy.seed, p.key_light.x,
              p.key_light.y, p.key_light.z, upAxisText(p.up).c_str(), p.cast_shadows ? "on" : "off",
              smoothRuleName(p.smooth_rule));
}

void printSizes(const Bake& bake, const EnhancementBytes& b, uint64_t file_bytes) {
  const double faces = bake.mesh.faceCount();
  std::printf("  file                %" PRIu64 " bytes (%.2f MB)\n", file_bytes, file_bytes / 1e6);
  std::printf("  shading             %" PRIu64
              " bytes (%.2f MB), %u levels per %s, %.2f bytes per face\n",
              b.shading, b.shading / 1e6, bake.levelCount(), bake.perVertex() ? "vertex" : "face",
              double(b.shading) / faces);
  std::printf("  summaries           %" PRIu64
              " bytes; shading and summaries %.2f bytes per face\n",
              b.summaries, double(b.shading + b.summaries) / faces);
}

void runBake(const BakeOptions& options) {
  app::checkOutput(options.output, {options.input});
  const BakeParams params = bakeParams(options.bake, bakeUp(options.up));
  if (isAerFile(options.input))
    throw Error(options.input + ": is already a baked .aer file; bake the mesh it came from");

  Stopwatch load_clock;
  LoadStats load_stats;
  Mesh loaded = app::loadMeshWarning(options.input, &load_stats, loadOptions(options.bake));
  requireSurface(loaded, options.input);  // issue 10: an all-degenerate mesh has nothing to bake
  const double load_s = load_clock.seconds();
  BakeTimings t;
  Bake bake = bakeWithProgress(std::move(loaded), params, &t);  // one copy of the mesh
  keepDem(bake, load_stats);
  const Mesh& mesh = bake.mesh;
  Stopwatch write_clock;
  uint64_t file_bytes = 0;
  EnhancementBytes stored;
  {
    Progress progress;
    const ProgressCallback report = progress.callback("writing " + options.output);
    file_bytes = writeAer(options.output, bake, report, &stored);
  }
  const double write_s = write_clock.seconds();

  nlohmann::json j;
  j["file"] = options.input;
  j["output"] = options.output;
  j["mesh"] = {{"vertices", mesh.vertexCount()}, {"faces", mesh.faceCount()}};
  j["params"] = paramsJson(params);
  j["bake"] = sizesJson(bake, stored, file_bytes);
  // total: everything bakeMesh does after loading (adjacency, geometry, hierarchy, lights,
  // shading, summaries); load and write are outside it.
  j["bake"]["seconds"] = {
      {"load", load_s},           {"adjacency", t.adjacency}, {"geometry", t.geometry},
      {"hierarchy", t.hierarchy}, {"lights", t.lights},       {"shading", t.shading},
      {"total", t.total},         {"write", write_s},
  };
  j["levels"] = levelsJson(bake);
  if (options.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s -> %s: %u vertices, %u faces, %u levels\n", options.input.c_str(),
              options.output.c_str(), mesh.vertexCount(), mesh.faceCount(), bake.levelCount());
  printLevelsTable(levelsJson(bake));
  printSizes(bake, stored, file_bytes);
  std::printf("  stage         seconds\n");
  const auto& s = j["bake"]["seconds"];
  for (const char* stage : {"load", "adjacency", "geometry", "hierarchy", "lights", "shading"})
    std::printf("  %-12s  %7.3f\n", stage, s[stage].get<double>());
  std::printf("  %-12s  %7.3f  (adjacency to shading, after loading)\n", "total",
              s["total"].get<double>());
  std::printf("  %-12s  %7.3f\n", "write", s["write"].get<double>());
}

// The version the file says it is (readAer has checked it is one this aer reads): a version 4
// file reads as a bake that would be written as 5 now.
uint32_t formatVersion(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  uint8_t header[12] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  uint32_t version = 0;
  for (int i = 0; i < 4; ++i) version |= static_cast<uint32_t>(header[8 + i]) << (8 * i);
  return version;
}

}  // namespace
}  // namespace bake_cmd

void printAerInfo(const std::string& path, bool json) {
  using namespace bake_cmd;
  Stopwatch clock;
  const Bake bake = readAer(path);
  const double read_s = clock.seconds();
  std::error_code ec;
  const uint64_t file_bytes = std::filesystem::file_size(path, ec);
  const EnhancementBytes stored = enhancementBytes(bake);  // as this aer would write it
  char hash[24];
  std::snprintf(hash, sizeof hash, "%016" PRIx64, bake.source_hash);

  nlohmann::json j;
  j["file"] = path;
  j["format_version"] = formatVersion(path);
  j["source_hash"] = hash;
  j["mesh"] = {
      {"vertices", bake.mesh.vertexCount()},
      {"faces", bake.mesh.faceCount()},
      {"has_feature_tags", !bake.mesh.face_feature.empty()},
      {"mean_face_area", bake.mean_face_area},
      {"bounding_sphere", {{"center", vec(bake.sphere.center)}, {"radius", bake.sphere.radius}}},
  };
  j["params"] = paramsJson(bake.params);
  if (bake.from_dem) j["dem"] = demJson(bake.dem);
  if (!bake.mesh.appearance.empty()) j["appearance"] = appearanceJson(bake.mesh.appearance);
  j["bake"] = sizesJson(bake, stored, file_bytes);
  j["levels"] = levelsJson(bake);
  j["seconds"] = {{"read", read_s}};
  if (json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s: aer bake, format version %u\n", path.c_str(), formatVersion(path));
  std::printf("  vertices            %u\n", bake.mesh.vertexCount());
  std::printf("  faces               %u\n", bake.mesh.faceCount());
  std::printf("  source hash         %s\n", hash);
  std::printf("  mean face area      %g\n", bake.mean_face_area);
  printAppearance(bake.mesh.appearance);
  std::printf("  bounding sphere     centre (%g, %g, %g), radius %g\n", bake.sphere.center.x,
              bake.sphere.center.y, bake.sphere.center.z, bake.sphere.radius);
  printParams(bake.params);
  if (bake.from_dem) printDem(bake.dem);
  printSizes(bake, stored, file_bytes);
  std::printf("  levels              %u\n", bake.levelCount());
  printLevelsTable(levelsJson(bake));
  std::printf("  read                %.3f s\n", read_s);
}

void registerBake(CLI::App& app) {
  using namespace bake_cmd;
  static BakeOptions o;
  CLI::App* sub = app.add_subcommand(
      "bake", "precompute hierarchy, lights and shading of a mesh into a .aer file");
  sub->add_option("mesh", o.input, "mesh file (PLY, OBJ, OFF, STL, glTF, ...)")->required();
  sub->add_option("-o,--output", o.output, "output .aer file")->required();
  addBakeOptions(sub, o.bake, BakeOptionSet::kAll);
  addUpOption(sub, o.up);
  sub->add_flag("--json", o.json, "print machine-readable JSON instead of the table");
  sub->callback([] { runBake(o); });
}

}  // namespace aer::cli
