// The grid bake of DEMs (SPEC §10, src/bake/grid_bake.cpp): its fields against the Gaussian
// sum they stand for, tiles that bake their cores as the whole does, gains from the histogram,
// levels fixed by the whole raster, and the mesh bake where the grid does not describe the mesh.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <glm/geometric.hpp>
#include <vector>

#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/error.hpp"
#include "aer/mesh.hpp"

namespace aer::grid_bake_test {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A DEM as dem_read.cpp makes it: cells of cx x cy metres, rows running south (step_y < 0),
// the window [col0, col0 + w) x [row0, row0 + h) of a whole_w x whole_h raster centred on the
// origin, cell (c, r) of the whole at height z(c, r) or left out where valid(c, r) is false.
Mesh gridMesh(uint32_t whole_w, uint32_t whole_h, uint32_t col0, uint32_t row0, uint32_t w,
              uint32_t h, double cx, double cy, const std::function<double(int, int)>& z,
              const std::function<bool(int, int)>& valid = {}) {
  Mesh mesh;
  HeightGrid& g = mesh.grid;
  g.columns = g.core_width = w;
  g.rows = g.core_height = h;
  g.step_x = cx;
  g.step_y = -cy;
  g.x0 = (double(col0) + 0.5 - 0.5 * whole_w) * cx;
  g.y0 = -(double(row0) + 0.5 - 0.5 * whole_h) * cy;
  g.col0 = col0;
  g.row0 = row0;
  g.whole_columns = whole_w;
  g.whole_rows = whole_h;
  std::vector<uint32_t> id(size_t(w) * h, kInvalid);
  for (uint32_t r = 0; r < h; ++r)
    for (uint32_t c = 0; c < w; ++c) {
      const int C = int(col0 + c), R = int(row0 + r);
      if (valid && !valid(C, R)) continue;
      id[size_t(r) * w + c] = mesh.vertexCount();
      mesh.positions.insert(mesh.positions.end(), {float(g.x0 + c * g.step_x),
                                                   float(g.y0 + r * g.step_y), float(z(C, R))});
    }
  for (uint32_t r = 0; r + 1 < h; ++r)
    for (uint32_t c = 0; c + 1 < w; ++c) {
      const size_t i = size_t(r) * w + c;
      const uint32_t a = id[i], b = id[i + 1], cc = id[i + w], d = id[i + w + 1];
      if (a == kInvalid || b == kInvalid || cc == kInvalid || d == kInvalid) continue;
      mesh.indices.insert(mesh.indices.end(), {a, cc, d, a, d, b});
    }
  return mesh;
}

// The vertex ids gridMesh gives the window's cells (kInvalid where left out).
std::vector<uint32_t> idsOf(uint32_t col0, uint32_t row0, uint32_t w, uint32_t h,
                            const std::function<bool(int, int)>& valid) {
  std::vector<uint32_t> id(size_t(w) * h, kInvalid);
  uint32_t next = 0;
  for (uint32_t r = 0; r < h; ++r)
    for (uint32_t c = 0; c < w; ++c)
      if (valid(int(col0 + c), int(row0 + r))) id[size_t(r) * w + c] = next++;
  return id;
}

double hills(int c, int r) {
  return 6.0 * std::sin(c / 9.0) * std::cos(r / 13.0) + 0.8 * std::sin(c * 0.9 + r * 0.4) +
         0.02 * c;
}

// The field the grid bake stands for: normalise(sum over squares of exp(-d^2 / 2 sigma^2) a n),
// d the distance in the plane from the square's centre to the vertex.
glm::dvec3 gaussianField(const Mesh& mesh, double sigma, uint32_t v) {
  const glm::dvec3 p(mesh.position(v));
  glm::dvec3 sum(0.0);
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
    const glm::dvec3 a(mesh.position(mesh.indices[3 * f])),
        b(mesh.position(mesh.indices[3 * f + 1])), c(mesh.position(mesh.indices[3 * f + 2]));
    // The faces come in pairs that make a square; the square's centre is the mean of the pair's
    // four corners: for the pair (a c d, a d b) it is (a + d) / 2.
    const glm::dvec3 centre = f % 2 == 0 ? 0.5 * (a + c) : 0.5 * (a + b);
    const glm::dvec2 d(centre.x - p.x, centre.y - p.y);
    sum += std::exp(-glm::dot(d, d) / (2.0 * sigma * sigma)) * 0.5 * glm::cross(b - a, c - a);
  }
  return glm::normalize(sum);
}

