#pragma once
// The adaptive style's stages inside the library (SPEC §8.2, §8.3): the normal fields one at a
// time, and the bake that shades each level as soon as its fields exist.
#include <cstdint>
#include <functional>
#include <vector>

#include "aer/bake.hpp"
#include "aer/hierarchy.hpp"
#include "aer/mesh.hpp"
#include "aer/progress.hpp"

namespace aer {

// Gets field j (1..K), its sigma (model units), whether it was interpolated from the grid
// (NormalFields::interpolated) and its 3 * vertex_count unit normals as snorm16 (component
// value / 32767), to keep or drop.
using FieldConsumer =
    std::function<void(uint32_t j, float sigma, bool interpolated, std::vector<int16_t> normals)>;

// levelNormalFields' fields, handed over one at a time in order j = 1..K (none for a mesh without
// faces or levels), so that a caller need not hold all K + 1. The hierarchy's upper levels may
// have dropped their faces (Hierarchy::dropUpperLevelFaces). Of the geometry only vertex_normals
// is read (the faces' vector areas come from the mesh), so a caller may have freed the rest.
void forEachNormalField(const Mesh& mesh, const Geometry& geometry, const Hierarchy& hierarchy,
                        const ProgressCallback& progress, const FieldConsumer& consume);

// bakeAdaptiveShading(mesh, levelNormalFields(...), params), the same values, holding a field
// only until the last level that needs it is shaded (as int16). Reads geometry.vertex_normals
// only.
std::vector<LevelShading> bakeAdaptive(const Mesh& mesh, const Geometry& geometry,
                                       const Hierarchy& hierarchy, const BakeParams& params,
                                       const ProgressCallback& progress);

}  // namespace aer
