// Enhancement lights (SPEC §3), baked shading (SPEC §4) and the .aer file: lights against their
// definition, shading against a brute-force evaluation of §4, the tabulated smooth-region sum
// against the exact one on the generated models, and the file against truncation and corruption.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <iterator>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/generate.hpp"
#include "aer/hierarchy.hpp"
#include "aer/io.hpp"
#include "aer/mesh.hpp"
#include "test_meshes.hpp"

namespace aer::bake_test {
namespace {

constexpr double kPi = std::numbers::pi;

// This file tests SPEC §2-§4, the paper's style; test_adaptive.cpp tests SPEC §8.
BakeParams paperParams() {
  return defaultBakeParams(Style::kPaper);
}

struct Built {
  Mesh mesh;
  FaceAdjacency adjacency;
  Geometry geometry;
  Hierarchy hierarchy;
  Lights lights;
};

Built build(Mesh mesh, const BakeParams& params = paperParams()) {
  Built b;
  b.mesh = std::move(mesh);
  b.adjacency = buildFaceAdjacency(b.mesh);
  b.geometry = computeGeometry(b.mesh, b.adjacency);
  b.hierarchy = buildHierarchy(b.mesh, b.geometry, b.adjacency, params.hierarchy);
  b.lights = computeLights(b.mesh, b.hierarchy, params);
  return b;
}

// A grid with bumps of two sizes, so that the hierarchy has patches of several normals.
Mesh bumpedGrid(uint32_t n) {
  Mesh m = test::grid(n, n);
  for (size_t i = 0; i < m.positions.size(); i += 3) {
    const float x = m.positions[i], y = m.positions[i + 1];
    m.positions[i + 2] = 0.08f * std::sin(6.0f * x) * std::cos(5.0f * y) +
                         0.015f * std::sin(31.0f * x + 1.0f) * std::sin(27.0f * y);
  }
  return m;
}

// One level of a hierarchy from face labels (patch ids 0..n-1) and the patches' parents; pn = sn.
Level handLevel(const Mesh& mesh, const Geometry& geometry, const std::vector<uint32_t>& labels,
                const std::vector<uint32_t>& parents) {
  Level level;
  const uint32_t n = static_cast<uint32_t>(parents.size());
  level.face_patch = labels;
  level.patch_parent = parents;
  level.patch_size.assign(n, 0);
  level.patch_area.assign(n, 0.0f);
  std::vector<glm::dvec3> normal_sum(n, glm::dvec3(0.0)), centroid_sum(n, glm::dvec3(0.0));
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
    const uint32_t p = labels[f];
    ++level.patch_size[p];
    const double a = geometry.face_areas[f];
    level.patch_area[p] += static_cast<float>(a);
    normal_sum[p] += glm::dvec3(geometry.faceNormal(f));
    glm::dvec3 c(0.0);
    for (int k = 0; k < 3; ++k) c += glm::dvec3(mesh.position(mesh.indices[3 * f + k])) / 3.0;
    centroid_sum[p] += a * c;
  }
  level.patch_offsets.assign(n + 1, 0);
  for (uint32_t p = 0; p < n; ++p)
    level.patch_offsets[p + 1] = level.patch_offsets[p] + level.patch_size[p];
  level.patch_faces.resize(mesh.faceCount());
  std::vector<uint32_t> cursor(level.patch_offsets.begin(), level.patch_offsets.end() - 1);
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) level.patch_faces[cursor[labels[f]]++] = f;
  for (uint32_t p = 0; p < n; ++p) {
    // A closed shell's normals cancel: such a patch faces +z by decree.
    const glm::vec3 sn = glm::length(normal_sum[p]) < 1e-6
                             ? glm::vec3(0, 0, 1)
                             : glm::vec3(glm::normalize(normal_sum[p]));
    const glm::vec3 c(centroid_sum[p] / static_cast<double>(level.patch_area[p]));
    level.patch_sn.insert(level.patch_sn.end(), {sn.x, sn.y, sn.z});
    level.patch_pn.insert(level.patch_pn.end(), {sn.x, sn.y, sn.z});
    level.patch_centroid.insert(level.patch_centroid.end(), {c.x, c.y, c.z});
  }
  level.adj_offsets.assign(n + 1, 0);
  computeDominantScale(level, 0.9f);
  return level;
}

// The cube with one patch per side (level 1), the three - sides and the three + sides (level 2),
// one patch (level 3, centred on the sphere centre, facing +z).
Built handCube(const BakeParams& params = paperParams()) {
  Built b;
  b.mesh = test::cube();
  b.adjacency = buildFaceAdjacency(b.mesh);
  b.geometry = computeGeometry(b.mesh, b.adjacency);
  std::vector<uint32_t> side(12), half(12), one(12, 0);
  for (uint32_t f = 0; f < 12; ++f) {
    side[f] = f / 2;  // test::cube's sides: -z +z -y +y -x +x, two faces each
    half[f] = (f / 2) % 2;
  }
  b.hierarchy.levels.push_back(handLevel(b.mesh, b.geometry, side, {0, 1, 0, 1, 0, 1}));
  b.hierarchy.levels.push_back(handLevel(b.mesh, b.geometry, half, {0, 0}));
  b.hierarchy.levels.push_back(handLevel(b.mesh, b.geometry, one, {kInvalid}));
  b.hierarchy.smooth =
      buildSmoothRegions(b.geometry, b.adjacency, params.hierarchy.smooth_angle_deg);
  b.hierarchy.component_count = 1;
  b.lights = computeLights(b.mesh, b.hierarchy, params);
  return b;
}

glm::vec3 at3(const std::vector<float>& a, uint32_t i) {
  return {a[3 * size_t{i}], a[3 * size_t{i} + 1], a[3 * size_t{i} + 2]};
}

double angleBetween(glm::dvec3 a, glm::dvec3 b) {
  const double c = glm::dot(glm::normalize(a), glm::normalize(b));
  return std::acos(std::clamp(c, -1.0, 1.0));
}

// ---------------------------------------------------------------------------------------------
// SPEC §4 by brute force, in double: O(faces x |S|), the smooth sum exactly as written.

struct BruteLevel {
  std::vector<double> energy;
  std::vector<uint8_t> shadow;
  double exposure = 1.0;
  std::vector<uint8_t> value;
};

