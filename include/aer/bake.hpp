#pragma once
// Enhancement lights (SPEC §3) and baked per-face shading (SPEC §4): everything the renderer
// needs to draw a mesh without its source file, as flat arrays. Stored in the .aer file.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "aer/hierarchy.hpp"
#include "aer/mesh.hpp"

namespace aer {

// How a lit face is shaded inside its smooth region (SPEC §4, paper §3.3).
enum class SmoothRule : uint8_t {
  kRegion = 0,  // as written (the reference): the lights of every level-l patch in the region,
                // weighted by their faces there
  kLocal = 1,   // SPEC §4's local variant: only the face's own patch and the patches adjacent to
                // it, inside the region, weighted the same way
  kOff = 2,     // the face's own patch light alone: the seams of the paper's Fig. 7b
};
const char* smoothRuleName(SmoothRule rule);  // "region", "local", "off"
// Throws aer::Error "--smooth-rule: ..." for anything but those names.
SmoothRule parseSmoothRule(const std::string& name);

// Parameters of the whole bake, with the paper's defaults. Angles in degrees at this interface.
struct BakeParams {
  HierarchyParams hierarchy;
  float zenith_deg = 75.0f;                     // SPEC §3.3 theta_z from each patch's pn
  // SPEC §3.1 key direction g (normalised on use), world coordinates: up-left-front in aer's z-up
  // frame (up +z, the orbit's front view from -y), i.e. light from above. y-up models: -1,2,1.
  glm::vec3 key_light{-1.0f, -1.0f, 2.0f};
  bool cast_shadows = false;                    // SPEC §4 optional ray-cast shadows (Embree)
  SmoothRule smooth_rule = SmoothRule::kRegion;  // SPEC §4 smooth regions (option beyond the paper)
};

// Throws aer::Error naming the first parameter out of range: zenith and the three angles in
// (0, 90) degrees, dominant_fraction in (0, 1], levels 1..8, key light finite and non-zero,
// smooth_rule one of SmoothRule's, cast_shadows only where castShadowsBuiltIn(). bakeMesh calls it.
void validateBakeParams(const BakeParams& params);

// Whether this build has the optional cast shadows of SPEC §4 (Embree 3 found at build time).
bool castShadowsBuiltIn();

// SPEC §3: per level, per patch, the main direction M (inherited from the top-level ancestor)
// and the light L. Unit vectors, 3 floats per patch.
struct LevelLights {
  std::vector<float> patch_main;   // 3 * patches: M, perpendicular to the top ancestor's pn
  std::vector<float> patch_light;  // 3 * patches: L, exactly zenith_deg from the patch's pn
};
struct Lights {
  glm::vec3 sphere_center{0.0f};
  float sphere_radius = 0.0f;
  glm::vec3 pole_direction[6];     // SPEC §3.1 D_p for +x, -x, +y, -y, +z, -z
  std::vector<LevelLights> levels;
};

// SPEC §3.1 and §3.2 for one point: the interpolated main direction seen from the sphere centre,
// D = normalise(sum_i |u_i| D_{p_i}) for u = normalise(point - centre), unit. A point at the centre
// weighs the three + poles equally.
glm::vec3 interpolatedMainDirection(const Lights& lights, glm::vec3 point);

// SPEC §3 for every patch of every level. Where a projection vanishes (g along a pole, M along pn)
// the fixed perpendicular is the coordinate axis least aligned with the vector, made perpendicular
// to it (for ±x: +y; for ±y and ±z: +x). A top-level patch whose centroid is the sphere centre uses
// its pn as u. Throws aer::Error on a zenith outside (0, 90) degrees or a zero key light.
Lights computeLights(const Mesh& mesh, const Hierarchy& hierarchy, const BakeParams& params);

// What `aer info` reports of one level (SPEC §2.3).
struct LevelSummary {
  uint32_t patch_count = 0;          // all patches of the level
  uint32_t dominant_min = 0, dominant_max = 0;  // dominant interval of face counts
  uint32_t dominant_count = 0;       // patches inside it
};

// What the per-frame size estimate of SPEC §5 reads (weights.hpp computeFrameWeights): the base
// patches (level 1, within theta_base of their seed, so nearly planar) as *parts* of the surface,
// each summarised by its centroid and vector area (sum of a_f n_f over its faces), and for every
// level the dominant patch each part belongs to. A level's dominant patch is visible when one of
// its parts faces the camera with its centroid inside the frustum; its projected area is the sum
// over its parts of max(0, projected area of the part) (SPEC: "full (unclipped)", front-facing).
// Built by weightPartsFromHierarchy (weights.hpp); bakeMesh stores it in the Bake and the .aer.
struct WeightParts {
  std::vector<float> centroid;        // 3 * parts: area-weighted centroid, model units
  std::vector<float> vector_area;     // 3 * parts: sum of a_f n_f (model units^2)
  std::vector<uint32_t> face_count;   // parts: >= 1 each, summing to the mesh's face count
  uint32_t level_count = 0;
  std::vector<uint32_t> level_patch;  // level_count * parts: [l * parts + p] = index of the
                                      // level-l dominant patch containing part p (dominant
                                      // patches numbered in patch id order), or kInvalid
  std::vector<uint32_t> dominant_count;  // level_count: dominant patches of each level, <= parts

