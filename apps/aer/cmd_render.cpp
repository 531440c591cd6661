// aer render MESH|FILE.aer -o out.png: one image (or one per --distances entry) of a method.
//
// A mesh path is baked on the fly with the default BakeParams (the key light of --up), giving
// the same image as `aer bake` (same --up) then `aer render` of the .aer; a .aer file (recognised
// by its magic bytes, not its extension) is read as it is. With --distances D1,D2,... the output
// name gets
// "-d<D>" before its extension (out.png -> out-d1.5.png, out-d3.png). frame_ms is the median over
// a few frames of draw + glFinish (after one warm-up frame), without the read-back.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "../common/cli_checks.hpp"
#include "../common/load_mesh.hpp"
#include "../common/output_guard.hpp"
#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/image.hpp"
#include "aer/io.hpp"
#include "aer/render.hpp"
#include "aer/weights.hpp"
#include "commands.hpp"
#include "method_options.hpp"
#include "report.hpp"

namespace aer::cli {

// This file's own names: the aer binary is built from unity sources (CMakeLists.txt).
namespace render_cmd {
namespace {

struct RenderOptions {
  std::string input;
  std::string output;
  std::string method = "aer";
  float azimuth = 30.0f, elevation = 30.0f, distance = 0.0f, fov = 40.0f;  // distance 0: frame it
  std::vector<float> distances;
  std::string size = "1024x1024";
  std::string camera;
  std::string save_camera;
  std::string check_source;  // mesh the .aer must have been baked from (report.hpp checkSource)
  ColourOptions colour;      // --albedo, --no-colour (SPEC §11)
  std::string background = "0.08,0.08,0.08";
  WeightOptions weights;
  BakeCliOptions bake;  // mesh input: --style and the shading's options
  std::string up;       // "": the .aer's, else z (report.hpp viewUp)
  std::string projection = "perspective";
  bool projection_given = false;  // --projection on the command line (it then applies to --camera)
  uint32_t ssaa = 1;
  uint32_t frames = 5;
  bool json = false;
  MethodOptions methods;  // --es-*, --rs-* (method_options.hpp)
};

std::string formatNumber(float v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", double(v));
  return buffer;
}

// out.png, 1.5 -> out-d1.5.png
std::string distanceOutput(const std::string& output, float distance) {
  const std::filesystem::path p(output);
  const std::string name =
      p.stem().string() + "-d" + formatNumber(distance) + p.extension().string();
  return (p.parent_path() / name).string();
}

nlohmann::json vec(glm::vec3 v) {
  return {v.x, v.y, v.z};
}

void run(const RenderOptions& o) {
  RenderParams params;
  params.method = parseMethod(o.method);
  parseSizeText(o.size, "--size", params.width, params.height);
  params.ssaa = o.ssaa;
  applyColourOptions(o.colour, params);
  params.background = parseColourList(o.background, "--background");
  params.weights = weightParams(o.weights);
  const glm::vec3 bake_up = bakeUp(o.up);
  applyMethodOptions(o.methods, params);
  if (uint64_t(params.width) * o.ssaa > 16384 || uint64_t(params.height) * o.ssaa > 16384) {
    throw Error("--ssaa " + std::to_string(o.ssaa) +
                " makes the render larger than 16384 pixels per side");
  }

  {
    const std::vector<std::string> inputs{o.input, o.camera, o.check_source};
    app::checkOutput(o.save_camera, inputs);
    if (o.distances.empty()) app::checkOutput(o.output, inputs);
    for (float d : o.distances) app::checkOutput(distanceOutput(o.output, d), inputs);
  }
  imageFormatFor(o.output);  // before any work: PNG or JPEG
  // Input: a .aer file as it is, anything else baked now.
  Stopwatch load_clock;
  Bake bake;
  double bake_s = 0.0;
  const bool from_aer = isAerFile(o.input);
  if (!o.check_source.empty() && !from_aer) {
    throw Error("--check-source: " + o.input + " is a mesh, not a .aer file");
  }
  if (from_aer) {
    refuseBakeOptions(o.bake, o.input);
    bake = readAer(o.input);
    if (!o.check_source.empty()) checkSource(bake, o.input, o.check_source);
  } else {
    const BakeParams bake_params = bakeParams(o.bake, bake_up);
    Mesh mesh = app::loadMeshWarning(o.input, nullptr, loadOptions(o.bake));
    requireSurface(mesh, o.input);  // issue 10: nothing to frame (a single point has no extent)
    Stopwatch bake_clock;
    // The same Bake as `aer bake --up` writes: same images.
    bake = bakeWithProgress(std::move(mesh), bake_params);
    bake_s = bake_clock.seconds();
  }
  const double load_s = load_clock.seconds();

  // Cameras: a camera file, or the orbit at each distance.
  struct Frame {
    std::string output;
    CameraPose pose;
    float distance = 0.0f;  // radii; 0 for a camera file
  };
  std::vector<Frame> frames;
  if (!o.camera.empty()) {
    bool says_projection = false;
    CameraPose pose = loadCameraPose(o.camera, &says_projection);
    // --projection applies to a camera file that does not name its own.
    if (o.projection_given) {
      const Projection projection = app::parseOption("--projection", o.projection, parseProjection);
      if (says_projection && projection != pose.projection)
        throw Error("--projection " + o.projection + ": " + o.camera + " names its projection (" +
                    projectionName(pose.projection) + ")");
      pose = withProjection(pose, projection);
    }
    frames.push_back({o.output, pose, 0.0f});
  } else {
    const float distance = orbitDistance(o.distance, o.fov, params.width, params.height);
    OrbitParams orbit{
        .azimuth_deg = o.azimuth,
        .elevation_deg = o.elevation,
        .distance = distance,
        .fov_deg = o.fov,
        .up = viewUp(o.up, bake),
        .projection = app::parseOption("--projection", o.projection, parseProjection)};
    if (o.distances.empty()) {
      frames.push_back({o.output, orbitPose(bake.sphere, orbit), distance});
    } else {
      for (float d : o.distances) {
        orbit.distance = d;
        frames.push_back({distanceOutput(o.output, d), orbitPose(bake.sphere, orbit), d});
      }
    }
  }

  auto context = createHeadlessContext();
  Renderer renderer(*context);
  renderer.upload(bake);
  // The method's own precompute (exaggerated: smoothed normals), never part of the .aer.
  MethodPrecompute precompute;
  {
    Progress progress;
    precompute = prepareMethod(renderer, bake, params.method, params.exaggerated, false,
                               progress.callback("exaggerated shading precompute"));
  }
  if (!o.json && precompute.bytes > 0) {
    std::printf("%s precompute: %.2f s, %.2f MB\n", methodName(params.method), precompute.seconds,
                double(precompute.bytes) / 1e6);
  }

  nlohmann::json out_frames = nlohmann::json::array();
  for (const Frame& frame : frames) {
    const Camera camera = makeCamera(frame.pose, bake.sphere);
    renderer.draw(camera, params);  // warm-up: shader compilation, buffer residency
    renderer.finish();
    std::vector<double> ms;
    FrameWeights weights;
    for (uint32_t i = 0; i < std::max<uint32_t>(1, o.frames); ++i) {
      Stopwatch clock;
      weights = renderer.draw(camera, params);
      renderer.finish();
      ms.push_back(1e3 * clock.seconds());
    }
    std::sort(ms.begin(), ms.end());
    const double frame_ms = ms[ms.size() / 2];
    const Image image = renderer.readImage();
    writeImage(frame.output, image);

    nlohmann::json j;
    j["output"] = frame.output;
    j["camera"] = {{"eye", vec(frame.pose.eye)}, {"target", vec(frame.pose.target)},
                   {"up", vec(frame.pose.up)},   {"fov_deg", frame.pose.fov_deg},
                   {"near", camera.near_plane},  {"far", camera.far_plane}};
    if (frame.distance > 0.0f) {
      j["camera"]["azimuth_deg"] = o.azimuth;
      j["camera"]["elevation_deg"] = o.elevation;
      j["camera"]["distance"] = frame.distance;
    }
    addFrameWeightsJson(j, weights);
    j["visible_dominant_patches"] = weights.level_visible;
    j["frame_ms"] = frame_ms;
    out_frames.push_back(j);
    if (!o.json) {
      std::printf("%s: %ux%u %s, %.2f ms/frame", frame.output.c_str(), params.width, params.height,
                  methodName(params.method), frame_ms);
      if (params.method == Method::kAer) {
        std::printf(", blend");
        for (size_t l = 0; l < weights.level_blend.size(); ++l)
          std::printf(" L%zu %.3f", l + 1, weights.level_blend[l]);
        std::printf(" view %.3f", weights.view_blend);
      }
      std::printf("\n");
    }
  }
  if (!o.save_camera.empty()) saveCameraPose(o.save_camera, frames.front().pose);

  if (o.json) {
    nlohmann::json j = out_frames.front();  // the top level repeats frames[0]
    addInputJson(j, o.input, from_aer, bake);
    j["levels"] = bake.levelCount();
    j["method"] = methodName(params.method);
    j["size"] = {params.width, params.height};
    j["ssaa"] = params.ssaa;
    j["albedo"] = vec(params.albedo);
    j["background"] = vec(params.background);
    j["weight_scale"] = o.weights.scale;
    j["view_floor"] = o.weights.view_floor;
    j["renderer"] = renderer.description();
    j["context"] = context->description();
    j["seconds"] = {{"load", load_s}, {"bake", bake_s}};
    j["precompute_s"] = precompute.seconds;
    j["precompute_bytes"] = precompute.bytes;
    j["method_params"] = methodParamsJson(o.methods);
    j["frames"] = out_frames;
    std::cout << j.dump(2) << "\n";
  }
}

}  // namespace
}  // namespace render_cmd

void registerRender(CLI::App& app) {
  using namespace render_cmd;
  static RenderOptions o;
  CLI::App* sub =
      app.add_subcommand("render", "render a mesh or .aer file to PNG (headless OpenGL)");
  sub->add_option("input", o.input, "mesh file (baked on the fly) or .aer file")->required();
  sub->add_option("-o,--output", o.output,
                  "output PNG; with --distances, -d<D> is added before .png")
      ->required();
  sub->add_option("--method", o.method, "aer | lambert | exaggerated | radiance-scaling")
      ->capture_default_str();
  addOrbitOptions(sub, o.azimuth, o.elevation, o.fov);
  auto* distance =
      sub->add_option("--distance", o.distance,
                      "eye to sphere centre, in bounding-sphere radii (default: the whole "
                      "model in view, 3.07 at --fov 40 and a square or wide image)")
          ->check(app::positiveNumber());
  auto* distances =
      sub->add_option("--distances", o.distances, "several distances, one PNG each: 1.5,3,6")
          ->delimiter(',')
          ->check(app::positiveNumber());
  sub->add_option("--size", o.size, "WIDTHxHEIGHT in pixels")->capture_default_str();
  auto* camera = sub->add_option("--camera", o.camera,
                                 "camera JSON {eye, target, up, fov_deg} instead of the orbit");
  sub->add_option("--save-camera", o.save_camera, "write the (first) camera used as JSON");
  sub->add_option("--check-source", o.check_source,
                  "with a .aer input: fail unless it was baked from this mesh (not stale)");
  addColourOptions(sub, o.colour);
  sub->add_option("--background", o.background, "r,g,b (or one grey) in [0, 1]")
      ->capture_default_str();
  sub->add_option("--ssaa", o.ssaa, "supersampling factor (render N times larger, box filter)")
      ->capture_default_str()
      ->check(app::numberIn(1u, 8u));
  addWeightOptions(sub, o.weights);
  addBakeOptions(sub, o.bake, BakeOptionSet::kShading);
  addUpOption(sub, o.up);
  auto* projection = addProjectionOption(sub, o.projection);
  sub->add_option("--frames", o.frames, "frames timed for frame_ms (median)")
      ->capture_default_str()
      ->check(app::numberIn(1u, 1000u));
  addMethodOptions(sub, o.methods);
  sub->add_flag("--json", o.json, "print weights, projected areas, timings and the camera as JSON");
  distance->excludes(distances);
  camera->excludes(distances);
  camera->excludes(distance);
  sub->callback([projection] {
    o.projection_given = projection->count() > 0;
    run(o);
  });
}

}  // namespace aer::cli