TEST(GridBake, FieldsMatchTheGaussianSumOverTheSquares) {
  // 80 x 70 cells of 2 x 3 m with a nodata hole; sigma 1.5 cells (taps) and 6 cells (boxes).
  const Mesh mesh = gridMesh(80, 70, 0, 0, 80, 70, 2.0, 3.0, hills, [](int c, int r) {
    return (c - 30) * (c - 30) + (r - 40) * (r - 40) > 36;
  });
  for (double sigma : {3.7, 14.7}) {
    const std::vector<float> field = gridNormalField(mesh, sigma);
    double worst = 0.0, mean = 0.0;
    uint32_t n = 0;
    for (uint32_t v = 0; v < mesh.vertexCount(); v += 7) {
      const glm::dvec3 got(field[3 * v], field[3 * v + 1], field[3 * v + 2]);
      const double deg =
          std::acos(std::clamp(glm::dot(got, gaussianField(mesh, sigma, v)), -1.0, 1.0)) * 180 /
          kPi;
      worst = std::max(worst, deg);
      mean += deg;
      ++n;
    }
    mean /= n;
    // Measured: taps (sigma 1.2-1.9 cells) mean 0.12, worst 1.7 degrees (next to the hole and
    // the edges, where a vertex has fewer than four squares); three boxes (4.9-7.4 cells) mean
    // 0.39, worst 2.5: a box filter's kernel is a Gaussian only to its variance.
    EXPECT_LT(worst, sigma < 5.0 ? 2.5 : 3.5) << "sigma " << sigma;
    EXPECT_LT(mean, sigma < 5.0 ? 0.2 : 0.5) << "sigma " << sigma;
  }
}

TEST(GridBake, LevelsAreFixedInMetresByTheWholeRaster) {
  HeightGrid g;
  g.step_x = 1.0;
  g.step_y = -1.0;
  g.whole_columns = g.whole_rows = 1000;
  g.columns = g.rows = 300;  // a window: the same levels
  HierarchyParams span = BakeParams{}.hierarchy;
  const std::vector<double> s = gridLevelSigmas(g, span);
  ASSERT_EQ(s.size(), 8u);
  for (size_t l = 0; l < s.size(); ++l) EXPECT_NEAR(s[l], 1.26 * std::ldexp(1.0, int(l)), 1e-12);
  g.whole_columns = g.whole_rows = 256;
  EXPECT_EQ(gridLevelSigmas(g, span).size(), 6u);  // the top level: at most 16 discs
  g.step_x = 30.0;
  g.step_y = -20.0;
  EXPECT_NEAR(gridLevelSigmas(g, span)[0], 1.26 * std::sqrt(600.0), 1e-9);
  EXPECT_GT(gridOverlapCells(g, span), 3 * uint32_t(gridLevelSigmas(g, span).back() / 30.0));
}

