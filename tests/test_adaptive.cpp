// The adaptive style (SPEC §8): spanning levels, normal fields against brute-force sums, the
// shading's invariants, determinism, the .aer version 6, magnification weights (resizing,
// orthographic cameras) and the images (no faceting, no black).
//
// Suites: SpanLevels (§8.1, no GL), NormalFields (§8.2), AdaptiveShading (§8.3),
// AdaptiveFile (the .aer of the style), AdaptiveWeights (§8.4, no GL), AdaptiveImage (EGL).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/generate.hpp"
#include "aer/hierarchy.hpp"
#include "aer/render.hpp"
#include "aer/weights.hpp"
#include "bake/adaptive.hpp"
#include "common/bucket_sort.hpp"
#include "common/order_statistic.hpp"
#include "common/ordered_blocks.hpp"
#include "common/random.hpp"
#include "common/rounded_to_float.hpp"
#include "test_meshes.hpp"

namespace aer::adaptive_test {
namespace {

constexpr double kDegrees = 180.0 / 3.14159265358979323846;

BakeParams adaptiveParams() {
  return defaultBakeParams(Style::kAdaptive);
}

struct Built {
  Mesh mesh;
  FaceAdjacency adjacency;
  Geometry geometry;
  Hierarchy hierarchy;
};

Built build(Mesh mesh, const HierarchyParams& params = BakeParams::spanningHierarchyDefaults()) {
  Built b;
  b.mesh = std::move(mesh);
  b.adjacency = buildFaceAdjacency(b.mesh);
  b.geometry = computeGeometry(b.mesh, b.adjacency);
  b.hierarchy = buildHierarchy(b.mesh, b.geometry, b.adjacency, params);
  return b;
}

double angleDeg(glm::dvec3 a, glm::dvec3 b) {
  return std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0)) *
         kDegrees;
}

uint32_t medianDominantFaces(const Level& level) {
  std::vector<uint32_t> sizes;
  for (uint32_t p = 0; p < level.patchCount(); ++p)
    if (level.isDominant(p)) sizes.push_back(level.patch_size[p]);
  if (sizes.empty()) return 0;
  std::nth_element(sizes.begin(), sizes.begin() + std::ptrdiff_t(sizes.size() / 2), sizes.end());
  return sizes[sizes.size() / 2];
}

// A height field of several octaves, no features: a scan-like surface for the hierarchy.
Mesh rollingHills(uint32_t n) {
  return test::heightGrid(n, [](float x, float y) {
    return 0.08f * std::sin(7.0f * x) * std::cos(5.0f * y) +
           0.02f * std::sin(31.0f * x + 3.0f * y) + 0.005f * std::cos(97.0f * y - 11.0f * x);
  });
}

// ------------------------------------------------------------------------------------------------
// [SpanLevels]

void expectSpanning(const std::string& name, const Built& b) {
  SCOPED_TRACE(name);
  const Hierarchy& h = b.hierarchy;
  ASSERT_EQ(h.rule, LevelRule::kSpan);
  ASSERT_NO_THROW(h.validate(b.mesh, b.adjacency));
  ASSERT_GE(h.levels.size(), 3u);
  ASSERT_LE(h.levels.size(), size_t{kMaxLevels});
  EXPECT_TRUE(h.smooth.face_region.empty()) << "the spanning rule builds no smooth regions";
  const uint32_t top = h.levels.back().patchCount();
  EXPECT_GE(top, 4u);
  EXPECT_LE(top, 64u);
  std::string line;
  uint32_t previous = 0;
  for (size_t l = 0; l < h.levels.size(); ++l) {
    const uint32_t median = medianDominantFaces(h.levels[l]);
    // (Appended piece by piece: GCC 12 at -O3 warns falsely of `" " + std::string&&`.)
    line.append(" ").append(std::to_string(h.levels[l].patchCount()));
    line.append("/").append(std::to_string(median));
    if (l > 0) {
      EXPECT_GE(median, 2 * previous) << "level " << l + 1 << "'s median dominant patch";
    }
    previous = median;
  }
  std::printf("[ span     ] %-22s %9u faces, levels (patches/median dominant faces):%s\n",
              name.c_str(), b.mesh.faceCount(), line.c_str());
}

TEST(SpanLevels, TopLevelHoldsFourToSixtyFourPatchesAndEachLevelDoublesTheLast) {
  // SPEC §8.1 on meshes of 5k to 2M faces: generated models, a smooth sphere, a scan-like height
  // field, two components.
  expectSpanning("terrain 5k", build(generateTerrain({.faces = 5000})));
  expectSpanning("terrain 161k", build(generateTerrain({})));
  expectSpanning("relief sphere 5k", build(generateReliefSphere({.faces = 5000})));
  expectSpanning("relief sphere 140k", build(generateReliefSphere({})));
  expectSpanning("uv sphere 10k", build(test::uvSphere(70, 72)));
  expectSpanning("rolling hills 80k", build(rollingHills(200)));
  expectSpanning("two spheres 20k",
                 build(test::concat(test::uvSphere(70, 72), test::uvSphere(50, 100, 0.3f))));
  expectSpanning("terrain 2M", build(generateTerrain({.faces = 2'000'000})));
}

TEST(SpanLevels, TenMillionFaces) {
  // The top of the range. Minutes under the sanitizers, so only in the optimised build.
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "10M faces under AddressSanitizer: covered by the optimised build";
#else
  expectSpanning("terrain 10M", build(generateTerrain({.faces = 10'000'000})));
#endif
}

TEST(SpanLevels, UpperLevelsBuiltWithoutTheirFacesAreTheSameLevels) {
  // Issue 15 (a 10M-face bake within 1 GB): the bake builds the levels above the base without
  // face_patch and patch_faces; everything else is the same, validate() still checks them, and
  // restoring gives back the arrays a full build makes.
  for (const Mesh& mesh : {generateTerrain({.faces = 30000}), test::uvSphere(60, 80)}) {
    Built full = build(mesh);
    HierarchyParams params = BakeParams::spanningHierarchyDefaults();
    params.keep_upper_level_faces = false;
    Hierarchy compact = buildHierarchy(full.mesh, full.geometry, full.adjacency, params);
    ASSERT_EQ(compact.levels.size(), full.hierarchy.levels.size());
    ASSERT_GE(compact.levels.size(), 3u);
    EXPECT_NO_THROW(compact.validate(full.mesh, full.adjacency));
    for (size_t l = 0; l < compact.levels.size(); ++l) {
      SCOPED_TRACE("level " + std::to_string(l + 1));
      const Level& a = full.hierarchy.levels[l];
      const Level& b = compact.levels[l];
      EXPECT_EQ(b.hasFaces(), l == 0);
      EXPECT_EQ(a.patch_parent, b.patch_parent);
      EXPECT_EQ(a.patch_size, b.patch_size);
      EXPECT_EQ(a.patch_sn, b.patch_sn);
      EXPECT_EQ(a.patch_pn, b.patch_pn);
      EXPECT_EQ(a.patch_centroid, b.patch_centroid);
      EXPECT_EQ(a.patch_area, b.patch_area);
      EXPECT_EQ(a.adj_offsets, b.adj_offsets);
      EXPECT_EQ(a.adj_data, b.adj_data);
      EXPECT_EQ(a.dominant_min, b.dominant_min);
      // baseAncestors: each base patch's patch in this level, as the full level's faces say.
      const std::vector<uint32_t> ancestor = compact.baseAncestors(uint32_t(l));
      const Level& base = full.hierarchy.levels[0];
      for (uint32_t p = 0; p < base.patchCount(); ++p)
        ASSERT_EQ(ancestor[p], a.face_patch[base.faces(p)[0]]);
    }
    compact.restoreUpperLevelFaces();
    for (size_t l = 0; l < compact.levels.size(); ++l) {
      EXPECT_EQ(compact.levels[l].face_patch, full.hierarchy.levels[l].face_patch);
      EXPECT_EQ(compact.levels[l].patch_faces, full.hierarchy.levels[l].patch_faces);
      EXPECT_EQ(compact.levels[l].patch_offsets, full.hierarchy.levels[l].patch_offsets);
    }
    full.hierarchy.dropUpperLevelFaces();
    for (size_t l = 1; l < full.hierarchy.levels.size(); ++l)
      EXPECT_FALSE(full.hierarchy.levels[l].hasFaces());
    EXPECT_NO_THROW(full.hierarchy.validate(full.mesh, full.adjacency));
  }
}

TEST(SpanLevels, SmallMeshesStillGetAValidHierarchy) {
  // Below the range of the claim: whatever the size, a valid hierarchy whose levels coarsen.
  for (const test::NamedMesh& m : test::allKinds()) {
    SCOPED_TRACE(m.name);
    const Built b = build(m.mesh);
    ASSERT_NO_THROW(b.hierarchy.validate(b.mesh, b.adjacency));
    for (size_t l = 1; l < b.hierarchy.levels.size(); ++l)
      EXPECT_LT(b.hierarchy.levels[l].patchCount(), b.hierarchy.levels[l - 1].patchCount());
  }
}

TEST(SpanLevels, BaseFacesAndTopPatchesAreObeyed) {
  const Mesh mesh = generateTerrain({.faces = 20000});
  for (uint32_t base : {8u, 32u}) {
    for (uint32_t top : {4u, 16u, 64u}) {
      HierarchyParams params = BakeParams::spanningHierarchyDefaults();
      params.span_base_faces = base;
      params.span_top_patches = top;
      const Built b = build(mesh, params);
      SCOPED_TRACE(std::to_string(base) + " base faces, " + std::to_string(top) + " top patches");
      uint32_t largest = 0;
      for (uint32_t s : b.hierarchy.levels[0].patch_size) largest = std::max(largest, s);
      EXPECT_LE(largest, base);
      EXPECT_LE(b.hierarchy.levels.back().patchCount(), top);
      EXPECT_GE(b.hierarchy.levels.back().patchCount(), std::min(4u, top));
    }
  }
}

