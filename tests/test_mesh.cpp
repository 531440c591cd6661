// Mesh geometry, adjacency and components on meshes made in code (SPEC §1).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <utility>

#include "aer/adjacency.hpp"
#include "aer/error.hpp"
#include "aer/mesh.hpp"
#include "test_meshes.hpp"

namespace aer::mesh_test {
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

TEST(MeshAdjacency, LargeMeshesMatchAnEdgeSortOnOneThreadOrTwo) {
  // Above 131072 faces the lists are found in blocks on every thread and joined (adjacency.cpp):
  // they must be an edge sort's, whatever the thread count, across blocks and waves. A grid of
  // 640k faces (two waves) with fins on shared edges (non-manifold: one near the first block
  // border, one in the second wave), a duplicate face and a collapsed one.
  Mesh mesh = test::grid(400, 800);
  const auto addFace = [&](uint32_t a, uint32_t b, uint32_t c) {
    mesh.indices.insert(mesh.indices.end(), {a, b, c});
  };
  for (const uint32_t f : {16383u, 16384u, 600000u}) {
    const uint32_t* t = &mesh.indices[3 * size_t{f}];
    const uint32_t a = t[0], b = t[1];
    mesh.positions.insert(mesh.positions.end(), {0.5f, 0.5f, 1.0f});
    addFace(a, b, mesh.vertexCount() - 1);
  }
  addFace(mesh.indices[3 * 20000], mesh.indices[3 * 20000 + 1], mesh.indices[3 * 20000 + 2]);
  addFace(mesh.indices[3 * 300000], mesh.indices[3 * 300000 + 1], mesh.indices[3 * 300000]);
  const uint32_t faces = mesh.faceCount();
  ASSERT_GT(faces, 32u * 16384u);  // more than a wave

  // The reference: every face's undirected edges, sorted; faces of one edge are adjacent.
  std::vector<std::pair<std::pair<uint32_t, uint32_t>, uint32_t>> edges;
  for (uint32_t f = 0; f < faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = mesh.indices[3 * size_t{f} + k];
      const uint32_t b = mesh.indices[3 * size_t{f} + (k + 1) % 3];
      if (a != b) edges.push_back({{std::min(a, b), std::max(a, b)}, f});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<std::vector<uint32_t>> expected(faces);
  uint32_t edge_count = 0, boundary = 0, non_manifold = 0;
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].first == edges[i].first) ++j;
    ++edge_count;
    boundary += j - i == 1 ? 1 : 0;
    non_manifold += j - i > 2 ? 1 : 0;
    for (size_t x = i; x < j; ++x)
      for (size_t y = i; y < j; ++y)
        if (x != y) expected[edges[x].second].push_back(edges[y].second);
    i = j;
  }
  for (auto& n : expected) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  // Three faces on an edge: each fin's, the duplicate's three, and the collapsed face's one.
  ASSERT_EQ(non_manifold, 7u);

  const int threads = omp_get_max_threads();
  for (const int t : {1, 2}) {
    SCOPED_TRACE(std::to_string(t) + " threads");
    omp_set_num_threads(t);
    const FaceAdjacency adj = buildFaceAdjacency(mesh);
    ASSERT_EQ(adj.faceCount(), faces);
    EXPECT_EQ(adj.edge_count, edge_count);
    EXPECT_EQ(adj.boundary_edges, boundary);
    EXPECT_EQ(adj.non_manifold_edges, non_manifold);
    uint32_t wrong = 0;
    for (uint32_t f = 0; f < faces; ++f) {
      const auto n = adj.neighbours(f);
      if (std::vector<uint32_t>(n.begin(), n.end()) != expected[f] && wrong++ < 5)
        ADD_FAILURE() << "face " << f;
    }
    EXPECT_EQ(wrong, 0u);
  }
  omp_set_num_threads(threads);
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

