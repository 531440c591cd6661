// Generated test models (include/aer/generate.hpp): determinism, counts, topology, winding and
// feature tags. Edges are counted here by sorting, independently of aer's adjacency.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <glm/geometric.hpp>
#include <vector>

#include "aer/error.hpp"
#include "aer/generate.hpp"
#include "aer/mesh.hpp"

namespace aer::generate_test {
namespace {

glm::dvec3 pos(const Mesh& m, uint32_t v) {
  return {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
}
// Unnormalised face normal (twice the area) from the winding.
glm::dvec3 faceCross(const Mesh& m, uint32_t f) {
  const glm::dvec3 a = pos(m, m.indices[3 * f]), b = pos(m, m.indices[3 * f + 1]),
                   c = pos(m, m.indices[3 * f + 2]);
  return glm::cross(b - a, c - a);
}
glm::dvec3 faceCentre(const Mesh& m, uint32_t f) {
  return (pos(m, m.indices[3 * f]) + pos(m, m.indices[3 * f + 1]) + pos(m, m.indices[3 * f + 2])) /
         3.0;
}

// Structural invariants shared by both models.
void expectWellFormed(const Mesh& m) {
  ASSERT_NO_THROW(m.validate());
  ASSERT_EQ(m.positions.size(), 3 * size_t{m.vertexCount()});
  ASSERT_EQ(m.face_feature.size(), size_t{m.faceCount()});
  for (float p : m.positions) ASSERT_TRUE(std::isfinite(p));
  std::vector<uint8_t> used(m.vertexCount(), 0);
  for (uint32_t i : m.indices) {
    ASSERT_LT(i, m.vertexCount());
    used[i] = 1;
  }
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0) << "unreferenced vertices";
  for (uint8_t t : m.face_feature) ASSERT_LE(t, static_cast<uint8_t>(Feature::kLarge));
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* t = &m.indices[3 * f];
    ASSERT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) << "face " << f;
    ASSERT_GT(glm::length(faceCross(m, f)), 0.0) << "degenerate face " << f;
  }
  // Shared vertices: no two vertices at the same position.
  std::vector<std::array<float, 3>> p(m.vertexCount());
  for (uint32_t v = 0; v < m.vertexCount(); ++v) {
    p[v] = {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
  }
  std::sort(p.begin(), p.end());
  EXPECT_EQ(std::adjacent_find(p.begin(), p.end()), p.end()) << "duplicate vertex positions";
}

struct EdgeCounts {
  size_t edges = 0, boundary = 0, interior = 0, other = 0;  // undirected edges by face count
  size_t repeated_directed = 0;  // directed edges used twice: inconsistent winding
};
EdgeCounts countEdges(const Mesh& m) {
  std::vector<std::pair<uint32_t, uint32_t>> directed;
  directed.reserve(m.indices.size());
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    for (int k = 0; k < 3; ++k)
      directed.emplace_back(m.indices[3 * f + k], m.indices[3 * f + (k + 1) % 3]);
  }
  EdgeCounts c;
  std::vector<std::pair<uint32_t, uint32_t>> sorted = directed;
  std::sort(sorted.begin(), sorted.end());
  c.repeated_directed =
      static_cast<size_t>(sorted.end() - std::unique(sorted.begin(), sorted.end()));
  for (auto& e : directed) {
    if (e.first > e.second) std::swap(e.first, e.second);
  }
  std::sort(directed.begin(), directed.end());
  for (size_t i = 0; i < directed.size();) {
    size_t j = i;
    while (j < directed.size() && directed[j] == directed[i]) ++j;
    ++c.edges;
    (j - i == 1 ? c.boundary : j - i == 2 ? c.interior : c.other) += 1;
    i = j;
  }
  return c;
}

std::array<double, 4> featureShares(const Mesh& m) {
  std::array<double, 4> share{};
  for (uint8_t t : m.face_feature) share[t] += 1.0 / m.faceCount();
  return share;
}

