#pragma once
// Enhancement lights (SPEC §3) and baked per-face shading (SPEC §4): everything the renderer
// needs to draw a mesh without its source file, as flat arrays. Stored in the .aer file.
// Errors (error.hpp): aer::Error for the user's errors — parameters out of range
// (validateBakeParams, named by field), an invalid mesh, .aer files that are missing, damaged or of
// another version (readAer, deserializeAer), writes that fail (writeAer). std::invalid_argument
// when a stage is handed the products of another mesh or hierarchy (geometry, adjacency, lights,
// normal fields of another mesh).
#include <cstdint>
#include <functional>
#include <glm/vec3.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "aer/hierarchy.hpp"
#include "aer/io.hpp"
#include "aer/mesh.hpp"
#include "aer/progress.hpp"
#include "aer/weights.hpp"

namespace aer {

struct FaceAdjacency;

// The two styles (SPEC §8). A registry: every list of styles (parsing, --help, the viewer's
// switch, aer info) iterates kStyles, so adding one touches this table and the code that bakes it.
enum class Style : uint8_t {
  kPaper = 0,     // SPEC §1-§7 as the article writes them: per-face shading, eq. 2 weights
  kAdaptive = 1,  // SPEC §8: levels that span the object, each shading its own band of scales,
                  // per-vertex values, weights that follow the on-screen size (the default)
};
struct StyleInfo {
  Style style;
  const char* name;     // as --style takes it
  const char* summary;  // one line for --help and the viewer
};
inline constexpr StyleInfo kStyles[] = {
    {Style::kAdaptive, "adaptive",
     "levels spanning the object, each its own band of scales, no black, blend by on-screen size"},
    {Style::kPaper, "paper", "the article as written: per-face shading, eq. 2 weights"},
};
const char* styleName(Style style);
// Throws aer::Error "unknown style \"x\" (adaptive or paper)".
Style parseStyle(std::string_view name);

// How a lit face is shaded inside its smooth region (SPEC §4, paper §3.3); the paper style only.
enum class SmoothRule : uint8_t {
  kRegion = 0,  // as written (the reference): the lights of every level-l patch in the region,
                // weighted by their faces there
  kLocal = 1,   // SPEC §4's local variant: only the face's own patch and the patches adjacent to
                // it, inside the region, weighted the same way
  kOff = 2,     // the face's own patch light alone: the seams of the paper's Fig. 7b
};
const char* smoothRuleName(SmoothRule rule);  // "region", "local", "off"
// Throws aer::Error "smooth rule: ..." for anything but those names.
SmoothRule parseSmoothRule(const std::string& name);

// SPEC §8.3: the tone of the adaptive style's levels (bakeAdaptiveShading below).
struct AdaptiveParams {
  float floor = 0.2f;         // value where the surface faces far away from the light, [0, 1)
  float mid = 0.72f;          // value on the level's reference surface, in (floor, 1)
  float contrast = 4.0f;      // c_1: logit units at the finest level's P90 tilt, > 0
  float contrast_top = 4.0f;  // c_K at the top level, > 0
  float gain_max = 25.0f;     // the most gain per unit tilt (smooth surfaces: no amplified noise)
  uint32_t detail_lag = 3;    // levels between a level's reference and its detail normal, >= 1
};

// Parameters of the whole bake. Angles in degrees at this interface. The member initialisers are
// the default style's (adaptive); defaultBakeParams(Style::kPaper) gives the paper's.
struct BakeParams {
  Style style = Style::kAdaptive;
  HierarchyParams hierarchy = spanningHierarchyDefaults();
  float zenith_deg = 75.0f;  // SPEC §3.3 theta_z from each patch's pn
  // SPEC §3.1 key direction g (normalised on use), world coordinates: up-left-front in aer's z-up
  // frame (up +z, the orbit's front view from -y), i.e. light from above. y-up models: -1,2,1.
  glm::vec3 key_light{-1.0f, -1.0f, 2.0f};
  // The model's up axis (unit, world coordinates): not used by the shading itself (key_light is
  // what lights it), but stored in the .aer so that every command orbits about it unless told
  // otherwise (camera.hpp orbitFrame). The apps set it from --up, with key_light = keyLightForUp.
  glm::vec3 up{0.0f, 0.0f, 1.0f};
  bool cast_shadows = false;  // SPEC §4 optional ray-cast shadows (Embree); paper
  SmoothRule smooth_rule = SmoothRule::kRegion;  // SPEC §4 smooth regions; paper style only
  AdaptiveParams adaptive;                       // SPEC §8.3; adaptive style only
  // SPEC §10, a DEM's grid bake only: the levels' gains G_l, fixed (the tiles of a map take the
  // whole DEM's, gridGains of their merged GridCore); empty: from the bake's own tilts. Not
  // stored (the .aer keeps each level's gain as its exposure).
  std::vector<float> grid_gains;

