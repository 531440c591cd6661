#include "method_options.hpp"

#include <algorithm>
#include <sstream>

#include "../common/cli_checks.hpp"
#include "aer/error.hpp"

namespace aer::cli {

void addMethodOptions(CLI::App* sub, MethodOptions& o) {
  ExaggeratedParams& es = o.exaggerated;
  RadianceScalingParams& rs = o.radiance_scaling;
  sub->add_option("--es-contrast", es.contrast,
                  "exaggerated: contrast a of each detail term (clamp(a c_i))")
      ->capture_default_str()
      ->check(app::numberIn(0.0f, 1e4f));
  sub->add_option("--es-scales", es.scales,
                  "exaggerated: smoothed normal fields b (precomputed per run)")
      ->capture_default_str()
      ->check(app::numberIn(0u, kMaxExaggeratedScales));
  sub->add_option("--es-falloff", es.detail_falloff,
                  "exaggerated: scale weights k_i ~ sigma_i^-falloff (0 equal, > 0 favours detail)")
      ->capture_default_str()
      ->check(app::numberIn(-4.0f, 4.0f));
  sub->add_option(
         "--es-light-angle", es.light_angle_deg,
         "exaggerated: degrees from the view direction toward the upper left (0: headlight)")
      ->capture_default_str()
      ->check(app::numberIn(0.0f, 90.0f));
  sub->add_option("--rs-enhancement", rs.enhancement,
                  "radiance-scaling: enhancement gamma in [0, 1] (0: Lambert)")
      ->capture_default_str()
      ->check(app::numberIn(0.0f, 1.0f));
  sub->add_flag("--rs-invert", rs.invert,
                "radiance-scaling: brighten concave parts, darken convex ones");
  sub->add_option("--hs-azimuth", o.hillshade.azimuth_deg,
                  "hillshade: the light's azimuth, degrees clockwise from north (gdaldem -az)")
      ->capture_default_str()
      ->check(app::numberIn(-360.0f, 720.0f));
  sub->add_option("--hs-altitude", o.hillshade.altitude_deg,
                  "hillshade, hillshade-multi: the light's altitude in degrees (gdaldem -alt)")
      ->capture_default_str()
      ->check(app::numberIn(0.0f, 90.0f));
}

void applyMethodOptions(const MethodOptions& o, RenderParams& params) {
  params.exaggerated = o.exaggerated;
  params.radiance_scaling = o.radiance_scaling;
  params.hillshade = o.hillshade;
}

nlohmann::json methodParamsJson(const MethodOptions& o) {
  const ExaggeratedParams& es = o.exaggerated;
  const RadianceScalingParams& rs = o.radiance_scaling;
  return {{"exaggerated",
           {{"scales", es.scales},
            {"contrast", es.contrast},
            {"detail_falloff", es.detail_falloff},
            {"sigma0_edges", es.sigma0_edges},
            {"scale_ratio", es.scale_ratio},
            {"light_angle_deg", es.light_angle_deg}}},
          {"radiance_scaling",
           {{"enhancement", rs.enhancement},
            {"invert", rs.invert},
            {"alpha", rs.alpha},
            {"foreshortening", rs.foreshortening}}},
          {"hillshade",
           {{"azimuth_deg", o.hillshade.azimuth_deg}, {"altitude_deg", o.hillshade.altitude_deg}}}};
}

std::vector<Method> parseMethodList(const std::string& text) {
  std::vector<Method> methods;
  std::stringstream in(text);
  std::string name;
  while (std::getline(in, name, ',')) {
    const Method m = parseMethod(name);
    if (std::find(methods.begin(), methods.end(), m) != methods.end()) {
      throw Error("--methods: " + name + " is listed twice");
    }
    methods.push_back(m);
  }
  if (methods.empty()) throw Error("--methods: no method given");
  return methods;
}

glm::vec3 parseColourList(const std::string& text, const char* option) {
  const std::string message =
      std::string(option) + ": \"" + text + "\" is not r,g,b or a grey level in [0, 1]";
  std::vector<float> v;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stof(part, &used));
      if (used != part.size()) throw Error(message);
    } catch (const std::exception&) {
      throw Error(message);
    }
  }
  if (v.size() == 1) v = {v[0], v[0], v[0]};
  if (v.size() != 3 ||
      std::any_of(v.begin(), v.end(), [](float c) { return !(c >= 0.0f && c <= 1.0f); })) {
    throw Error(message);
  }
  return {v[0], v[1], v[2]};
}

void addColourOptions(CLI::App* sub, ColourOptions& options) {
  sub->add_option("--albedo", options.albedo,
                  "r,g,b (or one grey) in [0, 1] for the whole model, instead of its own colours "
                  "[default: white times the model's colours and textures]");
  sub->add_flag("--no-colour", options.no_colour,
                "leave the model's colours and textures out: grey (white, or --albedo)");
}

void applyColourOptions(const ColourOptions& options, RenderParams& params) {
  params.albedo =
      options.albedo.empty() ? glm::vec3(1.0f) : parseColourList(options.albedo, "--albedo");
  params.colour = options.albedo.empty() && !options.no_colour;
}

}  // namespace aer::cli
