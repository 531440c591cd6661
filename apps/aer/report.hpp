#pragma once
// Reports shared by the subcommands: the per-level table of `aer info` and `aer bake`.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <string>

#include "aer/bake.hpp"
#include "aer/hierarchy.hpp"
#include "aer/mesh.hpp"
#include "aer/weights.hpp"

namespace aer::cli {

// One entry per level: {level, patches, dominant_min, dominant_max, dominant_fraction,
// mean_faces}, as `aer info --json` prints them (SPEC §2.3).
nlohmann::json levelsJson(const Hierarchy& hierarchy, uint32_t face_count);

// --base-angle, --level-angle, --smooth-angle, --levels, --seed (SPEC §2), shared by every
// subcommand that builds a hierarchy; ranges are checked by validateBakeParams.
void addHierarchyOptions(CLI::App* sub, HierarchyParams& params);

// One line of progress on stderr, overwritten in place, only when stderr is a terminal (so logs
// and pipes stay clean).
class Progress {
 public:
  Progress();
  void show(const std::string& text);
  void clear();

 private:
  bool enabled_;
};

// --up x|y|z|-x|-y|-z: the model's up axis (default z, aer's own frame; y for glTF and most
// scans). Cameras orbit about it (camera.hpp orbitFrame) and a mesh baked on the fly gets the
// key light of SPEC §3.1 for it (keyLightForUp); camera.hpp parseUpAxis reads the value.
void addUpOption(CLI::App* sub, std::string& up);

// --weight linear|log and --view-floor F (SPEC §5, options beyond the paper), shared by the
// commands that draw aer's blend. weightParams throws aer::Error on a --weight that is neither.
struct WeightOptions {
  std::string scale = "linear";
  float view_floor = 0.0f;
};
void addWeightOptions(CLI::App* sub, WeightOptions& options);
WeightParams weightParams(const WeightOptions& options);

// JSON of the drawing commands: {input, input_kind ("aer" or "mesh"), faces} of their input, and
// {weights, blend, projected_area} of one frame (SPEC §5), as `aer render --json` prints them.
void addInputJson(nlohmann::json& j, const std::string& input, bool from_aer, const Bake& bake);
void addFrameWeightsJson(nlohmann::json& j, const FrameWeights& weights);

// The input of the drawing commands: a .aer file as it is (by its magic), a mesh baked now with
// params after requireSurface.
Bake loadOrBake(const std::string& input, const BakeParams& params);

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
