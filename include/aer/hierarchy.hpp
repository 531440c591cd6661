#pragma once
// The multi-scale patch hierarchy and the smooth regions (SPEC §2), as flat tables.
// Errors (error.hpp): aer::Error from the validate() functions, naming the broken invariant;
// std::invalid_argument when the mesh, geometry and adjacency handed to buildHierarchy disagree.
// Parameters are checked by the bake (validateBakeParams), not here.
#include <cstdint>
#include <glm/vec3.hpp>
#include <span>
#include <vector>

#include "aer/adjacency.hpp"
#include "aer/mesh.hpp"

namespace aer {

// The most levels a hierarchy, a bake, a .aer file and the renderer hold: the one limit.
inline constexpr uint32_t kMaxLevels = 8;

// SPEC §8.1: how the levels are built.
enum class LevelRule : uint8_t {
  kPaper = 0,  // §2.1 base patches, §2.4 clustering, K levels (the paper)
  kSpan = 1,   // §2.1 base patches capped at span_base_faces, then compact merges that grow the
               // patches by a constant factor per level until the top level holds at most
               // span_top_patches (the adaptive style)
};

// SPEC §2 parameters with the paper's defaults. Angles in degrees at this interface.
struct HierarchyParams {
  float base_angle_deg = 10.0f;    // §2.1 theta_base, against the seed face's normal
  float level_angle_deg = 15.0f;   // §2.4 theta_level, between representative normals pn
  float dominant_fraction = 0.9f;  // §2.3 share of a level's patches inside the dominant interval
  float smooth_angle_deg = 10.0f;  // §2.5 theta_smooth, pairwise between neighbouring faces
  uint32_t levels = 3;             // §2.4 K (kSpan: the most levels); fewer when a level stops
  uint64_t seed = 0;               // §2.1 seed order of region growing
  LevelRule rule = LevelRule::kPaper;
  uint32_t span_base_faces = 32;   // kSpan: level-1 patches stop growing at this many faces
  uint32_t span_top_patches = 16;  // kSpan: the top level holds at most this many patches
  // kSpan: false builds the levels above the base without face_patch and patch_faces (as if
  // Hierarchy::dropUpperLevelFaces ran as each was made), so that a large mesh's hierarchy never
  // holds them all (8 bytes a face a level). The bake sets it; the levels are the same.
  bool keep_upper_level_faces = true;
};

// One level of patches. Level index 0 is the paper's level 1 (base patches). Arrays:
struct Level {
  std::vector<uint32_t> face_patch;     // faces: patch id of every face
  std::vector<uint32_t> patch_offsets;  // patches + 1: CSR patch -> faces
  std::vector<uint32_t> patch_faces;    // faces: face ids grouped by patch, ascending per patch
  std::vector<uint32_t> patch_parent;   // patches: patch id in the next level; kInvalid at the top
  std::vector<uint32_t> patch_size;     // patches: face count
  std::vector<float> patch_sn;          // 3 * patches: mean face normal, unit (eq. 1's sn)
  std::vector<float> patch_pn;          // 3 * patches: representative normal, unit (eq. 1's pn)
  std::vector<float> patch_centroid;    // 3 * patches: area-weighted centroid of its faces
  std::vector<float> patch_area;        // patches: summed face area
  std::vector<uint32_t> adj_offsets;    // patches + 1: CSR patch adjacency (shared mesh edge)
  std::vector<uint32_t> adj_data;       // neighbour patch ids, ascending per patch
  std::vector<uint32_t> patch_seed;     // level 0 only (patches): the seed face of each base
                                        // patch (§2.1); empty above level 0
  uint32_t dominant_min = 0;            // §2.3 dominant interval [min, max] of face counts
  uint32_t dominant_max = 0;
  float dominant_fraction = 0.0f;  // share of patches inside it (>= params.dominant_fraction)

