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

// SPEC §10: what the raster was and how it became the mesh.
nlohmann::json demJson(const DemInfo& d) {
  const double* g = d.geotransform;
  return {
      {"driver", d.driver},
      {"data_type", d.data_type},
      {"crs", d.crs},
      {"crs_authority", d.crs_authority},
      {"geographic", d.geographic},
      {"size", {d.width, d.height}},
      {"geotransform", {g[0], g[1], g[2], g[3], g[4], g[5]}},
      {"cell_m", {d.cell_x_m, d.cell_y_m}},
      {"extent",
       {{"min", {std::min(g[0], g[0] + d.width * g[1]), std::min(g[3], g[3] + d.height * g[5])}},
        {"max", {std::max(g[0], g[0] + d.width * g[1]), std::max(g[3], g[3] + d.height * g[5])}}}},
      {"origin", {d.origin_x, d.origin_y}},
      {"nodata", d.has_nodata ? nlohmann::json(d.nodata) : nlohmann::json(nullptr)},
      {"nodata_share", d.nodataShare()},
      {"valid_cells", d.valid_cells},
      {"height_range", {d.min_z, d.max_z}},
      {"z_scale", d.z_scale}};
}

void printDem(const DemInfo& d) {
  const double* g = d.geotransform;
  std::printf("  DEM (SPEC §10)      %s, %u x %u cells of %s\n", d.driver.c_str(), d.width,
              d.height, d.data_type.c_str());
  std::printf("  CRS                 %s%s%s%s\n", d.crs.empty() ? "none" : d.crs.c_str(),
              d.crs_authority.empty() ? "" : " (", d.crs_authority.c_str(),
              d.crs_authority.empty() ? "" : ")");
  if (d.geographic || d.linear_unit_m != 1.0)
    std::printf("  cell                %g x %g %s (%.3f x %.3f m%s)\n", std::fabs(g[1]),
                std::fabs(g[5]), d.geographic ? "degrees" : "CRS units", d.cell_x_m, d.cell_y_m,
                d.geographic ? " at the centre, on its tangent plane" : "");
  else
    std::printf("  cell                %g x %g m\n", d.cell_x_m, d.cell_y_m);
  std::printf("  extent              x %.10g to %.10g, y %.10g to %.10g\n",
              std::min(g[0], g[0] + d.width * g[1]), std::max(g[0], g[0] + d.width * g[1]),
              std::min(g[3], g[3] + d.height * g[5]), std::max(g[3], g[3] + d.height * g[5]));
  std::printf("  mesh origin         (%.10g, %.10g) in the CRS, x east, y north, z up\n",
              d.origin_x, d.origin_y);
  if (d.has_nodata)
    std::printf("  nodata              %.10g, %.2f%% of the cells left out\n", d.nodata,
                100.0 * d.nodataShare());
  else
    std::printf("  nodata              none set, %.2f%% of the cells NaN\n",
                100.0 * d.nodataShare());
  std::printf("  heights             %.10g to %.10g, times %g\n", d.min_z, d.max_z, d.z_scale);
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
  Stopwatch hierarchy_clock;
  const Hierarchy hierarchy = buildHierarchy(mesh, geometry, adjacency, params.hierarchy);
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
  j["levels"] = levelsJson(hierarchy, mesh.faceCount());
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
  std::printf("  bounding box        (%g, %g, %g) - (%g, %g, %g)\n", box.min.x, box.min.y,
              box.min.z, box.max.x, box.max.y, box.max.z);
  std::printf("  bounding sphere     centre (%g, %g, %g), radius %g\n", sphere.center.x,
              sphere.center.y, sphere.center.z, sphere.radius);
  std::printf("  smooth regions      %u (largest %.1f%% of faces)\n", smooth.count(),
              100.0 * largest_region / mesh.faceCount());
  std::printf("  load                %.3f s (adjacency %.3f s, hierarchy %.3f s)\n", load_s,
              adjacency_s, hierarchy_s);
  std::printf("  hierarchy (%s style, SPEC %s)\n", styleName(params.style),
              params.style == Style::kPaper ? "§2" : "§8.1");
  printLevelsTable(j["levels"]);
}
}  // namespace

void registerInfo(CLI::App& app) {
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
