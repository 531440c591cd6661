// The patch hierarchy and smooth regions (SPEC §2): invariants looped over mesh kinds and the
// generated models, eq. 1 against brute force, the dominant-interval tie rules, determinism.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <numbers>
#include <numeric>
#include <random>
#include <set>
#include <string>

#include "aer/adjacency.hpp"
#include "aer/error.hpp"
#include "aer/generate.hpp"
#include "aer/hierarchy.hpp"
#include "aer/mesh.hpp"
#include "test_meshes.hpp"

namespace aer::hierarchy_test {
namespace {

struct Built {
  Mesh mesh;
  FaceAdjacency adjacency;
  Geometry geometry;
  Components components;
  Hierarchy hierarchy;
};

Built build(Mesh mesh, const HierarchyParams& params = {}) {
  Built b;
  b.mesh = std::move(mesh);
  b.adjacency = buildFaceAdjacency(b.mesh);
  b.geometry = computeGeometry(b.mesh, b.adjacency);
  b.components = connectedComponents(b.adjacency);
  b.hierarchy = buildHierarchy(b.mesh, b.geometry, b.adjacency, params);
  return b;
}

// build() on `threads` OpenMP threads, the thread count restored after.
Built buildOnThreads(int threads, const Mesh& mesh, const HierarchyParams& params) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  Built b = build(mesh, params);
  omp_set_num_threads(before);
  return b;
}

float cosDeg(float deg) {
  return static_cast<float>(std::cos(static_cast<double>(deg) * std::numbers::pi / 180.0));
}

// Every invariant of SPEC §2 that holds on any mesh.
void checkInvariants(const Built& b, const HierarchyParams& params) {
  const Hierarchy& h = b.hierarchy;
  ASSERT_NO_THROW(h.validate(b.mesh, b.adjacency));
  ASSERT_FALSE(h.levels.empty());
  EXPECT_LE(h.levels.size(), std::max<uint32_t>(params.levels, 1));
  EXPECT_EQ(h.component_count, b.components.count);
  const uint32_t face_count = b.mesh.faceCount();

  // §2.1: every non-degenerate face within theta_base of its patch's seed normal; seeds are
  // never degenerate unless the whole patch is.
  const Level& base = h.levels[0];
  const float cos_base = cosDeg(params.base_angle_deg);
  for (uint32_t f = 0; f < face_count; ++f) {
    const uint32_t seed = base.patch_seed[base.face_patch[f]];
    if (b.geometry.degenerate[f]) continue;
    EXPECT_FALSE(b.geometry.degenerate[seed]) << "face " << f;
    EXPECT_GE(glm::dot(b.geometry.faceNormal(f), b.geometry.faceNormal(seed)), cos_base - 1e-6f)
        << "face " << f;
  }

  // Component of each face, and its size in faces.
  std::vector<uint32_t> component_size(b.components.count, 0);
  for (uint32_t f = 0; f < face_count; ++f) ++component_size[b.components.face_component[f]];

  for (size_t l = 0; l < h.levels.size(); ++l) {
    SCOPED_TRACE("level " + std::to_string(l + 1));
    const Level& level = h.levels[l];
    const uint32_t patch_count = level.patchCount();
    // §2.3: the dominant interval holds >= 90% of the patches and contains the peak.
    uint32_t inside = 0, max_size = 0;
    for (uint32_t p = 0; p < patch_count; ++p) {
      inside += level.isDominant(p);
      max_size = std::max(max_size, level.patch_size[p]);
    }
    EXPECT_GE(10ull * inside, 9ull * patch_count);
    EXPECT_FLOAT_EQ(level.dominant_fraction, static_cast<float>(inside) / patch_count);
    std::vector<uint32_t> histogram(max_size + 1, 0);
    for (uint32_t p = 0; p < patch_count; ++p) ++histogram[level.patch_size[p]];
    const uint32_t peak = static_cast<uint32_t>(
        std::max_element(histogram.begin(), histogram.end()) - histogram.begin());
    EXPECT_LE(level.dominant_min, peak);
    EXPECT_GE(level.dominant_max, peak);
    EXPECT_GT(histogram[level.dominant_min], 0u);
    EXPECT_GT(histogram[level.dominant_max], 0u);
    // A patch lies within one component.
    for (uint32_t p = 0; p < patch_count; ++p) {
      const uint32_t c = b.components.face_component[level.faces(p)[0]];
      for (const uint32_t f : level.faces(p)) ASSERT_EQ(b.components.face_component[f], c);
    }
    if (l + 1 == h.levels.size()) {
      // Early stop only at one patch per component; otherwise K levels were built.
      if (h.levels.size() < params.levels) {
        EXPECT_EQ(patch_count, b.components.count);
      }
      continue;
    }
    EXPECT_GT(patch_count, b.components.count) << "a level with one patch per component is the top";
    const Level& up = h.levels[l + 1];
    EXPECT_LT(up.patchCount(), patch_count);
    for (uint32_t q = 0; q < up.patchCount(); ++q) {
      // §2.4 rule 4: no cluster has a size inside the level-l interval unless it is a whole
      // connected component (it had no surviving neighbour).
      const uint32_t size = up.patch_size[q];
      if (size >= level.dominant_min && size <= level.dominant_max) {
        const uint32_t c = b.components.face_component[up.faces(q)[0]];
        EXPECT_EQ(size, component_size[c]) << "cluster " << q << " of " << size << " faces";
      }
    }
    // §2.4 rule 1: a patch larger than hi_l is a cluster of its own, so no cluster holds two.
    std::vector<uint32_t> large(up.patchCount(), 0);
    for (uint32_t p = 0; p < patch_count; ++p)
      if (level.patch_size[p] > level.dominant_max) ++large[level.patch_parent[p]];
    for (uint32_t q = 0; q < up.patchCount(); ++q) EXPECT_LE(large[q], 1u) << "cluster " << q;
  }

  // §2.5: regions are the components of "adjacent and within theta_smooth": every adjacent pair
  // within the angle shares a region, and there are as many regions as such components (found
  // here breadth first), so no region joins two of them.
  const float cos_smooth = cosDeg(params.smooth_angle_deg);
  std::vector<uint8_t> seen(face_count, 0);
  std::vector<uint32_t> queue;
  uint32_t smooth_components = 0;
  for (uint32_t seed = 0; seed < face_count; ++seed) {
    if (seen[seed]) continue;
    ++smooth_components;
    seen[seed] = 1;
    queue.assign(1, seed);
    while (!queue.empty()) {
      const uint32_t f = queue.back();
      queue.pop_back();
      for (const uint32_t g : b.adjacency.neighbours(f))
        if (!seen[g] && glm::dot(b.geometry.faceNormal(f), b.geometry.faceNormal(g)) > cos_smooth) {
          seen[g] = 1;
          queue.push_back(g);
        }
    }
  }
  EXPECT_EQ(h.smooth.count(), smooth_components);
  for (uint32_t f = 0; f < face_count; ++f)
    for (const uint32_t g : b.adjacency.neighbours(f))
      if (glm::dot(b.geometry.faceNormal(f), b.geometry.faceNormal(g)) > cos_smooth) {
        ASSERT_EQ(h.smooth.face_region[f], h.smooth.face_region[g]) << f << " " << g;
      }
}

TEST(HierarchyKinds, InvariantsHoldOnEveryKind) {
  for (auto& [name, mesh] : test::allKinds()) {
    SCOPED_TRACE(name);
    const HierarchyParams params;
    const Built b = build(mesh, params);
    checkInvariants(b, params);
  }
}

TEST(HierarchyKinds, InvariantsHoldWithOtherParams) {
  for (auto& [name, mesh] : test::allKinds()) {
    SCOPED_TRACE(name);
    HierarchyParams params;
    params.base_angle_deg = 3.0f;
    params.level_angle_deg = 30.0f;
    params.levels = 6;
    params.seed = 7;
    const Built b = build(mesh, params);
    checkInvariants(b, params);
  }
}

TEST(HierarchyBase, PlaneIsOnePatchPerLevel) {
  const Built b = build(test::grid(20, 15));
  for (const Level& level : b.hierarchy.levels) EXPECT_EQ(level.patchCount(), 1u);
  EXPECT_EQ(b.hierarchy.levels.size(), 1u);  // stops early: one patch per component
  EXPECT_EQ(b.hierarchy.smooth.count(), 1u);
  EXPECT_EQ(b.hierarchy.levels[0].dominant_min, 600u);
}

TEST(HierarchyBase, CubeHasSixBasePatchesAndSixSmoothRegions) {
  const Built b = build(test::cube());
  ASSERT_FALSE(b.hierarchy.levels.empty());
  const Level& base = b.hierarchy.levels[0];
  EXPECT_EQ(base.patchCount(), 6u);
  for (uint32_t p = 0; p < 6; ++p) EXPECT_EQ(base.patch_size[p], 2u);
  EXPECT_EQ(b.hierarchy.smooth.count(), 6u);
  // Two rings on the cube's patch graph reach every side: eq. 1 vanishes, pn = sn.
  for (uint32_t p = 0; p < 6; ++p) EXPECT_NEAR(glm::dot(base.pn(p), base.sn(p)), 1.0f, 1e-6f);
}

TEST(HierarchySmooth, FineSphereIsOneRegion) {
  const Built b = build(test::uvSphere(48, 96));
  EXPECT_EQ(b.hierarchy.smooth.count(), 1u);
  EXPECT_GT(b.hierarchy.levels[0].patchCount(), 10u);  // but many flat base patches
}

TEST(HierarchySmooth, AngleIsPairwiseAndStrict) {
  // The cube's sides meet at 90 degrees: pairwise growth joins them all past 90, none below.
  const Built cube = build(test::cube());
  EXPECT_EQ(buildSmoothRegions(cube.geometry, cube.adjacency, 89.0f).count(), 6u);
  EXPECT_EQ(buildSmoothRegions(cube.geometry, cube.adjacency, 91.0f).count(), 1u);
  // Strict: at 0 degrees even coplanar neighbours stay apart.
  const Built plane = build(test::grid(3, 2));
  EXPECT_EQ(buildSmoothRegions(plane.geometry, plane.adjacency, 0.0f).count(), 12u);
}

// Brute force of eq. 1 with std::set, from face adjacency.
TEST(HierarchyEq1, MatchesBruteForce) {
  Mesh mesh = test::uvSphere(14, 20);
  // Deterministic bumps so that patches differ in size.
  for (uint32_t v = 0; v < mesh.vertexCount(); ++v) {
    const float s = 1.0f + 0.05f * std::sin(7.0f * v);
    for (int k = 0; k < 3; ++k) mesh.positions[3 * v + k] *= s;
  }
  HierarchyParams params;
  params.levels = 4;
  const Built b = build(std::move(mesh), params);
  checkInvariants(b, params);
  for (size_t l = 0; l < b.hierarchy.levels.size(); ++l) {
    SCOPED_TRACE("level " + std::to_string(l + 1));
    const Level& level = b.hierarchy.levels[l];
    const uint32_t patch_count = level.patchCount();
    std::vector<std::set<uint32_t>> neighbours(patch_count);
    std::vector<glm::dvec3> sn(patch_count, glm::dvec3(0.0));
    std::vector<double> size(patch_count, 0.0);
    for (uint32_t f = 0; f < b.mesh.faceCount(); ++f) {
      const uint32_t p = level.face_patch[f];
      sn[p] += glm::dvec3(b.geometry.faceNormal(f));
      size[p] += 1.0;
      for (const uint32_t g : b.adjacency.neighbours(f))
        if (level.face_patch[g] != p) neighbours[p].insert(level.face_patch[g]);
    }
    for (uint32_t p = 0; p < patch_count; ++p) {
      sn[p] = glm::normalize(sn[p]);
      EXPECT_NEAR(glm::dot(glm::dvec3(level.sn(p)), sn[p]), 1.0, 1e-6) << "sn of " << p;
      EXPECT_EQ(level.patch_size[p], static_cast<uint32_t>(size[p]));
    }
    for (uint32_t k = 0; k < patch_count; ++k) {
      std::set<uint32_t> u = {k};
      for (const uint32_t j : neighbours[k]) {
        u.insert(j);
        u.insert(neighbours[j].begin(), neighbours[j].end());
      }
      glm::dvec3 sum(0.0);
      for (const uint32_t i : u) sum += size[i] * sn[i];
      const glm::dvec3 expected = glm::length(sum) > 1e-9 ? glm::normalize(sum) : sn[k];
      EXPECT_NEAR(glm::dot(glm::dvec3(level.pn(k)), expected), 1.0, 1e-6) << "pn of " << k;
    }
  }
}

// computeDominantScale on hand-made size lists: the tie rules of SPEC §2.3.
Level levelWithSizes(std::vector<uint32_t> sizes) {
  Level level;
  level.patch_size = std::move(sizes);
  return level;
}

TEST(HierarchyDominant, PeakTieTakesTheSmallerCount) {
  Level level = levelWithSizes({1, 1, 2, 2, 3});  // h[1] = h[2] = 2: start at 1
  computeDominantScale(level, 0.4f);
  EXPECT_EQ(level.dominant_min, 1u);
  EXPECT_EQ(level.dominant_max, 1u);
  EXPECT_FLOAT_EQ(level.dominant_fraction, 0.4f);
  computeDominantScale(level, 0.9f);  // grows right only: 1..2 (80%) then 1..3
  EXPECT_EQ(level.dominant_min, 1u);
  EXPECT_EQ(level.dominant_max, 3u);
}

TEST(HierarchyDominant, SideTieTakesTheLargerSide) {
  Level level = levelWithSizes({1, 3, 3, 3, 5});  // from 3: h[1] = h[5] = 1, ties go up
  computeDominantScale(level, 0.8f);
  EXPECT_EQ(level.dominant_min, 3u);
  EXPECT_EQ(level.dominant_max, 5u);
  computeDominantScale(level, 0.9f);
  EXPECT_EQ(level.dominant_min, 1u);
  EXPECT_EQ(level.dominant_max, 5u);
}

TEST(HierarchyDominant, GrowsTowardTheFullerSideSkippingEmptyCounts) {
  // From 10 (3 patches): next non-empty below is 4 (2 patches), above 40 (1 patch).
  Level level = levelWithSizes({10, 10, 10, 4, 4, 40, 1});
  computeDominantScale(level, 5.0f / 7.0f);
  EXPECT_EQ(level.dominant_min, 4u);
  EXPECT_EQ(level.dominant_max, 10u);
  computeDominantScale(level, 6.0f / 7.0f);  // then 1 (1) against 40 (1): ties go up
  EXPECT_EQ(level.dominant_min, 4u);
  EXPECT_EQ(level.dominant_max, 40u);
}

TEST(HierarchyDominant, NinetyPercentIsExact) {
  // 9 of 10 patches of size 1: exactly 90% is enough, the tenth (size 2) stays outside.
  Level level = levelWithSizes({1, 1, 1, 1, 1, 1, 1, 1, 1, 2});
  computeDominantScale(level, 0.9f);
  EXPECT_EQ(level.dominant_max, 1u);
  EXPECT_FLOAT_EQ(level.dominant_fraction, 0.9f);
}

bool sameLevels(const Hierarchy& a, const Hierarchy& b) {
  if (a.levels.size() != b.levels.size()) return false;
  for (size_t l = 0; l < a.levels.size(); ++l) {
    const Level &x = a.levels[l], &y = b.levels[l];
    if (x.face_patch != y.face_patch || x.patch_parent != y.patch_parent ||
        x.patch_pn != y.patch_pn || x.patch_sn != y.patch_sn || x.adj_data != y.adj_data ||
        x.patch_centroid != y.patch_centroid || x.patch_area != y.patch_area ||
        x.dominant_min != y.dominant_min || x.dominant_max != y.dominant_max)
      return false;
  }
  return a.smooth.face_region == b.smooth.face_region;
}

TEST(HierarchyDeterminism, SameSeedSameHierarchyOtherSeedOtherValidOne) {
  Mesh mesh = test::uvSphere(32, 64);
  HierarchyParams params;
  const Built a = build(mesh, params);
  const Built b = build(mesh, params);
  EXPECT_TRUE(sameLevels(a.hierarchy, b.hierarchy));
  params.seed = 12345;
  const Built c = build(mesh, params);
  checkInvariants(c, params);
  EXPECT_NE(a.hierarchy.levels[0].face_patch, c.hierarchy.levels[0].face_patch);
  EXPECT_EQ(a.hierarchy.smooth.face_region, c.hierarchy.smooth.face_region);  // seed-free (§2.5)
}

TEST(HierarchyDeterminism, TakingTheAdjacencyGivesTheSameLevelsAndFreesIt) {
  // The bake hands its adjacency over (buildHierarchy(..., FaceAdjacency&&, ...)) so that the
  // spanning levels run without it: the levels must be those of the overload that only reads it,
  // for both rules, on meshes of several kinds and with more than one thread's worth of patches.
  HierarchyParams span;
  span.rule = LevelRule::kSpan;
  span.levels = kMaxLevels;
  for (const HierarchyParams& params : {HierarchyParams{}, span}) {
    for (const Mesh& mesh :
         {generateTerrain({.faces = 200000}), test::uvSphere(40, 80), test::cube()}) {
      SCOPED_TRACE(params.rule == LevelRule::kSpan ? "span" : "paper");
      const Built read = build(mesh, params);
      FaceAdjacency handed = buildFaceAdjacency(read.mesh);
      const Hierarchy taken = buildHierarchy(read.mesh, read.geometry, std::move(handed), params);
      EXPECT_TRUE(sameLevels(read.hierarchy, taken));
      EXPECT_EQ(handed.faceCount(), 0u);  // moved from: the hierarchy owned and freed it
      EXPECT_NO_THROW(taken.validate(read.mesh, read.adjacency));
    }
  }
}

TEST(HierarchyDeterminism, TheSameLevelsOnOneThreadOrTwo) {
  // Above 8192 patches the base level's patch graph and the spanning levels' coarsenings run on
  // every thread (rows made per run of faces or per block of clusters and joined in order): the
  // levels must be one thread's. 400k faces: some 23k base patches and 11k clusters after the
  // first round, so both take their parallel paths (OrderedBlocks covers several waves).
  HierarchyParams span;
  span.rule = LevelRule::kSpan;
  span.levels = kMaxLevels;
  const Mesh mesh = generateTerrain({.faces = 400000});
  const Built one = buildOnThreads(1, mesh, span);
  const Built two = buildOnThreads(2, mesh, span);
  ASSERT_GT(one.hierarchy.levels[0].patchCount(), 2u * 8192u);
  EXPECT_TRUE(sameLevels(one.hierarchy, two.hierarchy));
  for (size_t l = 0; l < one.hierarchy.levels.size(); ++l) {
    EXPECT_EQ(one.hierarchy.levels[l].adj_offsets, two.hierarchy.levels[l].adj_offsets);
    EXPECT_EQ(one.hierarchy.levels[l].patch_size, two.hierarchy.levels[l].patch_size);
  }
  EXPECT_NO_THROW(two.hierarchy.validate(two.mesh, two.adjacency));
}

TEST(HierarchyDeterminism, TheSameSumsOnAnyThreadsWhenFacesAreShuffled) {
  // The base patches' sums run on every thread by ranges of faces, each patch's terms added in
  // face order (faceSums). In a mesh's own order few patches straddle a range; with the faces
  // shuffled nearly every one does, and with three threads their terms come from three ranges.
  HierarchyParams span;
  span.rule = LevelRule::kSpan;
  span.levels = 3;
  Mesh mesh = generateTerrain({.faces = 200000});
  std::vector<uint32_t> order(mesh.faceCount());
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), std::mt19937(7));
  std::vector<uint32_t> shuffled(mesh.indices.size());
  for (size_t f = 0; f < order.size(); ++f)
    for (int k = 0; k < 3; ++k) shuffled[3 * f + k] = mesh.indices[3 * size_t{order[f]} + k];
  mesh.indices = std::move(shuffled);
  if (!mesh.face_feature.empty()) {
    std::vector<uint8_t> features(mesh.face_feature.size());
    for (size_t f = 0; f < order.size(); ++f) features[f] = mesh.face_feature[order[f]];
    mesh.face_feature = std::move(features);
  }
  const Built one = buildOnThreads(1, mesh, span);
  const Built three = buildOnThreads(3, mesh, span);
  ASSERT_GT(one.hierarchy.levels[0].patchCount(), 8192u);
  EXPECT_TRUE(sameLevels(one.hierarchy, three.hierarchy));
}

