// aer eval MESH|FILE.aer: the paper's visual claims (§4, Figs. 8, 9) as numbers. For every
// distance of the orbit and every method: the image and the ID image of the same camera, the
// local contrast of each feature class (small, mid, large: the generators' per-face tags), the
// enhancement (contrast / Lambert's contrast for the same camera), the noise figure outside every
// feature and the silhouette against Lambert's. Definitions: include/aer/evaluate.hpp and
// docs/evaluation.md.
//
// Every method is drawn with a white albedo over pure red, so a pixel is background exactly when
// it is red (every method shades grey) and the silhouette of each image can be read back.
// --methods all (the default) evaluates every method the renderer can draw and lists the others
// as unavailable; a method named explicitly that cannot be drawn is an error.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>
#include <vector>

#include "../common/cli_checks.hpp"
#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/evaluate.hpp"
#include "aer/image.hpp"
#include "aer/io.hpp"
#include "aer/render.hpp"
#include "aer/weights.hpp"
#include "commands.hpp"
#include "method_options.hpp"
#include "report.hpp"

namespace aer::cli {

// This file's own names: the aer binary is built from unity sources (CMakeLists.txt).
namespace eval_cmd {
namespace {

[[noreturn]] void saveImagesError(const std::string& folder, int error) {
  throw Error(folder + ": --save-images cannot make this folder: " + std::strerror(error));
}

// Throws saveImagesError's message where create_directories(folder) would fail, making nothing:
// the folder, or the nearest part of its path that exists, must be a directory this process may
// create entries in (the folder itself, when it exists, only needs to be written into).
void checkCanMakeFolder(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path at = fs::absolute(folder, ec);
  if (ec) saveImagesError(folder, ec.value());
  while (!fs::exists(at, ec)) {
    if (at == at.parent_path()) return;  // nothing of it exists: the root will say
    at = at.parent_path();
  }
  if (!fs::is_directory(at, ec)) saveImagesError(folder, ENOTDIR);
  if (::access(at.c_str(), W_OK | X_OK) != 0) saveImagesError(folder, errno);
}

// SPEC §8.5 / issue 14: a pixel is pure black below 3/255.
constexpr float kBlack = 3.0f / 255.0f;
// Issue 26: a pixel is flat white at 255 in every channel (its brightness within half a step of 1:
// a supersampled pixel all of whose samples clipped).
constexpr float kWhite = 1.0f - 0.5f / 255.0f;

struct EvalOptions {
  std::string input;
  std::vector<float> distances{1.2f, 2.0f, 3.5f, 6.0f, 9.0f, 12.0f};
  std::vector<std::string> methods{"all"};
  std::string size = "512x512";
  uint32_t ssaa = 4;
  float azimuth = 30.0f, elevation = 30.0f, fov = 40.0f;
  WeightOptions weights;
  std::string up;  // "": the .aer's, else z (report.hpp viewUp)
  std::string projection = "perspective";
  BakeCliOptions bake;
  MethodOptions method_options;
  std::string save_images;
  std::vector<float> tag_bands;  // model units: band tags (evaluate.hpp heightBandTags)
  bool levels_alone = false;
  bool json = false;
};

std::string formatNumber(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

// NaN (an empty mask) as JSON null.
nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

struct MethodResult {
  Method method;
  std::string name;                           // methodName, or "level<L>" for --levels-alone
  int level = -1;                             // >= 0: one baked level alone, flat per face
  std::vector<ImageMetrics> metrics;          // per distance
  std::vector<double> mean_brightness;        // over covered pixels, per distance
  std::vector<double> black_fraction;         // covered pixels darker than 3/255, per distance
  std::vector<double> white_fraction;         // covered pixels at 255, per distance
  std::vector<uint32_t> silhouette_mismatch;  // pixels whose coverage differs from the ID pass
  std::vector<FrameWeights> weights;
};

void run(const EvalOptions& o) {
  uint32_t width = 0, height = 0;
  parseSizeText(o.size, "--size", width, height);
  if (width < 8 || height < 8)
    throw Error("--size: \"" + o.size + "\" is too small to measure (sides of at least 8)");
  if (o.distances.empty()) throw Error("--distances: give at least one distance");
  const WeightParams weight_params = weightParams(o.weights);
  const glm::vec3 up = bakeUp(o.up);

  // Methods: lambert always (the reference of every enhancement), first.
  std::vector<Method> methods{Method::kLambert};
  bool explicit_methods = true;
  for (const std::string& name : o.methods) {
    if (name == "all") {
      explicit_methods = false;
      for (Method m : {Method::kAer, Method::kExaggerated, Method::kRadianceScaling,
                       Method::kHillshade, Method::kHillshadeMulti})
        methods.push_back(m);
      continue;
    }
    const Method m = parseMethod(name);
    if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
  }
  if (o.methods.size() > 1 && !explicit_methods) throw Error("--methods: \"all\" goes alone");

  if (!o.save_images.empty()) checkCanMakeFolder(o.save_images);  // before the work

  const bool from_aer = isAerFile(o.input);
  Bake bake = loadOrBake(o.input, o.bake, up);
  if (!o.save_images.empty()) {  // once the input has loaded: a bad one leaves no folder
    std::error_code error;
    std::filesystem::create_directories(o.save_images, error);
    if (error) saveImagesError(o.save_images, error.value());
  }
  // The classes: the generators' tags, or (SPEC §9) the height's band energies of any height
  // field, or of any mesh with --tag-bands.
  std::string tags = "feature";
  std::array<float, 3> band_widths{};
  const glm::vec3 ground_up = viewUp(o.up, bake);
  if (!o.tag_bands.empty() || bake.mesh.face_feature.size() != bake.mesh.faceCount()) {
    if (!o.tag_bands.empty()) {
      if (o.tag_bands.size() != 3) throw Error("--tag-bands: give three widths, A,B,C");
      band_widths = {o.tag_bands[0], o.tag_bands[1], o.tag_bands[2]};
    } else if (isHeightField(bake.mesh, ground_up)) {
      band_widths = defaultBandWidths(bake.mesh);
    } else {
      throw Error(o.input +
                  ": no per-face feature tags (the `feature` face property `aer gen` writes) "
                  "and not a height field along the up axis; give --tag-bands A,B,C (model "
                  "units) to tag it by the height's band energies");
    }
    try {
      bake.mesh.face_feature = heightBandTags(bake.mesh, ground_up, band_widths);
    } catch (const Error& e) {
      throw Error(std::string("--tag-bands: ") + e.what());
    }
    tags = "bands";
  }
  const std::vector<uint32_t> components =
      featureComponents(bake.mesh, buildFaceAdjacency(bake.mesh));

  auto context = createHeadlessContext();
  Renderer renderer(*context);
  renderer.upload(bake);
  std::vector<std::string> unavailable;
  for (size_t k = 0; k < methods.size();) {
    try {
      Progress progress;  // ES's normals
      prepareMethod(renderer, bake, methods[k], o.method_options.exaggerated, false,
                    progress.callback("exaggerated shading precompute"));
      ++k;
    } catch (const Error& e) {
      if (explicit_methods || methods[k] == Method::kLambert || methods[k] == Method::kAer) throw;
      unavailable.push_back(std::string(methodName(methods[k])) + ": " + e.what());
      methods.erase(methods.begin() + long(k));
    }
  }

  const uint8_t red[3] = {255, 0, 0};
  std::vector<EvalLayout> layouts;
  std::vector<MethodResult> results;
  for (Method m : methods) results.push_back({m, methodName(m), -1, {}, {}, {}, {}});
  if (o.levels_alone) {
    for (uint32_t l = 0; l < bake.levelCount(); ++l) {
      results.push_back({Method::kAer, "level" + std::to_string(l + 1), int(l), {}, {}, {}, {}});
    }
  }
  for (float d : o.distances) {
    OrbitParams orbit{
        .azimuth_deg = o.azimuth,
        .elevation_deg = o.elevation,
        .distance = d,
        .fov_deg = o.fov,
        .up = viewUp(o.up, bake),
        .projection = app::parseOption("--projection", o.projection, parseProjection)};
    const Camera camera = makeCamera(orbitPose(bake.sphere, orbit), bake.sphere);
    const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, width, height);
    layouts.push_back(evalLayout(ids, width, height, bake.mesh.face_feature, components));
    const EvalLayout& layout = layouts.back();
    if (!o.save_images.empty()) {
      // The feature classes each pixel shows: small red, mid green, large blue, none grey.
      Image classes{width, height, std::vector<uint8_t>(size_t(4) * width * height, 0)};
      constexpr uint8_t kColour[4][3] = {{96, 96, 96}, {230, 60, 40}, {60, 200, 60}, {60, 90, 230}};
      for (size_t i = 0; i < ids.size(); ++i) {
        const uint8_t c = layout.pixel_class[i];
        uint8_t* px = classes.rgba.data() + 4 * i;
        for (int k = 0; k < 3; ++k) px[k] = c < 4 ? kColour[c][k] : 0;
        px[3] = 255;
      }
      writePng((std::filesystem::path(o.save_images) / ("classes-d" + formatNumber(d) + ".png"))
                   .string(),
               classes);
    }
    std::vector<uint8_t> lambert_silhouette;  // results[0] is Lambert's
    for (size_t k = 0; k < results.size(); ++k) {
      MethodResult& r = results[k];
      if (r.metrics.size() + 1 < layouts.size()) continue;  // dropped as unavailable
      RenderParams params{.method = r.method,
                          .width = width,
                          .height = height,
                          .ssaa = o.ssaa,
                          .albedo = glm::vec3(1.0f),
                          .colour = false,  // SPEC §11: the measures are of the grey shading
                          .background = glm::vec3(1.0f, 0.0f, 0.0f),
                          .weights = weight_params};
      applyMethodOptions(o.method_options, params);
      Image image;
      FrameWeights weights;
      if (r.level >= 0) {
        // The level's baked shading alone, as the renderer draws it, over red.
        params.solo_level = r.level;
        image = renderer.render(camera, params, &weights);
      } else {
        try {
          image = renderer.render(camera, params, &weights);
        } catch (const Error& e) {
          if (explicit_methods || r.method == Method::kLambert || r.method == Method::kAer) throw;
          unavailable.push_back(r.name + ": " + e.what());
          continue;
        }
      }
      // The silhouette against the ID pass at ssaa 1; supersampled, against Lambert's image of
      // the same camera (edge pixels mix with the background in both).
      const std::vector<uint8_t> silhouette = silhouetteMask(image, red);
      if (r.method == Method::kLambert && r.level < 0) lambert_silhouette = silhouette;
      uint32_t mismatch = 0;
      for (size_t i = 0; i < ids.size(); ++i)
        mismatch += silhouette[i] != (o.ssaa == 1 ? uint8_t(ids[i] != 0) : lambert_silhouette[i]);
      const GreyImage grey = greyImage(image, 1);
      double sum = 0.0;
      uint32_t black = 0, white = 0;
      for (size_t i = 0; i < ids.size(); ++i)
        if (ids[i] != 0) {
          sum += grey.value[i];
          black += grey.value[i] < kBlack;
          white += grey.value[i] >= kWhite;
        }
      r.metrics.push_back(evaluateImage(grey, layout));
      r.mean_brightness.push_back(layout.covered_pixels ? sum / layout.covered_pixels : 0.0);
      r.black_fraction.push_back(layout.covered_pixels ? double(black) / layout.covered_pixels
                                                       : 0.0);
      r.white_fraction.push_back(layout.covered_pixels ? double(white) / layout.covered_pixels
                                                       : 0.0);
      r.silhouette_mismatch.push_back(mismatch);
      r.weights.push_back(weights);
      if (!o.save_images.empty()) {
        writePng((std::filesystem::path(o.save_images) / (r.name + "-d" + formatNumber(d) + ".png"))
                     .string(),
                 image);
      }
    }
  }
  std::erase_if(results, [&](const MethodResult& r) { return r.metrics.size() != layouts.size(); });
  const MethodResult& lambert = results.front();
  const size_t nd = o.distances.size();
  auto enhancement = [&](const MethodResult& r, uint32_t k, size_t d) {
    return r.metrics[d].contrast[k].contrast / lambert.metrics[d].contrast[k].contrast;
  };
  // The same without either image's normalisation by its mean: how much more brightness
  // variation at the feature's scale, in display units, than Lambert shows.
  auto rmsRatio = [&](const MethodResult& r, uint32_t k, size_t d) {
    return r.metrics[d].contrast[k].rms / lambert.metrics[d].contrast[k].rms;
  };

  const std::string weight_scale =
      weightScaleName(resolvedWeightScale(weight_params.scale, bake.weight_parts));
  if (o.json) {
    nlohmann::json j;
    addInputJson(j, o.input, from_aer, bake);
    j["style"] = styleName(bake.params.style);
    j["levels"] = bake.levelCount();
    j["size"] = {width, height};
    j["ssaa"] = o.ssaa;
    j["camera"] = {{"azimuth_deg", o.azimuth}, {"elevation_deg", o.elevation}, {"fov_deg", o.fov}};
    j["distances"] = o.distances;
    j["weight_scale"] = weight_scale;
    j["tags"] = tags;
    if (tags == "bands") j["band_widths"] = band_widths;
    j["view_floor"] = o.weights.view_floor;
    j["methods"] = nlohmann::json::array();
    for (const MethodResult& r : results) j["methods"].push_back(r.name);
    j["unavailable"] = unavailable;
    j["method_params"] = methodParamsJson(o.method_options);
    j["renderer"] = renderer.description();
    nlohmann::json covered = nlohmann::json::array(), plain = nlohmann::json::array();
    for (const EvalLayout& layout : layouts) {
      covered.push_back(layout.covered_pixels);
      plain.push_back(layout.plain_pixels);
    }
    j["covered_pixels"] = covered;
    j["plain_pixels"] = plain;
    for (uint32_t k = 0; k < kFeatureClassCount; ++k) {
      const char* cls = featureClassName(k);
      nlohmann::json scale;
      for (const EvalLayout& layout : layouts) {
        scale["components"].push_back(layout.scale[k].components);
        scale["diameter_px"].push_back(layout.scale[k].diameter_px);
        scale["window_px"].push_back(layout.scale[k].window_px);
        scale["mask_pixels"].push_back(layout.scale[k].mask_pixels);
      }
      j["scale"][cls] = scale;
      for (const MethodResult& r : results) {
        nlohmann::json c = nlohmann::json::array(), e = nlohmann::json::array();
        for (size_t d = 0; d < nd; ++d) {
          c.push_back(number(r.metrics[d].contrast[k].contrast));
          e.push_back(number(enhancement(r, k, d)));
        }
        nlohmann::json rms = nlohmann::json::array(), ratio = nlohmann::json::array();
        for (size_t d = 0; d < nd; ++d) {
          rms.push_back(number(r.metrics[d].contrast[k].rms));
          ratio.push_back(number(rmsRatio(r, k, d)));
        }
        j["rms"][cls][r.name] = rms;
        j["rms_ratio"][cls][r.name] = ratio;
        j["contrast"][cls][r.name] = c;
        j["enhancement"][cls][r.name] = e;
      }
    }
    for (const MethodResult& r : results) {
      const char* name = r.name.c_str();
      for (size_t d = 0; d < nd; ++d) {
        j["noise"][name].push_back(number(r.metrics[d].noise.noise));
        j["noise_energy"][name].push_back(number(r.metrics[d].noise.energy));
        j["mean_brightness"][name].push_back(r.mean_brightness[d]);
        j["black_fraction"][name].push_back(r.black_fraction[d]);
        j["white_fraction"][name].push_back(r.white_fraction[d]);
        j["silhouette_mismatch"][name].push_back(r.silhouette_mismatch[d]);
      }
      if (r.method == Method::kAer && r.level < 0) {
        for (size_t d = 0; d < nd; ++d) {
          j["blend"].push_back(
              {{"levels", r.weights[d].level_blend}, {"view", r.weights[d].view_blend}});
        }
      }
    }
    std::cout << j.dump(2) << "\n";
    return;
  }

  std::printf(
      "%s: %s style, %u faces, %u levels, %ux%u, ssaa %u, azimuth %g, elevation %g, fov %g, weight "
      "%s, "
      "view floor %g\n",
      o.input.c_str(), styleName(bake.params.style), bake.mesh.faceCount(), bake.levelCount(),
      width, height, o.ssaa, double(o.azimuth), double(o.elevation), double(o.fov),
      weight_scale.c_str(), double(o.weights.view_floor));
  if (tags == "bands")
    std::printf("  classes: the height's band energies at widths %g, %g, %g (SPEC §9)\n",
                double(band_widths[0]), double(band_widths[1]), double(band_widths[2]));
  for (const std::string& u : unavailable) std::printf("  unavailable: %s\n", u.c_str());
  // One row per quantity, one column per distance, with `decimals` decimals (0 for counts).
  auto row = [&](const std::string& label, int decimals, auto value) {
    std::printf("  %-44s", label.c_str());
    for (size_t d = 0; d < nd; ++d) {
      const double v = value(d);
      if (!std::isfinite(v))
        std::printf(" %8s", "-");
      else
        std::printf(" %8.*f", decimals, v);
    }
    std::printf("\n");
  };
  std::printf("  %-44s", "distance (radii)");
  for (float d : o.distances) std::printf(" %8g", double(d));
  std::printf("\n");
  for (uint32_t k = 0; k < kFeatureClassCount; ++k) {
    const std::string cls = featureClassName(k);
    std::printf("  %s features\n", cls.c_str());
    row("  window (px)", 0, [&](size_t d) { return double(layouts[d].scale[k].window_px); });
    row("  mask (px)", 0, [&](size_t d) { return double(layouts[d].scale[k].mask_pixels); });
    for (const MethodResult& r : results)
      row("  contrast " + r.name, 3, [&](size_t d) { return r.metrics[d].contrast[k].contrast; });
    for (const MethodResult& r : results) {
      if (r.method == Method::kLambert) continue;
      row("  enhancement " + r.name, 3, [&](size_t d) { return enhancement(r, k, d); });
    }
    for (const MethodResult& r : results) {
      if (r.method == Method::kLambert) continue;
      row("  rms ratio " + r.name, 3, [&](size_t d) { return rmsRatio(r, k, d); });
    }
  }
  std::printf("  off the features\n");
  row("  plain (px)", 0, [&](size_t d) { return double(layouts[d].plain_pixels); });
  for (const MethodResult& r : results)
    row("  noise " + r.name, 4, [&](size_t d) { return r.metrics[d].noise.noise; });
  std::printf("  whole image\n");
  for (const MethodResult& r : results)
    row("  mean brightness " + r.name, 3, [&](size_t d) { return r.mean_brightness[d]; });
  for (const MethodResult& r : results)
    row("  black share (%) " + r.name, 2, [&](size_t d) { return 100.0 * r.black_fraction[d]; });
  for (const MethodResult& r : results)
    row("  white share (%) " + r.name, 2, [&](size_t d) { return 100.0 * r.white_fraction[d]; });
  for (const MethodResult& r : results)
    row("  silhouette mismatch (px) " + r.name, 0,
        [&](size_t d) { return double(r.silhouette_mismatch[d]); });
}

}  // namespace
}  // namespace eval_cmd

void registerEval(CLI::App& app) {
  using namespace eval_cmd;
  static EvalOptions o;
  CLI::App* sub = app.add_subcommand(
      "eval", "measure per-feature-scale contrast, enhancement over Lambert, and noise (paper §4)");
  sub->add_option("input", o.input,
                  "generated mesh with feature tags (aer gen), or a .aer baked from one")
      ->required();
  sub->add_option("--distances", o.distances, "eye to sphere centre, in bounding-sphere radii")
      ->delimiter(',')
      ->capture_default_str()
      ->check(app::positiveNumber());
  sub->add_option("--methods", o.methods,
                  "all, or a list of lambert, aer, exaggerated, radiance-scaling")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_option("--size", o.size, "WIDTHxHEIGHT in pixels")->capture_default_str();
  sub->add_option("--ssaa", o.ssaa,
                  "supersampling of every image (1..8): sub-pixel features do not decide")
      ->capture_default_str()
      ->check(app::numberIn(1u, 8u));
  addOrbitOptions(sub, o.azimuth, o.elevation, o.fov);
  addWeightOptions(sub, o.weights);
  addUpOption(sub, o.up);
  addMethodOptions(sub, o.method_options);
  addBakeOptions(sub, o.bake, BakeOptionSet::kShading);
  addProjectionOption(sub, o.projection);
  sub->add_option("--save-images", o.save_images,
                  "also write every image as DIR/<method>-d<D>.png");
  sub->add_option("--tag-bands", o.tag_bands,
                  "classes from the height's band energies at these feature widths (model units, "
                  "three, increasing; default for a height field without feature tags: 2, 10 and "
                  "50 median edges)")
      ->delimiter(',')
      ->expected(3);
  sub->add_flag("--levels-alone", o.levels_alone,
                "also evaluate each baked level's shading alone (rows level1, level2, ...)");
  sub->add_flag("--json", o.json, "print the tables as JSON");
  sub->callback([] { run(o); });
}

}  // namespace aer::cli