// ------------------------------------------------------------------------------------------------
// [NormalFields]

// The faces of a mesh for bruteForceField, made once: centroid, area and normal in double. (Made
// anew for every vertex and field, under the sanitizers the sums took 11.7 s.)
struct FacePoints {
  std::vector<glm::dvec3> centroid, normal;
  std::vector<double> area;
  explicit FacePoints(const Built& b) {
    for (uint32_t f = 0; f < b.mesh.faceCount(); ++f) {
      centroid.push_back((glm::dvec3(b.mesh.position(b.mesh.indices[3 * f])) +
                          glm::dvec3(b.mesh.position(b.mesh.indices[3 * f + 1])) +
                          glm::dvec3(b.mesh.position(b.mesh.indices[3 * f + 2]))) /
                         3.0);
      normal.push_back(glm::dvec3(b.geometry.faceNormal(f)));
      area.push_back(double(b.geometry.face_areas[f]));
    }
  }
};

// The field of SPEC §8.2 by brute force: normalise(sum over faces of K(|c_f - p|) a_f n_f), the
// kernel K(d) = (1 - d^2 / (2.5 sigma)^2)^3 inside its support.
glm::dvec3 bruteForceField(const FacePoints& faces, glm::dvec3 p, double sigma) {
  const double support2 = (2.5 * sigma) * (2.5 * sigma);
  glm::dvec3 sum(0.0);
  for (size_t f = 0; f < faces.area.size(); ++f) {
    const glm::dvec3 d = faces.centroid[f] - p;
    const double d2 = glm::dot(d, d);
    if (d2 >= support2) continue;
    const double k = 1.0 - d2 / support2;
    sum += k * k * k * faces.area[f] * faces.normal[f];
  }
  return sum;
}

TEST(NormalFields, KernelSumsOverPatchesMatchTheSumOverEveryFace) {
  // Field 1 sums over the faces, fields 2 and up over patches with moment corrections, the
  // coarse ones of the larger terrain at a grid's corners (src/bake/adaptive.cpp): against the
  // sum over every face, at 300 vertices spread over the mesh.
  uint32_t interpolated = 0, repeated = 0;
  for (int k = 0; k < 3; ++k) {
    const std::string name = k == 0 ? "terrain" : k == 1 ? "relief sphere" : "terrain 160k";
    SCOPED_TRACE(name);
    const Built b = build(k == 0   ? generateTerrain({.faces = 40000})
                          : k == 1 ? generateReliefSphere({.faces = 40000})
                                   : generateTerrain({.faces = 160000}));
    const NormalFields fields = levelNormalFields(b.mesh, b.geometry, b.adjacency, b.hierarchy);
    ASSERT_EQ(fields.field_count, b.hierarchy.levels.size() + 1);
    ASSERT_EQ(fields.vertex_count, b.mesh.vertexCount());
    ASSERT_EQ(fields.interpolated.size(), fields.field_count);
    const FacePoints faces(b);
    for (uint32_t j = 1; j < fields.field_count; ++j) {
      if (k == 2 && !fields.interpolated[j]) continue;  // the larger mesh for the grid alone
      interpolated += fields.interpolated[j];
      EXPECT_GE(fields.sigma[j], fields.sigma[j - 1]) << "field " << j;  // equal once capped
      double sum = 0.0, worst = 0.0;
      uint32_t count = 0;
      for (uint32_t v = 7; v < b.mesh.vertexCount(); v += b.mesh.vertexCount() / 300) {
        const glm::dvec3 exact =
            bruteForceField(faces, glm::dvec3(b.mesh.position(v)), fields.sigma[j]);
        const double a = angleDeg(glm::dvec3(fields.normal(j, v)), exact);
        sum += a;
        worst = std::max(worst, a);
        ++count;
      }
      std::printf(
          "[ fields   ] %-13s field %u (sigma %.4f%s): mean %.3f deg, worst %.3f deg over %u "
          "vertices\n",
          name.c_str(), j, fields.sigma[j], fields.interpolated[j] ? ", grid" : "", sum / count,
          worst, count);
      EXPECT_LT(sum / count, 0.1) << "field " << j;
      EXPECT_LT(worst, 0.4) << "field " << j;
      // Capped as the one before it (the relief sphere's top two), a field is that field again
      // (forEachNormalField passes it on instead of making it twice), and the check above holds
      // it to the sum over every face at its own sigma like any other.
      if (j > 1 && fields.sigma[j] == fields.sigma[j - 1]) {
        ++repeated;
        for (uint32_t v = 0; v < b.mesh.vertexCount(); ++v)
          ASSERT_EQ(fields.normal(j, v), fields.normal(j - 1, v)) << "field " << j << " " << v;
      }
      if (j == 1) {
        EXPECT_LT(worst, 0.005) << "field 1 is the sum over the faces (to 16 bits)";
      }
    }
  }
  EXPECT_GE(interpolated, 2u) << "the grid was not tried";
  EXPECT_GE(repeated, 1u) << "no field was capped as the one before it";
}

TEST(NormalFields, TheSameWhenLevelZeroComesFromTheMesh) {
  // Above kPiecesFromMeshFaces the finest field's points go once it is made, and level 0's pieces
  // and the faces the second field cuts come from the mesh, made together by that cut
  // (src/bake/adaptive.cpp, LevelPieces::dropFacePoints): every field must be the one the points
  // give, to the bit. A UV sphere's pole rings are cut into their faces from the mesh by the
  // third field too.
  for (const Mesh& mesh : {generateTerrain({.faces = 60000}), test::uvSphere(60, 80)}) {
    const Built b = build(mesh);
    std::vector<FieldNormals> fields[2];
    for (int from_mesh = 0; from_mesh < 2; ++from_mesh)
      forEachNormalField(
          b.mesh, b.geometry, b.hierarchy, {},
          [&](uint32_t, float, bool, FieldNormals normals) {
            fields[from_mesh].push_back(std::move(normals));
          },
          from_mesh ? 0 : kPiecesFromMeshFaces);
    ASSERT_GE(fields[0].size(), 3u);
    ASSERT_EQ(fields[0].size(), fields[1].size());
    for (size_t j = 0; j < fields[0].size(); ++j)
      EXPECT_TRUE(fields[0][j] == fields[1][j]) << "field " << j + 1;
  }
}

TEST(NormalFields, ASphereSmoothsToItsRadialNormals) {
  // Smoothing a sphere's normals at any scale gives the radial direction (by symmetry), so every
  // field of every vertex is within a fraction of a degree of it, even round a UV sphere's poles
  // where the triangles are slivers (field 1 sums over faces, not over one-ring passes, whose
  // one-sided spread there erred by 2.6 degrees).
  const Built b = build(test::uvSphere(90, 120));
  const NormalFields fields = levelNormalFields(b.mesh, b.geometry, b.adjacency, b.hierarchy);
  for (uint32_t j = 1; j < fields.field_count; ++j) {
    double worst = 0.0;
    for (uint32_t v = 0; v < b.mesh.vertexCount(); ++v)
      worst = std::max(worst,
                       angleDeg(glm::dvec3(fields.normal(j, v)), glm::dvec3(b.mesh.position(v))));
    EXPECT_LT(worst, 0.3) << "field " << j;
  }
}

// roundedToFloat gives every component as a float holds it: the centroids of 2,000 triangles
// of float corners, summed in double and divided by 3 (as adaptive.cpp's faceCentroid), each
// against its components rounded one at a time through a volatile float. The naive
// dvec3(glm::vec3(c)) fails this under GCC 12 at -O2 and above (x and y come back unrounded).
// SplitMix64::below skips the rejection bound's division for draws of n or more (the bound,
// 2^64 mod n, is below n): the same values and the same state as the rule with the bound every
// draw, for small bounds and for bounds near 2^64, where draws below n are common and the bound
// decides.
TEST(SplitMix64, BelowDrawsAsTheRejectionRule) {
  for (const uint64_t n :
       {uint64_t{1}, uint64_t{2}, uint64_t{7}, uint64_t{10000000}, uint64_t{0xFFFFFFFFull},
        (uint64_t{1} << 63) + 1, ~uint64_t{0} - 12345, ~uint64_t{0}}) {
    SplitMix64 rng(99), raw(99);
    uint64_t rejected = 0;
    for (int k = 0; k < 20000; ++k) {
      const uint64_t bound = (0 - n) % n;
      uint64_t want;
      for (;;) {
        const uint64_t r = raw.next();
        if (r >= bound) {
          want = r % n;
          break;
        }
        ++rejected;
      }
      ASSERT_EQ(rng.below(n), want) << "n " << n << ", draw " << k;
    }
    EXPECT_EQ(rng.next(), raw.next()) << n;
    if (n == (uint64_t{1} << 63) + 1) {
      EXPECT_GT(rejected, 0u);  // the bound was exercised
    }
  }
}

TEST(RoundedToFloat, EveryComponentIsTheFloatItRoundsTo) {
  std::vector<float> corners(9 * 2000);
  uint32_t state = 12345u;
  for (float& c : corners) {
    state = state * 1664525u + 1013904223u;
    c = float(state >> 8) / float(1u << 24) - 0.5f;
  }
  uint32_t rounded = 0;
  for (size_t t = 0; t < 2000; ++t) {
    const float* p = corners.data() + 9 * t;
    const glm::dvec3 c = (glm::dvec3(p[0], p[1], p[2]) + glm::dvec3(p[3], p[4], p[5]) +
                          glm::dvec3(p[6], p[7], p[8])) /
                         3.0;
    const glm::dvec3 r = roundedToFloat(c);
    for (int k = 0; k < 3; ++k) {
      volatile float f = float(c[k]);
      ASSERT_EQ(r[k], double(f)) << "triangle " << t << ", component " << k;
      rounded += double(f) != c[k];
    }
  }
  EXPECT_GT(rounded, 3000u);  // most of them needed the rounding (3,939 of 6,000)
}

