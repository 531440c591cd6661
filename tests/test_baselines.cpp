// Baselines of SPEC §6 on meshes made in code: Exaggerated Shading's smoothed normals and shading.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <stdexcept>
#include <vector>

#include "aer/adjacency.hpp"
#include "aer/baselines.hpp"
#include "aer/error.hpp"
#include "aer/mesh.hpp"
#include "test_meshes.hpp"

namespace aer::baselines_test {
namespace {

Geometry geometryOf(const Mesh& mesh) {
  return computeGeometry(mesh, buildFaceAdjacency(mesh));
}

// Deterministic value in [-1, 1] from an integer.
float hashNoise(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return static_cast<float>(x & 0xffffff) / static_cast<float>(0x7fffff) - 1.0f;
}

// A unit grid displaced in z by bumps at three scales plus per-vertex noise.
Mesh bumpedGrid(uint32_t n) {
  Mesh m = test::grid(n, n);
  const float two_pi = 6.28318531f;
  for (uint32_t v = 0; v < m.vertexCount(); ++v) {
    const float x = m.positions[3 * v], y = m.positions[3 * v + 1];
    m.positions[3 * v + 2] =
        0.05f * std::sin(two_pi * 1.5f * x) * std::cos(two_pi * y) +
        0.01f * std::sin(two_pi * 7.0f * x + 1.0f) * std::sin(two_pi * 6.0f * y) +
        0.002f * hashNoise(v);
  }
  return m;
}

// Mean squared deviation of field `i` from its mean, over all vertices.
float normalVariance(const SmoothedNormals& s, uint32_t field) {
  glm::dvec3 mean(0.0);
  for (uint32_t v = 0; v < s.vertex_count; ++v) mean += glm::dvec3(s.normal(field, v));
  mean /= static_cast<double>(s.vertex_count);
  double var = 0.0;
  for (uint32_t v = 0; v < s.vertex_count; ++v) {
    const glm::dvec3 d = glm::dvec3(s.normal(field, v)) - mean;
    var += glm::dot(d, d);
  }
  return static_cast<float>(var / s.vertex_count);
}

// The header's kernel, written out again: K(t) = (1 - t^2/2.5^2)^2 for t < 2.5.
float kernel(float d2, float sigma) {
  const float r2 = 2.5f * sigma * 2.5f * sigma;
  if (d2 >= r2) return 0.0f;
  const float t = 1.0f - d2 / r2;
  return t * t;
}

TEST(ExaggeratedSmoothing, SigmasFollowTheMedianEdge) {
  const Mesh m = test::grid(10, 10, 2.0f);  // axis edges 0.2, diagonals 0.28: median 0.2
  const ExaggeratedParams params;
  const SmoothedNormals s = computeSmoothedNormals(m, geometryOf(m), params);
  ASSERT_EQ(s.scales, 10u);
  ASSERT_EQ(s.fieldCount(), 11u);
  EXPECT_FLOAT_EQ(s.median_edge, 0.2f);
  EXPECT_FLOAT_EQ(s.sigma[0], 0.4f * 0.2f);
  for (uint32_t i = 0; i < 10; ++i) EXPECT_NEAR(s.sigma[i + 1] / s.sigma[i], std::sqrt(2.0f), 1e-5);
  EXPECT_NEAR(s.sigma[10], 0.4f * 0.2f * 32.0f, 1e-5);
  EXPECT_EQ(s.precomputeBytes(), 10u * m.vertexCount() * 12u);
  EXPECT_NO_THROW(s.validate());
}

// Progress (progress.hpp): shares that never fall, ("done", 1) last, the same normals as without;
// a callback that throws stops the work and its exception comes out.
TEST(ExaggeratedSmoothing, ReportsProgressAndStopsWhenTold) {
  const Mesh m = bumpedGrid(64);
  const Geometry g = geometryOf(m);
  std::vector<std::pair<std::string, float>> reports;
  const SmoothedNormals s =
      computeSmoothedNormals(m, g, ExaggeratedParams{}, [&](const std::string& stage, float done) {
        reports.push_back({stage, done});
      });
  EXPECT_EQ(s.normals, computeSmoothedNormals(m, g, ExaggeratedParams{}).normals);
  ASSERT_GE(reports.size(), 2u);
  EXPECT_EQ(reports.front().first, "smoothing normals");
  EXPECT_EQ(reports.back(), (std::pair<std::string, float>{"done", 1.0f}));
  for (size_t i = 1; i < reports.size(); ++i) EXPECT_GE(reports[i].second, reports[i - 1].second);
  int calls = 0;
  EXPECT_THROW(computeSmoothedNormals(m, g, ExaggeratedParams{},
                                      [&](const std::string&, float) {
                                        if (++calls == 2) throw Error("stop");
                                      }),
               Error);
}

TEST(ExaggeratedSmoothing, FieldZeroIsTheOriginalNormals) {
  const Mesh m = bumpedGrid(16);
  const Geometry g = geometryOf(m);
  const SmoothedNormals s = computeSmoothedNormals(m, g, ExaggeratedParams{});
  for (uint32_t v = 0; v < m.vertexCount(); ++v) EXPECT_EQ(s.normal(0, v), g.vertexNormal(v));
}

TEST(ExaggeratedSmoothing, KeepsAPlanesNormals) {
  const Mesh m = test::grid(20, 12);
  const SmoothedNormals s = computeSmoothedNormals(m, geometryOf(m), ExaggeratedParams{});
  for (uint32_t i = 0; i < s.fieldCount(); ++i)
    for (uint32_t v = 0; v < m.vertexCount(); ++v) {
      const glm::vec3 n = s.normal(i, v);
      EXPECT_EQ(n, glm::vec3(0.0f, 0.0f, 1.0f)) << "field " << i << " vertex " << v;
    }
}

// Smoothing a sphere's normals keeps them radial. The uv sphere's own (area-weighted) vertex
// normals are within 6e-4 of radial below |z| = 0.95 but off by up to 5e-3 in the thin triangles
// at the poles, so there the smoothed normals are held to the input's own error instead.
TEST(ExaggeratedSmoothing, KeepsAFineSpheresNormals) {
  const Mesh m = test::uvSphere(96, 192);
  const SmoothedNormals s = computeSmoothedNormals(m, geometryOf(m), ExaggeratedParams{});
  float input_worst = 0.0f, band_worst = 0.0f, worst = 0.0f;
  for (uint32_t i = 0; i < s.fieldCount(); ++i)
    for (uint32_t v = 0; v < m.vertexCount(); ++v) {
      const glm::vec3 exact = glm::normalize(m.position(v));
      const float error = glm::length(s.normal(i, v) - exact);
      if (i == 0) {
        input_worst = std::max(input_worst, error);
      } else {
        worst = std::max(worst, error);
        if (std::abs(exact.z) < 0.95f) band_worst = std::max(band_worst, error);
      }
    }
  EXPECT_LT(band_worst, 1e-3f);
  EXPECT_LE(worst, input_worst);
}

TEST(ExaggeratedSmoothing, NormalsAreUnitOnEveryMeshKind) {
  auto kinds = test::allKinds();
  kinds.push_back({"bumped grid", bumpedGrid(24)});
  for (const auto& [name, mesh] : kinds) {
    SCOPED_TRACE(name);
    const SmoothedNormals s = computeSmoothedNormals(mesh, geometryOf(mesh), ExaggeratedParams{});
    EXPECT_NO_THROW(s.validate());
    for (uint32_t i = 0; i < s.fieldCount(); ++i)
      for (uint32_t v = 0; v < mesh.vertexCount(); ++v)
        EXPECT_NEAR(glm::length(s.normal(i, v)), 1.0f, 1e-5f) << "field " << i << " vertex " << v;
  }
}

TEST(ExaggeratedSmoothing, CoarserScalesAreSmoother) {
  const Mesh m = bumpedGrid(64);
  const SmoothedNormals s = computeSmoothedNormals(m, geometryOf(m), ExaggeratedParams{});
  float previous = normalVariance(s, 0);
  for (uint32_t i = 1; i < s.fieldCount(); ++i) {
    const float var = normalVariance(s, i);
    EXPECT_LT(var, previous) << "field " << i;
    previous = var;
  }
  EXPECT_LT(normalVariance(s, s.scales), 0.5f * normalVariance(s, 0));
}

// On a plane, the flood fill reaches exactly the vertices within the Euclidean radius (the
// disc's grid vertices are edge-connected), so it must equal a brute-force gather over all
// vertices. Normals are synthetic (tilted up to ~40 degrees, so all agree, n_v . n_j > 0) and the
// grid spacing is uneven so vertex areas differ.
TEST(ExaggeratedSmoothing, FloodFillEqualsBruteForceOnAPlane) {
  Mesh m = test::grid(20, 16);
  for (uint32_t v = 0; v < m.vertexCount(); ++v) {
    float& x = m.positions[3 * v];
    x = x * (0.6f + 0.4f * x);  // uneven columns
  }
  Geometry g = geometryOf(m);
  for (uint32_t v = 0; v < m.vertexCount(); ++v) {
    const glm::vec3 n =
        glm::normalize(glm::vec3(0.4f * hashNoise(2 * v), 0.4f * hashNoise(2 * v + 1), 1.0f));
    for (int k = 0; k < 3; ++k) g.vertex_normals[3 * v + k] = n[k];
  }
  ExaggeratedParams params;
  params.scales = 6;
  const SmoothedNormals s = computeSmoothedNormals(m, g, params);

  std::vector<float> area(m.vertexCount(), 0.0f);
  for (uint32_t f = 0; f < m.faceCount(); ++f)
    for (int k = 0; k < 3; ++k) area[m.indices[3 * f + k]] += g.face_areas[f] / 3.0f;
  for (uint32_t i = 1; i <= params.scales; ++i)
    for (uint32_t v = 0; v < m.vertexCount(); ++v) {
      const glm::vec3 nv = g.vertexNormal(v);
      glm::dvec3 sum(0.0);
      for (uint32_t j = 0; j < m.vertexCount(); ++j) {
        const glm::vec3 d = m.position(j) - m.position(v);
        const float agreement = j == v ? 1.0f : std::max(0.0f, glm::dot(nv, g.vertexNormal(j)));
        sum += glm::dvec3(kernel(glm::dot(d, d), s.sigma[i]) * agreement * area[j] *
                          g.vertexNormal(j));
      }
      const glm::vec3 expected(glm::normalize(sum));
      EXPECT_LT(glm::length(s.normal(i, v) - expected), 2e-6f) << "field " << i << " vertex " << v;
    }
}

// Unlike a Euclidean gather, the flood fill does not jump to a disconnected part that happens to
// be near: a second sheet just above changes nothing.
TEST(ExaggeratedSmoothing, FloodFillStaysOnItsComponent) {
  const Mesh lower = bumpedGrid(16);
  Mesh upper = lower;  // the same sheet turned 90 degrees about the vertical and lifted: same
                       // edge lengths (so the same median and sigmas), other normals
  for (uint32_t v = 0; v < upper.vertexCount(); ++v) {
    const float x = upper.positions[3 * v], y = upper.positions[3 * v + 1];
    upper.positions[3 * v] = y;
    upper.positions[3 * v + 1] = 1.0f - x;
    upper.positions[3 * v + 2] += 0.1f;
  }
  const Mesh both = test::concat(lower, upper);
  const SmoothedNormals alone =
      computeSmoothedNormals(lower, geometryOf(lower), ExaggeratedParams{});
  const SmoothedNormals joint = computeSmoothedNormals(both, geometryOf(both), ExaggeratedParams{});
  ASSERT_EQ(alone.median_edge, joint.median_edge);  // same edge lengths in both sheets
  for (uint32_t i = 0; i < alone.fieldCount(); ++i)
    for (uint32_t v = 0; v < lower.vertexCount(); ++v)
      EXPECT_EQ(alone.normal(i, v), joint.normal(i, v)) << "field " << i << " vertex " << v;
}

TEST(ExaggeratedSmoothing, IsDeterministicAtOneThreadAndTwo) {
  // The header promises the same result whatever the thread count (OpenMP over vertices).
  const Mesh m = bumpedGrid(32);
  const Geometry g = geometryOf(m);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const SmoothedNormals a = computeSmoothedNormals(m, g, ExaggeratedParams{});
  omp_set_num_threads(2);
  const SmoothedNormals b = computeSmoothedNormals(m, g, ExaggeratedParams{});
  omp_set_num_threads(threads);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.kernel_evaluations, b.kernel_evaluations);
}

TEST(ExaggeratedSmoothing, RejectsGeometryOfAnotherMesh) {
  const Mesh m = test::grid(4, 4);
  const Geometry other = geometryOf(test::cube());
  // A programmer's error (error.hpp), not the user's.
  EXPECT_THROW(computeSmoothedNormals(m, other, ExaggeratedParams{}), std::invalid_argument);
}

TEST(ExaggeratedShade, WeightsSumToOneAndFollowSigma) {
  const Mesh m = test::grid(8, 8);
  ExaggeratedParams params;
  const SmoothedNormals s = computeSmoothedNormals(m, geometryOf(m), params);
  for (float lambda : {-1.0f, 0.0f, 0.5f, 1.0f, 2.0f}) {
    params.detail_falloff = lambda;
    const std::vector<float> k = exaggeratedScaleWeights(s, params);
    ASSERT_EQ(k.size(), s.fieldCount());
    double total = 0.0;
    for (float w : k) total += w;
    EXPECT_NEAR(total, 1.0, 1e-6);
    for (uint32_t i = 0; i + 1 < k.size(); ++i)  // sigma grows by sqrt 2: ratio 2^(-lambda/2)
      EXPECT_NEAR(k[i + 1] / k[i], std::pow(2.0f, -0.5f * lambda), 1e-4f);
  }
}

// The "one scale and contrast 1": with no smoothed field, only the base coat on the
// original normals remains, I = 1/2 + 1/2 n . l, exactly, whatever the contrast.
TEST(ExaggeratedShade, OneScaleIsHalfLambert) {
  const Mesh m = bumpedGrid(12);
  const Geometry g = geometryOf(m);
  ExaggeratedParams params;
  params.scales = 0;
  params.contrast = 1.0f;
  const SmoothedNormals s = computeSmoothedNormals(m, g, params);
  ASSERT_EQ(s.fieldCount(), 1u);
  const glm::vec3 lights[] = {glm::normalize(glm::vec3(-1, 2, 1)),
                              {0, 0, 1},
                              {1, 0, 0},
                              glm::normalize(glm::vec3(0.3f, -0.2f, -1))};
  for (float contrast : {1.0f, 10.0f}) {
    params.contrast = contrast;
    for (const glm::vec3& l : lights)
      for (uint32_t v = 0; v < m.vertexCount(); ++v)
        EXPECT_EQ(exaggeratedShade(s, v, l, params), 0.5f + 0.5f * glm::dot(g.vertexNormal(v), l));
  }
}

// On a plane every ñ_i is the plane's normal, so each tangent light is perpendicular to ñ_i and
// the detail terms vanish: only the base coat k_b (n . l) is left. With the light along the
// normal the tangent light has no direction (the guarded case); the result is the same.
TEST(ExaggeratedShade, PlaneShowsOnlyTheBaseCoat) {
  const Mesh m = test::grid(10, 10);
  const ExaggeratedParams params;
  const SmoothedNormals s = computeSmoothedNormals(m, geometryOf(m), params);
  const std::vector<float> k = exaggeratedScaleWeights(s, params);
  for (const glm::vec3 l : {glm::vec3(0, 0, 1), glm::normalize(glm::vec3(1, 1, 1)),
                            glm::normalize(glm::vec3(1, 0, -2))})
    for (uint32_t v = 0; v < m.vertexCount(); ++v)
      EXPECT_NEAR(exaggeratedShade(s, v, l, params), 0.5f + 0.5f * k.back() * l.z, 1e-6f);
}

TEST(ExaggeratedShade, StaysWithinZeroAndAlbedo) {
  for (const Mesh& m : {bumpedGrid(24), test::uvSphere(20, 40), test::cube(), test::book()}) {
    const SmoothedNormals s = computeSmoothedNormals(m, geometryOf(m), ExaggeratedParams{});
    for (float contrast : {0.0f, 1.0f, 10.0f, 1000.0f})
      for (float lambda : {-1.0f, 0.5f, 2.0f})
        for (uint32_t li = 0; li < 16; ++li) {
          ExaggeratedParams params;
          params.contrast = contrast;
          params.detail_falloff = lambda;
          const glm::vec3 l = glm::normalize(
              glm::vec3(hashNoise(3 * li), hashNoise(3 * li + 1), hashNoise(3 * li + 2)) + 1e-3f);
          const std::vector<float> k = exaggeratedScaleWeights(s, params);
          for (uint32_t v = 0; v < m.vertexCount(); ++v) {
            const float shade = exaggeratedShade(s, v, l, params, k);
            EXPECT_GE(shade, 0.0f);
            EXPECT_LE(shade, 1.0f);
          }
        }
  }
}

// Exaggeration shows detail the light alone hides: under a light along the mean normal, Lambert
// (1/2 + 1/2 n . l) barely varies on the bumps' slopes, Exaggerated Shading does.
TEST(ExaggeratedShade, ContrastRevealsDetailUnderAFrontalLight) {
  const Mesh m = bumpedGrid(48);
  const Geometry g = geometryOf(m);
  const SmoothedNormals s = computeSmoothedNormals(m, g, ExaggeratedParams{});
  const glm::vec3 l(0, 0, 1);
  auto spread = [&](auto shade) {
    double mean = 0.0, sq = 0.0;
    for (uint32_t v = 0; v < m.vertexCount(); ++v) {
      const double x = shade(v);
      mean += x;
      sq += x * x;
    }
    mean /= m.vertexCount();
    return std::sqrt(sq / m.vertexCount() - mean * mean);
  };
  const double lambert =
      spread([&](uint32_t v) { return 0.5 + 0.5 * glm::dot(g.vertexNormal(v), l); });
  const double es =
      spread([&](uint32_t v) { return exaggeratedShade(s, v, l, ExaggeratedParams{}); });
  EXPECT_GT(es, 2.0 * lambert);
}

}  // namespace
}  // namespace aer::baselines_test