// Above 131,072 faces the per-face and per-vertex passes run on every thread; the vertices still
// sum their faces in face order. A wavy grid of 135,200 faces with faces collapsed to zero area
// (and so a vertex that only such faces touch) against the formula evaluated here in that order,
// float for float, on one thread and on two.
TEST(MeshGeometry, LargeMeshesGiveTheSameFloatsOnOneThreadOrTwo) {
  Mesh m = test::grid(260, 260, 2.0f);
  for (uint32_t v = 0; v < m.vertexCount(); ++v)
    m.positions[3 * size_t{v} + 2] = 0.1f * std::sin(7.0f * m.positions[3 * size_t{v}]) *
                                     std::cos(5.0f * m.positions[3 * size_t{v} + 1]);
  // Vertex 1000 onto vertex 1001 (its row neighbour): the faces holding both lose their area.
  // The corner vertex 260 lies in one face only, 518 (259, 260, 522): onto vertex 259, it has
  // no face of any area and borrows its face's normal.
  for (int k = 0; k < 3; ++k) {
    m.positions[3 * 1000 + k] = m.positions[3 * 1001 + k];
    m.positions[3 * 260 + k] = m.positions[3 * 259 + k];
  }
  ASSERT_GT(m.faceCount(), 131072u);
  const FaceAdjacency adjacency = buildFaceAdjacency(m);
  std::vector<glm::vec3> sum(m.vertexCount(), glm::vec3(0.0f));
  std::vector<float> areas(m.faceCount());
  uint32_t degenerate = 0;
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* t = &m.indices[3 * size_t{f}];
    const glm::vec3 c =
        glm::cross(m.position(t[1]) - m.position(t[0]), m.position(t[2]) - m.position(t[0]));
    const float len = glm::length(c);
    areas[f] = len > 0.0f ? 0.5f * len : 0.0f;
    if (len == 0.0f) {
      ++degenerate;
      continue;
    }
    for (int k = 0; k < 3; ++k) sum[t[k]] += c;
  }
  ASSERT_GE(degenerate, 3u);
  ASSERT_EQ(sum[260], glm::vec3(0.0f));
  const int threads = omp_get_max_threads();
  std::vector<float> first_normals;
  for (int t : {1, 2}) {
    omp_set_num_threads(t);
    const Geometry g = computeGeometry(m, adjacency);
    EXPECT_EQ(g.degenerate_count, degenerate);
    EXPECT_EQ(g.face_areas, areas);
    for (uint32_t v = 0; v < m.vertexCount(); ++v) {
      if (glm::length(sum[v]) == 0.0f) continue;
      const glm::vec3 n = sum[v] / glm::length(sum[v]);
      ASSERT_EQ(g.vertexNormal(v), n) << "vertex " << v << ", " << t << " threads";
    }
    EXPECT_TRUE(g.degenerate[518]);
    EXPECT_EQ(g.vertexNormal(260), g.faceNormal(518));
    if (first_normals.empty()) {
      first_normals = g.face_normals;
    } else {
      EXPECT_EQ(g.face_normals, first_normals);
    }
  }
  omp_set_num_threads(threads);
}

// The bake makes the face arrays first and the vertex normals once its hierarchy is built: by
// then the face arrays hold unit normals, so computeVertexNormals sums the faces' cross products
// again from the mesh. Against that formula here, float for float, and the fallbacks: a pair of
// faces whose normals cancel (their vertices borrow the first face's normal), a vertex only a
// degenerate face touches (its borrowed normal) and one no face touches (+z).
TEST(MeshGeometry, VertexNormalsMadeAfterTheFaceArrays) {
  Mesh m = test::withDegenerate();
  const auto base = static_cast<uint32_t>(m.vertexCount());
  m.positions.insert(m.positions.end(), {5, 0,  0, 6, 0,  0, 5, 1,  0, 0,    0,  7,  9, 9,
                                         9, 20, 0, 0, 21, 0, 0, 20, 1, 0.3f, 20, -3, 2});
  // base .. base + 2: two faces of opposite normals (their sums cancel); base + 3: in a face of
  // no area only (a repeated vertex); base + 4: in no face.
  m.indices.insert(m.indices.end(),
                   {base, base + 1, base + 2, base, base + 2, base + 1, base + 3, base + 3, base});
  // base + 5: in two faces of unlike areas and normals (weighted by area, not alike).
  m.indices.insert(m.indices.end(), {base + 5, base + 6, base + 7, base + 5, base + 8, base + 6});
  if (!m.face_feature.empty()) m.face_feature.resize(m.faceCount(), 0);
  const uint32_t unreferenced = base + 4;
  const FaceAdjacency adjacency = buildFaceAdjacency(m);
  Geometry g = computeFaceGeometry(m, adjacency);
  EXPECT_TRUE(g.vertex_normals.empty());
  const Geometry faces_only = g;
  computeVertexNormals(m, g);
  EXPECT_EQ(g.face_normals, faces_only.face_normals);  // the face arrays as they were
  std::vector<glm::vec3> sum(m.vertexCount(), glm::vec3(0.0f));
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* t = &m.indices[3 * size_t{f}];
    const glm::vec3 c =
        glm::cross(m.position(t[1]) - m.position(t[0]), m.position(t[2]) - m.position(t[0]));
    if (glm::length(c) == 0.0f) continue;
    for (int k = 0; k < 3; ++k) sum[t[k]] += c;
  }
  for (uint32_t v = base; v <= unreferenced; ++v) ASSERT_EQ(sum[v], glm::vec3(0.0f)) << v;
  for (uint32_t v = 0; v < m.vertexCount(); ++v) {
    SCOPED_TRACE(v);
    if (glm::length(sum[v]) > 0.0f) {
      EXPECT_EQ(g.vertexNormal(v), sum[v] / glm::length(sum[v]));
      continue;
    }
    glm::vec3 expected(0.0f, 0.0f, 1.0f);  // no face: +z
    for (uint32_t f = m.faceCount(); f-- > 0;)
      for (int k = 0; k < 3; ++k)
        if (m.indices[3 * size_t{f} + k] == v) expected = g.faceNormal(f);  // its first face's
    EXPECT_EQ(g.vertexNormal(v), expected);
  }
  EXPECT_EQ(g.vertexNormal(base), g.faceNormal(m.faceCount() - 5));
  EXPECT_EQ(g.vertexNormal(unreferenced), glm::vec3(0.0f, 0.0f, 1.0f));
  EXPECT_EQ(computeGeometry(m, adjacency).vertex_normals, g.vertex_normals);
  Geometry other = computeFaceGeometry(test::cube(), buildFaceAdjacency(test::cube()));
  EXPECT_THROW(computeVertexNormals(m, other), std::invalid_argument);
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
}  // namespace aer::mesh_test