TEST(OrderStatistic, TheKthSmallestAbsoluteValueAsNthElementGivesIt) {
  // Each level's exposure reads the 90th percentile of its |tilt| (src/common/order_statistic.hpp)
  // against a sort of the absolute values: one value, ties, zeros of both signs (these copied
  // whole), and above 65536 values (the histogram, on every thread): 100 000 values in one bucket
  // of the histogram (the same top 16 bits) and 200 000 spread ones, on one, two and three
  // threads.
  std::mt19937 random(7);
  std::normal_distribution<float> normal(0.0f, 0.3f);
  std::vector<std::vector<float>> cases = {{-3.5f}, {0.0f, -0.0f, 0.0f, 1.0f, -1.0f, 1.0f, -2.0f}};
  std::vector<float> one_bucket(100000);
  for (size_t i = 0; i < one_bucket.size(); ++i)
    one_bucket[i] = (i % 2 ? -1.0f : 1.0f) * (1.0f + float((i * 7919) % 997) * 1e-7f);
  cases.push_back(one_bucket);
  std::vector<float> many(200000);
  for (float& x : many) x = normal(random);
  for (size_t i = 0; i < many.size(); i += 5) many[i] = many[i / 2];  // duplicates
  cases.push_back(many);
  const int threads = omp_get_max_threads();
  std::vector<float> scratch;
  for (const std::vector<float>& xs : cases) {
    std::vector<float> sorted(xs.size());
    for (size_t i = 0; i < xs.size(); ++i) sorted[i] = std::abs(xs[i]);
    std::sort(sorted.begin(), sorted.end());
    const size_t n = xs.size();
    for (const size_t k : {size_t{0}, n / 2, (9 * n) / 10, n - 1}) {
      for (int t : {1, 2, 3}) {
        omp_set_num_threads(t);
        const float got = orderStatisticOfAbs(xs, k, scratch);
        EXPECT_EQ(std::bit_cast<uint32_t>(got), std::bit_cast<uint32_t>(sorted[k]))
            << n << " values, rank " << k << ", " << t << " threads";
      }
    }
  }
  omp_set_num_threads(threads);
  EXPECT_THROW(orderStatisticOfAbs(std::vector<float>{1.0f, 2.0f}, 2, scratch), std::logic_error);
}

TEST(BucketSort, PlacesEachBucketsEntriesInItemOrderOnAnyNumberOfThreads) {
  // stableBucketSort (src/common/bucket_sort.hpp): items emitting 0-2 entries into 37 buckets
  // (some empty) must give what a serial stable sort gives, on one, two and three threads.
  const uint32_t count = 5000, buckets = 37;
  const auto emit = [](uint32_t i, const auto& put) {
    if (i % 5 != 0) put((i * 7) % 31, i);  // buckets 31-36 stay empty
    if (i % 3 == 0) put((i / 3) % 31, 100000 + i);
  };
  std::vector<std::vector<uint32_t>> expected(buckets);
  for (uint32_t i = 0; i < count; ++i)
    emit(i, [&](uint32_t b, uint32_t value) { expected[b].push_back(value); });
  const int threads = omp_get_max_threads();
  for (const int t : {1, 2, 3}) {
    SCOPED_TRACE(testing::Message() << t << " threads");
    omp_set_num_threads(t);
    std::vector<uint32_t> offsets, values;
    stableBucketSort(count, buckets, true, emit, offsets, values);
    ASSERT_EQ(offsets.size(), buckets + 1);
    for (uint32_t b = 0; b < buckets; ++b)
      EXPECT_EQ(std::vector<uint32_t>(values.begin() + offsets[b], values.begin() + offsets[b + 1]),
                expected[b])
          << "bucket " << b;
    EXPECT_EQ(offsets[buckets], values.size());
  }
  omp_set_num_threads(threads);
}

TEST(OrderedBlocks, JoinsTheBlocksInItemOrderOnAnyNumberOfThreads) {
  // inOrderedBlocks (src/common/ordered_blocks.hpp): a CSR whose row i holds i % 7 entries, made
  // in blocks of 100 items, 4 blocks a wave (so that there are several waves and a short last
  // block), must be the serial build, on one, two and three threads; each thread's scratch is
  // made once, and every join runs on the calling thread.
  const uint32_t count = 2345;
  std::vector<uint32_t> serial_offsets{0}, serial_data;
  for (uint32_t i = 0; i < count; ++i) {
    for (uint32_t k = 0; k < i % 7; ++k) serial_data.push_back(i * 10 + k);
    serial_offsets.push_back(uint32_t(serial_data.size()));
  }
  struct alignas(64) Block {
    std::vector<uint32_t> data;
  };
  const int threads = omp_get_max_threads();
  for (const int t : {1, 2, 3}) {
    SCOPED_TRACE(std::to_string(t) + " threads");
    omp_set_num_threads(t);
    std::vector<uint32_t> offsets(count + 1, 0), data;
    std::vector<int> scratches(size_t(t), 0);
    bool joined_elsewhere = false;
    const int caller = omp_get_thread_num();
    inOrderedBlocks<Block>(
        count, 100, 4, [&] { return &scratches[size_t(omp_get_thread_num())]; },
        [&](int* scratch, Block& block, uint32_t begin, uint32_t end) {
          ++*scratch;  // counts its blocks
          block.data.clear();
          for (uint32_t i = begin; i < end; ++i) {
            for (uint32_t k = 0; k < i % 7; ++k) block.data.push_back(i * 10 + k);
            offsets[i + 1] = uint32_t(block.data.size());
          }
        },
        [&](const Block& block, uint32_t begin, uint32_t end) {
          joined_elsewhere = joined_elsewhere || omp_get_thread_num() != caller;
          const auto base = uint32_t(data.size());
          for (uint32_t i = begin; i < end; ++i) offsets[i + 1] += base;
          data.insert(data.end(), block.data.begin(), block.data.end());
        });
    EXPECT_EQ(offsets, serial_offsets);
    EXPECT_EQ(data, serial_data);
    EXPECT_FALSE(joined_elsewhere);
    int made = 0;
    for (const int n : scratches) made += n;
    EXPECT_EQ(made, int((count + 99) / 100));  // every block once
  }
  omp_set_num_threads(threads);
}

// ------------------------------------------------------------------------------------------------
// [AdaptiveShading]

TEST(AdaptiveShading, AFlatOrSphericalSurfaceIsAtMidEverywhereAndNothingIsBlack) {
  // The reference surface of every level is at `mid` (SPEC §8.3): a plane and a sphere have no
  // detail at any scale, so every value is round(255 mid), give or take the fields' accuracy
  // times the gain (at its cap, gain_max, on a surface without relief). Round a UV sphere's
  // poles the vertex normals themselves (field 0, area-weighted over slivers) lean by 0.5
  // degrees, which the cap turns into 9 of 255.
  const BakeParams params = adaptiveParams();
  const int mid = int(std::lround(255.0 * params.adaptive.mid));
  for (int k = 0; k < 2; ++k) {
    const Mesh mesh = k == 0 ? test::grid(60, 60) : test::uvSphere(60, 80);
    const Bake bake = bakeMesh(mesh, params);
    ASSERT_TRUE(bake.perVertex());
    for (uint32_t l = 0; l < bake.levelCount(); ++l) {
      ASSERT_EQ(bake.shading[l].value.size(), mesh.vertexCount());
      int worst = 0, worst_pole = 0;
      for (uint32_t v = 0; v < mesh.vertexCount(); ++v) {
        const int d = std::abs(int(bake.shading[l].value[v]) - mid);
        (std::abs(mesh.positions[3 * v + 2]) > 0.99f && k == 1 ? worst_pole : worst) =
            std::max(std::abs(mesh.positions[3 * v + 2]) > 0.99f && k == 1 ? worst_pole : worst, d);
      }
      EXPECT_LE(worst, k == 0 ? 0 : 4) << (k == 0 ? "plane" : "sphere") << " level " << l + 1;
      EXPECT_LE(worst_pole, 10) << "level " << l + 1;
    }
  }
  // Relief: values spread on both sides of mid, and none under the floor.
  const Bake terrain = bakeMesh(generateTerrain({.faces = 20000}), params);
  const int floor = int(std::lround(255.0 * params.adaptive.floor));
  for (uint32_t l = 0; l < terrain.levelCount(); ++l) {
    const auto [lo, hi] =
        std::minmax_element(terrain.shading[l].value.begin(), terrain.shading[l].value.end());
    EXPECT_GE(int(*lo), floor) << "level " << l + 1;
    EXPECT_LT(int(*lo), mid - 40) << "level " << l + 1;
    EXPECT_GT(int(*hi), mid + 30) << "level " << l + 1;
  }
}

TEST(AdaptiveShading, TheSameBytesWithOneThreadOrTwo) {
  // The fields and the shading run in parallel above 65536 vertices, and the source hash is made
  // on a thread of its own beside the hierarchy above 65536 faces; the result must not depend on
  // the thread count (DESIGN: byte-identical output).
  const Mesh mesh = generateTerrain({});
  ASSERT_GT(mesh.vertexCount(), 65536u);
  for (Style style : {Style::kAdaptive, Style::kPaper}) {
    SCOPED_TRACE(styleName(style));
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    const std::vector<uint8_t> one = serializeAer(bakeMesh(mesh, defaultBakeParams(style)));
    omp_set_num_threads(2);
    const std::vector<uint8_t> two = serializeAer(bakeMesh(mesh, defaultBakeParams(style)));
    omp_set_num_threads(threads);
    EXPECT_TRUE(one == two);
  }
}

