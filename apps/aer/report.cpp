#include "report.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <glm/geometric.hpp>
#include <utility>

#include "../common/cli_checks.hpp"
#include "../common/load_mesh.hpp"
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

CLI::Option* BakeCliOptions::find(const char* name) const {
  for (CLI::Option* o : given)
    if (o->check_lname(name)) return o;
  return nullptr;
}

void addBakeOptions(CLI::App* sub, BakeCliOptions& o, BakeOptionSet set) {
  std::string styles;
  for (const StyleInfo& info : kStyles)
    styles += std::string(styles.empty() ? "" : " | ") + info.name;
  auto add = [&](CLI::Option* option) { o.given.push_back(option); };
  // The defaults shown are the library's, so that help and behaviour cannot drift apart.
  const BakeParams paper = defaultBakeParams(Style::kPaper),
                   adaptive = defaultBakeParams(Style::kAdaptive);
  const auto shown = [](double value) {
    char text[32];
    std::snprintf(text, sizeof text, "[%g]", value);
    return std::string(text);
  };
  add(sub->add_option("--style", o.style, styles + " (SPEC §8; paper reproduces the article)")
          ->capture_default_str());
  add(sub->add_option("--z-scale", o.z_scale,
                      "a DEM raster's heights times this (vertical exaggeration), > 0")
          ->capture_default_str());
  if (set != BakeOptionSet::kHierarchy) {
    add(sub->add_option(
        "--zenith", o.zenith,
        "light zenith angle from each patch's (or level's) normal, degrees, in (0, 90) " +
            shown(paper.zenith_deg)));
  }
  add(sub->add_option("--base-angle", o.base_angle,
                      "base patch growth angle against the seed normal, degrees, in (0, 90) " +
                          shown(paper.hierarchy.base_angle_deg)));
  add(sub->add_option("--level-angle", o.level_angle,
                      "paper: clustering angle between patch normals, degrees, in (0, 90) " +
                          shown(paper.hierarchy.level_angle_deg)));
  add(sub->add_option(
      "--smooth-angle", o.smooth_angle,
      "paper: smooth region angle between neighbouring faces, degrees, in (0, 90) " +
          shown(paper.hierarchy.smooth_angle_deg)));
  add(sub->add_option("--levels", o.levels,
                      "levels, 1.." + std::to_string(kMaxLevels) + " [paper " +
                          std::to_string(paper.hierarchy.levels) + "; adaptive: at most " +
                          std::to_string(adaptive.hierarchy.levels) + "]"));
  add(sub->add_option("--seed", o.seed, "seed order of the region growing [0]"));
  add(sub->add_option("--base-faces", o.base_faces,
                      "adaptive: level-1 patches stop growing at this many faces " +
                          shown(adaptive.hierarchy.span_base_faces)));
  add(sub->add_option("--top-patches", o.top_patches,
                      "adaptive: the top level holds at most this many patches, 4..64 " +
                          shown(adaptive.hierarchy.span_top_patches)));
  if (set == BakeOptionSet::kHierarchy) return;
  add(sub->add_option(
      "--smooth-rule", o.smooth_rule,
      "paper: lit faces in a smooth region: region (SPEC §4 as written) | local | off [region]"));
  add(sub->add_option(
      "--tone-floor", o.tone_floor,
      "adaptive: value of a surface facing away from its level's light, in [0, 1) " +
          shown(adaptive.adaptive.floor)));
  add(sub->add_option("--tone-mid", o.tone_mid,
                      "adaptive: value of a surface facing as its level's smoothed normal " +
                          shown(adaptive.adaptive.mid)));
  add(sub->add_option(
      "--contrast", o.contrast,
      "adaptive: the finest level's contrast, logit units at its 90th-percentile tilt " +
          shown(adaptive.adaptive.contrast)));
  add(sub->add_option(
      "--contrast-top", o.contrast_top,
      "adaptive: the top level's contrast " + shown(adaptive.adaptive.contrast_top)));
  add(sub->add_option(
      "--gain-max", o.gain_max,
      "adaptive: the most a level's tilts are amplified, in (0, 1000]: low keeps the "
      "rounding of smooth meshes out of sight " +
          shown(adaptive.adaptive.gain_max)));
  if (set != BakeOptionSet::kAll) return;
  add(sub->add_option("--key-light", o.key_light,
                      "key direction g that orients the lights, x,y,z (default: up-left-front for "
                      "--up; -1,-1,2 for z)"));
  add(sub->add_flag(
      "--cast-shadows", o.cast_shadows,
      "paper: also shadow faces whose ray toward their light hits the mesh (Embree)"));
}