  // The hierarchy's own defaults for the adaptive style: HierarchyParams{} with LevelRule::kSpan
  // and up to kMaxLevels levels.
  static HierarchyParams spanningHierarchyDefaults() {
    HierarchyParams h;
    h.rule = LevelRule::kSpan;
    h.levels = kMaxLevels;
    return h;
  }
};
// The defaults of a style: BakeParams{} for kAdaptive; for kPaper the paper's (SPEC §2-§4:
// LevelRule::kPaper, 3 levels).
BakeParams defaultBakeParams(Style style);

// Throws aer::Error naming the first parameter out of range (by its name in this struct, as
// "bake parameters: zenith_deg must be in (0, 90) degrees, got 95"): zenith and the three angles
// in (0, 90) degrees, dominant_fraction in (0, 1], levels 1..kMaxLevels, key light finite and
// non-zero, up finite and of unit length (within 1e-4), style and smooth_rule among theirs,
// hierarchy.rule the style's (kSpan for adaptive), span_base_faces >= 1 and span_top_patches
// in 4..64 (adaptive), the adaptive tone with 0 <= floor < mid < 1, cast_shadows only in the paper
// style and where castShadowsBuiltIn(). bakeMesh calls it.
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
  glm::vec3 pole_direction[6];  // SPEC §3.1 D_p for +x, -x, +y, -y, +z, -z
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
  uint32_t patch_count = 0;                     // all patches of the level
  uint32_t dominant_min = 0, dominant_max = 0;  // dominant interval of face counts
  uint32_t dominant_count = 0;                  // patches inside it
};

// One level's baked shading. Style::kPaper (SPEC §4): one value per face,
// round(255 * min(1, E_l / exposure)), 0 in shadow. Style::kAdaptive (SPEC §8.3): one value per
// vertex, round(255 * (floor + (1 - floor) * tone(r))), interpolated across faces when drawn.
struct LevelShading {
  std::vector<uint8_t> value;    // faces (paper) or vertices (adaptive)
  float exposure = 1.0f;         // paper: x_l, the 99.5th percentile of E_l over lit faces;
                                 // adaptive: the level's gain G_l
  float shadow_fraction = 0.0f;  // share of faces (paper) or vertices (adaptive) in attached
                                 // (or cast) shadow
};

// A baked mesh: the mesh, its vertex normals, per-level shading and summaries, and the parts the
// per-frame weights are estimated from.
struct Bake {
  BakeParams params;
  uint64_t source_hash = 0;           // hash of the source mesh's positions and indices
  Mesh mesh;                          // positions and indices (features kept when present)
  std::vector<float> vertex_normals;  // 3 * vertices, unit (SPEC §1)
  std::vector<LevelShading> shading;  // one per built level
  std::vector<LevelSummary> summary;  // one per built level
  WeightParts weight_parts;           // level_count == levelCount()
  float mean_face_area = 0.0f;        // for the view light's weight (SPEC §5)
  BoundingSphere sphere;
  // SPEC §10: the DEM raster the mesh was read from (its grid, CRS, --z-scale), when it was one;
  // the apps set it from LoadStats, and the .aer keeps it (format version 8), so that aer map
  // draws a baked DEM on its grid.
  bool from_dem = false;
  DemInfo dem;