TEST(AdaptiveShading, TheBakeShadesEachLevelAsItsFieldsComeAndMatchesTheWholeFields) {
  // bakeMesh keeps a few fields at a time and builds the upper levels without their faces
  // (issue 15); the values must be those of bakeAdaptiveShading over every field of the full
  // hierarchy, and asking for the hierarchy must not change the bake.
  for (const Mesh& mesh :
       {generateTerrain({.faces = 60000}), generateReliefSphere({.faces = 30000})}) {
    const BakeParams params = adaptiveParams();
    Hierarchy kept;
    const Bake with = bakeMesh(mesh, params, nullptr, &kept);
    const Bake without = bakeMesh(mesh, params);
    EXPECT_TRUE(serializeAer(with) == serializeAer(without));
    ASSERT_GE(kept.levels.size(), 4u);
    for (const Level& level : kept.levels) EXPECT_TRUE(level.hasFaces());
    const FaceAdjacency adjacency = buildFaceAdjacency(mesh);
    const Geometry geometry = computeGeometry(mesh, adjacency);
    const std::vector<LevelShading> whole =
        bakeAdaptiveShading(mesh, levelNormalFields(mesh, geometry, adjacency, kept), params);
    ASSERT_EQ(whole.size(), without.shading.size());
    for (size_t l = 0; l < whole.size(); ++l) {
      EXPECT_EQ(whole[l].value, without.shading[l].value) << "level " << l + 1;
      EXPECT_EQ(whole[l].exposure, without.shading[l].exposure);
      EXPECT_EQ(whole[l].shadow_fraction, without.shading[l].shadow_fraction);
    }
  }
}