  uint32_t partCount() const { return static_cast<uint32_t>(face_count.size()); }
  // Throws aer::Error ("weight parts: <what>") on the first broken invariant above, for a mesh
  // of face_count faces: array sizes, face counts, patch indices in range, finite values.
  void validate(uint32_t mesh_face_count) const;
};

// SPEC §4 result for one level.
struct LevelShading {
  std::vector<uint8_t> face_value;   // faces: round(255 * min(1, E_l / exposure)); 0 in shadow
  float exposure = 1.0f;             // x_l, the 99.5th percentile of E_l over lit faces
  float shadow_fraction = 0.0f;      // share of faces in attached (or cast) shadow
};

// A baked mesh: the mesh, its vertex normals, per-level shading and summaries, and the parts the
// per-frame weights are estimated from.
struct Bake {
  BakeParams params;
  uint64_t source_hash = 0;          // hash of the source mesh's positions and indices
  Mesh mesh;                         // positions and indices (features kept when present)
  std::vector<float> vertex_normals; // 3 * vertices, unit (SPEC §1)
  std::vector<LevelShading> shading; // one per built level
  std::vector<LevelSummary> summary; // one per built level
  WeightParts weight_parts;          // level_count == levelCount()
  float mean_face_area = 0.0f;       // for the view light's weight (SPEC §5)
  BoundingSphere sphere;