// This file's own names: the aer binary is built from unity sources (CMakeLists.txt).
namespace report_detail {
namespace {

// "x,y,z" -> three finite floats.
glm::vec3 parseKeyLight(const std::string& text) {
  glm::vec3 v(0.0f);
  const char* p = text.c_str();
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    errno = 0;
    const float x = std::strtof(p, &end);
    if (end == p || errno != 0 || !std::isfinite(x)) break;
    v[i] = x;
    p = end;
    if (i < 2) {
      if (*p != ',') break;
      ++p;
    } else if (*p == '\0') {
      return v;
    }
  }
  throw Error("--key-light: expected three numbers x,y,z, got '" + text + "'");
}

// The option of each BakeParams field, to reword validateBakeParams' messages.
constexpr std::pair<const char*, const char*> kParamOptions[] = {
    {"zenith_deg", "--zenith"},
    {"base_angle_deg", "--base-angle"},
    {"level_angle_deg", "--level-angle"},
    {"smooth_angle_deg", "--smooth-angle"},
    {"levels", "--levels"},
    {"span_base_faces", "--base-faces"},
    {"span_top_patches", "--top-patches"},
    {"the adaptive tone", "--tone-floor/--tone-mid"},
    {"contrast", "--contrast/--contrast-top"},
    {"gain_max", "--gain-max"},
    {"key_light", "--key-light"},
    {"cast shadows", "--cast-shadows"},
};

}  // namespace
}  // namespace report_detail

BakeParams bakeParams(const BakeCliOptions& o, glm::vec3 up) {
  Style style;
  try {
    style = parseStyle(o.style);
  } catch (const Error&) {
    std::string names;
    for (const StyleInfo& info : kStyles)
      names += std::string(names.empty() ? "" : " or ") + info.name;
    throw Error("--style: \"" + o.style + "\" is not " + names);
  }
  BakeParams p = defaultBakeParams(style);
  p.key_light = keyLightForUp(up);
  p.up = up;
  const bool paper = style == Style::kPaper;
  auto given = [&](const char* name) {
    return o.find(name) != nullptr && o.find(name)->count() > 0;
  };
  auto refuse = [&](const char* name) {
    if (given(name))
      throw Error(std::string("--") + name + ": not used by the " + styleName(style) +
                  " style (--style " + styleName(paper ? Style::kAdaptive : Style::kPaper) +
                  " uses it)");
  };
  if (given("zenith")) p.zenith_deg = o.zenith;
  if (given("base-angle")) p.hierarchy.base_angle_deg = o.base_angle;
  if (given("levels")) p.hierarchy.levels = o.levels;
  if (given("seed")) p.hierarchy.seed = o.seed;
  if (given("key-light")) p.key_light = report_detail::parseKeyLight(o.key_light);
  if (paper) {
    for (const char* name : {"tone-floor", "tone-mid", "contrast", "contrast-top", "gain-max",
                             "base-faces", "top-patches"})
      refuse(name);
    if (given("level-angle")) p.hierarchy.level_angle_deg = o.level_angle;
    if (given("smooth-angle")) p.hierarchy.smooth_angle_deg = o.smooth_angle;
    if (given("smooth-rule")) {
      try {
        p.smooth_rule = parseSmoothRule(o.smooth_rule);
      } catch (const Error&) {
        throw Error("--smooth-rule: \"" + o.smooth_rule + "\" is not region, local or off");
      }
    }
    p.cast_shadows = o.cast_shadows;
  } else {
    for (const char* name : {"level-angle", "smooth-angle", "smooth-rule", "cast-shadows"})
      refuse(name);
    if (given("tone-floor")) p.adaptive.floor = o.tone_floor;
    if (given("tone-mid")) p.adaptive.mid = o.tone_mid;
    if (given("contrast")) p.adaptive.contrast = o.contrast;
    if (given("contrast-top")) p.adaptive.contrast_top = o.contrast_top;
    if (given("gain-max")) p.adaptive.gain_max = o.gain_max;
    if (given("base-faces")) p.hierarchy.span_base_faces = o.base_faces;
    if (given("top-patches")) p.hierarchy.span_top_patches = o.top_patches;
  }
  try {
    validateBakeParams(p);
  } catch (const Error& e) {
    std::string why = e.what();
    const std::string prefix = "bake parameters: ";
    if (why.rfind(prefix, 0) == 0) why = why.substr(prefix.size());
    for (const auto& [field, option] : report_detail::kParamOptions) {
      if (why.rfind(field, 0) != 0) continue;
      // "zenith_deg must be ..." reads "--zenith: must be ...".
      const std::string rest = why.substr(std::strlen(field));
      throw Error(std::string(option) + ":" + (rest.rfind(" must", 0) == 0 ? rest : " " + why));
    }
    throw Error(why);
  }
  return p;
}