  uint32_t levelCount() const { return static_cast<uint32_t>(shading.size()); }
  // Whether LevelShading::value holds one value per vertex (the adaptive style) or per face.
  bool perVertex() const { return params.style == Style::kAdaptive; }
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
using BakeProgress = ProgressCallback;

// The whole precompute after loading: adjacency, geometry, hierarchy, lights, shading
// (params.smooth_rule, SmoothSum::kAuto). Throws aer::Error on an invalid mesh or parameters
// (validateBakeParams). Deterministic: the same mesh and params give the same Bake, whatever the
// thread count. progress may be empty; an exception it throws ends the bake (and propagates).
Bake bakeMesh(const Mesh& mesh, const BakeParams& params, BakeTimings* timings = nullptr,
              Hierarchy* hierarchy_out = nullptr, const BakeProgress& progress = {});
// The same, moving the mesh into the Bake instead of copying it (a 10M-face mesh is 180 MB).
Bake bakeMesh(Mesh&& mesh, const BakeParams& params, BakeTimings* timings = nullptr,
              Hierarchy* hierarchy_out = nullptr, const BakeProgress& progress = {});

// SPEC §8.2 (the adaptive style): the normal fields the levels shade with, per vertex. Field 0 is
// the mesh's vertex normals (SPEC §1); field j (1..K) is the face normals' kernel average at the
// scale of level j's patches: N_j(p) = normalise(sum over faces of K(|c_f - p| / S_j) a_f n_f),
// K(t) = (1 - t^2)^3 for t < 1, S_j = 2.5 sigma_j, sigma_j = sqrt(A_j / pi) with A_j the mean area
// of level j's patches, at most a quarter of the bounding radius. Field 1 sums over the faces
// themselves; field j > 1 over the patches of a level at most 0.6 sigma_j wide, long ones cut
// into pieces, with a second-order correction for the kernel's variation across each, and where
// a grid of side 0.15 sigma_j has many vertices to a cell, at the grid's corners, interpolated
// trilinearly (src/bake/adaptive.cpp): within about 0.2 degrees of the sum over faces, in
// 100-200 sample terms a vertex (or a corner). With a single level, field 1 is
// smoothVertexNormals instead.
struct NormalFields {
  uint32_t vertex_count = 0;
  uint32_t field_count = 0;           // K + 1
  std::vector<float> normals;         // field_count * vertex_count * 3: field j of vertex v at
                                      // [(j * vertex_count + v) * 3 + xyz], unit
  std::vector<float> sigma;           // field_count: sigma_j in model units (0 for field 0)
  std::vector<uint8_t> interpolated;  // field_count: 1 where field j was made on the grid
  glm::vec3 normal(uint32_t field, uint32_t v) const {
    const size_t o = (static_cast<size_t>(field) * vertex_count + v) * 3;
    return {normals[o], normals[o + 1], normals[o + 2]};
  }
};
// progress (progress.hpp) gets ("normal field h of K", share of the fields done) as each starts.
NormalFields levelNormalFields(const Mesh& mesh, const Geometry& geometry,
                               const FaceAdjacency& adjacency, const Hierarchy& hierarchy,
                               const ProgressCallback& progress = {});

// SPEC §8.3 for every level, from the fields above. Level l (1-based) has the reference normal
// N = field l and the detail normal n = field max(0, l - detail_lag) at each vertex; its light is
// SPEC §3.3's on the reference: L = normalise(cos(zenith) N + sin(zenith) t / max(|t|, 0.25)),
// t = g - (g.N) N the key direction's tangent part (so the light comes from the same side
// everywhere and varies smoothly). The vertex's tilt u = (n.L - N.L) / sin(zenith) (about the
// sine of n's lean toward the light; 0 on the reference). Each level is exposed on its own: gain
// G_l = min(gain_max, c_l / P90(|u|)), c_l running from `contrast` at level 1 to `contrast_top`
// at the top; value = floor + (1 - floor) logistic(core_l(G_l u) + logit((mid - floor) /
// (1 - floor))), core_l(x) = sign(x) max(|x| - c_l, 0) with c_l = max(0.3, 1.4 / 2^(l - 1))
// logit units (small tilts are the reference surface: no tessellation, no halos).
// exposure = G_l; shadow_fraction = share of vertices with n.L <= 0.
std::vector<LevelShading> bakeAdaptiveShading(const Mesh& mesh, const NormalFields& fields,
                                              const BakeParams& params);

// SPEC §10: the grid bake. bakeMesh bakes a mesh whose HeightGrid is present (a DEM's, as
// loadMesh reads it) in the adaptive style on its raster grid: no hierarchy; level l (0-based) has
// sigma_l = 1.26 cell 2^l metres (cell: the geometric mean of the cell's sides), as many levels
// as the whole raster (HeightGrid::whole_*) needs for its top level to hold at most
// span_top_patches discs of pi sigma^2 (at most hierarchy.levels); field l + 1 is the squares'
// vector areas blurred by a Gaussian of sigma_l in the plane (three box filters from 2 cells up),
// read at each vertex from its four squares; the shading is bakeAdaptiveShading's on those fields,
// with P90 from a histogram of |u| over the grid's core (kGridTiltBins bins a level, 0.54% wide)
// unless params.grid_gains fixes the gains; the weight parts are blocks of 8 x 8 cells of the
// whole raster, level_area pi sigma_l^2; summary: patch_count = the surface's area over pi
// sigma^2, dominant_min = dominant_max = faces in such a disc. Where the positions do not lie on
// the grid (a stale HeightGrid), the mesh bake runs instead.
std::vector<double> gridLevelSigmas(const HeightGrid& grid, const HierarchyParams& params);
// The overlap (cells) round a tile's core within which its grid bake's core vertices, and the
// view light's smoothed normals, are the whole DEM's: the widest level's filter support and 2.
uint32_t gridOverlapCells(const HeightGrid& grid, const HierarchyParams& params);
// The grid bake's field of scale sigma (metres) at every vertex: 3 floats a vertex, unit (to the
// snorm16 the bake keeps). std::invalid_argument for a mesh without a grid or off it.
std::vector<float> gridNormalField(const Mesh& mesh, double sigma);
inline constexpr uint32_t kGridTiltBins = 4096;
// What the tiles of a map share (SPEC §10): per level the histogram of |u| over the core's
// vertices, and the core's blocks as weight parts (magnification form, every face of the core's
// squares once) with their area and faces. merge appends another tile's (the same levels; the
// first merge into an empty GridCore copies).
struct GridCore {
  uint32_t level_count = 0;
  std::vector<uint64_t> tilt_counts;  // level_count * kGridTiltBins
  WeightParts parts;
  double face_area = 0.0;
  uint64_t face_count = 0;
  void merge(const GridCore& other);
};
// The GridCore of a DEM mesh's core (HeightGrid::core_*): its fields and tilts, no tone.
// std::invalid_argument for a mesh without a grid or whose vertices are not on it.
GridCore summariseGridCore(const Mesh& mesh, const BakeParams& params);
// G_l of every level from the histograms (as bakeAdaptiveShading's P90, to the bin).
std::vector<float> gridGains(const std::vector<uint64_t>& tilt_counts, uint32_t levels,
                             const BakeParams& params);

// The vertex normals smoothed by `passes` passes of: each vertex takes the face-area-weighted sum
// over its faces of the faces' three vertex normals, normalised (vertices of no valid face keep
// theirs). Deterministic (face order). Each pass spreads a normal over about 0.58 mean edges on a
// regular mesh, growing with the square root of the passes; smoothingPasses(mesh, sigma) is the
// count (1..8) for a spread of sigma model units. The renderer's far view light (SPEC §8.4), and
// field 1 of levelNormalFields for a single level. vertex_normals: 3 * vertices, unit.
uint32_t smoothingPasses(const Mesh& mesh, double sigma);
// The passes of the adaptive style's far view light normals (about 1.6 mean edges).
inline constexpr uint32_t kViewLightSmoothingPasses = 8;
std::vector<float> smoothVertexNormals(const Mesh& mesh, const std::vector<float>& vertex_normals,
                                       uint32_t passes);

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
  bool local_rule = false;    // with smooth_rule: SmoothRule::kLocal instead of kRegion
  bool cast_shadows = false;  // also ray-cast shadows (needs castShadowsBuiltIn())
  SmoothSum sum = SmoothSum::kAuto;
  uint32_t table_resolution = 0;  // cells per cube-face edge of the table; 0: the default (32)
  std::function<void(uint32_t level)>
      on_level;  // called as each level (0-based) starts; may be empty
};