TEST(HierarchyDeterminism, SeedsGrownSideBySideGiveThePatchesOfOneAtATime) {
  // Above 2^17 faces on several threads the base patches' seeds grow side by side, a batch at a
  // time, and each patch one at a time would have grown otherwise grows again (growInBatches in
  // src/hierarchy/hierarchy.cpp). A flat grid under the paper's rule is one patch, which every
  // seed of the first batch starts to grow; a sphere's patches meet wherever they grow, and the
  // span rule's cap stops them part way.
  HierarchyParams paper;
  paper.levels = 1;
  HierarchyParams span = paper;
  span.rule = LevelRule::kSpan;
  span.span_base_faces = 6;
  struct Case {
    const char* name;
    Mesh mesh;
    HierarchyParams params;
    uint32_t min_patches, max_patches;
  };
  const Case cases[] = {{"flat grid", test::grid(260, 260), paper, 1, 1},
                        {"sphere", test::uvSphere(260, 300), paper, 100, 100000},
                        {"sphere, capped", test::uvSphere(260, 300), span, 10000, 100000}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    ASSERT_GT(c.mesh.faceCount(), 1u << 17);
    const Built one = buildOnThreads(1, c.mesh, c.params);
    const Level& base = one.hierarchy.levels[0];
    EXPECT_GE(base.patchCount(), c.min_patches);
    EXPECT_LE(base.patchCount(), c.max_patches);
    for (const int threads : {2, 4}) {
      const Built many = buildOnThreads(threads, c.mesh, c.params);
      EXPECT_EQ(many.hierarchy.levels[0].face_patch, base.face_patch) << threads << " threads";
      EXPECT_EQ(many.hierarchy.levels[0].patch_seed, base.patch_seed) << threads << " threads";
    }
  }
}