double relativeError(uint32_t got, uint32_t wanted) {
  return std::abs(double(got) - double(wanted)) / wanted;
}

// ---- terrain -----------------------------------------------------------------------------------

TEST(GenerateTerrain, IsDeterministicAndSeeded) {
  const Mesh a = generateTerrain({}), b = generateTerrain({});
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_EQ(a.face_feature, b.face_feature);
  const Mesh c = generateTerrain({.faces = 161000, .seed = 1});
  EXPECT_EQ(c.indices, a.indices);  // same grid
  EXPECT_NE(c.positions, a.positions);
  EXPECT_NE(c.face_feature, a.face_feature);
}

// FNV-1a over the bits of positions, indices and tags.
uint64_t meshHash(const Mesh& m) {
  uint64_t hash = 1469598103934665603ull;
  auto mix = [&hash](uint32_t word) {
    for (int k = 0; k < 4; ++k) hash = (hash ^ ((word >> (8 * k)) & 0xffu)) * 1099511628211ull;
  };
  for (float p : m.positions) {
    uint32_t bits;
    std::memcpy(&bits, &p, sizeof bits);
    mix(bits);
  }
  for (uint32_t i : m.indices) mix(i);
  for (uint8_t t : m.face_feature) mix(t);
  return hash;
}

// Pins the default models to the bit: a change to a generator must be deliberate (the evaluation's
// numbers depend on the models), and a platform whose floating point differs shows up here.
TEST(GenerateTerrain, DefaultModelIsPinned) {
  const Mesh m = generateTerrain({});
  EXPECT_EQ(m.faceCount(), 161312u);  // 284 x 284 cells
  EXPECT_EQ(m.vertexCount(), 285u * 285u);
  EXPECT_EQ(meshHash(m), 7634024360111508541ull) << "the default terrain changed";
}

TEST(GenerateTerrain, FaceCountsWithinTwoPercent) {
  for (uint32_t faces : {161000u, 1250u, 20000u, 99999u, 1000000u}) {
    SCOPED_TRACE(faces);
    const Mesh m = generateTerrain({.faces = faces});
    EXPECT_LE(relativeError(m.faceCount(), faces), 0.02);
    // A regular grid: nx + 1 vertices on the row y = -1, (nx + 1)(ny + 1) vertices, 2 nx ny faces.
    uint32_t row = 0;
    for (uint32_t v = 0; v < m.vertexCount(); ++v) row += m.positions[3 * v + 1] == -1.0f;
    ASSERT_GE(row, 2u);
    const uint32_t nx = row - 1, ny = m.faceCount() / (2 * nx);
    EXPECT_EQ(m.faceCount(), 2 * nx * ny);
    EXPECT_EQ(m.vertexCount(), (nx + 1) * (ny + 1));
  }
  EXPECT_EQ(generateTerrain({.faces = 2}).faceCount(), 2u);
}

TEST(GenerateTerrain, IsAWellFormedHeightFieldFacingUp) {
  const Mesh m = generateTerrain({});
  expectWellFormed(m);
  float zmin = 1e9f, zmax = -1e9f;
  for (uint32_t v = 0; v < m.vertexCount(); ++v) {
    EXPECT_GE(m.positions[3 * v], -1.0f);
    EXPECT_LE(m.positions[3 * v], 1.0f);
    EXPECT_GE(m.positions[3 * v + 1], -1.0f);
    EXPECT_LE(m.positions[3 * v + 1], 1.0f);
    zmin = std::min(zmin, m.positions[3 * v + 2]);
    zmax = std::max(zmax, m.positions[3 * v + 2]);
  }
  EXPECT_GT(zmax - zmin, 0.2f);  // the ridges are there
  EXPECT_LT(zmax - zmin, 1.0f);
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    const glm::dvec3 n = glm::normalize(faceCross(m, f));
    ASSERT_GT(n.z, 0.2) << "face " << f << " does not face +z";  // slopes stay below ~78°
  }
  // A disc: one boundary loop of 2 (nx + ny) edges, every other edge shared by two faces with
  // opposite directions.
  const EdgeCounts e = countEdges(m);
  EXPECT_EQ(e.boundary, 4u * 284u);
  EXPECT_EQ(e.other, 0u);
  EXPECT_EQ(e.repeated_directed, 0u);
  EXPECT_EQ(int64_t(m.vertexCount()) - int64_t(e.edges) + int64_t(m.faceCount()), 1);  // chi = 1
}