TEST(AdaptiveShading, ParametersOutOfRangeAreNamed) {
  const Mesh mesh = test::cube();
  auto expectError = [&](const BakeParams& p, const std::string& words) {
    try {
      bakeMesh(mesh, p);
      ADD_FAILURE() << "no error for " << words;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  // Each case: one change to the adaptive defaults, and words its message must hold.
  const struct {
    void (*change)(BakeParams&);
    const char* words;
  } cases[] = {
      {[](BakeParams& p) { p.adaptive.floor = 0.8f; }, "0 <= floor < mid < 1"},  // above mid
      {[](BakeParams& p) { p.adaptive.mid = 1.0f; }, "0 <= floor < mid < 1"},
      {[](BakeParams& p) { p.adaptive.contrast = 0.0f; }, "contrast must be in (0, 20]"},
      {[](BakeParams& p) { p.adaptive.contrast_top = 25.0f; }, "contrast must be in (0, 20]"},
      {[](BakeParams& p) { p.adaptive.gain_max = -1.0f; }, "gain_max"},
      {[](BakeParams& p) { p.adaptive.detail_lag = 0; }, "detail_lag"},
      {[](BakeParams& p) { p.hierarchy.span_top_patches = 3; }, "span_top_patches must be 4..64"},
      {[](BakeParams& p) { p.hierarchy.span_base_faces = 0; }, "span_base_faces"},
      {[](BakeParams& p) { p.cast_shadows = true; }, "cast shadows belong to the paper style"},
      // The rule must match the style: a paper hierarchy under the adaptive shading, or the
      // reverse.
      {[](BakeParams& p) { p.hierarchy = HierarchyParams{}; }, "spanning"},
      {[](BakeParams& p) {
         p = defaultBakeParams(Style::kPaper);
         p.hierarchy = BakeParams::spanningHierarchyDefaults();
       },
       "paper's"},
  };
  for (const auto& c : cases) {
    BakeParams p = adaptiveParams();
    c.change(p);
    expectError(p, c.words);
  }
  EXPECT_NO_THROW(bakeMesh(mesh, adaptiveParams()));
}

// ------------------------------------------------------------------------------------------------
// [AdaptiveFile]

// Where the payload of the section `tag` starts in a .aer's bytes (after its tag and length), and
// the length; the tags are fixed and in order (docs/file-format.md).
std::pair<size_t, uint64_t> sectionOf(const std::vector<uint8_t>& bytes, const char (&tag)[5]) {
  const auto at = std::search(bytes.begin(), bytes.end(), std::begin(tag), std::begin(tag) + 4);
  if (at == bytes.end() || size_t(bytes.end() - at) < 12) return {0, 0};
  uint64_t length = 0;
  for (int i = 0; i < 8; ++i) length |= uint64_t(at[4 + i]) << (8 * i);
  return {static_cast<size_t>(at - bytes.begin()) + 12, length};
}

TEST(AdaptiveFile, Version7RoundTripsAndIsDeterministic) {
  const Mesh mesh = generateReliefSphere({.faces = 20000});
  BakeParams params = adaptiveParams();
  params.adaptive.contrast = 3.5f;  // every field of PARM away from its default
  params.adaptive.contrast_top = 5.0f;
  params.adaptive.floor = 0.15f;
  params.adaptive.mid = 0.7f;
  params.hierarchy.span_base_faces = 24;
  params.hierarchy.span_top_patches = 12;
  params.hierarchy.seed = 77;
  params.up = glm::vec3(-1.0f, 0.0f, 0.0f);
  const Bake bake = bakeMesh(mesh, params);
  const std::vector<uint8_t> bytes = serializeAer(bake);
  EXPECT_EQ(bytes[8], 7);
  EXPECT_EQ(serializeAer(bakeMesh(mesh, params)), bytes);
  // The checksum (version 7): XXH3-64 of every byte before it.
  uint64_t stored = 0;
  for (int i = 0; i < 8; ++i) stored |= uint64_t(bytes[bytes.size() - 8 + i]) << (8 * i);
  EXPECT_EQ(stored, aerChecksum(7, bytes.data(), bytes.size() - 8));
  EXPECT_NE(stored, fnv1a64(bytes.data(), bytes.size() - 8));
  const Bake back = deserializeAer(bytes.data(), bytes.size(), "x.aer");
  EXPECT_EQ(serializeAer(back), bytes);
  EXPECT_EQ(back.params.style, Style::kAdaptive);
  EXPECT_EQ(back.params.hierarchy.rule, LevelRule::kSpan);
  EXPECT_EQ(back.params.adaptive.contrast, 3.5f);
  EXPECT_EQ(back.params.adaptive.contrast_top, 5.0f);
  EXPECT_EQ(back.params.adaptive.floor, 0.15f);
  EXPECT_EQ(back.params.adaptive.mid, 0.7f);
  EXPECT_EQ(back.params.hierarchy.span_base_faces, 24u);
  EXPECT_EQ(back.params.hierarchy.span_top_patches, 12u);
  EXPECT_EQ(back.params.hierarchy.seed, 77u);
  EXPECT_EQ(back.params.up, glm::vec3(-1.0f, 0.0f, 0.0f));
  ASSERT_EQ(back.levelCount(), bake.levelCount());
  for (uint32_t l = 0; l < bake.levelCount(); ++l)
    EXPECT_EQ(back.shading[l].value, bake.shading[l].value);
  EXPECT_TRUE(back.weight_parts.magnificationForm());
  EXPECT_EQ(back.weight_parts.level_area, bake.weight_parts.level_area);
  // Storage (issue 14's budget): at most 4 bytes per face with the summaries, as written.
  const EnhancementBytes b = enhancementBytes(bake);
  EXPECT_LE(double(b.shading + b.summaries) / mesh.faceCount(), 4.0);
  EXPECT_EQ(sectionOf(bytes, "SHAD").second, 4 + 8 * bake.levelCount() + b.shading)
      << "SHAD's payload";
  // Packed (format 6): under the level bytes themselves (0.65 of them on this small sphere, 0.28
  // on the 2M terrain).
  EXPECT_LT(b.shading, size_t{bake.levelCount()} * mesh.vertexCount() * 4 / 5);
  // Another seed, other bytes.
  params.hierarchy.seed = 78;
  EXPECT_NE(serializeAer(bakeMesh(mesh, params)), bytes);
}

void reseal(std::vector<uint8_t>& bytes) {
  const uint32_t version = uint32_t(bytes[8]) | uint32_t(bytes[9]) << 8 |
                           uint32_t(bytes[10]) << 16 | uint32_t(bytes[11]) << 24;
  const uint64_t h = aerChecksum(version, bytes.data(), bytes.size() - 8);
  for (int i = 0; i < 8; ++i) bytes[bytes.size() - 8 + i] = static_cast<uint8_t>(h >> (8 * i));
}

std::string errorOf(const std::vector<uint8_t>& bytes) {
  try {
    deserializeAer(bytes.data(), bytes.size(), "x.aer");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(AdaptiveFile, DamagedPackedValuesAreCorruptNotACrash) {
  // Format 6's deflated values, damaged and resealed (a crafted file): a change to the packed
  // bytes, a level's length or the codec byte is an error, never a crash. (A few bits change
  // nothing that is read: the padding of a stream's last byte.)
  const Bake bake = bakeMesh(generateTerrain({.faces = 5000}), adaptiveParams());
  const std::vector<uint8_t> bytes = serializeAer(bake);
  const size_t shad = sectionOf(bytes, "SHAD").first;
  ASSERT_GT(shad, 0u);
  const size_t codec = shad + 4 + 8 * bake.levelCount();
  uint64_t packed = 0;
  for (int i = 0; i < 8; ++i) packed |= uint64_t(bytes[codec + 1 + i]) << (8 * i);
  ASSERT_GT(packed, 100u);
  size_t caught = 0, tried = 0, same = 0;
  for (size_t at = codec; at < codec + 9 + packed; at += (at < codec + 9 ? 1 : 7)) {
    for (uint8_t flip : {uint8_t{0x01}, uint8_t{0x80}, uint8_t{0xff}}) {
      std::vector<uint8_t> bad = bytes;
      bad[at] ^= flip;
      reseal(bad);
      ++tried;
      try {
        const Bake read = deserializeAer(bad.data(), bad.size(), "x.aer");
        // Read without complaint: then the change was to bits the stream does not use.
        bool equal = read.levelCount() == bake.levelCount();
        for (uint32_t l = 0; equal && l < bake.levelCount(); ++l)
          equal = read.shading[l].value == bake.shading[l].value;
        EXPECT_TRUE(equal) << "a change at byte " << at - codec << " of the values read back";
        same += equal;
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("x.aer: corrupted"), std::string::npos) << e.what();
        ++caught;
      }
    }
  }
  // zlib's own checksum (Adler-32) catches nearly every change in the stream; the rest change
  // nothing that is read.
  std::printf("[ damaged  ] %zu of %zu changes caught, %zu read back the same values\n", caught,
              tried, same);
  EXPECT_GE(caught, tried - tried / 25) << caught << " of " << tried;
}

TEST(AdaptiveFile, CraftedMagnificationPartsAreRejected) {
  // PART in its magnification form: count, levels, form byte, centroids, vector areas, face
  // counts, areas, level areas (docs/file-format.md).
  const Bake bake = bakeMesh(generateTerrain({.faces = 5000}), adaptiveParams());
  const std::vector<uint8_t> bytes = serializeAer(bake);
  const size_t at = sectionOf(bytes, "PART").first;
  ASSERT_GT(at, 0u);
  const uint32_t parts = bake.weight_parts.partCount(), levels = bake.levelCount();
  const size_t form = at + 8;
  const size_t areas = form + 1 + 28 * size_t(parts);
  const size_t level_areas = areas + 4 * size_t(parts);
  auto expectCorrupt = [&](size_t field, std::vector<uint8_t> value, const std::string& words) {
    std::vector<uint8_t> bad = bytes;
    std::copy(value.begin(), value.end(), bad.begin() + std::ptrdiff_t(field));
    reseal(bad);
    const std::string e = errorOf(bad);
    EXPECT_TRUE(e.find("x.aer: corrupted (") != std::string::npos &&
                e.find(words) != std::string::npos)
        << words << ": " << e;
  };
  const std::vector<uint8_t> nan = {0x00, 0x00, 0xc0, 0x7f}, negative = {0x00, 0x00, 0x80, 0xbf};
  expectCorrupt(form, {2}, "part form is 2");
  expectCorrupt(form, {0}, "");  // the paper's form: its arrays do not fit what follows
  expectCorrupt(areas, nan, "");
  expectCorrupt(areas, negative, "");
  expectCorrupt(level_areas + 4 * size_t(levels - 1), nan, "");
  EXPECT_EQ(errorOf(bytes), "");
}

// ------------------------------------------------------------------------------------------------
// [AdaptiveWeights]

const Bake& terrainBake() {
  static const Bake bake = bakeMesh(generateTerrain({.faces = 40000}), adaptiveParams());
  return bake;
}

float largestDifference(const FrameWeights& a, const FrameWeights& b) {
  float d = std::abs(a.view_blend - b.view_blend);
  for (size_t l = 0; l < a.level_blend.size(); ++l)
    d = std::max(d, std::abs(a.level_blend[l] - b.level_blend[l]));
  return d;
}

WeightParams bandParams() {
  WeightParams p;
  p.scale = WeightScale::kBand;
  return p;
}

// The orbit of these tests: 30 degrees of azimuth and elevation.
Camera orbitCamera(const Bake& bake, float distance, Projection projection) {
  return makeCamera(
      orbitPose(
          bake.sphere,
          {.azimuth_deg = 30, .elevation_deg = 30, .distance = distance, .projection = projection}),
      bake.sphere);
}

TEST(AdaptiveWeights, ResizingTheWindowWithTheSameFramingKeepsTheBandsBlend) {
  // SPEC §8.4's band measures sizes against the window's height: a bigger window of the same
  // vertical framing, or a wider one, must not move the blend.
  const Bake& bake = terrainBake();
  for (Projection projection : {Projection::kPerspective, Projection::kOrthographic}) {
    for (float distance : {1.2f, 3.0f, 9.0f}) {
      SCOPED_TRACE(std::string(projectionName(projection)) + " at " + std::to_string(distance));
      const Camera camera = orbitCamera(bake, distance, projection);
      const FrameWeights base = computeFrameWeights(bake, camera, 512, 512, bandParams());
      for (auto [w, h] : {std::pair{256u, 256u}, {1024u, 1024u}, {683u, 512u}, {2048u, 1536u}}) {
        const FrameWeights other = computeFrameWeights(bake, camera, w, h, bandParams());
        EXPECT_LE(largestDifference(base, other), 0.02f) << w << "x" << h;
      }
    }
  }
}

double diameterPx(double area_px) {
  return 2.0 * std::sqrt(std::max(area_px, 0.0) / 3.14159265358979);
}

// weights.hpp's close-up factor of a frame, from its typical face's on-screen size.
double closeUp(const FrameWeights& w) {
  const double face = diameterPx(w.view_area);
  return 1.0 / (1.0 + (face / kCloseUpFacePx) * (face / kCloseUpFacePx));
}

TEST(AdaptiveWeights, GainsFollowWhatThePixelsResolve) {
  // SPEC §9: a level's gain is resolveGain of its typical patch's on-screen diameter in pixels,
  // times the close-up factor of a typical face's, not a share: no level dilutes another. The
  // same framing at another window size gives the same sizes in units of the height, so a level
  // resolved in both keeps its gain (within 0.02) wherever faces are small; one that is
  // sub-pixel in the smaller window gains as the window grows.
  const Bake& bake = terrainBake();
  const WeightParams params;
  for (Projection projection : {Projection::kPerspective, Projection::kOrthographic}) {
    for (float distance : {1.2f, 3.0f, 9.0f, 30.0f}) {
      SCOPED_TRACE(std::string(projectionName(projection)) + " at " + std::to_string(distance));
      const Camera camera = orbitCamera(bake, distance, projection);
      const FrameWeights base = computeFrameWeights(bake, camera, 512, 512);
      ASSERT_TRUE(base.gains);
      EXPECT_EQ(base.view_blend, 1.0f);
      for (auto [w, h] :
           {std::pair{512u, 512u}, {256u, 256u}, {1024u, 1024u}, {683u, 512u}, {2048u, 1536u}}) {
        SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
        const FrameWeights other = computeFrameWeights(bake, camera, w, h);
        const double face = diameterPx(other.view_area), close_up = closeUp(other);
        for (size_t l = 0; l < other.level_weight.size(); ++l) {
          const double d = diameterPx(other.level_area[l]), d0 = diameterPx(base.level_area[l]);
          EXPECT_NEAR(d / double(h), d0 / 512.0, 0.03 * d0 / 512.0) << "level " << l + 1;
          const double want = resolveGain(d, h, params) * close_up;
          EXPECT_NEAR(other.level_weight[l], want, 1e-5) << "level " << l + 1;
          EXPECT_NEAR(other.level_blend[l],
                      resolveShareScale(uint32_t(l), uint32_t(other.level_blend.size())) *
                          resolveLevelShare(uint32_t(l)) * params.resolve_contrast * want,
                      1e-5);
          if (d < params.resolve_low) {
            EXPECT_EQ(other.level_weight[l], 0.0f);
          }
          const bool resolved_in_both =
              std::min(d, d0) >= params.resolve_high && std::max(d / h, d0 / 512.0) <= 0.6;
          if (resolved_in_both && face < 1.5 && diameterPx(base.view_area) < 1.5) {
            EXPECT_NEAR(other.level_weight[l], base.level_weight[l], 0.02) << "level " << l + 1;
          }
        }
      }
    }
  }
  // Far away the finest level is sub-pixel at 512 and resolved at 2048: its gain grows.
  const Camera far = makeCamera(orbitPose(bake.sphere, {.distance = 12.0f}), bake.sphere);
  const FrameWeights small = computeFrameWeights(bake, far, 512, 512),
                     large = computeFrameWeights(bake, far, 2048, 2048);
  EXPECT_LT(small.level_weight[0], 0.05f);
  EXPECT_GT(large.level_weight[0], small.level_weight[0] + 0.5f);
}

TEST(AdaptiveWeights, ResolveGainCurve) {
  const WeightParams p;  // 1.5 .. 4 px
  EXPECT_EQ(resolveGain(0.0, 512, p), 0.0f);
  EXPECT_EQ(resolveGain(1.5, 512, p), 0.0f);
  EXPECT_NEAR(resolveGain(2.75, 512, p), 0.5f, 1e-6f);
  EXPECT_EQ(resolveGain(4.0, 512, p), 1.0f);
  EXPECT_EQ(resolveGain(300.0, 512, p), 1.0f);  // below 0.6 H
  EXPECT_NEAR(resolveGain(0.9 * 512, 512, p), 0.5f, 1e-6f);
  EXPECT_EQ(resolveGain(1.2 * 512, 512, p), 0.0f);  // larger than the view
  // The tone's logit: 0 at mid, symmetric, finite at both ends.
  EXPECT_NEAR(toneLogit(0.72f, 0.2f, 0.72f), 0.0f, 1e-6f);
  EXPECT_TRUE(std::isfinite(toneLogit(0.0f, 0.2f, 0.72f)));
  EXPECT_TRUE(std::isfinite(toneLogit(1.0f, 0.2f, 0.72f)));
  const float lo = toneLogit(0.2f + 0.8f * 0.3f, 0.2f, 0.72f),
              hi = toneLogit(0.2f + 0.8f * 0.7f, 0.2f, 0.72f),
              m = toneLogit(0.2f + 0.8f * 0.5f, 0.2f, 0.72f);
  EXPECT_NEAR(hi - m, m - lo, 1e-4f);
  // The bound and the shoulder: never past B, never past 1, the identity below the shoulder.
  EXPECT_LE(std::abs(modulationExponent(50.0f, 1.0f)), 1.0f);
  EXPECT_LE(std::abs(modulationExponent(-50.0f, 0.5f)), 0.5f);
  EXPECT_EQ(modulationExponent(0.0f, 1.0f), 0.0f);
  EXPECT_EQ(frameShoulder(0.5f), 0.5f);
  EXPECT_EQ(frameShoulder(50.0f), 1.0f);
  EXPECT_EQ(frameShoulder(1.25f), 1.0f);  // the knee reaches 1 at s + 2 (1 - s)
  EXPECT_LT(frameShoulder(1.2f), 1.0f);
  EXPECT_GT(frameShoulder(1.2f), frameShoulder(1.1f));
  EXPECT_NEAR(tanhPade(0.5f), std::tanh(0.5f), 0.025f);
  EXPECT_EQ(tanhPade(3.0f), 1.0f);
  EXPECT_EQ(tanhPade(-7.0f), -1.0f);
  EXPECT_GT(frameShoulder(0.9f), 0.75f);
  EXPECT_LT(frameShoulder(0.9f), 0.9f);
}

TEST(AdaptiveWeights, FacingFramesAreExposedTowardAHillshadesGroundAndBoundedBelowWhite) {
  // Orbit views (the surface's mean view light at most kHeadroom) keep exposure 1 and B.
  for (double v : {0.0, 0.3, 0.65, double(kHeadroom)}) {
    EXPECT_EQ(frameExposure(v).exposure, 1.0f) << v;
    EXPECT_EQ(frameExposure(v).bright_share, 0.0f) << v;
  }
  // Above it the exposed mean falls without a step from kHeadroom to kFacingBase, and the bright
  // share rises to 1 by kFacingFull.
  double last = double(kHeadroom);
  for (int i = 1; i <= 150; ++i) {
    const double v = double(kHeadroom) + (1.0 - double(kHeadroom)) * i / 150.0;
    const FrameExposure e = frameExposure(v);
    const double exposed = double(e.exposure) * v;
    EXPECT_LE(exposed, last + 1e-6) << v;
    EXPECT_GE(exposed, last - 0.002) << v;  // continuous: 0.13 over 150 steps
    last = exposed;
    EXPECT_GE(e.bright_share, 0.0f);
    EXPECT_LE(e.bright_share, 1.0f);
  }
  EXPECT_NEAR(double(frameExposure(1.0).exposure), double(kFacingBase), 1e-6);
  EXPECT_EQ(frameExposure(double(kFacingFull)).bright_share, 1.0f);
  EXPECT_NEAR(double(frameExposure(0.9).bright_share), 0.5, 1e-6);  // smoothstep's middle
  // The bright bound: B without the share, log(white / (exposure view)) with it, clamped.
  EXPECT_EQ(brightBound(1.0f, 0.72f, 1.0f, 0.0f), 1.0f);
  EXPECT_NEAR(brightBound(1.0f, 0.72f, 1.0f, 1.0f), std::log(kWhitePoint / 0.72f), 1e-6f);
  EXPECT_NEAR(brightBound(1.0f, 0.72f, 1.0f, 0.5f), 0.5f * (1.0f + std::log(kWhitePoint / 0.72f)),
              1e-6f);
  EXPECT_EQ(brightBound(0.2f, 1.0f, 1.0f, 1.0f), 1.0f);  // a dim vertex keeps B
  EXPECT_FLOAT_EQ(brightBound(1.0f, 2.0f, 1.0f, 1.0f), kBrightBoundMin);
  // Lightening takes the bright bound, darkening B.
  EXPECT_LE(modulationExponent(50.0f, 1.0f, 0.3f), 0.3f);
  EXPECT_GT(modulationExponent(50.0f, 1.0f, 0.3f), 0.29f);
  EXPECT_LT(modulationExponent(-50.0f, 1.0f, 0.3f), -0.99f);
  // With the whole share, a level never lifts a vertex past the white point, however strong.
  for (float view : {0.3f, 0.6f, 0.9f, 1.0f})
    for (float exposure : {0.72f, 0.85f, 1.0f})
      for (float e : {0.5f, 2.0f, 10.0f, 1000.0f}) {
        const float bright = brightBound(view, exposure, 1.0f, 1.0f);
        const float x = exposure * view * std::exp(modulationExponent(e, 1.0f, bright));
        const float room = std::log(kWhitePoint / (exposure * view));
        if (room >= kBrightBoundMin && room <= 1.0f) {
          EXPECT_LE(x, kWhitePoint * 1.00001f) << view << " " << exposure << " " << e;
        }
      }
  EXPECT_LT(frameShoulder(kWhitePoint), 0.98f);  // the white point is below 0.98 of white
}

TEST(AdaptiveWeights, SevenOrEightLevelsShareWhatSixGive) {
  // The fine levels and bakes of up to six levels keep their shares.
  for (uint32_t levels = 1; levels <= 8; ++levels)
    for (uint32_t l = 0; l < levels; ++l)
      if (l < kShareFineLevels || levels <= kShareLevels) {
        EXPECT_EQ(resolveShareScale(l, levels), 1.0f) << l << " of " << levels;
      }
  // The coarse levels of seven or eight sum to what six levels' coarse ones do.
  float six = 0.0f;
  for (uint32_t l = kShareFineLevels; l < 6; ++l) six += resolveLevelShare(l);
  for (uint32_t levels : {7u, 8u}) {
    float sum = 0.0f;
    for (uint32_t l = kShareFineLevels; l < levels; ++l)
      sum += resolveShareScale(l, levels) * resolveLevelShare(l);
    EXPECT_NEAR(sum, six, 1e-5f) << levels;
    EXPECT_LT(resolveShareScale(kShareFineLevels, levels), 1.0f);
  }
}

TEST(AdaptiveWeights, AHeightFieldFromAboveIsNeverLaidFlatWhite) {
  // A gently rolling height field (the generated terrain at a fifth of its relief) seen from
  // straight above: the surface faces the camera on the whole, the frame is exposed toward a
  // hillshade's ground and the levels' bright side bounded, so no vertex reaches 0.98 of white
  // (250 of 255); without the bright bound (the frame's weights with bright_share 0) the same
  // frame has vertices above it: the bound is what keeps them below (the coarse levels' own
  // bound, coarseExponent, keeps most of them there already: 0.3% of the vertices' channels pass
  // 250 without the frame's, 1% before it).
  Mesh mesh = generateTerrain({.faces = 40000});
  for (size_t v = 0; v < mesh.vertexCount(); ++v) mesh.positions[3 * v + 2] *= 0.2f;
  const Bake bake = bakeMesh(mesh, adaptiveParams());
  const Camera camera = makeCamera(
      orbitPose(
          bake.sphere,
          {.elevation_deg = 90.0f, .distance = 2.0f, .projection = Projection::kOrthographic}),
      bake.sphere);
  FrameWeights weights = computeFrameWeights(bake, camera, 512, 512);
  ASSERT_TRUE(weights.gains);
  EXPECT_EQ(weights.bright_share, 1.0f);
  EXPECT_LT(weights.exposure, 0.85f);
  const std::vector<uint8_t> bounded =
      frameColours(bake, weights, camera, 512, glm::vec3(1.0f), ColourAt::kVertex);
  const uint8_t brightest = *std::max_element(bounded.begin(), bounded.end());
  EXPECT_LE(brightest, 250);
  weights.bright_share = 0.0f;
  const std::vector<uint8_t> unbounded =
      frameColours(bake, weights, camera, 512, glm::vec3(1.0f), ColourAt::kVertex);
  size_t white = 0;
  for (uint8_t c : unbounded) white += c > 250 ? 1 : 0;
  EXPECT_GT(white, unbounded.size() / 1000) << "the bound never acted";
}

TEST(AdaptiveWeights, TheCoarseLevelsLightenAtMostToNearWhiteAndDarkenMore) {
  // weights.hpp coarseExponent: where the coarse levels lighten, the exposed view light times
  // their modulation stays at or below kCoarseWhite (the frame's shoulder then keeps it below
  // 255), monotone and continuous in the levels' sum; where they darken, kCoarseDarken times
  // the sum; with room below white, small sums pass as they are.
  for (const float bound : {1.0f, 0.5f}) {
    for (const float exposure : {1.0f, 0.8f}) {
      for (float view = 0.05f; view <= 1.0f; view += 0.05f) {
        float last = -1e9f;
        for (float c = -8.0f; c <= 8.0f; c += 1.0f / 64.0f) {
          const float x = coarseExponent(c, view, exposure, bound);
          EXPECT_GE(x, last - 1e-6f) << view << " " << c;  // to a float's rounding
          last = x;
          if (c <= 0.0f) {
            EXPECT_FLOAT_EQ(x, kCoarseDarken * c);
          } else {
            EXPECT_LE(x, bound * 1.00001f);
            EXPECT_LE(
                exposure * view * std::exp(x),
                std::max(kCoarseWhite, exposure * view * std::exp(kCoarseBoundMin)) * 1.00001f)
                << view << " " << c;
          }
        }
      }
      EXPECT_NEAR(coarseExponent(1e-3f, 0.5f, exposure, bound), 1e-3f, 1e-5f);
    }
  }
  EXPECT_NEAR(std::exp(coarseExponent(50.0f, 0.7f, 1.0f, 1.0f)), kCoarseWhite / 0.7f, 1e-4f);
  EXPECT_LT(coarseExponent(50.0f, 1.0f, 1.0f, 1.0f), 0.05f) << "a white view light: no room";
}

// The blend's mean level (1-based), weighted by the levels' shares alone.
double meanLevel(const FrameWeights& w) {
  double sum = 0.0, weight = 0.0;
  for (size_t l = 0; l < w.level_blend.size(); ++l) {
    sum += double(l + 1) * w.level_blend[l];
    weight += w.level_blend[l];
  }
  return weight > 0.0 ? sum / weight : 0.0;
}

TEST(AdaptiveWeights, AnOrthographicViewGetsThePerspectiveWeightsOfItsFramingAndZoomMovesThem) {
  // An orthographic view as high as the perspective one at the model's centre shows the model at
  // about the same size: its weights are close to the perspective one's. Zooming in (a smaller
  // view) moves the band's blend toward the finer levels, step by step, and never lowers the
  // gain of a level smaller than the view.
  const Bake& bake = terrainBake();
  double previous = 1e9;
  std::vector<float> previous_gain(bake.levelCount(), -1.0f);
  for (float distance : {12.0f, 6.0f, 3.0f, 1.5f}) {
    SCOPED_TRACE(distance);
    const OrbitParams orbit{.azimuth_deg = 30, .elevation_deg = 30, .distance = distance};
    OrbitParams ortho_orbit = orbit;
    ortho_orbit.projection = Projection::kOrthographic;
    const Camera perspective = makeCamera(orbitPose(bake.sphere, orbit), bake.sphere);
    const Camera ortho = makeCamera(orbitPose(bake.sphere, ortho_orbit), bake.sphere);
    ASSERT_TRUE(ortho.orthographic());
    const FrameWeights wp = computeFrameWeights(bake, perspective, 512, 512, bandParams());
    const FrameWeights wo = computeFrameWeights(bake, ortho, 512, 512, bandParams());
    float sum = wo.view_blend;
    for (float b : wo.level_blend) sum += b;
    EXPECT_NEAR(sum, 1.0f, 1e-5f);
    EXPECT_FALSE(wo.all_zero);
    EXPECT_NEAR(meanLevel(wo), meanLevel(wp), 0.35)
        << "mean level, orthographic against perspective";
    EXPECT_LT(meanLevel(wo), previous) << "zooming in moves the blend toward finer levels";
    previous = meanLevel(wo);
    const FrameWeights gp = computeFrameWeights(bake, perspective, 512, 512),
                       go = computeFrameWeights(bake, ortho, 512, 512);
    EXPECT_FALSE(go.all_zero);
    for (size_t l = 0; l < go.level_weight.size(); ++l) {
      EXPECT_NEAR(go.level_weight[l], gp.level_weight[l], 0.15) << "level " << l + 1;
      // The pixels' part of the gain, without the close-up factor (faces grow too).
      const float gain = static_cast<float>(go.level_weight[l] / closeUp(go));
      if (diameterPx(go.level_area[l]) < 0.6 * 512) {
        EXPECT_GE(gain, previous_gain[l] - 1e-5f) << "level " << l + 1;
      }
      previous_gain[l] = gain;
    }
  }
}

// ------------------------------------------------------------------------------------------------
// [AdaptiveImage]

GlContext& context() {
  static std::unique_ptr<GlContext> c = createHeadlessContext();
  return *c;
}

// Mean |difference| of horizontally and vertically adjacent object pixels, split by whether the
// two pixels show the same face (within) or two faces (across an edge). Green channel.
struct EdgeSteps {
  double within = 0.0, across = 0.0;
};
EdgeSteps edgeSteps(const Image& image, const std::vector<uint32_t>& ids) {
  double within = 0.0, across = 0.0;
  uint64_t n_within = 0, n_across = 0;
  const uint32_t w = image.width, h = image.height;
  for (uint32_t y = 0; y + 1 < h; ++y) {
    for (uint32_t x = 0; x + 1 < w; ++x) {
      const uint32_t id = ids[size_t(y) * w + x];
      if (id == 0) continue;
      for (auto [dx, dy] : {std::pair{1u, 0u}, {0u, 1u}}) {
        const uint32_t other = ids[size_t(y + dy) * w + x + dx];
        if (other == 0) continue;
        const double d = std::abs(int(image.pixel(x, y)[1]) - int(image.pixel(x + dx, y + dy)[1]));
        if (other == id) {
          within += d;
          ++n_within;
        } else {
          across += d;
          ++n_across;
        }
      }
    }
  }
  return {n_within ? within / double(n_within) : 0.0, n_across ? across / double(n_across) : 0.0};
}

TEST(AdaptiveImage, NoStepsAlongFaceEdgesOnACoarseSphere) {
  // A 600-face sphere filling the view, faces 20-40 pixels wide: the adaptive style's values
  // are per vertex and interpolated, so crossing an edge changes a pixel no more than moving
  // within a face does. The paper style's flat faces step at every edge (the test can fail).
  const Mesh sphere = test::uvSphere(20, 30);
  Renderer renderer(context());
  for (Style style : {Style::kAdaptive, Style::kPaper}) {
    SCOPED_TRACE(styleName(style));
    const Bake bake = bakeMesh(sphere, defaultBakeParams(style));
    renderer.upload(bake);
    const Camera camera = makeCamera(
        orbitPose(bake.sphere, {.azimuth_deg = 20, .elevation_deg = 25, .distance = 1.6f}),
        bake.sphere);
    const Image image =
        renderer.render(camera, {.method = Method::kAer, .width = 512, .height = 512});
    const EdgeSteps steps = edgeSteps(image, renderer.renderFaceIds(camera, 512, 512));
    std::printf("[ faceting ] %-8s mean step within faces %.3f, across edges %.3f (of 255)\n",
                styleName(style), steps.within, steps.across);
    if (style == Style::kAdaptive) {
      EXPECT_LE(steps.across, 1.5 * steps.within + 0.5);
    } else {
      EXPECT_GT(steps.across, 3.0 * steps.within + 1.0);
    }
  }
}

// Every test mesh, the generated models at 20k faces and rolling hills.
std::vector<test::NamedMesh> testMeshesAndModels() {
  std::vector<test::NamedMesh> meshes = test::allKinds();
  meshes.push_back({"terrain", generateTerrain({.faces = 20000})});
  meshes.push_back({"relief sphere", generateReliefSphere({.faces = 20000})});
  meshes.push_back({"rolling hills", rollingHills(60)});
  return meshes;
}

TEST(ViewFloor, FacesWhoseNormalsStrayFromTheirOwn) {
  // weights.hpp viewFloorFaces against the angles themselves (acos in double): a face keeps the
  // floor where any of its three vertex or smoothed normals lies more than 10 degrees from its
  // own normal, or where it has no area.
  const std::vector<test::NamedMesh> meshes = testMeshesAndModels();
  for (const test::NamedMesh& m : meshes) {
    SCOPED_TRACE(m.name);
    const Geometry g = computeGeometry(m.mesh, buildFaceAdjacency(m.mesh));
    const std::vector<float> smooth =
        smoothVertexNormals(m.mesh, g.vertex_normals, kViewLightSmoothingPasses);
    const std::vector<uint8_t> floor = viewFloorFaces(m.mesh, g.vertex_normals, smooth);
    ASSERT_EQ(floor.size(), size_t(m.mesh.faceCount()));
    size_t with = 0, near_threshold = 0;
    for (uint32_t f = 0; f < m.mesh.faceCount(); ++f) {
      const uint32_t* t = m.mesh.indices.data() + 3 * size_t(f);
      const glm::dvec3 a(m.mesh.position(t[0]));
      const glm::dvec3 n =
          glm::cross(glm::dvec3(m.mesh.position(t[1])) - a, glm::dvec3(m.mesh.position(t[2])) - a);
      double worst = 0.0;  // degrees
      for (const std::vector<float>* normals : {&g.vertex_normals, &smooth})
        for (int k = 0; k < 3; ++k) {
          const glm::dvec3 v((*normals)[3 * t[k]], (*normals)[3 * t[k] + 1],
                             (*normals)[3 * t[k] + 2]);
          const double c = glm::dot(glm::normalize(n), glm::normalize(v));
          worst = std::max(worst, std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / 3.14159265358979);
        }
      const bool want = !(glm::length(n) > 0.0) || worst > kViewFloorAngleDeg;
      with += floor[f];
      if (std::abs(worst - kViewFloorAngleDeg) < 1e-4) {
        ++near_threshold;
        continue;
      }
      EXPECT_EQ(floor[f], want ? 1 : 0) << "face " << f << ", " << worst << " degrees";
    }
    std::printf("[ floor    ] %-22s %zu of %u faces with the view light's floor\n", m.name.c_str(),
                with, m.mesh.faceCount());
    EXPECT_LE(near_threshold, 2u);
  }
  // A welded cube's vertex normals are its diagonals, 54.7 degrees from every face: all keep it.
  const Mesh cube = test::cube();
  const Geometry g = computeGeometry(cube, buildFaceAdjacency(cube));
  const std::vector<uint8_t> floor =
      viewFloorFaces(cube, g.vertex_normals,
                     smoothVertexNormals(cube, g.vertex_normals, kViewLightSmoothingPasses));
  EXPECT_EQ(std::count(floor.begin(), floor.end(), uint8_t{1}), 12);
}

TEST(AdaptiveImage, TheFloorPassDrawsTheFacesThatKeepTheFloor) {
  // The renderer draws the faces without the floor and those with it in two ranges (grey), or
  // in two ranges of each texture group (a coloured mesh, the albedo pass's split vertices):
  // every face the id pass sees is drawn by aer (no pixel left at the background), and both
  // kinds of face cover pixels.
  Mesh mesh = generateReliefSphere({.faces = 20000});
  for (bool coloured : {false, true}) {
    SCOPED_TRACE(coloured ? "coloured" : "grey");
    // White corners: the colour pass draws, and no drawn pixel can be the magenta background.
    if (coloured) mesh.appearance.corner_colors.assign(12 * size_t(mesh.faceCount()), 255);
    const Bake bake = bakeMesh(mesh, adaptiveParams());
    const std::vector<float> smooth =
        smoothVertexNormals(bake.mesh, bake.vertex_normals, kViewLightSmoothingPasses);
    const std::vector<uint8_t> floor = viewFloorFaces(bake.mesh, bake.vertex_normals, smooth);
    const size_t with = size_t(std::count(floor.begin(), floor.end(), uint8_t{1}));
    ASSERT_GT(with, 0u);
    ASSERT_LT(with, floor.size());
    Renderer renderer(context());
    renderer.upload(bake);
    const Camera camera = makeCamera(
        orbitPose(bake.sphere, {.azimuth_deg = 30, .elevation_deg = 20, .distance = 2.0f}),
        bake.sphere);
    const RenderParams params{.method = Method::kAer,
                              .width = 384,
                              .height = 384,
                              .background = glm::vec3(1.0f, 0.0f, 1.0f)};
    const Image image = renderer.render(camera, params);
    const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, 384, 384);
    size_t seen[2] = {0, 0}, background = 0;
    for (size_t i = 0; i < ids.size(); ++i) {
      if (ids[i] == 0) continue;
      const uint8_t* px = &image.rgba[4 * i];
      ++seen[floor[ids[i] - 1]];
      background += px[0] == 255 && px[1] == 0 && px[2] == 255;
    }
    EXPECT_EQ(background, 0u);
    EXPECT_GT(seen[0], 1000u);
    EXPECT_GT(seen[1], 100u);
  }
}

TEST(AdaptiveImage, NoBlackPixelsOnAnyTestMeshOrGeneratedModel) {
  // Issue 14: pure-black object pixels (below 3/255) at most 1% at every distance. The view
  // light is two-sided and the tone never under its floor, so open meshes seen from behind and
  // silhouettes stay lit.
  Renderer renderer(context());
  const std::vector<test::NamedMesh> meshes = testMeshesAndModels();
  for (const test::NamedMesh& m : meshes) {
    SCOPED_TRACE(m.name);
    const Bake bake = bakeMesh(m.mesh, adaptiveParams());
    renderer.upload(bake);
    for (float elevation : {30.0f, -40.0f}) {  // from below too: the backs of open meshes
      for (float distance : {1.2f, 3.0f, 9.0f}) {
        const Camera camera = makeCamera(
            orbitPose(bake.sphere,
                      {.azimuth_deg = 30, .elevation_deg = elevation, .distance = distance}),
            bake.sphere);
        const Image image =
            renderer.render(camera, {.method = Method::kAer, .width = 256, .height = 256});
        const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, 256, 256);
        size_t object = 0, black = 0;
        for (size_t i = 0; i < ids.size(); ++i) {
          if (ids[i] == 0) continue;
          ++object;
          black += image.rgba[4 * i + 1] < 3;
        }
        ASSERT_GT(object, 0u);
        EXPECT_LE(double(black), 0.01 * double(object))
            << "elevation " << elevation << " distance " << distance;
      }
    }
  }
}

TEST(AdaptiveImage, ExportedColoursAreTheRenderedPixels) {
  // `aer export`'s vertex colours are the frame at each vertex; its face colours the mean of
  // those. The renderer interpolates the view light and the levels' term across a face and
  // multiplies them per pixel: every pixel lies within the range of its face's three vertex
  // colours (3/255 of slack for the product), and where faces are large against a pixel, the
  // one at the centroid within 2/255 plus half that range of the face colour.
  const Bake bake = bakeMesh(generateReliefSphere({.faces = 5000}), adaptiveParams());
  Renderer renderer(context());
  renderer.upload(bake);
  for (float distance : {2.0f, 6.0f}) {
    SCOPED_TRACE(distance);
    const Camera camera = makeCamera(orbitPose(bake.sphere, {.distance = distance}), bake.sphere);
    RenderParams params{.method = Method::kAer, .width = 512, .height = 512};
    FrameWeights weights;
    const Image image = renderer.render(camera, params, &weights);
    const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, 512, 512);
    const std::vector<uint8_t> face =
        frameColours(bake, weights, camera, 512, params.albedo, ColourAt::kFace);
    const std::vector<uint8_t> vertex =
        frameColours(bake, weights, camera, 512, params.albedo, ColourAt::kVertex);
    ASSERT_EQ(face.size(), 3 * size_t(bake.mesh.faceCount()));
    ASSERT_EQ(vertex.size(), 3 * size_t(bake.mesh.vertexCount()));
    const glm::mat4 vp = camera.projection(1.0f) * camera.view();
    size_t checked = 0, over = 0, outside = 0;
    for (uint32_t f = 0; f < bake.mesh.faceCount(); ++f) {
      const uint32_t* t = bake.mesh.indices.data() + 3 * size_t(f);
      const glm::vec3 c =
          (bake.mesh.position(t[0]) + bake.mesh.position(t[1]) + bake.mesh.position(t[2])) / 3.0f;
      const glm::vec4 clip = vp * glm::vec4(c, 1.0f);
      if (clip.w <= 0.0f) continue;
      const int x = int(std::floor((clip.x / clip.w * 0.5f + 0.5f) * 512.0f));
      const int y = int(std::floor((0.5f - clip.y / clip.w * 0.5f) * 512.0f));
      if (x < 0 || y < 0 || x >= 512 || y >= 512 || ids[size_t(y) * 512 + x] != f + 1) continue;
      const int a = vertex[3 * size_t(t[0]) + 1], b = vertex[3 * size_t(t[1]) + 1],
                d = vertex[3 * size_t(t[2]) + 1];
      // The mean, or brighter where half the face's own light beats its vertices' (the floor).
      EXPECT_GE(face[3 * size_t(f) + 1], (a + b + d) / 3.0 - 1.0) << "face " << f;
      if (std::min({a, b, d}) >= 40) {
        EXPECT_LE(std::abs(face[3 * size_t(f) + 1] - (a + b + d) / 3.0), 1.0) << "face " << f;
      }
      const int spread = std::max({a, b, d}) - std::min({a, b, d});
      const int diff =
          std::abs(int(image.pixel(uint32_t(x), uint32_t(y))[1]) - int(face[3 * size_t(f) + 1]));
      const int pixel = image.pixel(uint32_t(x), uint32_t(y))[1];
      over += diff > 2 + spread / 2;
      // Not at a silhouette, where the interpolated normal turns edge-on between vertices that
      // both see the eye (V = |n . v| dips to 0 there and no vertex shows it).
      if (std::min({a, b, d}) >= 40)
        outside += pixel < std::min({a, b, d}) - 3 || pixel > std::max({a, b, d}) + 3;
      ++checked;
    }
    std::printf(
        "[ export   ] distance %.1f: %zu faces checked, %zu beyond 2 + spread / 2, %zu outside\n",
        distance, checked, over, outside);
    EXPECT_GT(checked, 200u);
    EXPECT_EQ(outside, 0u);
    if (distance < 3.0f) {
      EXPECT_EQ(over, 0u);
    }
  }
}

