#pragma once
// The indexed triangle mesh and its per-element geometry (SPEC §1), as flat arrays.
// Errors (error.hpp): Mesh::validate throws aer::Error naming the first broken invariant (a mesh
// made from user data is checked there); the geometry functions take a valid mesh and its own
// adjacency and do not throw.
#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "aer/appearance.hpp"

namespace aer {

inline constexpr uint32_t kInvalid = ~0u;

// Feature-scale tag carried by generated models (PLY face property `feature`).
enum class Feature : uint8_t { kNone = 0, kSmall = 1, kMid = 2, kLarge = 3 };

// Indexed triangle list. Invariants, checked by validate():
//   positions.size() == 3 * vertexCount(), all finite;
//   indices.size()   == 3 * faceCount() > 0, every index < vertexCount();
//   face_feature is empty or has faceCount() entries (values 0..3, see Feature);
//   appearance as Appearance::validate(faceCount()) checks.
// By convention faces wind counter-clockwise seen from outside; nothing checks it (a mesh whose
// winding is inconsistent is still valid: `aer info` reports it).
// SPEC §10: where a mesh is a DEM's height field, the raster grid its vertices lie on, so that
// the adaptive bake can smooth on the grid (bake.hpp) instead of over the faces. Vertex v lies
// at the centre of cell (c, r) of the window: x = x0 + c step_x, y = y0 + r step_y, in the
// mesh's units (metres), to float rounding; which cells are vertices the positions say
// (gridCells). The window is cells [col0, col0 + columns) x [row0, row0 + rows) of a raster of
// whole_columns x whole_rows, so that tiles of one DEM share the levels of the whole (SPEC
// §10). The core: the cells of the window whose tilts set the levels' gains and that the grid
// bake shades (with two cells round it; beyond, a level is its reference surface): all of it
// unless a map tile says otherwise. Absent (columns == 0) for every mesh but a DEM's.
struct HeightGrid {
  uint32_t columns = 0, rows = 0;
  double x0 = 0.0, y0 = 0.0, step_x = 0.0, step_y = 0.0;
  uint32_t col0 = 0, row0 = 0, whole_columns = 0, whole_rows = 0;
  uint32_t core_x0 = 0, core_y0 = 0, core_width = 0, core_height = 0;
  bool present() const { return columns > 0; }
};

struct Mesh {
  std::vector<float> positions;       // xyz per vertex
  std::vector<uint32_t> indices;      // three vertex ids per face
  std::vector<uint8_t> face_feature;  // optional per-face Feature
  HeightGrid grid;                    // a DEM's raster grid (SPEC §10), else absent
  Appearance appearance;              // the file's colours and textures (SPEC §11), or empty

  uint32_t vertexCount() const { return static_cast<uint32_t>(positions.size() / 3); }
  uint32_t faceCount() const { return static_cast<uint32_t>(indices.size() / 3); }
  glm::vec3 position(uint32_t v) const {
    return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
  }
  // Throws aer::Error naming the first broken invariant.
  void validate() const;
};

struct FaceAdjacency;

// Per-face and per-vertex geometry of a mesh (SPEC §1).
struct Geometry {
  std::vector<float> face_normals;    // 3 * faces, unit; degenerate faces borrow a neighbour's
  std::vector<float> face_areas;      // faces; 0 for degenerate faces
  std::vector<float> vertex_normals;  // 3 * vertices, unit: area-weighted mean of incident faces
  std::vector<uint8_t> degenerate;    // faces; 1 where area is 0 or the normal is not finite
  uint32_t degenerate_count = 0;

  glm::vec3 faceNormal(uint32_t f) const {
    return {face_normals[3 * f], face_normals[3 * f + 1], face_normals[3 * f + 2]};
  }
  glm::vec3 vertexNormal(uint32_t v) const {
    return {vertex_normals[3 * v], vertex_normals[3 * v + 1], vertex_normals[3 * v + 2]};
  }
};

// SPEC §1: degenerate faces take the normal of an adjacent valid face (breadth first, so chains of
// degenerate faces resolve), or +z when no valid face is reachable. Vertices with no valid incident
// face get the normal of any incident face, or +z.
Geometry computeGeometry(const Mesh& mesh, const FaceAdjacency& adjacency);
// computeGeometry in two steps: the face arrays, vertex_normals left empty; then the vertex
// normals from the mesh and those face arrays (face_normals and degenerate, as the first made
// them), the same floats. A caller that needs the faces' arrays first (the bake's hierarchy) makes
// the vertex normals (12 bytes a vertex) once those are done.
Geometry computeFaceGeometry(const Mesh& mesh, const FaceAdjacency& adjacency);
void computeVertexNormals(const Mesh& mesh, Geometry& geometry);

struct BoundingBox {
  glm::vec3 min{0.0f}, max{0.0f};
};
struct BoundingSphere {
  glm::vec3 center{0.0f};
  float radius = 0.0f;
};
BoundingBox boundingBox(const Mesh& mesh);
// Ritter's sphere: contains every vertex, within about 5% of the minimal one.
BoundingSphere boundingSphere(const Mesh& mesh);

}  // namespace aer
