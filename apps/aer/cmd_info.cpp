// aer info FILE: what a mesh (or later a .aer file) holds.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "../common/load_mesh.hpp"
#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/error.hpp"
#include "aer/hierarchy.hpp"
#include "aer/io.hpp"
#include "aer/mesh.hpp"
#include "commands.hpp"
#include "report.hpp"

namespace aer::cli {

// This file's own names: the aer binary is built from unity sources (CMakeLists.txt).
namespace info_cmd {
namespace {
struct InfoOptions {
  std::string input;
  bool json = false;
  std::string check_source;  // mesh the .aer must have been baked from (report.hpp checkSource)
  BakeCliOptions bake;       // --style and the hierarchy's options
};

nlohmann::json vec(glm::vec3 v) {
  return {v.x, v.y, v.z};
}

void run(const InfoOptions& o) {
  // A .aer file is recognised by its magic, not its extension (cmd_bake.cpp prints it).
  if (isAerFile(o.input)) {
    refuseBakeOptions(o.bake, o.input);
    // --check-source first, so a stale file prints nothing but the error (issue 10).
    if (!o.check_source.empty()) checkSource(readAer(o.input), o.input, o.check_source);
    printAerInfo(o.input, o.json);
    if (!o.check_source.empty() && !o.json)
      std::printf("  source              up to date with %s\n", o.check_source.c_str());
    return;
  }
  if (!o.check_source.empty()) {
    throw Error("--check-source: " + o.input + " is a mesh, not a .aer file");
  }
  const BakeParams params = bakeParams(o.bake, glm::vec3(0.0f, 0.0f, 1.0f));
  Stopwatch load_clock;
  LoadStats load_stats;
  const Mesh mesh = app::loadMeshWarning(o.input, &load_stats, loadOptions(o.bake));
  const double load_s = load_clock.seconds();
  Stopwatch adjacency_clock;
  const FaceAdjacency adjacency = buildFaceAdjacency(mesh);
  const double adjacency_s = adjacency_clock.seconds();
  const Geometry geometry = computeGeometry(mesh, adjacency);
  const Components components = connectedComponents(adjacency);
  const BoundingBox box = boundingBox(mesh);
  const BoundingSphere sphere = boundingSphere(mesh);
  // A DEM bakes on its grid in the adaptive style (SPEC §10, docs/terrain.md): its levels are
  // scales in metres, not a hierarchy.
  const bool grid_levels = mesh.grid.present() && params.style == Style::kAdaptive;
  Stopwatch hierarchy_clock;
  const Hierarchy hierarchy =
      grid_levels ? Hierarchy{} : buildHierarchy(mesh, geometry, adjacency, params.hierarchy);
  const double hierarchy_s = hierarchy_clock.seconds();
  // SPEC §2.5, a property of the mesh whatever the style (the adaptive style does not use them).
  const SmoothRegions smooth =
      hierarchy.smooth.count() > 0
          ? hierarchy.smooth
          : buildSmoothRegions(geometry, adjacency, params.hierarchy.smooth_angle_deg);
  uint32_t largest_region = 0;
  for (uint32_t size : smooth.region_size) largest_region = std::max(largest_region, size);

  nlohmann::json j;
  j["file"] = o.input;
  j["mesh"] = {
      {"vertices", mesh.vertexCount()},
      {"faces", mesh.faceCount()},
      {"edges", adjacency.edge_count},
      {"components", components.count},
      {"boundary_edges", adjacency.boundary_edges},
      {"non_manifold_edges", adjacency.non_manifold_edges},
      {"degenerate_faces", geometry.degenerate_count},
      {"has_feature_tags", !mesh.face_feature.empty()},
      {"bounding_box", {{"min", vec(box.min)}, {"max", vec(box.max)}}},
      {"bounding_sphere", {{"center", vec(sphere.center)}, {"radius", sphere.radius}}},
  };
  if (load_stats.is_dem) j["dem"] = demJson(load_stats.dem);
  if (!mesh.appearance.empty()) j["appearance"] = appearanceJson(mesh.appearance);
  if (grid_levels) {
    const double cell = std::sqrt(std::fabs(mesh.grid.step_x * mesh.grid.step_y));
    nlohmann::json levels = nlohmann::json::array();
    const std::vector<double> sigma = gridLevelSigmas(mesh.grid, params.hierarchy);
    for (size_t l = 0; l < sigma.size(); ++l)
      levels.push_back({{"level", l + 1}, {"sigma_m", sigma[l]}, {"sigma_cells", sigma[l] / cell}});
    j["grid_levels"] = levels;
    j["tile_overlap"] = gridOverlapCells(mesh.grid, params.hierarchy);
  } else {
    j["levels"] = levelsJson(hierarchy, mesh.faceCount());
  }
  j["style"] = styleName(params.style);
  j["smooth_regions"] = {
      {"count", smooth.count()},
      {"largest_faces", largest_region},
      {"largest_fraction", static_cast<double>(largest_region) / mesh.faceCount()}};
  j["seconds"] = {{"load", load_s}, {"adjacency", adjacency_s}, {"hierarchy", hierarchy_s}};
  if (o.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s\n", o.input.c_str());
  if (load_stats.is_dem) printDem(load_stats.dem);
  std::printf("  vertices            %u\n", mesh.vertexCount());
  std::printf("  faces               %u\n", mesh.faceCount());
  std::printf("  edges               %u\n", adjacency.edge_count);
  std::printf("  components          %u\n", components.count);
  std::printf("  boundary edges      %u\n", adjacency.boundary_edges);
  std::printf("  non-manifold edges  %u\n", adjacency.non_manifold_edges);
  std::printf("  degenerate faces    %u\n", geometry.degenerate_count);
  printAppearance(mesh.appearance);
  std::printf("  bounding box        (%g, %g, %g) - (%g, %g, %g)\n", box.min.x, box.min.y,
              box.min.z, box.max.x, box.max.y, box.max.z);
  std::printf("  bounding sphere     centre (%g, %g, %g), radius %g\n", sphere.center.x,
              sphere.center.y, sphere.center.z, sphere.radius);
  std::printf("  smooth regions      %u (largest %.1f%% of faces)\n", smooth.count(),
              100.0 * largest_region / mesh.faceCount());
  std::printf("  load                %.3f s (adjacency %.3f s, hierarchy %.3f s)\n", load_s,
              adjacency_s, hierarchy_s);
  if (grid_levels) {
    std::printf("  levels (adaptive style on the DEM's grid, SPEC §10)\n");
    std::printf("  level  sigma (m)  sigma (cells)\n");
    for (const auto& l : j["grid_levels"])
      std::printf("  %-5d  %9.4g  %13.4g\n", l["level"].get<int>(), l["sigma_m"].get<double>(),
                  l["sigma_cells"].get<double>());
    std::printf("  aer map --tile overlap  %u cells\n", j["tile_overlap"].get<uint32_t>());
    return;
  }
  std::printf("  hierarchy (%s style, SPEC %s)\n", styleName(params.style),
              params.style == Style::kPaper ? "§2" : "§8.1");
  printLevelsTable(j["levels"]);
}
}  // namespace
}  // namespace info_cmd

void registerInfo(CLI::App& app) {
  using namespace info_cmd;
  static InfoOptions o;
  CLI::App* sub = app.add_subcommand("info", "counts, topology, bounds and timings of a mesh");
  sub->add_option("file", o.input, "mesh file (PLY, OBJ, OFF, STL, glTF, ...) or .aer file")
      ->required();
  sub->add_flag("--json", o.json, "print machine-readable JSON");
  sub->add_option("--check-source", o.check_source,
                  "with a .aer file: fail unless it was baked from this mesh (not stale)");
  addBakeOptions(sub, o.bake, BakeOptionSet::kHierarchy);
  sub->callback([] { run(o); });
}

}  // namespace aer::cli