bool anyBakeOptionGiven(const BakeCliOptions& o) {
  for (const CLI::Option* option : o.given)
    if (option->count() > 0) return true;
  return false;
}

void refuseBakeOptions(const BakeCliOptions& o, const std::string& input) {
  for (const CLI::Option* option : o.given)
    if (option->count() > 0)
      throw Error(option->get_name() + ": " + input +
                  " is baked already (the option applies to a mesh input; bake the mesh again)");
}

// SPEC §10: what the raster was and how it became the mesh.
namespace report_detail {
namespace {
// The raster's extent in the CRS: {min x, min y, max x, max y}, whatever the grid's orientation.
std::array<double, 4> demExtent(const DemInfo& d) {
  const double* g = d.geotransform;
  const double x1 = g[0] + d.width * g[1], y1 = g[3] + d.height * g[5];
  return {std::min(g[0], x1), std::min(g[3], y1), std::max(g[0], x1), std::max(g[3], y1)};
}
}  // namespace
}  // namespace report_detail

nlohmann::json appearanceJson(const Appearance& a) {
  nlohmann::json textures = nlohmann::json::array();
  for (const Texture& t : a.textures)
    textures.push_back({{"name", t.name},
                        {"width", t.width},
                        {"height", t.height},
                        {"encoded_bytes", t.encoded.size()}});
  const size_t textured = size_t(std::count_if(a.face_texture.begin(), a.face_texture.end(),
                                               [](uint16_t t) { return t != kNoTexture; }));
  return {{"corner_colors", !a.corner_colors.empty()},
          {"textures", textures},
          {"textured_faces", textured},
          {"bytes", a.bytes()}};
}

void printAppearance(const Appearance& a) {
  if (a.empty()) return;
  const size_t textured = size_t(std::count_if(a.face_texture.begin(), a.face_texture.end(),
                                               [](uint16_t t) { return t != kNoTexture; }));
  std::printf("  appearance          %s%s%zu textured faces, %.2f MB in memory\n",
              a.corner_colors.empty() ? "" : "colours, ", a.textured() ? "" : "no texture, ",
              textured, double(a.bytes()) / 1e6);
  for (const Texture& t : a.textures)
    std::printf("  texture             %s: %ux%u, %.2f MB\n", t.name.c_str(), t.width, t.height,
                double(t.rgba.size() + t.encoded.size()) / 1e6);
}