  uint32_t levelCount() const { return static_cast<uint32_t>(shading.size()); }
};

// Seconds spent in each stage of bakeMesh (steady clock). total is the whole call: the stages plus
// parameter checks, summaries, hash and copies (loading and writing are outside bakeMesh).
struct BakeTimings {
  double adjacency = 0, geometry = 0, hierarchy = 0, lights = 0, shading = 0, total = 0;
};

// Progress of a bake, called on the baking thread as each stage starts: the stage's name
// ("adjacency", "geometry", "hierarchy", "lights", "shading level 2 of 3", "summaries") and the
// share of the bake done before it, in [0, 1), from the stages' typical shares of the time
// (measured on the generated models: shading ~60%, hierarchy ~15%); then ("done", 1).
using BakeProgress = std::function<void(const std::string& stage, float done)>;

// The whole precompute after loading: adjacency, geometry, hierarchy, lights, shading
// (params.smooth_rule, SmoothSum::kAuto). Throws aer::Error on an invalid mesh or parameters (validateBakeParams).
// Deterministic: the same mesh and params give the same Bake, whatever the thread count.
// progress may be empty; an exception it throws ends the bake (and propagates).
Bake bakeMesh(const Mesh& mesh, const BakeParams& params, BakeTimings* timings = nullptr,
              Hierarchy* hierarchy_out = nullptr, const BakeProgress& progress = {});

// SPEC §4 alone, for tests and tools that already have the stages before it. With
// smooth_rule false, the smooth-region averaging is skipped (each face lit by its own patch).
std::vector<LevelShading> bakeShading(const Mesh& mesh, const Geometry& geometry,
                                      const Hierarchy& hierarchy, const Lights& lights,
                                      bool smooth_rule = true);

// How the smooth-region sum of SPEC §4 is evaluated. For a region R and level l it is
// g(n) = sum_P m_P max(0, n.L_P) / sum_P m_P at each vertex normal n of R's lit faces.
enum class SmoothSum : uint8_t {
  kAuto,       // per (R, l) the cheaper of kExact and kTabulated (what bakeMesh uses)
  kExact,      // the sum as written, O(|S| x vertices of R) per region: the reference
  kTabulated,  // every region with |S| >= 2 tabulated: lights of weight m_P / sum m > 1% exact,
               // the rest as W(n) = sum m_P [n.L_P > 0] L_P / sum m on a cube map of the sphere
               // of normals, bilinear in each cube face; error bound shown by tests/test_bake.cpp
};
struct ShadingOptions {
  bool smooth_rule = true;
  bool local_rule = false;        // with smooth_rule: SmoothRule::kLocal instead of kRegion
  bool cast_shadows = false;      // also ray-cast shadows (needs castShadowsBuiltIn())
  SmoothSum sum = SmoothSum::kAuto;
  uint32_t table_resolution = 0;  // cells per cube-face edge of the table; 0: the default (32)
  std::function<void(uint32_t level)> on_level;  // called as each level (0-based) starts; may be empty
};

// SPEC §4 before exposure: per level, E_l(f) for every face (0 where shadowed) and the shadow
// flags: 1 in attached shadow (n_f . L_Q <= 0), 2 in cast shadow (the ray from the face toward
// L_Q hits the mesh; only with cast_shadows), 0 lit.
struct LevelEnergy {
  std::vector<float> energy;     // faces
  std::vector<uint8_t> shadow;   // faces: 0 lit, 1 attached, 2 cast
  uint32_t exact_regions = 0;    // smooth regions with |S| >= 2 summed exactly ...
  uint32_t tabulated_regions = 0;  // ... and through the table
};
std::vector<LevelEnergy> shadingEnergy(const Mesh& mesh, const Geometry& geometry,
                                       const Hierarchy& hierarchy, const Lights& lights,
                                       const ShadingOptions& options = {});
// SPEC §4 exposure and quantisation of one level: x_l = the 99.5th percentile (nearest rank) of
// E over lit faces (1 when there are none or it is 0), value = round(255 min(1, E / x_l)).
LevelShading exposeLevel(const LevelEnergy& energy);
std::vector<LevelShading> bakeShading(const Mesh& mesh, const Geometry& geometry,
                                      const Hierarchy& hierarchy, const Lights& lights,
                                      const ShadingOptions& options);

// FNV-1a 64 over the mesh's vertex count, face count (u32), positions (f32) and indices (u32),
// as little-endian bytes. face_feature is not hashed (it does not change the bake's geometry).
uint64_t hashMesh(const Mesh& mesh);
// FNV-1a 64 of bytes, continuing from state (the offset basis by default); the .aer checksum.
uint64_t fnv1a64(const void* data, size_t size, uint64_t state = 0xcbf29ce484222325ull);

// Version of the .aer layout this build writes and reads (docs/file-format.md).
inline constexpr uint32_t kAerFormatVersion = 3;
// True when the file exists and starts with the .aer magic "AERBAKE\0" (the extension is not
// looked at). Never throws.
bool isAerFile(const std::string& path);

// The .aer file (docs/file-format.md). write is atomic; read throws aer::Error "<path>: <why>"
// on a missing, truncated, corrupted (checksum) or wrong-version file.
void writeAer(const std::string& path, const Bake& bake);
Bake readAer(const std::string& path);
// The serialised bytes (what writeAer writes), for tests and size reports.
std::vector<uint8_t> serializeAer(const Bake& bake);
Bake deserializeAer(const uint8_t* data, size_t size, const std::string& name);

}  // namespace aer