  uint32_t patchCount() const { return static_cast<uint32_t>(patch_size.size()); }
  // False for a level above the base whose face_patch and patch_faces were dropped
  // (Hierarchy::dropUpperLevelFaces): faces() is then not to be called.
  bool hasFaces() const { return face_patch.size() == patch_faces.size() && !face_patch.empty(); }
  std::span<const uint32_t> faces(uint32_t p) const {
    return {patch_faces.data() + patch_offsets[p], patch_faces.data() + patch_offsets[p + 1]};
  }
  std::span<const uint32_t> neighbours(uint32_t p) const {
    return {adj_data.data() + adj_offsets[p], adj_data.data() + adj_offsets[p + 1]};
  }
  glm::vec3 pn(uint32_t p) const {
    return {patch_pn[3 * p], patch_pn[3 * p + 1], patch_pn[3 * p + 2]};
  }
  glm::vec3 sn(uint32_t p) const {
    return {patch_sn[3 * p], patch_sn[3 * p + 1], patch_sn[3 * p + 2]};
  }
  glm::vec3 centroid(uint32_t p) const {
    return {patch_centroid[3 * p], patch_centroid[3 * p + 1], patch_centroid[3 * p + 2]};
  }
  bool isDominant(uint32_t p) const {
    return patch_size[p] >= dominant_min && patch_size[p] <= dominant_max;
  }
};

// SPEC §2.5: every face in exactly one region.
struct SmoothRegions {
  std::vector<uint32_t> face_region;  // faces
  std::vector<uint32_t> region_size;  // regions: face count
  uint32_t count() const { return static_cast<uint32_t>(region_size.size()); }
};

struct Hierarchy {
  std::vector<Level> levels;  // 1..params.levels entries (none only for a mesh without faces)
  SmoothRegions smooth;       // empty for LevelRule::kSpan (the adaptive style has no smooth rule)
  uint32_t component_count = 0;        // edge-connected components of the mesh (§2.4 early stop)
  LevelRule rule = LevelRule::kPaper;  // how the levels were built (HierarchyParams::rule)
  // Frees face_patch and patch_faces of every level above the base; the per-patch data stays.
  // A level's faces then follow from the base's and baseAncestors.
  void dropUpperLevelFaces();
  // Rebuilds the arrays dropUpperLevelFaces freed, equal to those buildHierarchy makes.
  void restoreUpperLevelFaces();
  // For every base patch, its patch in level l (patch_parent composed; the identity for l = 0).
  std::vector<uint32_t> baseAncestors(uint32_t l) const;
  // Throws aer::Error naming the first broken invariant (checking dropped levels as restored):
  // every face in exactly one patch per level, CSR consistent, parents consistent (each
  // level-(l+1) patch is a union of level-l patches), sizes and areas match, normals unit.
  void validate(const Mesh& mesh, const FaceAdjacency& adjacency) const;
};

// SPEC §2.1-2.4: base patches, representative normals, dominant scales, clustering, and §2.5.
// Deterministic for given inputs and params.seed, on every standard library (own PRNG and
// shuffle). Choices where SPEC leaves room (details in src/hierarchy/hierarchy.cpp):
//  - §2.1 seeds one at a time, in a Fisher-Yates order of the face ids (splitmix64 stream 0 of
//    params.seed); breadth-first growth against the seed's normal. Degenerate faces are never
//    seeds but join by the same rule with their borrowed normal; any left over join an adjacent
//    patch (closest seed normal, breadth first), and a component of degenerate faces alone is a
//    patch of its own.
//  - §2.4 rule 2 seeds in a Fisher-Yates order of the level's patch ids (stream l). Rules 3 and
//    4 join breadth first, wave by wave (a wave sees the cluster normals of the waves before it).
//    Rule 4's leftovers merge Kruskal-style over adjacent pairs, closest level-l pn first, a pair
//    merging unless both clusters already exceed hi_l.
//  - patch ids: level 0 in seed order; level l+1 in order of each cluster's lowest level-l id.
//  - params.levels == 0 is taken as 1. A mesh without faces gives no level.
// LevelRule::kSpan (SPEC §8.1), in src/hierarchy/hierarchy.cpp [SECTION] spanning levels:
//  - level 1 is §2.1 with each patch's growth stopped at span_base_faces faces;
//  - each next level merges the patches of the one below by rounds of heavy-edge matching
//    (each patch pairs with the unpaired neighbour sharing the most boundary per face, weighted
//    by how alike their mean normals are; seeded order) until its patch count is at most the
//    previous one's divided by the growth factor g = max(4, (F / (span_base_faces *
//    span_top_patches))^(1 / (levels - 1))), so that levels - 1 steps reach the top;
//  - it stops at params.levels levels, once a level holds at most span_top_patches patches (or
//    one per connected component), or when a round of matching merges nothing.
//  No smooth regions are built.
Hierarchy buildHierarchy(const Mesh& mesh, const Geometry& geometry, const FaceAdjacency& adjacency,
                         const HierarchyParams& params);
// The same hierarchy, taking the adjacency and freeing it once the levels no longer need it
// (LevelRule::kSpan: after the base level's patch graph, before the spanning levels, which at 10M
// faces lowers the peak by its 120 MB; the paper's rule needs it to the end, for §2.5).
Hierarchy buildHierarchy(const Mesh& mesh, const Geometry& geometry, FaceAdjacency&& adjacency,
                         const HierarchyParams& params);

// SPEC §2.5 alone (buildHierarchy calls it). The rule is pairwise (angle(n_g, n_h) < theta
// between neighbours), so regions are the components of that graph whatever the seed order;
// region ids follow each region's lowest face id.
SmoothRegions buildSmoothRegions(const Geometry& geometry, const FaceAdjacency& adjacency,
                                 float smooth_angle_deg);

// SPEC §2.2 (eq. 1) for one level whose patches, sizes and sn are set: fills patch_pn.
void computeRepresentativeNormals(Level& level);

// SPEC §2.3 for one level whose patch_size is set: fills dominant_min/max/fraction.
void computeDominantScale(Level& level, float dominant_fraction);

}  // namespace aer