nlohmann::json demJson(const DemInfo& d) {
  const std::array<double, 4> e = report_detail::demExtent(d);
  const double* g = d.geotransform;
  return {{"driver", d.driver},
          {"data_type", d.data_type},
          {"crs", d.crs},
          {"crs_authority", d.crs_authority},
          {"geographic", d.geographic},
          {"size", {d.width, d.height}},
          {"geotransform", {g[0], g[1], g[2], g[3], g[4], g[5]}},
          {"cell_m", {d.cell_x_m, d.cell_y_m}},
          {"extent", {{"min", {e[0], e[1]}}, {"max", {e[2], e[3]}}}},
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
  const std::array<double, 4> e = report_detail::demExtent(d);
  std::printf("  extent              x %.10g to %.10g, y %.10g to %.10g\n", e[0], e[2], e[1], e[3]);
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

void keepDem(Bake& bake, const LoadStats& stats) {
  bake.from_dem = stats.is_dem;
  if (stats.is_dem) bake.dem = stats.dem;
}

LoadOptions loadOptions(const BakeCliOptions& o) {
  if (!(std::isfinite(o.z_scale) && o.z_scale > 0.0))
    throw Error("--z-scale: must be finite and above 0, got " + std::to_string(o.z_scale));
  return LoadOptions{.z_scale = o.z_scale};
}

void addUpOption(CLI::App* sub, std::string& up) {
  sub->add_option(
      "--up", up,
      "the model's up axis: x, y, z, -x, -y or -z (y for glTF and most scans); default: "
      "a .aer's own, else z");
}

glm::vec3 bakeUp(const std::string& up) {
  return up.empty() ? glm::vec3(0.0f, 0.0f, 1.0f) : app::parseOption("--up", up, parseUpAxis);
}

glm::vec3 viewUp(const std::string& up, const Bake& bake) {
  return up.empty() ? bake.params.up : app::parseOption("--up", up, parseUpAxis);
}

float orbitDistance(float distance_option, float fov_deg, uint32_t width, uint32_t height) {
  if (distance_option > 0.0f) return distance_option;
  return framingDistance(fov_deg, float(width) / float(height));
}

void addOrbitOptions(CLI::App* sub, float& azimuth, float& elevation, float& fov) {
  sub->add_option("--azimuth", azimuth, "degrees about up; 0 looks from -y, 90 from +x")
      ->capture_default_str();
  sub->add_option("--elevation", elevation, "degrees above the horizontal")->capture_default_str();
  sub->add_option("--fov", fov, "vertical field of view, degrees")
      ->capture_default_str()
      ->check(app::numberIn(1.0f, 179.0f));
}

CLI::Option* addProjectionOption(CLI::App* sub, std::string& projection) {
  return sub
      ->add_option("--projection", projection,
                   "perspective | ortho (as high as the perspective view at the model's centre)")
      ->capture_default_str();
}

void addWeightOptions(CLI::App* sub, WeightOptions& options) {
  sub->add_option("--weight", options.scale,
                  "default (the style's) | linear (SPEC eq. 2) | log (the parabola over log s) | "
                  "band (SPEC §8.4) | resolve (SPEC §9, the adaptive style's)")
      ->capture_default_str();
  sub->add_option("--view-floor", options.view_floor, "the view light's share never below this")
      ->capture_default_str()
      ->check(app::numberIn(0.0f, 1.0f));
  sub->add_option("--band-target", options.band_target,
                  "band: the on-screen diameter a level peaks at, as a share of the image height")
      ->capture_default_str()
      ->check(app::numberIn(1e-4f, 1.0f));
  sub->add_option("--band-width", options.band_width,
                  "band: the curve's width in octaves of diameter")
      ->capture_default_str()
      ->check(app::numberIn(0.05f, 8.0f));
  sub->add_option("--resolve-low", options.resolve_low,
                  "resolve: a level whose patches span fewer pixels than this has no gain")
      ->capture_default_str()
      ->check(app::numberIn(0.0f, 1000.0f));
  sub->add_option("--resolve-high", options.resolve_high,
                  "resolve: from this many pixels on a level's gain is full")
      ->capture_default_str()
      ->check(app::numberIn(0.01f, 1000.0f));
  sub->add_option("--resolve-contrast", options.resolve_contrast,
                  "resolve: log modulation per logit unit of a level's tilt")
      ->capture_default_str()
      ->check(app::numberIn(0.0f, 4.0f));
  sub->add_option("--resolve-bound", options.resolve_bound,
                  "resolve: the log modulation stays within this (soft, tanh)")
      ->capture_default_str()
      ->check(app::numberIn(0.01f, 8.0f));
}

WeightParams weightParams(const WeightOptions& options) {
  WeightParams params;
  params.scale = app::parseOption("--weight", options.scale, parseWeightScale);
  params.view_floor = options.view_floor;
  params.band_target = options.band_target;
  params.band_width = options.band_width;
  if (!(options.resolve_high > options.resolve_low))
    throw Error("--resolve-high must be above --resolve-low");
  params.resolve_low = options.resolve_low;
  params.resolve_high = options.resolve_high;
  params.resolve_contrast = options.resolve_contrast;
  params.resolve_bound = options.resolve_bound;
  return params;
}

void addInputJson(nlohmann::json& j, const std::string& input, bool from_aer, const Bake& bake) {
  j["input"] = input;
  j["input_kind"] = from_aer ? "aer" : "mesh";
  j["faces"] = bake.mesh.faceCount();
}

void addFrameWeightsJson(nlohmann::json& j, const FrameWeights& weights) {
  j["weights"] = {{"levels", weights.level_weight}, {"view", weights.view_weight}};
  j["blend"] = {{"levels", weights.level_blend},
                {"view", weights.view_blend},
                {"all_zero", weights.all_zero}};
  j["projected_area"] = {{"levels", weights.level_area}, {"view", weights.view_area}};
}

Bake loadOrBake(const std::string& input, const BakeCliOptions& options, glm::vec3 up) {
  if (isAerFile(input)) {
    refuseBakeOptions(options, input);
    return readAer(input);
  }
  const BakeParams params = bakeParams(options, up);
  LoadStats stats;
  Mesh mesh = app::loadMeshWarning(input, &stats, loadOptions(options));
  requireSurface(mesh, input);
  Bake bake = bakeWithProgress(std::move(mesh), params);
  keepDem(bake, stats);
  return bake;
}

Bake bakeWithProgress(const Mesh& mesh, const BakeParams& params, BakeTimings* timings) {
  Progress progress;
  return bakeMesh(mesh, params, timings, nullptr, progress.callback("bake"));
}

Bake bakeWithProgress(Mesh&& mesh, const BakeParams& params, BakeTimings* timings) {
  Progress progress;
  return bakeMesh(std::move(mesh), params, timings, nullptr, progress.callback("bake"));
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
  // A DEM's bake was read with its --z-scale: the raster is read so again.
  const LoadOptions options{.z_scale = bake.from_dem ? bake.dem.z_scale : 1.0};
  const uint64_t now = hashMesh(app::loadMeshWarning(mesh_path, nullptr, options));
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
