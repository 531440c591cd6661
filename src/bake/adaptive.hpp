#pragma once
// The adaptive style's stages inside the library (SPEC §8.2, §8.3): the normal fields one at a
// time, and the bake that shades each level as soon as its fields exist.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "aer/bake.hpp"
#include "aer/hierarchy.hpp"
#include "aer/mesh.hpp"
#include "aer/progress.hpp"
#include "common/default_init.hpp"

namespace aer {

// A field's 3 * vertex_count unit normals as snorm16 (component value / 32767).
using FieldNormals = FilledVector<int16_t>;
// A level's tilts, vertex_count floats.
using Tilts = FilledVector<float>;

// Gets field j (1..K), its sigma (model units), whether it was interpolated from the grid
// (NormalFields::interpolated) and its normals, to keep or drop.
using FieldConsumer =
    std::function<void(uint32_t j, float sigma, bool interpolated, FieldNormals normals)>;

// Above this many faces the finest field's points (24 MB and more) are freed once it is made and
// level 0's pieces come from the mesh: the same values either way.
inline constexpr size_t kPiecesFromMeshFaces = size_t{1} << 20;

// levelNormalFields' fields, handed over one at a time in order j = 1..K (none for a mesh without
// faces or levels), so that a caller need not hold all K + 1. The hierarchy's upper levels may
// have dropped their faces (Hierarchy::dropUpperLevelFaces). Of the geometry only vertex_normals
// is read (the faces' vector areas come from the mesh), so a caller may have freed the rest.
// pieces_from_mesh_above: kPiecesFromMeshFaces but for the test that both ways agree.
// vertex_base: empty (made from level 0's face_patch), or what releaseBaseForFields returned.
void forEachNormalField(const Mesh& mesh, const Geometry& geometry, const Hierarchy& hierarchy,
                        const ProgressCallback& progress, const FieldConsumer& consume,
                        size_t pieces_from_mesh_above = kPiecesFromMeshFaces,
                        std::vector<uint32_t> vertex_base = {});

// Each vertex's base patch, that of its lowest-numbered face (kInvalid where no face uses it):
// vertex_count entries. The base level must hold its face_patch.
std::vector<uint32_t> vertexBasePatches(const Mesh& mesh, const Level& base);

// For a caller that keeps no hierarchy after the fields: vertexBasePatches(mesh, base), then
// frees what forEachNormalField does not read of the base level (face_patch, patch_sn, patch_pn,
// patch_seed and the patch adjacency: at 10M faces 70 MB, and the fields' peak). The level then
// holds only what the fields and the level summaries read.
std::vector<uint32_t> releaseBaseForFields(const Mesh& mesh, Level& base);

// bakeAdaptiveShading(mesh, levelNormalFields(...), params), the same values, holding a field
// only until the last level that needs it is shaded (as int16). Reads geometry.vertex_normals
// only.
// vertex_base: as forEachNormalField's.
std::vector<LevelShading> bakeAdaptive(const Mesh& mesh, const Geometry& geometry,
                                       const Hierarchy& hierarchy, const BakeParams& params,
                                       const ProgressCallback& progress,
                                       std::vector<uint32_t> vertex_base = {});

// SPEC §8.3 for one level in its steps, for a bake that sets the gains otherwise (the grid bake of
// SPEC §10: from a histogram over a map's tiles). reference: the level's field (snorm16, 3 per
// vertex); detail: its detail field (snorm16) or the vertex normals (float). levelTilts fills tilt
// (vertex_count floats) and returns how many vertices face away from the light; levelGain is
// G_l = min(gain_max, c_l / p90); toneLevel tones the tilts with it (value and exposure set,
// shadow_fraction 0).
uint64_t levelTilts(const int16_t* reference, const int16_t* detail, uint32_t vertex_count,
                    const BakeParams& params, Tilts& tilt);
uint64_t levelTilts(const int16_t* reference, const float* detail, uint32_t vertex_count,
                    const BakeParams& params, Tilts& tilt);
double levelGain(uint32_t l, uint32_t levels, double p90, const AdaptiveParams& a);
LevelShading toneLevel(uint32_t l, double gain, const Tilts& tilt, const BakeParams& params);
// The field level l (0-based) takes its detail normal from: l + 1 - detail_lag, or 0 (the vertex
// normals).
uint32_t detailField(uint32_t l, const AdaptiveParams& a);
// Per field j (0..levels), the last level (0-based) that reads it, as reference or detail: a
// bake keeps a field only until then (detail_lag fields at a time, not all K + 1).
std::vector<uint32_t> fieldLastUse(uint32_t levels, const AdaptiveParams& a);
// SPEC §10: bakeMesh's grid bake of a mesh with a HeightGrid (bake.hpp): fills bake (all but
// the mesh) and t; false, with nothing filled, where the vertices are not on the grid.
bool bakeOnGrid(const Mesh& mesh, const BakeParams& params, Bake& bake, BakeTimings& t,
                const BakeProgress& progress);
// A unit normal's component as the fields hold it: snorm16, value * kFieldComponentScale (SPEC
// §8.2's fields need no more: 0.002 degrees).
inline constexpr float kFieldComponentScale = 32767.0f;
// Rounded half away from zero, as std::lround rounds (a call into libm for each of three
// components of every vertex of every field): the float scaled is exact in double, and so is
// adding a half there. A NaN packs to 0.
inline int16_t packFieldComponent(float c) {
  const double v = double(std::clamp(c, -1.0f, 1.0f) * kFieldComponentScale);
  return v == v ? static_cast<int16_t>(std::trunc(v + std::copysign(0.5, v))) : int16_t{0};
}

}  // namespace aer