TEST(GridBake, ATilesCoreBakesAsTheWholeDoesWithTheWholesGains) {
  const uint32_t W = 400, H = 380;
  const auto valid = [](int c, int r) { return !(c > 200 && c < 215 && r > 60 && r < 70); };
  BakeParams params;
  const Bake whole = bakeMesh(gridMesh(W, H, 0, 0, W, H, 1.0, 1.0, hills, valid), params);
  ASSERT_EQ(whole.levelCount(), 7u);
  // The window of a core 60 x 50 at (20, 30), with the overlap the levels need (244 cells).
  const HeightGrid probe = gridMesh(W, H, 0, 0, 2, 2, 1.0, 1.0, hills).grid;
  const uint32_t overlap = gridOverlapCells(probe, params.hierarchy);
  const uint32_t x0 = 20 - std::min(20u, overlap), y0 = 30 - std::min(30u, overlap);
  const uint32_t x1 = std::min(W, 80 + overlap), y1 = std::min(H, 80 + overlap);
  ASSERT_TRUE(x0 > 0 || x1 < W || y0 > 0 || y1 < H) << "the window is the whole";
  Mesh tile_mesh = gridMesh(W, H, x0, y0, x1 - x0, y1 - y0, 1.0, 1.0, hills, valid);
  tile_mesh.grid.core_x0 = 20 - x0;
  tile_mesh.grid.core_y0 = 30 - y0;
  tile_mesh.grid.core_width = 60;
  tile_mesh.grid.core_height = 50;
  BakeParams tile_params = params;
  for (const LevelShading& l : whole.shading) tile_params.grid_gains.push_back(l.exposure);
  const Bake tile = bakeMesh(tile_mesh, tile_params);
  ASSERT_EQ(tile.levelCount(), whole.levelCount());
  const std::vector<uint32_t> whole_id = idsOf(0, 0, W, H, valid);
  const std::vector<uint32_t> tile_id = idsOf(x0, y0, x1 - x0, y1 - y0, valid);
  int worst = 0;
  for (uint32_t r = 30; r < 80; ++r)
    for (uint32_t c = 20; c < 80; ++c) {
      const uint32_t vw = whole_id[r * W + c];
      const uint32_t vt = tile_id[(r - y0) * (x1 - x0) + (c - x0)];
      ASSERT_EQ(whole.mesh.position(vw), tile.mesh.position(vt));
      for (uint32_t l = 0; l < whole.levelCount(); ++l)
        worst = std::max(
            worst, std::abs(int(whole.shading[l].value[vw]) - int(tile.shading[l].value[vt])));
    }
  EXPECT_LE(worst, 1);

  // The whole's gains again from four quarter tiles' summaries, merged (to the histogram's bin).
  GridCore merged;
  for (uint32_t q = 0; q < 4; ++q) {
    const uint32_t cx0 = q % 2 ? 200 : 0, cy0 = q / 2 ? 190 : 0;
    const uint32_t wx0 = cx0 > overlap ? cx0 - overlap : 0, wy0 = cy0 > overlap ? cy0 - overlap : 0;
    const uint32_t wx1 = std::min(W, cx0 + 200 + overlap), wy1 = std::min(H, cy0 + 190 + overlap);
    Mesh m = gridMesh(W, H, wx0, wy0, wx1 - wx0, wy1 - wy0, 1.0, 1.0, hills, valid);
    m.grid.core_x0 = cx0 - wx0;
    m.grid.core_y0 = cy0 - wy0;
    m.grid.core_width = 200;
    m.grid.core_height = 190;
    merged.merge(summariseGridCore(m, params));
  }
  EXPECT_EQ(merged.face_count, whole.mesh.faceCount());
  // The cores' blocks (64 cells a side, and split where a core ends) hold the same faces and
  // area as the whole bake's blocks of 8.
  double area = 0.0, whole_area = 0.0;
  for (float a : merged.parts.area) area += a;
  for (float a : whole.weight_parts.area) whole_area += a;
  EXPECT_NEAR(area, whole_area, 1e-6 * whole_area);
  EXPECT_NEAR(merged.face_area, whole_area, 1e-6 * whole_area);
  const std::vector<float> gains = gridGains(merged.tilt_counts, merged.level_count, params);
  for (uint32_t l = 0; l < whole.levelCount(); ++l)
    EXPECT_NEAR(gains[l], whole.shading[l].exposure, 1e-6 * whole.shading[l].exposure) << l;
}