std::vector<BruteLevel> bruteShading(const Built& b, SmoothRule rule) {
  const bool smooth_rule = rule != SmoothRule::kOff;
  const Mesh& m = b.mesh;
  const uint32_t face_count = m.faceCount();
  std::vector<BruteLevel> out;
  for (size_t l = 0; l < b.hierarchy.levels.size(); ++l) {
    const Level& level = b.hierarchy.levels[l];
    const auto& lights = b.lights.levels[l].patch_light;
    auto e = [&](uint32_t f, uint32_t patch) {
      const glm::dvec3 light(at3(lights, patch));
      double sum = 0.0;
      for (int k = 0; k < 3; ++k)
        sum += std::max(0.0,
                        glm::dot(glm::dvec3(b.geometry.vertexNormal(m.indices[3 * f + k])), light));
      return sum / 3.0;
    };
    BruteLevel r;
    r.energy.assign(face_count, 0.0);
    r.shadow.assign(face_count, 0);
    for (uint32_t f = 0; f < face_count; ++f) {
      const uint32_t q = level.face_patch[f];
      if (glm::dot(b.geometry.faceNormal(f), at3(lights, q)) <= 0.0f) {
        r.shadow[f] = 1;
        continue;
      }
      if (!smooth_rule) {
        r.energy[f] = e(f, q);
        continue;
      }
      // m_P: faces of P inside f's smooth region.
      const uint32_t region = b.hierarchy.smooth.face_region[f];
      std::vector<uint32_t> count(level.patchCount(), 0);
      for (uint32_t g = 0; g < face_count; ++g)
        if (b.hierarchy.smooth.face_region[g] == region) ++count[level.face_patch[g]];
      // The local variant: only q and its neighbours count (those with faces in the region), and
      // only where the region spans two or more patches (else it is q's light alone either way).
      std::vector<bool> counted(level.patchCount(), rule == SmoothRule::kRegion);
      if (rule == SmoothRule::kLocal) {
        counted[q] = true;
        for (uint32_t p : level.neighbours(q)) counted[p] = true;
      }
      double num = 0.0, den = 0.0;
      for (uint32_t p = 0; p < level.patchCount(); ++p) {
        if (count[p] == 0 || !counted[p]) continue;
        num += count[p] * e(f, p);
        den += count[p];
      }
      r.energy[f] = num / den;
    }
    std::vector<double> lit;
    for (uint32_t f = 0; f < face_count; ++f)
      if (!r.shadow[f]) lit.push_back(r.energy[f]);
    std::sort(lit.begin(), lit.end());
    if (!lit.empty()) {
      const size_t k = static_cast<size_t>(std::ceil(0.995 * static_cast<double>(lit.size()))) - 1;
      if (lit[k] > 0.0) r.exposure = lit[k];
    }
    r.value.resize(face_count);
    for (uint32_t f = 0; f < face_count; ++f)
      r.value[f] =
          r.shadow[f]
              ? 0
              : static_cast<uint8_t>(std::lround(255.0 * std::min(1.0, r.energy[f] / r.exposure)));
    out.push_back(std::move(r));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Lights (SPEC §3).

std::vector<std::pair<std::string, Built>> lightCases() {
  std::vector<std::pair<std::string, Built>> cases;
  cases.emplace_back("hand cube", handCube());
  cases.emplace_back("sphere", build(test::uvSphere(24, 48)));
  cases.emplace_back("bumped grid", build(bumpedGrid(40)));
  cases.emplace_back("terrain", build(generateTerrain({.faces = 20000})));
  cases.emplace_back("relief sphere", build(generateReliefSphere({.faces = 20000})));
  return cases;
}

TEST(Lights, EveryLightIsExactlyZenithFromItsPatchNormal) {
  for (float zenith : {75.0f, 30.0f, 89.0f, 1.0f}) {
    BakeParams params = paperParams();
    params.zenith_deg = zenith;
    for (auto& [name, built] : lightCases()) {
      SCOPED_TRACE(name + " zenith " + std::to_string(zenith));
      const Lights lights = computeLights(built.mesh, built.hierarchy, params);
      ASSERT_EQ(lights.levels.size(), built.hierarchy.levels.size());
      for (size_t l = 0; l < lights.levels.size(); ++l) {
        const Level& level = built.hierarchy.levels[l];
        ASSERT_EQ(lights.levels[l].patch_light.size(), 3 * size_t{level.patchCount()});
        for (uint32_t p = 0; p < level.patchCount(); ++p) {
          const glm::dvec3 light(at3(lights.levels[l].patch_light, p));
          EXPECT_NEAR(glm::length(light), 1.0, 1e-6);
          EXPECT_NEAR(angleBetween(light, glm::dvec3(level.pn(p))), zenith * kPi / 180.0, 1e-5)
              << "level " << l << " patch " << p;
        }
      }
    }
  }
}

TEST(Lights, DescendantsShareTheirTopAncestorsMainDirection) {
  for (auto& [name, built] : lightCases()) {
    SCOPED_TRACE(name);
    const auto& levels = built.hierarchy.levels;
    const size_t top = levels.size() - 1;
    for (size_t l = 0; l <= top; ++l)
      for (uint32_t p = 0; p < levels[l].patchCount(); ++p) {
        uint32_t ancestor = p;
        for (size_t k = l; k < top; ++k) ancestor = levels[k].patch_parent[ancestor];
        const glm::vec3 m = at3(built.lights.levels[l].patch_main, p);
        EXPECT_EQ(m, at3(built.lights.levels[top].patch_main, ancestor))
            << "level " << l << " patch " << p;
        // M is perpendicular to the top ancestor's pn (SPEC §3.2) and unit.
        EXPECT_NEAR(glm::dot(m, levels[top].pn(ancestor)), 0.0f, 1e-6f);
        EXPECT_NEAR(glm::length(m), 1.0f, 1e-6f);
      }
  }
}

TEST(Lights, PoleDirectionsAreTangentAtTheirPoles) {
  for (glm::vec3 key : {paperParams().key_light, glm::vec3(-1, 2, 1), glm::vec3(0, 1, 0),
                        glm::vec3(0, 0, -3), glm::vec3(1, 1e-9f, 0)}) {
    BakeParams params = paperParams();
    params.key_light = key;
    const Built b = build(test::uvSphere(8, 12));
    const Lights lights = computeLights(b.mesh, b.hierarchy, params);
    const glm::vec3 g = glm::normalize(key);
    for (int i = 0; i < 6; ++i) {
      glm::vec3 pole(0.0f);
      pole[i / 2] = i % 2 == 0 ? 1.0f : -1.0f;
      const glm::vec3 d = lights.pole_direction[i];
      EXPECT_NEAR(glm::length(d), 1.0f, 1e-6f);
      EXPECT_NEAR(glm::dot(d, pole), 0.0f, 1e-6f) << "pole " << i;
      // D_p = normalise(g - (g.p) p) whenever g is not along p.
      const glm::vec3 r = g - glm::dot(g, pole) * pole;
      if (glm::length(r) > 1e-3f) {
        EXPECT_LT(glm::length(d - glm::normalize(r)), 1e-6f);
      }
    }
  }
  BakeParams zero = paperParams();
  zero.key_light = glm::vec3(0.0f);
  const Built b = build(test::cube());
  EXPECT_THROW(computeLights(b.mesh, b.hierarchy, zero), Error);
}

// D(u) = normalise(sum_i |u_i| D_{p_i}). With the default g = normalise(-1, -1, 2) every D_p has
// D_p . g = |g - (g.p) p| >= sqrt(1 - 4/6) = 0.577, and the weights sum to |u|_1 >= 1, so the sum
// has length >= 0.577; the weights move by at most |du|_1 <= sqrt(3) |du|. Hence
// angle(D(u), D(u')) <= sqrt(3) / 0.577 |u - u'| = 3 |u - u'| (to first order): the bound asserted,
// across octant borders too (D_{+p} = D_{-p}, and the weight of a pole whose sign flips is ~0).
// With g = +y (the fixed perpendicular +x at the y poles, g itself elsewhere) the sum is
// w_y x + (w_x + w_z) y, of length >= |u|_1 / sqrt(2) >= 0.707: ratio <= sqrt(3) / 0.707 < 3 too.
TEST(Lights, PoleInterpolationIsContinuous) {
  for (glm::vec3 key : {paperParams().key_light, glm::vec3(0.0f, 1.0f, 0.0f)}) {
    BakeParams params = paperParams();
    params.key_light = key;
    const Built b = build(test::uvSphere(8, 12), params);
    const Lights& lights = b.lights;
    const glm::dvec3 c(lights.sphere_center);
    std::mt19937 rng(7);
    std::normal_distribution<double> normal(0.0, 1.0);
    auto direction = [&](glm::dvec3 u) {
      return glm::dvec3(interpolatedMainDirection(lights, glm::vec3(c + 3.0 * glm::normalize(u))));
    };
    double worst_ratio = 0.0;
    auto check = [&](glm::dvec3 u, glm::dvec3 v) {
      u = glm::normalize(u);
      v = glm::normalize(v);
      const double step = glm::length(u - v);
      const double turn = angleBetween(direction(u), direction(v));
      worst_ratio = std::max(worst_ratio, turn / step);
      EXPECT_LE(turn, 3.0 * step * 1.01 + 2e-6)
          << "u (" << u.x << ", " << u.y << ", " << u.z << ")";
    };
    for (int i = 0; i < 20000; ++i) {
      const glm::dvec3 u(normal(rng), normal(rng), normal(rng));
      const glm::dvec3 du(normal(rng), normal(rng), normal(rng));
      check(u, u + 1e-3 * du);
      // Across each octant border: the same point with one coordinate on either side of 0.
      for (int axis = 0; axis < 3; ++axis) {
        glm::dvec3 a = u, bb = u;
        a[axis] = 1e-4;
        bb[axis] = -1e-4;
        check(a, bb);
      }
    }
    // Across the octant corners and the poles themselves.
    for (int axis = 0; axis < 3; ++axis)
      for (double s : {1.0, -1.0}) {
        glm::dvec3 pole(0.0);
        pole[axis] = s;
        for (int k = 0; k < 100; ++k)
          check(pole, pole + 1e-3 * glm::dvec3(normal(rng), normal(rng), normal(rng)));
      }
    std::printf(
        "[ info ] key (%g, %g, %g): largest angle/step ratio of the interpolated direction: "
        "%.3f (bound 3)\n",
        key.x, key.y, key.z, worst_ratio);
  }
}

// Principle (2) of paper §3.1: neighbouring patches get similar light directions. Adjacent patches
// share M when they share a top-level ancestor, and elsewhere M changes by at most 3x the angle
// between their centroid directions (PoleInterpolationIsContinuous). Projecting one M onto two
// tangent planes whose normals differ by an angle a turns it by about a when M is near both planes
// (M is perpendicular to the top ancestor's pn, and its descendants' normals are near it). So the
// azimuths t (L's part perpendicular to pn) of adjacent patches should differ by about as much as
// their normals do and no more: the median over adjacent pairs is asserted below 1.25x the median
// normal difference (plus 1 degree for the coarsest level's few pairs); unrelated azimuths would
// differ by 90 degrees in the median. At level 1, where patches are small, this means below 10.
TEST(Lights, AdjacentPatchesGetSimilarAzimuthsOnTheReliefSphere) {
  const Built b = build(generateReliefSphere({.faces = 40000}));
  for (size_t l = 0; l < b.hierarchy.levels.size(); ++l) {
    const Level& level = b.hierarchy.levels[l];
    auto azimuth = [&](uint32_t p) {
      const glm::dvec3 light(at3(b.lights.levels[l].patch_light, p)), pn(level.pn(p));
      return glm::normalize(light - glm::dot(light, pn) * pn);
    };
    std::vector<double> neighbour, normal;
    for (uint32_t p = 0; p < level.patchCount(); ++p)
      for (uint32_t q : level.neighbours(p))
        if (p < q) {
          neighbour.push_back(angleBetween(azimuth(p), azimuth(q)) * 180.0 / kPi);
          normal.push_back(angleBetween(glm::dvec3(level.pn(p)), glm::dvec3(level.pn(q))) * 180.0 /
                           kPi);
        }
    if (neighbour.empty()) continue;
    auto median = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      return v[v.size() / 2];
    };
    const double m = median(neighbour), mn = median(normal);
    std::printf(
        "[ info ] level %zu: %zu adjacent pairs, median azimuth difference %.2f deg, "
        "median normal difference %.2f deg\n",
        l + 1, neighbour.size(), m, mn);
    EXPECT_LT(m, 1.25 * mn + 1.0) << "level " << l + 1;
    if (l == 0) {
      EXPECT_LT(m, 10.0);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Shading (SPEC §4).

std::vector<std::pair<std::string, Built>> shadingCases() {
  std::vector<std::pair<std::string, Built>> cases;
  cases.emplace_back("hand cube", handCube());
  cases.emplace_back("cube", build(test::cube()));
  cases.emplace_back("sphere", build(test::uvSphere(12, 24)));
  cases.emplace_back("bumped grid", build(bumpedGrid(24)));
  cases.emplace_back("disconnected", build(test::concat(test::uvSphere(8, 16), bumpedGrid(10))));
  BakeParams grazing = paperParams();
  grazing.zenith_deg = 85.0f;
  grazing.key_light = glm::vec3(0.3f, -1.0f, 0.2f);
  cases.emplace_back("bumped grid, zenith 85", build(bumpedGrid(20), grazing));
  return cases;
}

TEST(BakeShading, MatchesBruteForceEvaluation) {
  for (auto& [name, b] : shadingCases()) {
    for (SmoothRule rule : {SmoothRule::kOff, SmoothRule::kRegion, SmoothRule::kLocal})
      for (SmoothSum sum : {SmoothSum::kExact, SmoothSum::kAuto, SmoothSum::kTabulated}) {
        // The tabulation is an approximation (tested below), not compared byte for byte.
        if (sum == SmoothSum::kTabulated) continue;
        SCOPED_TRACE(name + ", smooth rule " + smoothRuleName(rule) +
                     (sum == SmoothSum::kExact ? ", exact" : ", auto"));
        ShadingOptions options;
        options.smooth_rule = rule != SmoothRule::kOff;
        options.local_rule = rule == SmoothRule::kLocal;
        options.sum = sum;
        const auto energy = shadingEnergy(b.mesh, b.geometry, b.hierarchy, b.lights, options);
        const auto shading = bakeShading(b.mesh, b.geometry, b.hierarchy, b.lights, options);
        const auto brute = bruteShading(b, rule);
        ASSERT_EQ(shading.size(), brute.size());
        for (size_t l = 0; l < brute.size(); ++l) {
          SCOPED_TRACE("level " + std::to_string(l + 1));
          EXPECT_NEAR(shading[l].exposure, brute[l].exposure, 1e-5 * brute[l].exposure);
          size_t shadowed = 0;
          // kAuto sums small regions exactly; should it tabulate one here, the SPEC's 2/255 holds.
          const bool table = energy[l].tabulated_regions > 0;
          const double tolerance = table ? 2.0 / 255.0 * brute[l].exposure : 2e-6;
          for (uint32_t f = 0; f < b.mesh.faceCount(); ++f) {
            ASSERT_EQ(energy[l].shadow[f], brute[l].shadow[f]) << "face " << f;
            shadowed += brute[l].shadow[f];
            EXPECT_NEAR(energy[l].energy[f], brute[l].energy[f], tolerance) << "face " << f;
            // Float against double can differ only where a value sits on a rounding boundary.
            EXPECT_LE(std::abs(int(shading[l].value[f]) - int(brute[l].value[f])), table ? 2 : 1)
                << "face " << f;
          }
          EXPECT_FLOAT_EQ(shading[l].shadow_fraction, float(shadowed) / float(b.mesh.faceCount()));
        }
      }
  }
}

TEST(BakeShading, AttachedShadowExactlyWhereTheFaceLooksAwayFromItsLight) {
  for (auto& [name, b] : shadingCases()) {
    SCOPED_TRACE(name);
    const auto energy = shadingEnergy(b.mesh, b.geometry, b.hierarchy, b.lights);
    const auto shading = bakeShading(b.mesh, b.geometry, b.hierarchy, b.lights, true);
    for (size_t l = 0; l < energy.size(); ++l) {
      const Level& level = b.hierarchy.levels[l];
      for (uint32_t f = 0; f < b.mesh.faceCount(); ++f) {
        const float d = glm::dot(b.geometry.faceNormal(f),
                                 at3(b.lights.levels[l].patch_light, level.face_patch[f]));
        EXPECT_EQ(energy[l].shadow[f] == 1, d <= 0.0f) << "level " << l << " face " << f;
        if (d <= 0.0f) {
          EXPECT_EQ(energy[l].energy[f], 0.0f);
          EXPECT_EQ(shading[l].value[f], 0);
        }
      }
    }
  }
}

// SPEC §4 optional cast shadows. A cube floating over a plane throws a shadow on it; a convex mesh
// throws none on itself (every lit face sees its light); attached shadows are unchanged.
TEST(BakeShading, CastShadowsDarkenOccludedFacesOnly) {
  if (!castShadowsBuiltIn()) GTEST_SKIP() << "built without Embree 3";
  Mesh ground = test::grid(40, 40, 4.0f);
  for (size_t i = 0; i < ground.positions.size(); i += 3) {
    ground.positions[i] -= 2.0f;
    ground.positions[i + 1] -= 2.0f;
  }
  Mesh box = test::cube();
  for (size_t i = 0; i < box.positions.size(); i += 3) {
    box.positions[i] *= 0.4f;
    box.positions[i + 1] *= 0.4f;
    box.positions[i + 2] = 0.4f * box.positions[i + 2] + 0.6f;
  }
  BakeParams params = paperParams();
  params.zenith_deg = 60.0f;
  struct Case {
    std::string name;
    Built built;
    bool expect_cast;
  };
  std::vector<Case> cases;
  cases.push_back({"cube over a plane", build(test::concat(ground, box), params), true});
  cases.push_back({"sphere", build(test::uvSphere(32, 64), params), false});
  cases.push_back({"relief sphere", build(generateReliefSphere({.faces = 20000}), params), true});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const Built& b = c.built;
    ShadingOptions cast, plain;
    cast.cast_shadows = true;
    const auto with = shadingEnergy(b.mesh, b.geometry, b.hierarchy, b.lights, cast);
    const auto without = shadingEnergy(b.mesh, b.geometry, b.hierarchy, b.lights, plain);
    const auto again = shadingEnergy(b.mesh, b.geometry, b.hierarchy, b.lights, cast);
    size_t cast_faces = 0;
    for (size_t l = 0; l < with.size(); ++l) {
      EXPECT_EQ(with[l].shadow, again[l].shadow);
      EXPECT_EQ(with[l].energy, again[l].energy);
      const LevelShading s = exposeLevel(with[l]);
      for (uint32_t f = 0; f < b.mesh.faceCount(); ++f) {
        // Attached shadow exactly as before; cast shadow only on faces lit before.
        EXPECT_EQ(with[l].shadow[f] == 1, without[l].shadow[f] == 1);
        if (with[l].shadow[f] == 2) {
          EXPECT_EQ(without[l].shadow[f], 0);
          EXPECT_EQ(s.value[f], 0);
          ++cast_faces;
        }
      }
    }
    std::printf("[ info ] %s: %zu face-levels in cast shadow\n", c.name.c_str(), cast_faces);
    if (c.expect_cast) {
      EXPECT_GT(cast_faces, 0u);
    } else {
      EXPECT_EQ(cast_faces, 0u);
    }
  }
}

// Mean |value difference| across edges inside one smooth region whose faces belong to different
// level-l patches, both faces lit.
double seamJump(const Built& b, const LevelShading& s, const LevelEnergy& e, const Level& level) {
  double sum = 0.0;
  size_t count = 0;
  for (uint32_t f = 0; f < b.mesh.faceCount(); ++f)
    for (uint32_t g : b.adjacency.neighbours(f)) {
      if (g < f || level.face_patch[f] == level.face_patch[g]) continue;
      if (b.hierarchy.smooth.face_region[f] != b.hierarchy.smooth.face_region[g]) continue;
      if (e.shadow[f] || e.shadow[g]) continue;
      sum += std::abs(int(s.value[f]) - int(s.value[g]));
      ++count;
    }
  return count == 0 ? 0.0 : sum / static_cast<double>(count);
}

TEST(BakeShading, SmoothRuleLowersSeamsAndKeepsShadows) {
  const Built b = build(test::uvSphere(64, 128));
  ShadingOptions with, without;
  without.smooth_rule = false;
  const auto e_with = shadingEnergy(b.mesh, b.geometry, b.hierarchy, b.lights, with);
  const auto e_without = shadingEnergy(b.mesh, b.geometry, b.hierarchy, b.lights, without);
  for (size_t l = 0; l < b.hierarchy.levels.size(); ++l) {
    SCOPED_TRACE("level " + std::to_string(l + 1));
    const LevelShading s_with = exposeLevel(e_with[l]), s_without = exposeLevel(e_without[l]);
    // Shadows do not depend on the rule; shadowed faces stay 0.
    EXPECT_EQ(e_with[l].shadow, e_without[l].shadow);
    for (uint32_t f = 0; f < b.mesh.faceCount(); ++f)
      if (e_with[l].shadow[f]) {
        EXPECT_EQ(s_with.value[f], 0);
      }
    const double jump_with = seamJump(b, s_with, e_with[l], b.hierarchy.levels[l]);
    const double jump_without = seamJump(b, s_without, e_without[l], b.hierarchy.levels[l]);
    std::printf(
        "[ info ] level %zu: mean jump across patch borders %.2f without, %.2f with the smooth "
        "rule\n",
        l + 1, jump_without, jump_with);
    if (jump_without > 0.0) {
      EXPECT_LT(jump_with, 0.5 * jump_without);
    }
  }
}

// SPEC §4 allows an approximation of the smooth sum if its error against the exact formula is at
// most 2/255 (stored units, after exposure) on the test models. Checked on both generated models at
// their default sizes (161k and 140k faces), a bumped grid and a smooth sphere, with the default
// choice (kAuto) and with the table forced on every region of two or more patches.
TEST(BakeShading, TabulatedSmoothSumWithinTwoOf255OfExact) {
  struct Case {
    std::string name;
    Mesh mesh;
  };
  std::vector<Case> cases;
  cases.push_back({"terrain 161k", generateTerrain({})});
  cases.push_back({"relief sphere 140k", generateReliefSphere({})});
  cases.push_back({"sphere", test::uvSphere(96, 192)});
  cases.push_back({"bumped grid", bumpedGrid(120)});
  for (const Case& c : cases) {
    const Built b = build(c.mesh);
    ShadingOptions exact_options;
    exact_options.sum = SmoothSum::kExact;
    const auto exact = shadingEnergy(b.mesh, b.geometry, b.hierarchy, b.lights, exact_options);
    for (SmoothSum sum : {SmoothSum::kAuto, SmoothSum::kTabulated}) {
      SCOPED_TRACE(c.name + (sum == SmoothSum::kAuto ? ", auto" : ", table everywhere"));
      ShadingOptions options;
      options.sum = sum;
      const auto approx = shadingEnergy(b.mesh, b.geometry, b.hierarchy, b.lights, options);
      uint32_t tabulated = 0;
      for (size_t l = 0; l < exact.size(); ++l) {
        tabulated += approx[l].tabulated_regions;
        const LevelShading se = exposeLevel(exact[l]), sa = exposeLevel(approx[l]);
        double worst = 0.0;
        int worst_byte = 0;
        for (uint32_t f = 0; f < b.mesh.faceCount(); ++f) {
          ASSERT_EQ(approx[l].shadow[f], exact[l].shadow[f]);
          const double ve = std::min(1.0, double(exact[l].energy[f]) / se.exposure);
          const double va = std::min(1.0, double(approx[l].energy[f]) / sa.exposure);
          worst = std::max(worst, std::abs(va - ve));
          worst_byte = std::max(worst_byte, std::abs(int(sa.value[f]) - int(se.value[f])));
        }
        std::printf(
            "[ info ] %s, %s, level %zu: %u regions tabulated, %u exact; largest error "
            "%.3f/255 (stored values differ by at most %d)\n",
            c.name.c_str(), sum == SmoothSum::kAuto ? "auto" : "table", l + 1,
            approx[l].tabulated_regions, approx[l].exact_regions, 255.0 * worst, worst_byte);
        EXPECT_LE(255.0 * worst, 2.0) << "level " << l + 1;
        EXPECT_LE(worst_byte, 2) << "level " << l + 1;
      }
      // The test says nothing unless the table was used.
      EXPECT_GT(tabulated, 0u);
    }
  }
}

TEST(BakeShading, ExposureIsTheNearestRankPercentileOfLitFaces) {
  LevelEnergy e;
  for (int i = 1; i <= 1000; ++i) {
    e.energy.push_back(static_cast<float>(i) / 1000.0f);
    e.shadow.push_back(0);
  }
  e.energy.push_back(0.0f);  // a shadowed face does not count
  e.shadow.push_back(1);
  const LevelShading s = exposeLevel(e);
  EXPECT_FLOAT_EQ(s.exposure, 0.995f);  // rank ceil(0.995 * 1000) = 995
  EXPECT_EQ(s.value[994], 255);
  EXPECT_EQ(s.value[999], 255);  // above the exposure: clamped
  EXPECT_EQ(s.value[497], std::lround(255.0 * 0.498 / 0.995));
  EXPECT_EQ(s.value[1000], 0);
  EXPECT_FLOAT_EQ(s.shadow_fraction, 1.0f / 1001.0f);
  // No lit faces, or all of them black: exposure 1.
  LevelEnergy dark;
  dark.energy = {0.0f, 0.0f};
  dark.shadow = {1, 0};
  EXPECT_EQ(exposeLevel(dark).exposure, 1.0f);
  dark.shadow = {1, 1};
  EXPECT_EQ(exposeLevel(dark).exposure, 1.0f);
  EXPECT_EQ(exposeLevel(dark).shadow_fraction, 1.0f);
}

// ---------------------------------------------------------------------------------------------
// The whole bake.

TEST(Bake, SummariesAndFieldsFollowTheHierarchy) {
  const Mesh mesh = generateTerrain({.faces = 20000});
  BakeTimings t;
  Hierarchy h;
  const Bake bake = bakeMesh(mesh, paperParams(), &t, &h);
  EXPECT_EQ(bake.source_hash, hashMesh(mesh));
  EXPECT_EQ(bake.mesh.positions, mesh.positions);
  EXPECT_EQ(bake.mesh.indices, mesh.indices);
  EXPECT_EQ(bake.mesh.face_feature, mesh.face_feature);
  EXPECT_EQ(bake.vertex_normals.size(), mesh.positions.size());
  ASSERT_EQ(bake.levelCount(), h.levels.size());
  ASSERT_EQ(bake.summary.size(), h.levels.size());
  for (size_t l = 0; l < h.levels.size(); ++l) {
    const Level& level = h.levels[l];
    const LevelSummary& s = bake.summary[l];
    EXPECT_EQ(bake.shading[l].value.size(), mesh.faceCount());
    EXPECT_EQ(s.patch_count, level.patchCount());
    EXPECT_EQ(s.dominant_min, level.dominant_min);
    EXPECT_EQ(s.dominant_max, level.dominant_max);
    uint32_t dominant = 0;
    for (uint32_t p = 0; p < level.patchCount(); ++p) dominant += level.isDominant(p);
    EXPECT_EQ(s.dominant_count, dominant);
  }
  // The weight parts are the base patches, each mapped to its dominant ancestor per level.
  const WeightParts& parts = bake.weight_parts;
  EXPECT_NO_THROW(parts.validate(mesh.faceCount()));
  const Level& base = h.levels[0];
  ASSERT_EQ(parts.partCount(), base.patchCount());
  ASSERT_EQ(parts.level_count, h.levels.size());
  EXPECT_EQ(parts.face_count, base.patch_size);
  EXPECT_EQ(parts.centroid, base.patch_centroid);
  const Geometry geometry = computeGeometry(mesh, buildFaceAdjacency(mesh));
  for (uint32_t p = 0; p < base.patchCount(); ++p) {
    glm::dvec3 va(0.0);
    for (uint32_t f : base.faces(p))
      va += double(geometry.face_areas[f]) * glm::dvec3(geometry.faceNormal(f));
    EXPECT_LT(glm::length(glm::dvec3(at3(parts.vector_area, p)) - va),
              1e-5 * (glm::length(va) + 1e-6))
        << p;
  }
  for (uint32_t l = 0; l < parts.level_count; ++l) {
    const Level& level = h.levels[l];
    std::vector<uint32_t> dominant_index(level.patchCount(), kInvalid);
    uint32_t count = 0;
    for (uint32_t q = 0; q < level.patchCount(); ++q)
      if (level.isDominant(q)) dominant_index[q] = count++;
    EXPECT_EQ(parts.dominant_count[l], count);
    for (uint32_t p = 0; p < parts.partCount(); ++p) {
      uint32_t q = p;  // the level-l ancestor of base patch p
      for (uint32_t k = 0; k < l; ++k) q = h.levels[k].patch_parent[q];
      EXPECT_EQ(parts.level_patch[size_t(l) * parts.partCount() + p], dominant_index[q])
          << l << " " << p;
    }
  }
  double area = 0.0;
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
    const glm::vec3 a = mesh.position(mesh.indices[3 * f]),
                    b = mesh.position(mesh.indices[3 * f + 1]),
                    c = mesh.position(mesh.indices[3 * f + 2]);
    area += 0.5 * glm::length(glm::cross(b - a, c - a));
  }
  EXPECT_NEAR(bake.mean_face_area, area / mesh.faceCount(), 1e-4 * area / mesh.faceCount());
  EXPECT_GT(bake.sphere.radius, 0.0f);
  for (double s : {t.adjacency, t.geometry, t.hierarchy, t.lights, t.shading}) EXPECT_GE(s, 0.0);
  EXPECT_GE(t.total, t.adjacency + t.geometry + t.hierarchy + t.lights + t.shading);
}

TEST(Bake, ProgressNamesEveryStageInOrderAndChangesNothing) {
  const Mesh mesh = generateTerrain({.faces = 8000});
  std::vector<std::pair<std::string, float>> calls;
  const Bake with =
      bakeMesh(mesh, paperParams(), nullptr, nullptr,
               [&](const std::string& stage, float done) { calls.emplace_back(stage, done); });
  const std::vector<std::string> stages{"adjacency",
                                        "geometry",
                                        "hierarchy",
                                        "lights",
                                        "shading level 1 of 3",
                                        "shading level 2 of 3",
                                        "shading level 3 of 3",
                                        "summaries",
                                        "done"};
  ASSERT_EQ(with.levelCount(), 3u);
  ASSERT_EQ(calls.size(), stages.size());
  for (size_t i = 0; i < calls.size(); ++i) {
    EXPECT_EQ(calls[i].first, stages[i]);
    if (i > 0) {
      EXPECT_GT(calls[i].second, calls[i - 1].second) << calls[i].first;
    }
    if (i + 1 < calls.size()) {
      EXPECT_GE(calls[i].second, 0.0f);
      EXPECT_LT(calls[i].second, 1.0f);
    }
  }
  EXPECT_EQ(calls.back().second, 1.0f);
  // Reporting progress does not change the bake.
  EXPECT_EQ(serializeAer(with), serializeAer(bakeMesh(mesh, paperParams())));
  // A callback that throws (a cancelled job) ends the bake with its exception.
  EXPECT_THROW(bakeMesh(mesh, paperParams(), nullptr, nullptr,
                        [](const std::string& stage, float) {
                          if (stage == "hierarchy") throw Error("cancelled");
                        }),
               Error);
}

TEST(Bake, SmoothRuleChoosesTheShadingOfSpecSection4) {
  // bakeMesh follows params.smooth_rule: off is each face's own patch light (bakeShading with the
  // rule off), region is the default, local differs from both on the terrain, and the shadows
  // (n_f . L_Q <= 0) do not depend on the rule.
  const Mesh mesh = generateTerrain({.faces = 8000});
  std::map<SmoothRule, Bake> bakes;
  for (SmoothRule rule : {SmoothRule::kRegion, SmoothRule::kLocal, SmoothRule::kOff}) {
    BakeParams params = paperParams();
    params.smooth_rule = rule;
    bakes[rule] = bakeMesh(mesh, params);
  }
  const Built b = build(mesh);
  const auto own = bakeShading(b.mesh, b.geometry, b.hierarchy, b.lights, false);
  const Bake& off = bakes[SmoothRule::kOff];
  ASSERT_EQ(own.size(), off.levelCount());
  for (size_t l = 0; l < own.size(); ++l) EXPECT_EQ(own[l].value, off.shading[l].value);
  EXPECT_EQ(serializeAer(bakes[SmoothRule::kRegion]), serializeAer(bakeMesh(mesh, paperParams())));
  for (size_t l = 0; l < off.levelCount(); ++l) {
    uint32_t local_vs_region = 0, local_vs_off = 0;
    for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
      const uint8_t r = bakes[SmoothRule::kRegion].shading[l].value[f],
                    c = bakes[SmoothRule::kLocal].shading[l].value[f], o = off.shading[l].value[f];
      local_vs_region += c != r;
      local_vs_off += c != o;
    }
    // The shadows are the same faces (a lit face may still round to byte 0, so compare shares).
    EXPECT_EQ(bakes[SmoothRule::kRegion].shading[l].shadow_fraction,
              off.shading[l].shadow_fraction);
    EXPECT_EQ(bakes[SmoothRule::kLocal].shading[l].shadow_fraction, off.shading[l].shadow_fraction);
    EXPECT_GT(local_vs_region, mesh.faceCount() / 10) << "level " << l + 1;
    EXPECT_GT(local_vs_off, mesh.faceCount() / 10) << "level " << l + 1;
  }
  EXPECT_EQ(parseSmoothRule("local"), SmoothRule::kLocal);
  EXPECT_THROW(parseSmoothRule("global"), Error);
  BakeParams bad = paperParams();
  bad.smooth_rule = static_cast<SmoothRule>(7);
  EXPECT_THROW(validateBakeParams(bad), Error);
}

TEST(Bake, RejectsParametersOutOfRange) {
  const Mesh mesh = test::cube();
  auto expectError = [&](BakeParams p, const std::string& words) {
    try {
      bakeMesh(mesh, p);
      ADD_FAILURE() << "no error for " << words;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  BakeParams p = paperParams();
  p.zenith_deg = 90.0f;
  expectError(p, "zenith_deg");
  p = paperParams();
  p.zenith_deg = 0.0f;
  expectError(p, "zenith_deg");
  p = paperParams();
  p.zenith_deg = std::nanf("");
  expectError(p, "zenith_deg");
  p = paperParams();
  p.hierarchy.base_angle_deg = -1.0f;
  expectError(p, "base_angle_deg");
  p = paperParams();
  p.hierarchy.level_angle_deg = 90.0f;
  expectError(p, "level_angle_deg");
  p = paperParams();
  p.hierarchy.smooth_angle_deg = 120.0f;
  expectError(p, "smooth_angle_deg");
  p = paperParams();
  p.hierarchy.levels = 0;
  expectError(p, "levels must be");
  p.hierarchy.levels = 9;
  expectError(p, "levels must be");
  p = paperParams();
  p.key_light = glm::vec3(0.0f);
  expectError(p, "key_light");
  p = paperParams();
  p.cast_shadows = true;
  if (castShadowsBuiltIn()) {
    EXPECT_NO_THROW(validateBakeParams(p));
  } else {
    expectError(p, "cast shadows are not built in");
  }
  EXPECT_THROW(bakeMesh(Mesh{}, paperParams()), Error);
}

TEST(Bake, HashFollowsPositionsAndIndices) {
  const Mesh a = test::cube();
  Mesh b = a;
  EXPECT_EQ(hashMesh(a), hashMesh(b));
  b.positions[4] = std::nextafter(b.positions[4], 2.0f);
  EXPECT_NE(hashMesh(a), hashMesh(b));
  b = a;
  std::swap(b.indices[0], b.indices[1]);
  EXPECT_NE(hashMesh(a), hashMesh(b));
  b = a;
  b.face_feature.assign(a.faceCount(), 2);
  EXPECT_EQ(hashMesh(a), hashMesh(b));
  // FNV-1a 64 reference values.
  EXPECT_EQ(fnv1a64("", 0), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a", 1), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a64("foobar", 6), 0x85944171f73967e8ull);
}

// ---------------------------------------------------------------------------------------------
// The .aer file.

void expectSameBake(const Bake& a, const Bake& b) {
  EXPECT_EQ(a.params.hierarchy.base_angle_deg, b.params.hierarchy.base_angle_deg);
  EXPECT_EQ(a.params.hierarchy.level_angle_deg, b.params.hierarchy.level_angle_deg);
  EXPECT_EQ(a.params.hierarchy.dominant_fraction, b.params.hierarchy.dominant_fraction);
  EXPECT_EQ(a.params.hierarchy.smooth_angle_deg, b.params.hierarchy.smooth_angle_deg);
  EXPECT_EQ(a.params.hierarchy.levels, b.params.hierarchy.levels);
  EXPECT_EQ(a.params.hierarchy.seed, b.params.hierarchy.seed);
  EXPECT_EQ(a.params.zenith_deg, b.params.zenith_deg);
  EXPECT_EQ(a.params.key_light, b.params.key_light);
  EXPECT_EQ(a.params.cast_shadows, b.params.cast_shadows);
  EXPECT_EQ(a.params.smooth_rule, b.params.smooth_rule);
  EXPECT_EQ(a.source_hash, b.source_hash);
  EXPECT_EQ(a.mesh.positions, b.mesh.positions);
  EXPECT_EQ(a.mesh.indices, b.mesh.indices);
  EXPECT_EQ(a.mesh.face_feature, b.mesh.face_feature);
  EXPECT_EQ(a.vertex_normals, b.vertex_normals);
  ASSERT_EQ(a.levelCount(), b.levelCount());
  for (size_t l = 0; l < a.levelCount(); ++l) {
    EXPECT_EQ(a.shading[l].value, b.shading[l].value);
    EXPECT_EQ(a.shading[l].exposure, b.shading[l].exposure);
    EXPECT_EQ(a.shading[l].shadow_fraction, b.shading[l].shadow_fraction);
    EXPECT_EQ(a.summary[l].patch_count, b.summary[l].patch_count);
    EXPECT_EQ(a.summary[l].dominant_min, b.summary[l].dominant_min);
    EXPECT_EQ(a.summary[l].dominant_max, b.summary[l].dominant_max);
    EXPECT_EQ(a.summary[l].dominant_count, b.summary[l].dominant_count);
  }
  EXPECT_EQ(a.weight_parts.centroid, b.weight_parts.centroid);
  EXPECT_EQ(a.weight_parts.vector_area, b.weight_parts.vector_area);
  EXPECT_EQ(a.weight_parts.face_count, b.weight_parts.face_count);
  EXPECT_EQ(a.weight_parts.level_count, b.weight_parts.level_count);
  EXPECT_EQ(a.weight_parts.level_patch, b.weight_parts.level_patch);
  EXPECT_EQ(a.weight_parts.dominant_count, b.weight_parts.dominant_count);
  EXPECT_EQ(a.mean_face_area, b.mean_face_area);
  EXPECT_EQ(a.sphere.center, b.sphere.center);
  EXPECT_EQ(a.sphere.radius, b.sphere.radius);
}

std::string errorOf(const std::vector<uint8_t>& bytes) {
  try {
    deserializeAer(bytes.data(), bytes.size(), "x.aer");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// A small bake with every optional part present (features, several levels).
Bake smallBake() {
  Mesh mesh = test::uvSphere(6, 8);
  mesh.face_feature.assign(mesh.faceCount(), 0);
  for (uint32_t f = 0; f < mesh.faceCount(); ++f)
    mesh.face_feature[f] = static_cast<uint8_t>(f % 4);
  BakeParams params = paperParams();
  params.hierarchy.seed = 123456789012345ull;
  params.key_light = glm::vec3(0.5f, 1.0f, -0.25f);
  params.smooth_rule = SmoothRule::kLocal;
  return bakeMesh(mesh, params);
}

TEST(AerFile, SameInputGivesIdenticalBytes) {
  const Mesh mesh = generateReliefSphere({.faces = 20000});
  const std::vector<uint8_t> a = serializeAer(bakeMesh(mesh, paperParams()));
  const std::vector<uint8_t> b = serializeAer(bakeMesh(mesh, paperParams()));
  EXPECT_EQ(a, b);
  BakeParams other = paperParams();
  other.hierarchy.seed = 1;
  EXPECT_NE(a, serializeAer(bakeMesh(mesh, other)));
}

TEST(AerFile, WriteReadRoundTrip) {
  // writeAer streams the file (two passes: lengths, then bytes and checksum as they go):
  // the same bytes as serializeAer, for both styles.
  for (const Bake& bake :
       {smallBake(), bakeMesh(generateTerrain({.faces = 5000}), paperParams()),
        bakeMesh(generateTerrain({.faces = 5000}), defaultBakeParams(Style::kAdaptive))}) {
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("aer-test-" + std::to_string(::getpid()) + ".aer"))
                                 .string();
    const uint64_t written = writeAer(path, bake);
    EXPECT_TRUE(isAerFile(path));
    const Bake back = readAer(path);
    expectSameBake(bake, back);
    const std::vector<uint8_t> bytes = serializeAer(bake);
    EXPECT_EQ(serializeAer(back), bytes);
    EXPECT_EQ(std::filesystem::file_size(path), bytes.size());
    EXPECT_EQ(written, bytes.size());
    std::ifstream in(path, std::ios::binary);
    const std::vector<uint8_t> on_disk((std::istreambuf_iterator<char>(in)),
                                       std::istreambuf_iterator<char>());
    EXPECT_TRUE(on_disk == bytes);
    std::filesystem::remove(path);
  }
}

TEST(AerFile, EveryTruncationIsDetected) {
  const std::vector<uint8_t> bytes = serializeAer(smallBake());
  ASSERT_GT(bytes.size(), 100u);
  EXPECT_EQ(errorOf(bytes), "");
  for (size_t n = 0; n < bytes.size(); ++n) {
    const std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    const std::string e = errorOf(cut);
    ASSERT_NE(e, "") << "truncated to " << n << " bytes";
    EXPECT_TRUE(contains(e, "x.aer: ")) << e;
    if (n > 0) {
      EXPECT_TRUE(contains(e, "truncated")) << n << ": " << e;
    }
  }
}

TEST(AerFile, FlippedBytesAreDetected) {
  const std::vector<uint8_t> bytes = serializeAer(smallBake());
  for (size_t at = 0; at < bytes.size(); ++at)
    for (uint8_t mask : {uint8_t{0x01}, uint8_t{0x80}, uint8_t{0xff}}) {
      std::vector<uint8_t> bad = bytes;
      bad[at] ^= mask;
      const std::string e = errorOf(bad);
      ASSERT_NE(e, "") << "flip at " << at;
      if (at < 8) {
        EXPECT_TRUE(contains(e, "not an aer file")) << e;
      } else if (at < 12) {
        EXPECT_TRUE(contains(e, "format version")) << e;
      } else if (at < 20) {
        EXPECT_TRUE(contains(e, "truncated") || contains(e, "corrupted")) << e;
      } else {
        EXPECT_TRUE(contains(e, "corrupted (checksum mismatch)")) << at << ": " << e;
      }
    }
}

// Rewrites the checksum after an edit, as a crafted (not merely damaged) file would.
void reseal(std::vector<uint8_t>& bytes) {
  const uint32_t version = uint32_t(bytes[8]) | uint32_t(bytes[9]) << 8 |
                           uint32_t(bytes[10]) << 16 | uint32_t(bytes[11]) << 24;
  const uint64_t h = aerChecksum(version, bytes.data(), bytes.size() - 8);
  for (int i = 0; i < 8; ++i) bytes[bytes.size() - 8 + i] = static_cast<uint8_t>(h >> (8 * i));
}

TEST(AerFile, ADemsBakeKeepsItsGridAsVersion8) {
  // SPEC §10: a bake of a DEM raster is version 7 with a GEOR section; every field comes back,
  // and a crafted GEOR (resealed) with a grid out of range is named.
  Bake bake = bakeMesh(generateTerrain({.faces = 5000}), defaultBakeParams(Style::kAdaptive));
  ASSERT_EQ(aerFormatVersion(bake), kAerFormatVersion);
  const std::vector<uint8_t> plain = serializeAer(bake);
  bake.from_dem = true;
  DemInfo& d = bake.dem;
  d.driver = "GTiff";
  d.data_type = "Int16";
  d.crs = "WGS 84";
  d.crs_authority = "EPSG:4326";
  d.crs_wkt = "GEOGCRS[\"WGS 84\"]";
  d.geographic = true;
  d.width = 51;
  d.height = 50;
  const double g[6] = {9.75, 0.000277, 0.0, 49.9, 0.0, -0.000277};
  std::copy(g, g + 6, d.geotransform);
  d.cell_x_m = 19.9;
  d.cell_y_m = 30.9;
  d.origin_x = 9.757;
  d.origin_y = 49.893;
  d.has_nodata = true;
  d.nodata = -32768.0;
  d.valid_cells = 2500;
  d.min_z = 140.0;
  d.max_z = 379.5;
  d.z_scale = 2.0;
  EXPECT_EQ(aerFormatVersion(bake), kAerFormatVersionGeo);
  const std::vector<uint8_t> bytes = serializeAer(bake);
  EXPECT_GT(bytes.size(), plain.size());
  const Bake back = deserializeAer(bytes.data(), bytes.size(), "x.aer");
  expectSameBake(bake, back);
  ASSERT_TRUE(back.from_dem);
  const DemInfo& e = back.dem;
  EXPECT_EQ(e.driver, d.driver);
  EXPECT_EQ(e.data_type, d.data_type);
  EXPECT_EQ(e.crs_authority, d.crs_authority);
  EXPECT_EQ(e.crs_wkt, d.crs_wkt);
  EXPECT_TRUE(e.geographic);
  EXPECT_EQ(e.width, 51u);
  EXPECT_EQ(e.height, 50u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(e.geotransform[i], g[i]);
  EXPECT_EQ(e.cell_y_m, 30.9);
  EXPECT_EQ(e.origin_x, 9.757);
  EXPECT_TRUE(e.has_nodata);
  EXPECT_EQ(e.nodata, -32768.0);
  EXPECT_EQ(e.valid_cells, 2500u);
  EXPECT_EQ(e.max_z, 379.5);
  EXPECT_EQ(e.z_scale, 2.0);
  EXPECT_EQ(serializeAer(back), bytes);
  bake.dem.z_scale = 0.0;
  const std::vector<uint8_t> bad = serializeAer(bake);
  EXPECT_TRUE(contains(errorOf(bad), "DEM grid out of range")) << errorOf(bad);
}

TEST(AerFile, OtherVersionIsNamed) {
  // The paper style about up +z writes version 3 (its bytes unchanged since), a DEM's bake 8, a
  // bake with the mesh's colours 9, everything else 7; this aer reads 3 to 9.
  std::vector<uint8_t> bytes = serializeAer(smallBake());
  ASSERT_EQ(kAerFormatVersionPaper, 3u);
  ASSERT_EQ(kAerFormatVersionNoUp, 4u);
  ASSERT_EQ(kAerFormatVersionUnpacked, 5u);
  ASSERT_EQ(kAerFormatVersionFnv, 6u);
  ASSERT_EQ(kAerFormatVersion, 7u);
  ASSERT_EQ(kAerFormatVersionGeo, 8u);
  ASSERT_EQ(kAerFormatVersionAppearance, 9u);
  EXPECT_EQ(bytes[8], 3);
  EXPECT_EQ(serializeAer(bakeMesh(test::cube(), defaultBakeParams(Style::kAdaptive)))[8], 7);
  // Older files (version 1: no weight parts; 2: no smooth rule) are refused: re-bake.
  for (uint8_t old : {1, 2}) {
    bytes[8] = old;
    reseal(bytes);
    EXPECT_EQ(errorOf(bytes), "x.aer: format version " + std::to_string(old) +
                                  ", this aer reads 3 to 9 (bake the mesh again)");
  }
  bytes[8] = 10;
  reseal(bytes);
  EXPECT_EQ(errorOf(bytes), "x.aer: format version 10, this aer reads 3 to 9");
  bytes[8] = 0;
  bytes[11] = 1;
  reseal(bytes);
  EXPECT_EQ(errorOf(bytes), "x.aer: format version 16777216, this aer reads 3 to 9");
  // A file labelled with another version does not parse as that layout.
  for (uint8_t other : {4, 5, 6, 7, 8, 9}) {
    bytes = serializeAer(smallBake());
    bytes[8] = other;
    reseal(bytes);
    EXPECT_TRUE(contains(errorOf(bytes), "x.aer: corrupted")) << errorOf(bytes);
  }
  for (uint8_t other : {3, 4, 5, 8, 9}) {
    bytes = serializeAer(bakeMesh(test::cube(), defaultBakeParams(Style::kAdaptive)));
    bytes[8] = other;
    reseal(bytes);
    EXPECT_TRUE(contains(errorOf(bytes), "x.aer: corrupted")) << errorOf(bytes);
  }
  // Versions 6 and 7 differ in the checksum alone: relabelled but not resealed, the file is
  // corrupt; resealed, it is the same bake.
  const Bake cube = bakeMesh(test::cube(), defaultBakeParams(Style::kAdaptive));
  bytes = serializeAer(cube);
  bytes[8] = 6;
  EXPECT_EQ(errorOf(bytes), "x.aer: corrupted (checksum mismatch)");
  reseal(bytes);
  EXPECT_EQ(errorOf(bytes), "");
  EXPECT_EQ(serializeAer(deserializeAer(bytes.data(), bytes.size(), "x.aer")), serializeAer(cube));
}

// Issue 15: the up axis travels in the file (version 5 on), for both styles; a paper bake about
// +z stays version 3, and a version 4 file (written before the up axis was stored) reads as up
// +z. A version 5 file (values unpacked) reads as it was written, and writes again as 7.
TEST(AerFile, UpAxisIsStored) {
  for (Style style : {Style::kAdaptive, Style::kPaper}) {
    BakeParams params = defaultBakeParams(style);
    params.up = parseUpAxis("-y");
    params.key_light = keyLightForUp(params.up);
    const Bake bake = bakeMesh(test::cube(), params);
    const std::vector<uint8_t> bytes = serializeAer(bake);
    EXPECT_EQ(bytes[8], 7) << styleName(style);
    EXPECT_EQ(aerFormatVersion(bake), 7u);
    const Bake back = deserializeAer(bytes.data(), bytes.size(), "x.aer");
    EXPECT_EQ(back.params.up, glm::vec3(0.0f, -1.0f, 0.0f)) << styleName(style);
    EXPECT_EQ(serializeAer(back), bytes);
  }
  BakeParams bad = defaultBakeParams(Style::kAdaptive);
  bad.up = glm::vec3(0.0f, 2.0f, 0.0f);
  EXPECT_THROW(validateBakeParams(bad), Error);
  const Bake v4 = readAer(std::string(AER_TEST_DATA) + "/compat/relief-sphere-4k-v4.aer");
  EXPECT_EQ(v4.params.up, glm::vec3(0.0f, 0.0f, 1.0f));
  EXPECT_EQ(v4.params.style, Style::kAdaptive);
  EXPECT_EQ(v4.mesh.faceCount(), 4032u);
  EXPECT_EQ(v4.levelCount(), 4u);
  EXPECT_EQ(aerFormatVersion(v4), 7u);  // written again, it is version 7
  const std::string v5_path = std::string(AER_TEST_DATA) + "/compat/relief-sphere-4k-v5.aer";
  const Bake v5 = readAer(v5_path);
  EXPECT_EQ(v5.mesh.faceCount(), 4032u);
  EXPECT_EQ(v5.levelCount(), 4u);
  // Its values are the file's own bytes, level after level, after each level's exposure and
  // shadow share (the unpacked layout).
  {
    std::ifstream in(v5_path, std::ios::binary);
    const std::vector<uint8_t> file((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
    const auto tag =
        std::search(file.begin(), file.end(), std::begin("SHAD"), std::begin("SHAD") + 4);
    ASSERT_NE(tag, file.end());
    size_t at = static_cast<size_t>(tag - file.begin()) + 12 + 4;
    for (const LevelShading& level : v5.shading) {
      at += 8;
      ASSERT_LE(at + level.value.size(), file.size());
      EXPECT_TRUE(std::equal(level.value.begin(), level.value.end(), file.begin() + long(at)));
      at += level.value.size();
    }
  }
  const std::vector<uint8_t> v7 = serializeAer(v5);
  EXPECT_EQ(v7[8], 7);
  const Bake again = deserializeAer(v7.data(), v7.size(), "x.aer");
  for (uint32_t l = 0; l < v5.levelCount(); ++l)
    EXPECT_EQ(again.shading[l].value, v5.shading[l].value);
}

// Issue 15: version 7 changed only the checksum (XXH3-64 for FNV-1a 64, a third of a second on a
// 10M-face bake's file); a version 6 file, written by the aer before, still reads, its checksum
// still checked, and writes again as 7 with the same values.
TEST(AerFile, Version6FilesStillRead) {
  const std::string path = std::string(AER_TEST_DATA) + "/compat/relief-sphere-4k-v6.aer";
  std::ifstream in(path, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 28u);
  EXPECT_EQ(bytes[8], 6);
  uint64_t stored = 0;
  for (int i = 0; i < 8; ++i) stored |= uint64_t(bytes[bytes.size() - 8 + i]) << (8 * i);
  EXPECT_EQ(stored, fnv1a64(bytes.data(), bytes.size() - 8));
  EXPECT_EQ(aerChecksum(6, bytes.data(), bytes.size() - 8), stored);
  const Bake v6 = deserializeAer(bytes.data(), bytes.size(), "x.aer");
  EXPECT_EQ(v6.params.style, Style::kAdaptive);
  EXPECT_EQ(v6.mesh.faceCount(), 4032u);
  EXPECT_EQ(v6.levelCount(), 4u);
  const std::vector<uint8_t> v7 = serializeAer(v6);
  EXPECT_EQ(v7[8], 7);
  const Bake again = deserializeAer(v7.data(), v7.size(), "x.aer");
  for (uint32_t l = 0; l < v6.levelCount(); ++l)
    EXPECT_EQ(again.shading[l].value, v6.shading[l].value);
  // Its own checksum is still the one checked: one byte changed, the file is corrupt.
  bytes[40] ^= 1;
  EXPECT_EQ(errorOf(bytes), "x.aer: corrupted (checksum mismatch)");
}

TEST(AerFile, CraftedCountsAreBoundsChecked) {
  const std::vector<uint8_t> bytes = serializeAer(smallBake());
  // Every u32 field set to large values, checksum resealed: an error, never a crash or a huge
  // allocation.
  for (size_t at = 20; at + 8 <= bytes.size() - 8; ++at)
    for (uint32_t value : {0xffffffffu, 0x7fffffffu, 0x10000u, 0u}) {
      std::vector<uint8_t> bad = bytes;
      for (int i = 0; i < 4; ++i) bad[at + i] = static_cast<uint8_t>(value >> (8 * i));
      reseal(bad);
      try {
        deserializeAer(bad.data(), bad.size(), "x.aer");
      } catch (const Error& e) {
        EXPECT_TRUE(contains(e.what(), "x.aer: corrupted")) << at << ": " << e.what();
      }
    }
  // Appended bytes.
  std::vector<uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_TRUE(contains(errorOf(longer), "corrupted")) << errorOf(longer);
}

uint32_t readU32(const std::vector<uint8_t>& bytes, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(bytes[at + i]) << (8 * i);
  return v;
}
void writeU32(std::vector<uint8_t>& bytes, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<uint8_t>(v >> (8 * i));
}

// The PART section (weight parts): crafted patch ids, counts and face counts are named, not read
// out of bounds later by the per-frame weights.
TEST(AerFile, CraftedWeightPartsAreRejected) {
  const Bake bake = smallBake();
  const std::vector<uint8_t> bytes = serializeAer(bake);
  const auto tag =
      std::search(bytes.begin(), bytes.end(), std::begin("PART"), std::begin("PART") + 4);
  ASSERT_NE(tag, bytes.end());
  const size_t at = static_cast<size_t>(tag - bytes.begin()) + 12;  // payload: after tag and length
  const uint32_t parts = readU32(bytes, at), levels = readU32(bytes, at + 4);
  ASSERT_EQ(parts, bake.weight_parts.partCount());
  ASSERT_EQ(levels, bake.levelCount());
  const size_t face_counts = at + 8 + 24 * size_t(parts);
  const size_t dominant_counts = face_counts + 4 * size_t(parts);
  const size_t level_patch = dominant_counts + 4 * size_t(levels);
  auto expectCorrupt = [&](size_t field, uint32_t value, const std::string& words) {
    std::vector<uint8_t> bad = bytes;
    writeU32(bad, field, value);
    reseal(bad);
    const std::string e = errorOf(bad);
    EXPECT_TRUE(contains(e, "x.aer: corrupted (") && contains(e, words)) << words << ": " << e;
  };
  expectCorrupt(level_patch, bake.weight_parts.dominant_count[0], "out of range");
  expectCorrupt(level_patch, 0xfffffffeu, "out of range");
  expectCorrupt(dominant_counts, 0xffffffffu, "dominant patches");
  expectCorrupt(face_counts, 0, "a part without faces");
  expectCorrupt(face_counts, readU32(bytes, face_counts) + 1, "faces, the mesh");
  expectCorrupt(at + 4, levels + 1, "levels");
  expectCorrupt(at, bake.mesh.faceCount() + 1, "weight parts for");
  // kInvalid (a part in no dominant patch of that level) is valid.
  std::vector<uint8_t> fine = bytes;
  writeU32(fine, level_patch, kInvalid);
  reseal(fine);
  EXPECT_EQ(errorOf(fine), "");
}

TEST(AerFile, OtherFilesAreNamed) {
  EXPECT_EQ(errorOf({'p', 'l', 'y', '\n', 'f', 'o', 'r', 'm', 'a', 't'}), "x.aer: not an aer file");
  EXPECT_TRUE(contains(errorOf({}), "not an aer file"));
  const std::string dir = std::filesystem::temp_directory_path().string();
  try {
    readAer(dir + "/aer-no-such-file.aer");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "aer-no-such-file.aer: cannot open")) << e.what();
  }
  EXPECT_THROW(readAer(dir), Error);
  EXPECT_FALSE(isAerFile(dir + "/aer-no-such-file.aer"));
  EXPECT_FALSE(isAerFile(dir));
}

}  // namespace
}  // namespace aer::bake_test