// SPEC §4 before exposure: per level, E_l(f) for every face (0 where shadowed) and the shadow
// flags: 1 in attached shadow (n_f . L_Q <= 0), 2 in cast shadow (the ray from the face toward
// L_Q hits the mesh; only with cast_shadows), 0 lit.
struct LevelEnergy {
  std::vector<float> energy;       // faces
  std::vector<uint8_t> shadow;     // faces: 0 lit, 1 attached, 2 cast
  uint32_t exact_regions = 0;      // smooth regions with |S| >= 2 summed exactly ...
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
// FNV-1a 64 of bytes, continuing from state (the offset basis by default); the source hash, and
// the .aer checksum up to version 6.
uint64_t fnv1a64(const void* data, size_t size, uint64_t state = 0xcbf29ce484222325ull);

// Versions of the .aer layout (docs/file-format.md). This build writes kAerFormatVersion (7: the
// style and the up axis stored, the shading values packed, the checksum XXH3-64) except for a
// paper-style bake whose up is +z, which it writes as kAerFormatVersionPaper (3, the layout it has
// always had, so such a bake stays byte for byte what it was). It reads 3, 4 (the adaptive style
// before the up axis was stored), 5 (values unpacked), 6 (the checksum FNV-1a 64) and 7; a file
// of version 3 or 4 reads as up +z, the axis every command assumed then.
inline constexpr uint32_t kAerFormatVersion = 7;
// A bake of a DEM raster (Bake::from_dem): version 7 and a last section GEOR with its DemInfo.
inline constexpr uint32_t kAerFormatVersionGeo = 8;
// A bake of a mesh with its own colours (Mesh::appearance, SPEC §11): version 7 and a last
// section APPR with the corner colours, texture coordinates and textures (as the model stored
// them: PNG or JPEG bytes, decoded again on reading).
inline constexpr uint32_t kAerFormatVersionAppearance = 9;
inline constexpr uint32_t kAerFormatVersionFnv = 6;  // the last whose checksum is FNV-1a 64
inline constexpr uint32_t kAerFormatVersionUnpacked = 5;
inline constexpr uint32_t kAerFormatVersionPaper = 3;
inline constexpr uint32_t kAerFormatVersionNoUp = 4;
// The version serializeAer writes for this bake (3 or 7, as above; 8 for a DEM's bake, 9 for a
// bake with appearance).
uint32_t aerFormatVersion(const Bake& bake);
// The checksum that ends a file of this version, of its size bytes before the trailer: FNV-1a 64
// up to version 6, XXH3-64 (seed 0) from 7.
uint64_t aerChecksum(uint32_t version, const void* data, size_t size);
// True when the file exists and starts with the .aer magic "AERBAKE\0" (the extension is not
// looked at). Never throws.
bool isAerFile(const std::string& path);

// What a bake stores beyond its mesh and vertex normals (the paper's "precompute space", SPEC
// §7), as the .aer file holds it: the shading values (SHAD's values; packed in format 6, so
// enhancementBytes compresses them to know) and the summaries (SHAD's per-level header, SUMM,
// PART).
struct EnhancementBytes {
  uint64_t shading = 0, summaries = 0;
};
EnhancementBytes enhancementBytes(const Bake& bake);

// The .aer file (docs/file-format.md). write is atomic and streamed (no second copy of the file
// in memory) and returns the file's size; read throws aer::Error "<path>: <why>" on a missing,
// truncated, corrupted (checksum) or wrong-version file.
// stored, when given, gets the enhancement data's bytes as written (enhancementBytes, without
// packing the values a second time).
uint64_t writeAer(const std::string& path, const Bake& bake, const ProgressCallback& progress = {},
                  EnhancementBytes* stored = nullptr);
Bake readAer(const std::string& path);
// The serialised bytes (what writeAer writes), for tests and size reports.
std::vector<uint8_t> serializeAer(const Bake& bake);
Bake deserializeAer(const uint8_t* data, size_t size, const std::string& name);

}  // namespace aer