TEST(HierarchyDegenerate, DegenerateFacesJoinAPatchAndAreNeverSeeds) {
  const Built b = build(test::withDegenerate());
  checkInvariants(b, {});
  const Level& base = b.hierarchy.levels[0];
  for (uint32_t p = 0; p < base.patchCount(); ++p)
    EXPECT_FALSE(b.geometry.degenerate[base.patch_seed[p]]);
}

TEST(HierarchyDegenerate, ChainOfDegenerateFacesResolves) {
  // A flat strip, then a fan of zero-area faces hanging off its edge, one behind the other.
  Mesh m = test::grid(4, 1);
  const uint32_t v0 = m.vertexCount();
  // Collinear points along the grid's edge y = 0 beyond x = 1: faces (a, b, c) of zero area,
  // each sharing an edge with the previous one.
  m.positions.insert(m.positions.end(), {1.5f, 0.0f, 0.0f, 2.0f, 0.0f, 0.0f, 2.5f, 0.0f, 0.0f});
  const uint32_t corner = 4;  // grid vertex (1, 0)
  const uint32_t before = 3;  // grid vertex (0.75, 0)
  m.indices.insert(m.indices.end(), {before, corner, v0});
  m.indices.insert(m.indices.end(), {corner, v0, v0 + 1});
  m.indices.insert(m.indices.end(), {v0, v0 + 1, v0 + 2});
  const Built b = build(m);
  ASSERT_GE(b.geometry.degenerate_count, 1u);
  checkInvariants(b, {});
}

