#pragma once
// Face adjacency over shared edges (SPEC §1), as CSR, with the mesh's edge statistics.
// Errors (error.hpp): none but std::bad_alloc. Every function takes a valid Mesh (Mesh::validate;
// loadMesh and bakeMesh guarantee it) and does not check it again.
#include <cstdint>
#include <span>
#include <vector>

#include "aer/mesh.hpp"

namespace aer {

// Two faces are adjacent when they share an edge (both vertex ids). A non-manifold edge (more than
// two faces) makes all of its faces adjacent to each other. Vertex-only contact is not adjacency.
// Edges whose two ends are the same vertex (collapsed faces) connect nothing.
struct FaceAdjacency {
  std::vector<uint32_t> offsets;  // faces + 1; neighbours of f are data[offsets[f] .. offsets[f+1])
  std::vector<uint32_t> data;     // neighbour face ids, each listed once per face, ascending
  uint32_t edge_count = 0;        // distinct undirected edges (collapsed edges excluded)
  uint32_t boundary_edges = 0;    // edges with exactly one face
  uint32_t non_manifold_edges = 0;  // edges with more than two faces

  uint32_t faceCount() const {
    return offsets.empty() ? 0 : static_cast<uint32_t>(offsets.size() - 1);
  }
  std::span<const uint32_t> neighbours(uint32_t f) const {
    return {data.data() + offsets[f], data.data() + offsets[f + 1]};
  }
};

FaceAdjacency buildFaceAdjacency(const Mesh& mesh);

// Vertex -> incident faces, CSR.
struct VertexFaces {
  std::vector<uint32_t> offsets;  // vertices + 1
  std::vector<uint32_t> data;     // face ids, ascending per vertex
};
VertexFaces buildVertexFaces(const Mesh& mesh);

// Edge-connected components of faces: component id per face, ids 0..count-1 in order of the
// lowest face id of each component.
struct Components {
  std::vector<uint32_t> face_component;  // faces
  uint32_t count = 0;
};
Components connectedComponents(const FaceAdjacency& adjacency);

}  // namespace aer
