// Mesh geometry, adjacency and components on meshes made in code (SPEC §1).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "aer/adjacency.hpp"
#include "aer/error.hpp"
#include "aer/mesh.hpp"
#include "test_meshes.hpp"

namespace aer {
namespace {

// Brute force: faces sharing both vertices of an edge, O(F^2).
std::vector<std::vector<uint32_t>> bruteAdjacency(const Mesh& m) {
  std::vector<std::vector<uint32_t>> out(m.faceCount());
  for (uint32_t f = 0; f < m.faceCount(); ++f)
    for (uint32_t g = 0; g < m.faceCount(); ++g) {
      if (f == g) continue;
      int shared = 0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          if (m.indices[3 * f + i] == m.indices[3 * g + j]) {
            ++shared;
            break;
          }
      // Distinct shared vertices; faces in these tests have three distinct vertices.
      if (shared >= 2) out[f].push_back(g);
    }
  return out;
}

TEST(MeshAdjacency, MatchesBruteForceAndIsSymmetric) {
  for (const auto& [name, mesh] : test::allKinds()) {
    SCOPED_TRACE(name);
    const FaceAdjacency adj = buildFaceAdjacency(mesh);
    ASSERT_EQ(adj.faceCount(), mesh.faceCount());
    const auto brute = bruteAdjacency(mesh);
    for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
      auto n = adj.neighbours(f);
      ASSERT_TRUE(std::is_sorted(n.begin(), n.end()));
      EXPECT_EQ(std::vector<uint32_t>(n.begin(), n.end()), brute[f]) << "face " << f;
      for (uint32_t g : n) {
        auto back = adj.neighbours(g);
        EXPECT_TRUE(std::binary_search(back.begin(), back.end(), f));
      }
    }
  }
}

TEST(MeshAdjacency, EulerCharacteristicAndEdgeCounts) {
  struct Case {
    Mesh mesh;
    int chi;
    uint32_t edges, boundary, non_manifold, components;
  };
  const Case cases[] = {
      {test::tetrahedron(), 2, 6, 0, 0, 1},
      {test::cube(), 2, 18, 0, 0, 1},
      {test::grid(4, 3), 1, 4 * 4 + 5 * 3 + 12, 2 * (4 + 3), 0, 1},
      {test::uvSphere(10, 14), 2, 0, 0, 0, 1},
      {test::book(), 1, 7, 6, 1, 1},
  };
  for (const auto& c : cases) {
    const FaceAdjacency adj = buildFaceAdjacency(c.mesh);
    const int chi = static_cast<int>(c.mesh.vertexCount()) - static_cast<int>(adj.edge_count) +
                    static_cast<int>(c.mesh.faceCount());
    EXPECT_EQ(chi, c.chi);
    if (c.edges) {
      EXPECT_EQ(adj.edge_count, c.edges);
    }
    EXPECT_EQ(adj.boundary_edges, c.boundary);
    EXPECT_EQ(adj.non_manifold_edges, c.non_manifold);
    EXPECT_EQ(connectedComponents(adj).count, c.components);
  }
}

TEST(MeshAdjacency, NonManifoldEdgeJoinsAllItsFaces) {
  const FaceAdjacency adj = buildFaceAdjacency(test::book());
  for (uint32_t f = 0; f < 3; ++f) EXPECT_EQ(adj.neighbours(f).size(), 2u);
}

TEST(MeshAdjacency, VertexContactIsNotAdjacency) {
  Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0};
  m.indices = {0, 1, 2, 0, 3, 4};  // two triangles touching at vertex 0
  const FaceAdjacency adj = buildFaceAdjacency(m);
  EXPECT_TRUE(adj.neighbours(0).empty());
  EXPECT_EQ(connectedComponents(adj).count, 2u);
}