TEST(HierarchyDegenerate, LeftoverDegenerateFaceJoinsAnAdjacentPatch) {
  // A borrowed normal far from every seed's (made by hand: computeGeometry borrows from a
  // neighbour, which then always passes): the face cannot join by the normal rule and is
  // attached to an adjacent patch afterwards.
  Built b = build(test::withDegenerate());
  ASSERT_TRUE(b.geometry.degenerate[2]);
  b.geometry.face_normals[6] = 1.0f;
  b.geometry.face_normals[7] = 0.0f;
  b.geometry.face_normals[8] = 0.0f;
  const Hierarchy h = buildHierarchy(b.mesh, b.geometry, b.adjacency, {});
  ASSERT_NO_THROW(h.validate(b.mesh, b.adjacency));
  const Level& base = h.levels[0];
  EXPECT_EQ(base.face_patch[2], base.face_patch[0]);  // its only neighbour
}

TEST(HierarchyDegenerate, ComponentOfOnlyDegenerateFacesIsAPatchOfItsOwn) {
  Mesh flat;
  flat.positions = {0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0};
  flat.indices = {0, 1, 2, 1, 2, 3};  // two zero-area faces sharing edge (1, 2)
  const Built b = build(test::concat(test::cube(), flat));
  checkInvariants(b, {});
  const Level& base = b.hierarchy.levels[0];
  EXPECT_EQ(base.face_patch[12], base.face_patch[13]);
  EXPECT_EQ(base.patch_size[base.face_patch[12]], 2u);
}