TEST(GenerateTerrain, EveryFeatureScaleIsPresent) {
  for (uint32_t seed : {0u, 1u, 2u, 17u, 12345u}) {
    SCOPED_TRACE(seed);
    const std::array<double, 4> share =
        featureShares(generateTerrain({.faces = 161000, .seed = seed}));
    EXPECT_GT(share[1], 0.05);  // small (bumps)
    EXPECT_GT(share[2], 0.10);  // mid (hills)
    EXPECT_GT(share[3], 0.10);  // large (ridge and valley flanks)
    EXPECT_GT(share[0], 0.01);  // some plain ground between features
  }
}

// Small features are steep: on a bump, face normals tilt well beyond the 10° base-patch
// threshold, so each bump spans several base patches; unfeatured ground stays nearly flat.
TEST(GenerateTerrain, FeaturesTiltNormalsBeyondTenDegrees) {
  const Mesh m = generateTerrain({});
  std::array<size_t, 4> steep{}, all{};
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    ++all[m.face_feature[f]];
    steep[m.face_feature[f]] +=
        glm::normalize(faceCross(m, f)).z < std::cos(15.0 * 3.14159265358979 / 180.0);
  }
  auto share = [&](Feature k) {
    return double(steep[size_t(k)]) / double(std::max<size_t>(all[size_t(k)], 1));
  };
  EXPECT_GT(share(Feature::kSmall), 0.3);
  EXPECT_GT(share(Feature::kMid), 0.3);
  EXPECT_GT(share(Feature::kLarge), 0.3);
  EXPECT_LT(share(Feature::kNone), 0.05);
}