TEST(GridBake, HistogramGainsMatchTheExactPercentile) {
  BakeParams params;
  std::vector<float> tilts;
  for (int i = 0; i < 20000; ++i)
    tilts.push_back(float(0.002 + 0.3 * std::pow(std::fabs(std::sin(i * 0.7311)), 3.0)));
  std::vector<uint64_t> counts(kGridTiltBins, 0);
  // As the bake bins them: the float's exponent and top 7 mantissa bits above 2^-24.
  for (float t : tilts) {
    const uint32_t key = std::bit_cast<uint32_t>(t) >> 16;
    ++counts[std::min<uint32_t>(key - (0x33800000u >> 16), kGridTiltBins - 1)];
  }
  std::vector<float> sorted = tilts;
  std::sort(sorted.begin(), sorted.end());
  const double exact = params.adaptive.contrast / sorted[(9 * sorted.size()) / 10];
  const float gain = gridGains(counts, 1, params)[0];
  EXPECT_NEAR(gain, exact, 0.006 * exact);
  EXPECT_THROW(gridGains(counts, 2, params), std::invalid_argument);
}

TEST(GridBake, AFlatDemIsAtMidAndAStaleGridBakesAsAMesh) {
  BakeParams params;
  const Bake flat =
      bakeMesh(gridMesh(64, 64, 0, 0, 64, 64, 1.0, 1.0, [](int, int) { return 5.0; }), params);
  const uint8_t mid = uint8_t(std::lround(255.0 * params.adaptive.mid));
  for (const LevelShading& l : flat.shading)
    for (uint8_t v : l.value) ASSERT_NEAR(v, mid, 1);
  // A vertex moved off its cell: the grid no longer describes the mesh, and the mesh bake runs.
  Mesh moved = gridMesh(64, 64, 0, 0, 64, 64, 1.0, 1.0, hills);
  moved.positions[3 * 100] += 0.4f;
  Mesh plain = moved;
  plain.grid = HeightGrid{};
  const Bake a = bakeMesh(moved, params), b = bakeMesh(plain, params);
  ASSERT_EQ(a.levelCount(), b.levelCount());
  for (uint32_t l = 0; l < a.levelCount(); ++l) EXPECT_EQ(a.shading[l].value, b.shading[l].value);
  // The grid bake's vertex normals are SPEC §1's, as computeGeometry makes them.
  const Mesh hilly = gridMesh(64, 64, 0, 0, 64, 64, 1.0, 1.0, hills);
  EXPECT_EQ(bakeMesh(hilly, params).vertex_normals,
            computeGeometry(hilly, buildFaceAdjacency(hilly)).vertex_normals);
  // The paper style bakes a DEM as a mesh.
  const Mesh hill = gridMesh(64, 64, 0, 0, 64, 64, 1.0, 1.0, hills);
  Mesh hill_plain = hill;
  hill_plain.grid = HeightGrid{};
  const BakeParams paper = defaultBakeParams(Style::kPaper);
  EXPECT_EQ(bakeMesh(hill, paper).shading[0].value, bakeMesh(hill_plain, paper).shading[0].value);
}

TEST(GridBake, TheSameBytesWithOneThreadOrTwo) {
  // The filters run on every thread above 65536 cells, by rows and by chunks of columns.
  const Mesh mesh = gridMesh(400, 300, 0, 0, 400, 300, 1.0, 1.0, hills);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const std::vector<uint8_t> one = serializeAer(bakeMesh(mesh, BakeParams{}));
  omp_set_num_threads(2);
  const std::vector<uint8_t> two = serializeAer(bakeMesh(mesh, BakeParams{}));
  omp_set_num_threads(threads);
  EXPECT_TRUE(one == two);
}

TEST(GridBake, AGridThatDoesNotFitIsAnError) {
  Mesh mesh = gridMesh(8, 8, 0, 0, 8, 8, 1.0, 1.0, hills);
  mesh.grid.core_width = 9;
  EXPECT_THROW(mesh.validate(), Error);
  mesh.grid.core_width = 8;
  mesh.grid.step_x = 0.0;
  EXPECT_THROW(mesh.validate(), Error);
  mesh.grid.step_x = 1.0;
  mesh.grid.whole_columns = 4;
  EXPECT_THROW(mesh.validate(), Error);
}

}  // namespace
}  // namespace aer::grid_bake_test
