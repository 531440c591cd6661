// aer export MESH|FILE.aer -o shaded.ply: one frame of aer (SPEC §5) baked into the colours of a
// PLY, so that the enhanced shading can be looked at in any mesh viewer (MeshLab, Blender, ...).
// -o model.glb / view.html: the bake itself for the web (gltf.hpp): a glTF binary that any glTF
// viewer shows as the plain mesh and aer's web viewer (web/) shades, or that viewer and the model
// in one HTML page. The camera options then set the page's first view.
//
// The frame is the one `aer render` draws for the same camera and --size: the weights come from
// the on-screen sizes at that camera and window, so the colours hold for that viewpoint's scale
// (the baked levels themselves do not depend on the view; only the blend and the view light do).
// Face colours by default (the paper's per-face shading, faithful to its shadows); --colours
// vertex for viewers that only read vertex colours (smoother, shadows blur over one ring).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "../common/cli_checks.hpp"
#include "../common/output_guard.hpp"
#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/gltf.hpp"
#include "aer/io.hpp"
#include "aer/weights.hpp"
#include "commands.hpp"
#include "method_options.hpp"
#include "report.hpp"

namespace aer::cli {

// This file's own names: the aer binary is built from unity sources (CMakeLists.txt).
namespace export_cmd {
namespace {

struct ExportOptions {
  std::string input;
  std::string output;
  float azimuth = 30.0f, elevation = 30.0f, distance = 0.0f, fov = 40.0f;  // distance 0: frame it
  std::string camera;
  std::string size = "1024x1024";
  ColourOptions colour;  // --albedo, --no-colour (SPEC §11)
  std::string colours = "face";
  std::string background = "0.08,0.08,0.08";
  bool no_compress = false;
  WeightOptions weights;
  BakeCliOptions bake;  // mesh input: --style and the shading's options
  std::string up;       // "": the .aer's, else z (report.hpp viewUp)
  std::string projection = "perspective";
  bool json = false;
};

// What every export's --json starts with.
nlohmann::json exportJson(const ExportOptions& o, bool from_aer, const Bake& bake) {
  nlohmann::json j;
  j["output"] = o.output;
  addInputJson(j, o.input, from_aer, bake);
  j["vertices"] = bake.mesh.vertexCount();
  return j;
}

enum class Output { kPly, kGlb, kHtml };

Output outputKind(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".ply") return Output::kPly;
  if (ext == ".glb") return Output::kGlb;
  if (ext == ".html" || ext == ".htm") return Output::kHtml;
  throw Error(path +
              ": aer export writes .ply (colours), .glb (glTF) or .html (web viewer), not '" + ext +
              "'");
}

// -o model.glb | view.html: the bake for the web, the page's first view from the camera options.
void runWeb(const ExportOptions& o, Output kind, const CLI::App& sub) {
  for (const char* ply_only : {"--colours", "--size"})
    if (sub.count(ply_only) > 0)
      throw Error(std::string(ply_only) +
                  " applies to a PLY output; the web viewer measures its own window");
  WebExportParams params;
  params.compress = !o.no_compress;
  params.weights = weightParams(o.weights);
  RenderParams colour_params;
  applyColourOptions(o.colour, colour_params);
  params.albedo = colour_params.albedo;
  params.colour = colour_params.colour;
  params.background = parseColourList(o.background, "--background");
  const glm::vec3 up = bakeUp(o.up);
  if (!o.camera.empty()) params.camera = loadCameraPose(o.camera);
  Stopwatch clock;
  const bool from_aer = isAerFile(o.input);
  const Bake bake = loadOrBake(o.input, o.bake, up);
  const double load_s = clock.seconds();
  params.home = {.azimuth_deg = o.azimuth,
                 .elevation_deg = o.elevation,
                 .distance = o.distance,
                 .fov_deg = o.fov,
                 .up = viewUp(o.up, bake),
                 .projection = app::parseOption("--projection", o.projection, parseProjection)};
  params.name = std::filesystem::path(o.input).stem().string();
  const size_t glb_bytes = writeWebExport(o.output, bake, params);
  const uint64_t bytes = std::filesystem::file_size(o.output);
  const uint32_t faces = bake.mesh.faceCount();
  const double per_face = double(glb_bytes) / double(std::max<uint32_t>(faces, 1));
  if (o.json) {
    nlohmann::json j = exportJson(o, from_aer, bake);
    j["compressed"] = params.compress;
    j["bytes"] = bytes;
    j["glb_bytes"] = glb_bytes;
    j["glb_bytes_per_face"] = per_face;
    j["seconds"] = {{"load", load_s}, {"total", clock.seconds()}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s: %u faces, %s, %.1f MB (glTF %.2f bytes per face)\n", o.output.c_str(), faces,
              kind == Output::kGlb ? (params.compress ? "glTF binary, meshopt-compressed"
                                                      : "glTF binary, uncompressed")
                                   : "web viewer",
              double(bytes) / 1e6, per_face);
}

void run(const ExportOptions& o, const CLI::App& sub) {
  app::checkOutput(o.output, {o.input, o.camera});
  const Output kind = outputKind(o.output);
  if (kind != Output::kPly) {
    runWeb(o, kind, sub);
    return;
  }
  if (o.no_compress) throw Error("--no-compress applies to a .glb or .html output");
  ColourAt at = ColourAt::kFace;
  if (o.colours == "vertex") {
    at = ColourAt::kVertex;
  } else if (o.colours != "face") {
    throw Error("--colours: \"" + o.colours + "\" is not face or vertex");
  }
  uint32_t width = 0, height = 0;
  parseSizeText(o.size, "--size", width, height);
  RenderParams colour_params;
  applyColourOptions(o.colour, colour_params);
  const glm::vec3 albedo = colour_params.albedo;
  const WeightParams weight_params = weightParams(o.weights);
  const glm::vec3 up = bakeUp(o.up);
  // The camera file first: a bad one fails before any baking.
  CameraPose pose;
  if (!o.camera.empty()) pose = loadCameraPose(o.camera);

  Stopwatch clock;
  const bool from_aer = isAerFile(o.input);
  const Bake bake = loadOrBake(o.input, o.bake, up);
  const double load_s = clock.seconds();
  if (o.camera.empty()) {
    pose =
        orbitPose(bake.sphere,
                  {.azimuth_deg = o.azimuth,
                   .elevation_deg = o.elevation,
                   .distance = orbitDistance(o.distance, o.fov, width, height),
                   .fov_deg = o.fov,
                   .up = viewUp(o.up, bake),
                   .projection = app::parseOption("--projection", o.projection, parseProjection)});
  }
  const Camera camera = makeCamera(pose, bake.sphere);
  const FrameWeights weights = computeFrameWeights(bake, camera, width, height, weight_params);
  std::vector<uint8_t> rgb = frameColours(bake, weights, camera, height, albedo, at, weight_params);
  if (colour_params.colour && !bake.mesh.appearance.empty()) {
    // SPEC §11: the shading times the surface's own colour, per face or vertex as the PLY holds
    // it (a texture sampled at the corners and averaged: a PLY has no texture).
    const std::vector<uint8_t> surface = appearanceColours(bake.mesh, at == ColourAt::kVertex);
    for (size_t i = 0; i < rgb.size(); ++i)
      rgb[i] = uint8_t((uint32_t(rgb[i]) * surface[i] + 127) / 255);
  }
  if (at == ColourAt::kFace) {
    writePly(o.output, bake.mesh, rgb);
  } else {
    writePly(o.output, bake.mesh, {}, rgb);
  }

  if (o.json) {
    nlohmann::json j = exportJson(o, from_aer, bake);
    j["colours"] = o.colours;
    j["size"] = {width, height};
    j["camera"] = nlohmann::json::parse(cameraPoseToJson(pose));
    j["weight_scale"] = o.weights.scale;
    j["view_floor"] = o.weights.view_floor;
    addFrameWeightsJson(j, weights);
    j["seconds"] = {{"load", load_s}, {"total", clock.seconds()}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s: %u faces, %s colours; blend", o.output.c_str(), bake.mesh.faceCount(),
              o.colours.c_str());
  for (size_t l = 0; l < weights.level_blend.size(); ++l)
    std::printf(" level%zu %.2f", l + 1, double(weights.level_blend[l]));
  std::printf(" view %.2f\n", double(weights.view_blend));
}

}  // namespace
}  // namespace export_cmd

void registerExport(CLI::App& app) {
  using namespace export_cmd;
  static ExportOptions o;
  CLI::App* sub = app.add_subcommand(
      "export",
      "write one frame of aer's shading into PLY colours, or the bake as glTF (.glb) or a web "
      "viewer (.html)");
  sub->add_option("input", o.input, "mesh file (baked on the fly) or .aer file")->required();
  sub->add_option("-o,--output", o.output,
                  "output: .ply (colours of one frame), .glb (glTF 2.0 with aer's bake) or .html "
                  "(self-contained WebGL2 viewer)")
      ->required();
  addOrbitOptions(sub, o.azimuth, o.elevation, o.fov);
  auto* distance =
      sub->add_option("--distance", o.distance,
                      "eye to sphere centre, in bounding-sphere radii (default: the whole "
                      "model in view at --size)")
          ->check(app::positiveNumber());
  auto* camera = sub->add_option("--camera", o.camera,
                                 "camera JSON {eye, target, up, fov_deg} instead of the orbit");
  sub->add_option("--size", o.size,
                  "WIDTHxHEIGHT of the window the weights are measured in (eq. 2's S_c)")
      ->capture_default_str();
  addColourOptions(sub, o.colour);
  sub->add_option("--colours", o.colours,
                  "face (the baked per-face shading) | vertex (smoothed, for viewers that need it)")
      ->capture_default_str();
  addWeightOptions(sub, o.weights);
  addBakeOptions(sub, o.bake, BakeOptionSet::kShading);
  addUpOption(sub, o.up);
  addProjectionOption(sub, o.projection);
  sub->add_option("--background", o.background, "r,g,b (or one grey) in [0, 1]; .glb and .html")
      ->capture_default_str();
  sub->add_flag("--no-compress", o.no_compress,
                ".glb and .html: float attributes, no KHR_mesh_quantization or "
                "EXT_meshopt_compression (for tools that lack them)");
  sub->add_flag("--json", o.json, "print weights, blend, projected areas and the camera as JSON");
  camera->excludes(distance);
  sub->callback([sub] { run(o, *sub); });
}

}  // namespace aer::cli