TEST(GenerateTerrain, RejectsImpossibleFaceCounts) {
  EXPECT_THROW(generateTerrain({.faces = 0}), Error);
  EXPECT_THROW(generateTerrain({.faces = 1}), Error);
  EXPECT_THROW(generateTerrain({.faces = 4'000'000'000u}), Error);
}

// ---- relief sphere -----------------------------------------------------------------------------

TEST(GenerateReliefSphere, IsDeterministicAndSeeded) {
  const Mesh a = generateReliefSphere({}), b = generateReliefSphere({});
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_EQ(a.face_feature, b.face_feature);
  const Mesh c = generateReliefSphere({.faces = 140000, .seed = 1});
  EXPECT_EQ(c.indices, a.indices);
  EXPECT_NE(c.positions, a.positions);
}

TEST(GenerateReliefSphere, DefaultModelIsPinned) {
  const Mesh m = generateReliefSphere({});
  EXPECT_EQ(m.faceCount(), 139968u);  // 108^3 cube cells
  EXPECT_EQ(meshHash(m), 2045128700655870666ull) << "the default relief sphere changed";
}

TEST(GenerateReliefSphere, FaceCountsWithinTwoPercent) {
  for (uint32_t faces : {4000u, 5001u, 20000u, 77777u, 1000000u}) {
    SCOPED_TRACE(faces);
    const Mesh m = generateReliefSphere({.faces = faces});
    EXPECT_LE(relativeError(m.faceCount(), faces), 0.02);
    EXPECT_EQ(m.vertexCount(), m.faceCount() / 2 + 2);  // closed, genus 0
  }
  EXPECT_EQ(generateReliefSphere({.faces = 12}).faceCount(), 12u);  // a cube
}

TEST(GenerateReliefSphere, IsClosedOutwardAndNearUnit) {
  for (uint32_t faces : {12u, 1000u, 140000u}) {
    SCOPED_TRACE(faces);
    const Mesh m = generateReliefSphere({.faces = faces});
    expectWellFormed(m);
    const EdgeCounts e = countEdges(m);
    EXPECT_EQ(e.boundary, 0u);
    EXPECT_EQ(e.other, 0u);
    EXPECT_EQ(e.repeated_directed, 0u);  // consistent winding
    EXPECT_EQ(int64_t(m.vertexCount()) - int64_t(e.edges) + int64_t(m.faceCount()), 2);
    double volume = 0.0;  // sum of signed tetrahedra with the origin
    size_t inward = 0;
    for (uint32_t f = 0; f < m.faceCount(); ++f) {
      const glm::dvec3 c = faceCentre(m, f), n = faceCross(m, f);
      volume += glm::dot(c, n) / 6.0;
      inward += glm::dot(c, n) <= 0.0;
    }
    EXPECT_EQ(inward, 0u);
    if (faces >= 1000) {
      EXPECT_NEAR(volume, 4.0 / 3.0 * 3.14159265, 0.25);
    }
    for (uint32_t v = 0; v < m.vertexCount(); ++v) {
      const double r = glm::length(pos(m, v));
      ASSERT_GT(r, 0.9);
      ASSERT_LT(r, 1.1);
    }
  }
}

TEST(GenerateReliefSphere, TrianglesAreNearUniform) {
  const Mesh m = generateReliefSphere({});
  double amin = 1e9, amax = 0.0;
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    const double a = glm::length(faceCross(m, f));
    amin = std::min(amin, a);
    amax = std::max(amax, a);
  }
  EXPECT_LT(amax / amin, 3.0);
}

TEST(GenerateReliefSphere, FeaturesAreWhereTheTagsSay) {
  for (uint32_t seed : {0u, 1u, 99u}) {
    SCOPED_TRACE(seed);
    const Mesh m = generateReliefSphere({.faces = 140000, .seed = seed});
    const std::array<double, 4> share = featureShares(m);
    EXPECT_GT(share[1], 0.02);  // dents: 52 of them, ~3.4%
    EXPECT_GT(share[2], 0.2);   // groove: |z| < 0.28
    EXPECT_GT(share[3], 0.15);  // blobs
    // Dents and the groove are carved in (radius < 1), blobs raised (radius > 1).
    std::array<double, 4> radius{}, count{};
    for (uint32_t f = 0; f < m.faceCount(); ++f) {
      radius[m.face_feature[f]] += glm::length(faceCentre(m, f));
      count[m.face_feature[f]] += 1.0;
    }
    for (int k = 0; k < 4; ++k) radius[k] /= std::max(count[k], 1.0);
    EXPECT_LT(radius[1], 0.997);
    EXPECT_LT(radius[2], 0.98);
    EXPECT_GT(radius[3], 1.02);
    EXPECT_NEAR(radius[0], 1.0, 0.01);
    // The groove is around the equator, the dents in the northern hemisphere.
    for (uint32_t f = 0; f < m.faceCount(); ++f) {
      const glm::dvec3 c = glm::normalize(faceCentre(m, f));
      if (m.face_feature[f] == static_cast<uint8_t>(Feature::kMid)) {
        ASSERT_LT(std::abs(c.z), 0.3);
      }
      if (m.face_feature[f] == static_cast<uint8_t>(Feature::kSmall)) {
        ASSERT_GT(c.z, 0.35);
      }
    }
  }
}

TEST(GenerateReliefSphere, RejectsImpossibleFaceCounts) {
  EXPECT_THROW(generateReliefSphere({.faces = 0}), Error);
  EXPECT_THROW(generateReliefSphere({.faces = 11}), Error);
  EXPECT_THROW(generateReliefSphere({.faces = 4'000'000'000u}), Error);
}

}  // namespace
}  // namespace aer::generate_test
