#pragma once
// Reports shared by the subcommands: the per-level table of `aer info` and `aer bake`.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../common/option_text.hpp"
#include "../common/progress.hpp"
#include "aer/bake.hpp"
#include "aer/hierarchy.hpp"
#include "aer/io.hpp"
#include "aer/mesh.hpp"
#include "aer/weights.hpp"

namespace aer::cli {

// One entry per level: {level, patches, dominant_min, dominant_max, dominant_fraction,
// mean_faces}, as `aer info --json` prints them (SPEC §2.3).
nlohmann::json levelsJson(const Hierarchy& hierarchy, uint32_t face_count);

// The bake options of every subcommand that bakes or builds a hierarchy: --style and the
// parameters of SPEC §2-§4 (--zenith, --base-angle, --level-angle, --smooth-angle, --levels,
// --seed, --smooth-rule, --key-light, --cast-shadows) and §8 (--tone-floor, --tone-mid,
// --contrast, --contrast-top, --gain-max, --base-faces, --top-patches). Each is taken only when
// given: bakeParams() starts from the style's defaults (defaultBakeParams), applies the options
// given and refuses, naming it, one the style does not use (--smooth-rule with --style adaptive,
// --tone-floor with --style paper). Ranges are checked by validateBakeParams, whose messages
// bakeParams rewords with the options' names.
struct BakeCliOptions {
  std::string style = "adaptive";
  float zenith = 75.0f, base_angle = 10.0f, level_angle = 15.0f, smooth_angle = 10.0f;
  uint32_t levels = 0;
  uint64_t seed = 0;
  std::string smooth_rule = "region", key_light;
  bool cast_shadows = false;
  float tone_floor = 0.0f, tone_mid = 0.0f, contrast = 0.0f, contrast_top = 0.0f, gain_max = 0.0f;
  uint32_t base_faces = 0, top_patches = 0;
  double z_scale = 1.0;  // --z-scale: a DEM's heights times this (SPEC §10)
  // Which were given (set by addBakeOptions; CLI11 counts them).
  std::vector<CLI::Option*> given;
  CLI::Option* find(const char* name) const;
};
// what: kAll for `aer bake`; kHierarchy for `aer info` (--style and the hierarchy's options);
// kShading for the drawing commands (every option but --cast-shadows and --key-light, which
// follow --up).
enum class BakeOptionSet { kAll, kHierarchy, kShading };
void addBakeOptions(CLI::App* sub, BakeCliOptions& options, BakeOptionSet set);
// The BakeParams of the options for a model whose up is `up` (stored as BakeParams::up; the key
// light follows it unless --key-light is given). Throws aer::Error "--smooth-rule: ..." etc.
BakeParams bakeParams(const BakeCliOptions& options, glm::vec3 up);
// Whether any of the bake options was given (a .aer input takes none: it is baked already).
bool anyBakeOptionGiven(const BakeCliOptions& options);
// Throws aer::Error "<input>: is baked already; --style applies to a mesh input" when any was.
void refuseBakeOptions(const BakeCliOptions& options, const std::string& input);
// What loading a mesh input takes of the options (--z-scale).
LoadOptions loadOptions(const BakeCliOptions& options);
// SPEC §10: a bake of a DEM raster keeps what the raster was (Bake::dem, the .aer's GEOR).
void keepDem(Bake& bake, const LoadStats& stats);
// What a DEM raster was (aer info on the raster or on its .aer): JSON ("dem") and the table rows.
// SPEC §11: what a mesh's appearance holds and what it costs in memory (Appearance::bytes):
// {"corner_colors": bool, "textures": [{"name", "width", "height", "encoded_bytes"}, ...],
// "textured_faces", "bytes"}; printAppearance prints it as lines, nothing when it is empty.
nlohmann::json appearanceJson(const Appearance& appearance);
void printAppearance(const Appearance& appearance);
nlohmann::json demJson(const DemInfo& dem);
void printDem(const DemInfo& dem);

using app::Progress;  // ../common/progress.hpp

// --up x|y|z|-x|-y|-z: the model's up axis (aer's own frame z; y for glTF and most scans); ""
// when not given. A mesh is baked with bakeUp(up) (the option's axis, else z): the key light of
// SPEC §3.1 follows it (keyLightForUp) and the .aer stores it (BakeParams::up). Cameras orbit
// about viewUp(up, bake) (camera.hpp orbitFrame): the option's axis when given, else the bake's.
// camera.hpp parseUpAxis reads the value; errors name --up.
void addUpOption(CLI::App* sub, std::string& up);
glm::vec3 bakeUp(const std::string& up);
glm::vec3 viewUp(const std::string& up, const Bake& bake);

// --distance when not given (0): the orbit distance that shows the whole model (its bounding
// sphere) at this field of view and aspect ratio (camera.hpp framingDistance); else the option's.
float orbitDistance(float distance_option, float fov_deg, uint32_t width, uint32_t height);

// --azimuth, --elevation (degrees; the orbit of camera.hpp OrbitParams) and --fov (vertical,
// degrees, 1..179), with their defaults shown.
void addOrbitOptions(CLI::App* sub, float& azimuth, float& elevation, float& fov);

// --projection perspective|ortho of the orbit (camera.hpp OrbitParams): an orthographic view as
// high as the perspective one at the model's centre. parseProjection reads the value.
CLI::Option* addProjectionOption(CLI::App* sub, std::string& projection);

// --weight default|linear|log|band|resolve, --view-floor F, --band-target T, --band-width B,
// --resolve-low/-high/-contrast/-bound (SPEC §5, §8.4, §9), shared by the commands that draw
// aer's blend. default is the bake's style's curve (eq. 2 linear for the paper style, resolve for
// the adaptive style). weightParams throws aer::Error on a --weight that is none of them, or a
// --resolve-high not above --resolve-low.
struct WeightOptions {
  std::string scale = "default";
  float view_floor = 0.0f;
  float band_target = WeightParams{}.band_target;
  float band_width = WeightParams{}.band_width;
  float resolve_low = WeightParams{}.resolve_low;
  float resolve_high = WeightParams{}.resolve_high;
  float resolve_contrast = WeightParams{}.resolve_contrast;
  float resolve_bound = WeightParams{}.resolve_bound;
};
void addWeightOptions(CLI::App* sub, WeightOptions& options);
WeightParams weightParams(const WeightOptions& options);

// JSON of the drawing commands: {input, input_kind ("aer" or "mesh"), faces} of their input, and
// {weights, blend, projected_area} of one frame (SPEC §5), as `aer render --json` prints them.
void addInputJson(nlohmann::json& j, const std::string& input, bool from_aer, const Bake& bake);
void addFrameWeightsJson(nlohmann::json& j, const FrameWeights& weights);

// The input of the drawing commands: a .aer file as it is (by its magic; bake options given
// with it are refused), a mesh baked now with bakeParams(options, up) after requireSurface, with
// progress (../common/progress.hpp) for the load and the bake.
Bake loadOrBake(const std::string& input, const BakeCliOptions& options, glm::vec3 up);
// bakeMesh with progress, "bake: <stage> (NN%)".
Bake bakeWithProgress(const Mesh& mesh, const BakeParams& params, BakeTimings* timings = nullptr);
// The same, moving the mesh into the Bake (no second copy of a large mesh).
Bake bakeWithProgress(Mesh&& mesh, const BakeParams& params, BakeTimings* timings = nullptr);

// The levels as a text table; shadow_fraction and exposure columns when the entries have them.
void printLevelsTable(const nlohmann::json& levels);

// Throws aer::Error "<path>: all N faces are degenerate ..." when no face of the mesh has a
// positive, finite area (the test of computeGeometry). `aer bake` and `aer render` call it after
// loading: such a mesh has nothing to shade or frame (and a single-point mesh has no extent for
// the camera), while `aer info` still describes it. Stops at the first valid face.
void requireSurface(const Mesh& mesh, const std::string& path);

// --check-source MESH of `aer info FILE.aer` and `aer render FILE.aer`: loads MESH and throws
// aer::Error "<aer_path>: stale: baked from another mesh (source hash X, MESH now hashes to Y)"
// unless hashMesh of it equals the hash the bake recorded.
void checkSource(const Bake& bake, const std::string& aer_path, const std::string& mesh_path);

}  // namespace aer::cli