// ------------------------------------------------------------------------------------------------
// [PaperStyleUnchanged]

uint64_t hashImage(const Image& image) {
  return fnv1a64(image.rgba.data(), image.rgba.size());
}

TEST(PaperStyleUnchanged, ItsFilesAndImagesAreThoseOfTheReleaseBeforeTheAdaptiveStyle) {
  // Issue 14: `--style paper` keeps the article's algorithm and its bytes. These hashes are of
  // the .aer files (version 3) and images that aer made before the adaptive style existed; the
  // .aer bytes depend on the compiler's floating point only, the images on the GL driver too, so
  // those are compared on Mesa's llvmpipe (CI's and these machines') only.
  struct Case {
    const char* name;
    Mesh mesh;
    SmoothRule rule;
    uint32_t levels;
    uint64_t file, aer, lambert;
  };
  const Case cases[] = {
      // From commit f77dbe4 (the last before the adaptive style), BakeParams{} and the same calls.
      {"terrain 20k", generateTerrain({.faces = 20000}), SmoothRule::kRegion, 3,
       0x5f8f0e71b8b3b6b2ull, 0x55f98698a01de502ull, 0x2906b3e2dcfa6e9dull},
      {"relief sphere 20k, smooth rule off, 4 levels", generateReliefSphere({.faces = 20000}),
       SmoothRule::kOff, 4, 0x4c51a49e90907890ull, 0x110c0ae74afb81f5ull, 0xfb3fe5b3d3c00233ull},
  };
  Renderer renderer(context());
  const bool llvmpipe = context().description().find("llvmpipe") != std::string::npos;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    BakeParams params = defaultBakeParams(Style::kPaper);
    params.smooth_rule = c.rule;
    params.hierarchy.levels = c.levels;
    const Bake bake = bakeMesh(c.mesh, params);
    const std::vector<uint8_t> bytes = serializeAer(bake);
    renderer.upload(bake);
    const Camera camera = makeCamera(orbitPose(bake.sphere, {}), bake.sphere);
    const Image aer =
        renderer.render(camera, {.method = Method::kAer, .width = 256, .height = 256});
    const Image lambert =
        renderer.render(camera, {.method = Method::kLambert, .width = 256, .height = 256});
    std::printf("[ paper    ] %s: file %016llx, aer %016llx, lambert %016llx\n", c.name,
                (unsigned long long)fnv1a64(bytes.data(), bytes.size()),
                (unsigned long long)hashImage(aer), (unsigned long long)hashImage(lambert));
    EXPECT_EQ(bytes[8], 3);
    EXPECT_EQ(fnv1a64(bytes.data(), bytes.size()), c.file);
    if (llvmpipe) {
      EXPECT_EQ(hashImage(aer), c.aer);
      EXPECT_EQ(hashImage(lambert), c.lambert);
    }
  }
}

}  // namespace
}  // namespace aer::adaptive_test
