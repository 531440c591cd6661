// aer debug-export MESH --level L | --smooth-regions -o out.ply: faces coloured by patch or smooth
// region, so the hierarchy can be inspected in any mesh viewer.
#include <cmath>
#include <cstdio>
#include <string>

#include "../common/load_mesh.hpp"
#include "../common/output_guard.hpp"
#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/error.hpp"
#include "aer/hierarchy.hpp"
#include "aer/io.hpp"
#include "commands.hpp"
#include "report.hpp"

namespace aer::cli {

// This file's own names: the aer binary is built from unity sources (CMakeLists.txt).
namespace debug_export_cmd {
namespace {
struct DebugExportOptions {
  std::string input, output = "patches.ply";
  uint32_t level = 1;
  bool smooth_regions = false;
  BakeCliOptions bake;  // --style and the hierarchy's options
};

// A well-spread colour per id (golden-ratio hue walk), bright enough to tell neighbours apart.
void idColour(uint32_t id, uint8_t* rgb) {
  const double h = std::fmod(0.1 + id * 0.618033988749895, 1.0) * 6.0;
  const double s = 0.55 + 0.35 * ((id * 2654435761u >> 8) % 3) / 2.0;
  const double v = 0.95 - 0.25 * ((id * 40503u >> 4) % 2);
  const int i = static_cast<int>(h);
  const double f = h - i, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (i % 6) {
    case 1:
      r = q, g = v, b = p;
      break;
    case 2:
      r = p, g = v, b = t;
      break;
    case 3:
      r = p, g = q, b = v;
      break;
    case 4:
      r = t, g = p, b = v;
      break;
    case 5:
      r = v, g = p, b = q;
      break;
    default:
      break;
  }
  rgb[0] = static_cast<uint8_t>(std::lround(255 * r));
  rgb[1] = static_cast<uint8_t>(std::lround(255 * g));
  rgb[2] = static_cast<uint8_t>(std::lround(255 * b));
}

void run(const DebugExportOptions& o) {
  app::checkOutput(o.output, {o.input});
  requirePlyName(o.output);
  const BakeParams params = bakeParams(o.bake, glm::vec3(0.0f, 0.0f, 1.0f));
  const Mesh mesh = app::loadMeshWarning(o.input, nullptr, loadOptions(o.bake));
  const FaceAdjacency adjacency = buildFaceAdjacency(mesh);
  const Geometry geometry = computeGeometry(mesh, adjacency);
  const Hierarchy h = buildHierarchy(mesh, geometry, adjacency, params.hierarchy);
  // Smooth regions (SPEC §2.5) are a property of the mesh; the adaptive style builds none.
  const SmoothRegions smooth =
      o.smooth_regions && h.smooth.count() == 0
          ? buildSmoothRegions(geometry, adjacency, params.hierarchy.smooth_angle_deg)
          : h.smooth;
  const std::vector<uint32_t>* ids = &smooth.face_region;
  uint32_t count = smooth.count();
  if (!o.smooth_regions) {
    if (o.level < 1 || o.level > h.levels.size())
      throw Error(o.input + ": level " + std::to_string(o.level) +
                  " does not exist (the hierarchy has " + std::to_string(h.levels.size()) +
                  " levels)");
    ids = &h.levels[o.level - 1].face_patch;
    count = h.levels[o.level - 1].patchCount();
  }
  std::vector<uint8_t> rgb(3 * static_cast<size_t>(mesh.faceCount()));
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) idColour((*ids)[f], &rgb[3 * f]);
  writePly(o.output, mesh, rgb);
  std::printf("%s: %u faces, %u %s\n", o.output.c_str(), mesh.faceCount(), count,
              o.smooth_regions ? "smooth regions" : "patches");
}
}  // namespace
}  // namespace debug_export_cmd

void registerDebugExport(CLI::App& app) {
  using namespace debug_export_cmd;
  static DebugExportOptions o;
  CLI::App* sub = app.add_subcommand(
      "debug-export", "write the mesh with faces coloured by patch or smooth region");
  sub->add_option("mesh", o.input, "mesh file")->required();
  sub->add_option("-o,--output", o.output, "output PLY with per-face red/green/blue")
      ->capture_default_str();
  sub->add_option("--level", o.level, "hierarchy level to colour, 1 = base patches")
      ->capture_default_str();
  sub->add_flag("--smooth-regions", o.smooth_regions, "colour smooth regions instead of patches");
  addBakeOptions(sub, o.bake, BakeOptionSet::kHierarchy);
  sub->callback([] { run(o); });
}

}  // namespace aer::cli
