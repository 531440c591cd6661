#pragma once
// Options of the methods aer is compared against (SPEC §6, the hillshades), shared by every
// subcommand that can name a method (`aer render`, `aer compare`, `aer eval`, `aer bench`):
// --es-* for Exaggerated Shading, --rs-* for Radiance Scaling, --hs-* for the hillshades
// (definitions and defaults in include/aer/baselines.hpp), and the parsing of --methods lists,
// sizes and colours.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../common/size_text.hpp"
#include "aer/baselines.hpp"
#include "aer/render.hpp"

namespace aer::cli {

struct MethodOptions {
  ExaggeratedParams exaggerated;
  RadianceScalingParams radiance_scaling;
  HillshadeParams hillshade;
};

// --es-contrast, --es-scales, --es-falloff, --es-light-angle, --rs-enhancement, --rs-invert,
// --hs-azimuth, --hs-altitude.
void addMethodOptions(CLI::App* sub, MethodOptions& options);
// Copies them into params.exaggerated, params.radiance_scaling and params.hillshade.
void applyMethodOptions(const MethodOptions& options, RenderParams& params);
// {"exaggerated": {...}, "radiance_scaling": {...}, "hillshade": {...}} for --json.
nlohmann::json methodParamsJson(const MethodOptions& options);

// "lambert,aer,exaggerated,radiance-scaling" -> methods, in the given order; throws aer::Error
// naming a bad or repeated entry, or an empty list.
std::vector<Method> parseMethodList(const std::string& text);

// "r,g,b" or one grey level, each in [0, 1]; throws aer::Error naming `option`.
glm::vec3 parseColourList(const std::string& text, const char* option);
// SPEC §11: --albedo (one colour for the whole model, instead of its own) and --no-colour (grey:
// the model's colours and textures left out).
struct ColourOptions {
  std::string albedo;  // "": not given (white, times the model's own colours)
  bool no_colour = false;
};
void addColourOptions(CLI::App* sub, ColourOptions& options);
// params.albedo and params.colour; throws aer::Error on a bad --albedo.
void applyColourOptions(const ColourOptions& options, RenderParams& params);

// "WIDTHxHEIGHT", sides in 1..16384; throws aer::Error naming `option` (shared with aer-view).
using app::parseSizeText;

}  // namespace aer::cli
