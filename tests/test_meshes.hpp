#pragma once
// Small meshes made in code, shared by the tests. Each is a closed, boundary, non-manifold,
// degenerate or disconnected case with counts known by hand.
#include <cstdint>
#include <string>
#include <vector>

#include "aer/mesh.hpp"

namespace aer::test {

Mesh tetrahedron();                                      // 4 v, 4 f, closed, chi = 2
Mesh cube();                                             // 8 v, 12 f, closed, outward winding
Mesh grid(uint32_t nx, uint32_t ny, float size = 1.0f);  // (nx+1)(ny+1) v, 2 nx ny f, z = 0
Mesh book();            // three triangles on one edge: 5 v, 3 f, one non-manifold edge
Mesh withDegenerate();  // two triangles plus one of zero area sharing an edge
Mesh uvSphere(uint32_t rings, uint32_t segments, float radius = 1.0f);  // closed
Mesh concat(const Mesh& a, const Mesh& b);                              // disjoint union

// A height field z = height(x, y) over [-1, 1]^2 with n x n cells (grid() recentred).
template <typename Height>
Mesh heightGrid(uint32_t n, Height height) {
  Mesh m = grid(n, n, 2.0f);
  for (uint32_t v = 0; v < m.vertexCount(); ++v) {
    float& x = m.positions[3 * v];
    float& y = m.positions[3 * v + 1];
    x -= 1.0f;
    y -= 1.0f;
    m.positions[3 * v + 2] = height(x, y);
  }
  return m;
}

struct NamedMesh {
  std::string name;
  Mesh mesh;
};
// Every kind above, for tests that loop an invariant over mesh kinds.
std::vector<NamedMesh> allKinds();

}  // namespace aer::test