TEST(HierarchyKinds, DisconnectedComponentsStayApart) {
  Mesh shifted = test::uvSphere(20, 40);
  for (size_t i = 0; i < shifted.positions.size(); i += 3) shifted.positions[i] += 5.0f;
  HierarchyParams params;
  params.levels = 8;
  const Built b = build(test::concat(test::uvSphere(24, 48), shifted), params);
  EXPECT_EQ(b.components.count, 2u);
  checkInvariants(b, params);
}

TEST(HierarchyKinds, EmptyMeshGivesEmptyHierarchy) {
  const Built b = build(Mesh{});
  EXPECT_TRUE(b.hierarchy.levels.empty());
  EXPECT_NO_THROW(b.hierarchy.validate(b.mesh, b.adjacency));
}

TEST(HierarchyValidate, NamesABrokenInvariant) {
  Built b = build(test::uvSphere(16, 24));
  ASSERT_NO_THROW(b.hierarchy.validate(b.mesh, b.adjacency));
  Hierarchy broken = b.hierarchy;
  broken.levels[0].face_patch[0] = broken.levels[0].face_patch[0] == 0 ? 1 : 0;
  EXPECT_THROW(broken.validate(b.mesh, b.adjacency), Error);
  broken = b.hierarchy;
  if (broken.levels.size() > 1) {
    broken.levels[0].patch_parent[0] =
        (broken.levels[0].patch_parent[0] + 1) % broken.levels[1].patchCount();
    EXPECT_THROW(broken.validate(b.mesh, b.adjacency), Error);
  }
  broken = b.hierarchy;
  broken.levels[0].patch_pn[0] *= 2.0f;
  EXPECT_THROW(broken.validate(b.mesh, b.adjacency), Error);
  broken = b.hierarchy;
  broken.smooth.region_size[0] += 1;
  EXPECT_THROW(broken.validate(b.mesh, b.adjacency), Error);
}

