// aer export MESH|FILE.aer -o shaded.ply: one frame of aer (SPEC §5) baked into the colours of a
// PLY, so that the enhanced shading can be looked at in any mesh viewer (MeshLab, Blender, ...).
//
// The frame is the one `aer render` draws for the same camera and --size: the weights come from
// the on-screen sizes at that camera and window, so the colours hold for that viewpoint's scale
// (the baked levels themselves do not depend on the view; only the blend and the view light do).
// Face colours by default (the paper's per-face shading, faithful to its shadows); --colours
// vertex for viewers that only read vertex colours (smoother, shadows blur over one ring).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "../common/cli_checks.hpp"
#include "../common/output_guard.hpp"
#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/io.hpp"
#include "aer/weights.hpp"
#include "commands.hpp"
#include "method_options.hpp"
#include "report.hpp"

namespace aer::cli {

namespace {

struct ExportOptions {
  std::string input;
  std::string output;
  float azimuth = 30.0f, elevation = 30.0f, distance = 0.0f, fov = 40.0f;  // distance 0: frame it
  std::string camera;
  std::string size = "1024x1024";
  std::string albedo = "1,1,1";
  std::string colours = "face";
  WeightOptions weights;
  BakeCliOptions bake;  // mesh input: --style and the shading's options
  std::string up;       // "": the .aer's, else z (report.hpp viewUp)
  std::string projection = "perspective";
  bool json = false;
};

void run(const ExportOptions& o) {
  app::refuseOverwritingInputs(o.output, {o.input, o.camera});
  requirePlyName(o.output);
  ColourAt at = ColourAt::kFace;
  if (o.colours == "vertex") {
    at = ColourAt::kVertex;
  } else if (o.colours != "face") {
    throw Error("--colours: \"" + o.colours + "\" is not face or vertex");
  }
  uint32_t width = 0, height = 0;
  parseSizeText(o.size, "--size", width, height);
  const glm::vec3 albedo = parseColourList(o.albedo, "--albedo");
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
  const std::vector<uint8_t> rgb =
      frameColours(bake, weights, camera, height, albedo, at, weight_params);
  if (at == ColourAt::kFace) {
    writePly(o.output, bake.mesh, rgb);
  } else {
    writePly(o.output, bake.mesh, {}, rgb);
  }

  if (o.json) {
    nlohmann::json j;
    j["output"] = o.output;
    addInputJson(j, o.input, from_aer, bake);
    j["vertices"] = bake.mesh.vertexCount();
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

void registerExport(CLI::App& app) {
  static ExportOptions o;
  CLI::App* sub = app.add_subcommand(
      "export",
      "write the mesh with one frame of aer's shading baked into PLY colours, for other viewers");
  sub->add_option("input", o.input, "mesh file (baked on the fly) or .aer file")->required();
  sub->add_option("-o,--output", o.output,
                  "output PLY (binary, with red/green/blue per face or vertex)")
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
  sub->add_option("--albedo", o.albedo, "r,g,b (or one grey) in [0, 1]")->capture_default_str();
  sub->add_option("--colours", o.colours,
                  "face (the baked per-face shading) | vertex (smoothed, for viewers that need it)")
      ->capture_default_str();
  addWeightOptions(sub, o.weights);
  addBakeOptions(sub, o.bake, BakeOptionSet::kShading);
  addUpOption(sub, o.up);
  addProjectionOption(sub, o.projection);
  sub->add_flag("--json", o.json, "print weights, blend, projected areas and the camera as JSON");
  camera->excludes(distance);
  sub->callback([] { run(o); });
}

}  // namespace aer::cli
