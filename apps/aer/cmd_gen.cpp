// aer gen terrain|relief-sphere: the deterministic test models.
#include <cstdio>
#include <string>

#include "../common/cli_checks.hpp"
#include "../common/output_guard.hpp"
#include "aer/generate.hpp"
#include "aer/io.hpp"
#include "commands.hpp"

namespace aer::cli {

// This file's own names: the aer binary is built from unity sources (CMakeLists.txt).
namespace gen_cmd {
namespace {
struct GenOptions {
  std::string output;
  uint32_t faces = 0;
  uint32_t seed = 0;
};

// The face range is the library's (generate.hpp); the 2% holds from exact_from faces up.
void addCommon(CLI::App* sub, GenOptions& o, const std::string& default_output,
               uint32_t default_faces, uint32_t min_faces, uint32_t exact_from) {
  o.output = default_output;
  o.faces = default_faces;
  sub->add_option("-o,--output", o.output, "output binary PLY (with a per-face `feature` property)")
      ->capture_default_str();
  sub->add_option("--faces", o.faces,
                  "approximate face count, " + std::to_string(min_faces) + " to " +
                      std::to_string(kMaxGeneratedFaces) + " (within 2% from " +
                      std::to_string(exact_from) + ")")
      ->capture_default_str()
      ->check(app::numberIn(min_faces, kMaxGeneratedFaces));
  sub->add_option("--seed", o.seed, "placement of the features")->capture_default_str();
}

void report(const std::string& path, const Mesh& mesh) {
  std::printf("%s: %u vertices, %u faces\n", path.c_str(), mesh.vertexCount(), mesh.faceCount());
}
}  // namespace
}  // namespace gen_cmd

void registerGen(CLI::App& app) {
  using namespace gen_cmd;
  CLI::App* gen = app.add_subcommand("gen", "generate a test model with features at three scales");
  gen->require_subcommand(1);

  static GenOptions terrain;
  CLI::App* t = gen->add_subcommand("terrain", "height field: ridges and valleys, hills, bumps");
  addCommon(t, terrain, "terrain.ply", TerrainParams{}.faces, kMinTerrainFaces, 1250);
  t->callback([] {
    requirePlyName(terrain.output);
    app::checkOutput(terrain.output, {});
    const Mesh mesh = generateTerrain({.faces = terrain.faces, .seed = terrain.seed});
    writePly(terrain.output, mesh);
    report(terrain.output, mesh);
  });

  static GenOptions relief;
  CLI::App* r =
      gen->add_subcommand("relief-sphere", "sphere with a groove, dents and embossed shapes");
  addCommon(r, relief, "relief.ply", ReliefSphereParams{}.faces, kMinReliefSphereFaces, 4000);
  r->callback([] {
    requirePlyName(relief.output);
    app::checkOutput(relief.output, {});
    const Mesh mesh = generateReliefSphere({.faces = relief.faces, .seed = relief.seed});
    writePly(relief.output, mesh);
    report(relief.output, mesh);
  });
}

}  // namespace aer::cli