// The generated models at their default size: invariants and the level table (printed, for
// docs; the expected shape is SPEC §2.4a).
void generatedModel(const char* name, Mesh mesh) {
  if (mesh.faceCount() == 0) GTEST_SKIP() << name << " generator not implemented yet";
  const HierarchyParams params;
  const Built b = build(std::move(mesh), params);
  checkInvariants(b, params);
  EXPECT_EQ(b.hierarchy.levels.size(), params.levels);
  uint32_t largest = 0;
  for (const uint32_t size : b.hierarchy.smooth.region_size) largest = std::max(largest, size);
  std::printf("%s: %u faces, %u components, %u smooth regions (largest %.1f%% of faces)\n", name,
              b.mesh.faceCount(), b.components.count, b.hierarchy.smooth.count(),
              100.0 * largest / b.mesh.faceCount());
  for (size_t l = 0; l < b.hierarchy.levels.size(); ++l) {
    const Level& level = b.hierarchy.levels[l];
    std::printf("  level %zu: %u patches, dominant %u-%u (%.1f%%), mean %.1f faces\n", l + 1,
                level.patchCount(), level.dominant_min, level.dominant_max,
                100.0 * level.dominant_fraction,
                static_cast<double>(b.mesh.faceCount()) / level.patchCount());
  }
  // Levels grow: each level's dominant patches are larger than the level below's.
  for (size_t l = 0; l + 1 < b.hierarchy.levels.size(); ++l)
    EXPECT_GT(b.hierarchy.levels[l + 1].dominant_min, b.hierarchy.levels[l].dominant_max);
}