TEST(MeshComponents, DisjointUnionAddsComponents) {
  Mesh shifted = test::tetrahedron();
  for (size_t i = 0; i < shifted.positions.size(); i += 3) shifted.positions[i] += 4;
  const Mesh m = test::concat(test::concat(test::cube(), shifted), test::grid(2, 2));
  const Components c = connectedComponents(buildFaceAdjacency(m));
  EXPECT_EQ(c.count, 3u);
  EXPECT_EQ(c.face_component[0], 0u);
  EXPECT_EQ(c.face_component[12], 1u);
  EXPECT_EQ(c.face_component[16], 2u);
}

TEST(MeshGeometry, NormalsAreasAndDegenerateFaces) {
  const Mesh m = test::withDegenerate();
  const FaceAdjacency adj = buildFaceAdjacency(m);
  const Geometry g = computeGeometry(m, adj);
  EXPECT_EQ(g.degenerate_count, 1u);
  EXPECT_EQ(g.degenerate[2], 1);
  EXPECT_FLOAT_EQ(g.face_areas[0], 0.5f);
  EXPECT_FLOAT_EQ(g.face_areas[2], 0.0f);
  // The degenerate face borrows its valid neighbour's normal (+z here).
  EXPECT_NEAR(g.faceNormal(2).z, 1.0f, 1e-6f);
  for (uint32_t v = 0; v < m.vertexCount(); ++v)
    EXPECT_NEAR(glm::length(g.vertexNormal(v)), 1.0f, 1e-5f);
}

TEST(MeshGeometry, CubeNormalsPointOutward) {
  const Mesh m = test::cube();
  const Geometry g = computeGeometry(m, buildFaceAdjacency(m));
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    const glm::vec3 c = (m.position(m.indices[3 * f]) + m.position(m.indices[3 * f + 1]) +
                         m.position(m.indices[3 * f + 2])) /
                        3.0f;
    EXPECT_GT(glm::dot(c, g.faceNormal(f)), 0.0f) << "face " << f;
  }
}

TEST(MeshGeometry, VertexNormalsAreAreaWeightedMeans) {
  for (const auto& [name, mesh] : test::allKinds()) {
    SCOPED_TRACE(name);
    const Geometry g = computeGeometry(mesh, buildFaceAdjacency(mesh));
    for (uint32_t v = 0; v < mesh.vertexCount(); ++v) {
      glm::dvec3 sum(0.0);
      for (uint32_t f = 0; f < mesh.faceCount(); ++f)
        for (int k = 0; k < 3; ++k)
          if (mesh.indices[3 * f + k] == v && !g.degenerate[f])
            sum += static_cast<double>(g.face_areas[f]) * glm::dvec3(g.faceNormal(f));
      if (glm::length(sum) == 0.0) continue;
      EXPECT_NEAR(glm::dot(glm::dvec3(g.vertexNormal(v)), glm::normalize(sum)), 1.0, 1e-5) << v;
    }
  }
}

TEST(MeshGeometry, BoundingSphereContainsEveryVertex) {
  for (const auto& [name, mesh] : test::allKinds()) {
    const BoundingSphere s = boundingSphere(mesh);
    for (uint32_t v = 0; v < mesh.vertexCount(); ++v)
      EXPECT_LE(glm::length(mesh.position(v) - s.center), s.radius) << name;
  }
  const BoundingSphere unit = boundingSphere(test::uvSphere(20, 30));
  EXPECT_NEAR(unit.radius, 1.0f, 0.06f);
}

TEST(MeshValidate, RejectsBrokenMeshes) {
  Mesh m = test::tetrahedron();
  EXPECT_NO_THROW(m.validate());
  Mesh bad_index = m;
  bad_index.indices[5] = 99;
  EXPECT_THROW(bad_index.validate(), Error);
  Mesh nan = m;
  nan.positions[4] = std::nanf("");
  EXPECT_THROW(nan.validate(), Error);
  EXPECT_THROW(Mesh{}.validate(), Error);
}

}  // namespace
}  // namespace aer