TEST(HierarchyGenerated, Terrain) {
  generatedModel("terrain", generateTerrain({}));
}
TEST(HierarchyGenerated, ReliefSphere) {
  generatedModel("relief-sphere", generateReliefSphere({}));
}

TEST(HierarchyGenerated, InvariantsOverSeedsAndAngles) {
  const Mesh terrain = generateTerrain({20000, 3});
  const Mesh relief = generateReliefSphere({20000, 3});
  if (terrain.faceCount() == 0 || relief.faceCount() == 0) GTEST_SKIP() << "generators not ready";
  for (const Mesh* mesh : {&terrain, &relief})
    for (const float base : {5.0f, 10.0f, 20.0f})
      for (const float level : {10.0f, 15.0f, 30.0f})
        for (uint64_t seed = 0; seed < 3; ++seed) {
          HierarchyParams params;
          params.base_angle_deg = base;
          params.level_angle_deg = level;
          params.levels = 5;
          params.seed = seed;
          SCOPED_TRACE(std::to_string(mesh->faceCount()) + " faces, base " + std::to_string(base) +
                       ", level " + std::to_string(level) + ", seed " + std::to_string(seed));
          checkInvariants(build(*mesh, params), params);
        }
}

}  // namespace
}  // namespace aer::hierarchy_test
