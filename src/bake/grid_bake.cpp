// The adaptive bake of a DEM on its own raster grid (SPEC §10; docs/terrain.md "The grid
// bake").
//
// A height field's faces tile the plane cell by cell, so the normal fields of SPEC §8.2 need no
// hierarchy to sample the surface: the vector area of each cell square (the sum of its two
// triangles' a_f n_f, ½ d1 x d2 of its diagonals whichever way it is split) is an image, and a
// field of scale sigma is that image blurred by a Gaussian of sigma and read at the vertices.
// The Gaussian is separable, and from 2 cells up it is three box filters (running sums, a few
// operations a cell whatever sigma), so a level costs the same at any scale: about 20 passes over
// the cells, not the hundreds of kernel terms a vertex that the mesh bake's sums cost (issue 29).
//
// The levels' scales are fixed in metres by the cell size and the whole raster's extent
// (gridLevelSigmas), not by the window baked, and the box filters have a finite support, so a
// tile read with an overlap of gridOverlapCells round its core bakes its core's vertices as the
// whole DEM does; the gains come from a histogram of the tilts, which tiles merge (GridCore), so
// that a map drawn in tiles is the whole map (SPEC §10).
//
// The kernel is the Gaussian in the plane, where the mesh bake's is (1 - t^2 / 2.5^2)^3 of the
// distance in space (about a Gaussian of 1.02 sigma): on a slope of 45 degrees the mesh's kernel
// reaches 30% less far across the slope. The levels are one octave apart (the mesh hierarchy's
// growth factor 4 in area), starting at kGridSigma1 cells, where the spanning hierarchy's first
// level lies on DEMs (mean patches of 6-12 faces: sigma 0.97-1.39 cells).
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "adaptive.hpp"
#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/error.hpp"
#include "aer/weights.hpp"

namespace aer {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Level 1's sigma, in cells (the geometric mean of the two cell sides).
constexpr double kGridSigma1 = 1.26;
// Below this sigma (cells) the Gaussian is summed tap by tap, out to kTapSigmas; from it on,
// three box filters of the same variance stand for it.
constexpr double kBoxFromSigma = 2.0;
constexpr double kTapSigmas = 3.0;
constexpr int kBoxPasses = 3;
// The blocks of cells the frame's weights are measured on (WeightParts), in the whole raster's
// frame so that tiles cut the same blocks: 8 x 8 cells, 128 faces, F / 128 parts. A map's tiles
// summarise their cores in blocks of 64 x 64 (GridCore: 50 MB less for 100M cells): seen from
// above every block faces the camera whole, and the frame's sums over them are the same.
constexpr uint32_t kBlock = 8;
constexpr uint32_t kCoreBlock = 64;

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// A 1-D Gaussian of sigma cells as the filters that make it: taps (odd count, summing to 1), or
// box radii (each box 2r + 1 cells wide, mean filter).
struct Kernel1D {
  std::vector<float> taps;
  int radius[kBoxPasses] = {0, 0, 0};
  bool boxes = false;
  int support() const {
    if (!boxes) return int(taps.size() / 2);
    int s = 0;
    for (int r : radius) s += r;
    return s;
  }
};

Kernel1D kernelFor(double sigma) {
  Kernel1D k;
  if (sigma < kBoxFromSigma) {
    const int r = std::max(1, int(std::ceil(kTapSigmas * sigma)));
    double sum = 0.0;
    std::vector<double> w(size_t(2 * r + 1));
    for (int i = -r; i <= r; ++i)
      sum += w[size_t(i + r)] = std::exp(-0.5 * i * i / (sigma * sigma));
    for (double v : w) k.taps.push_back(float(v / sum));
    return k;
  }
  // Three boxes of widths wl and wl + 2 whose variances, (w^2 - 1) / 12 each, sum to sigma^2
  // (the first m of width wl): Kovesi's choice, within a few percent of the Gaussian.
  k.boxes = true;
  const double ideal = std::sqrt(12.0 * sigma * sigma / kBoxPasses + 1.0);
  int wl = int(std::floor(ideal));
  if (wl % 2 == 0) --wl;
  const int wu = wl + 2;
  const double m =
      (12.0 * sigma * sigma - kBoxPasses * wl * wl - 4.0 * kBoxPasses * wl - 3.0 * kBoxPasses) /
      (-4.0 * wl - 4.0);
  const int first = std::clamp(int(std::lround(m)), 0, kBoxPasses);
  for (int p = 0; p < kBoxPasses; ++p) k.radius[p] = ((p < first ? wl : wu) - 1) / 2;
  return k;
}

// Planes of more cells than this are filtered on every OpenMP thread: rows, or chunks of
// kColumnChunk columns, each whole on one thread (the same sums in the same order whatever the
// thread count).
constexpr size_t kParallelCells = 65536;
constexpr uint32_t kColumnChunk = 256;

// Filters one line of n values by k, zero outside: src -> dst, line as scratch (n floats).
void filterLine(const float* src, float* dst, int n, const Kernel1D& k, float* line) {
  if (!k.boxes) {
    const int r = int(k.taps.size() / 2);
    for (int x = 0; x < n; ++x) {
      double s = 0.0;
      const int lo = std::max(0, x - r), hi = std::min(n - 1, x + r);
      for (int j = lo; j <= hi; ++j) s += double(k.taps[size_t(j - x + r)]) * src[j];
      dst[x] = float(s);
    }
    return;
  }
  std::copy(src, src + n, line);
  for (int p = 0; p < kBoxPasses; ++p) {
    const int r = k.radius[p];
    const double inv = 1.0 / double(2 * r + 1);
    double s = 0.0;
    for (int j = 0; j <= r && j < n; ++j) s += line[j];
    for (int x = 0; x < n; ++x) {
      dst[x] = float(s * inv);
      if (x + r + 1 < n) s += line[x + r + 1];
      if (x - r >= 0) s -= line[x - r];
    }
    if (p + 1 < kBoxPasses) std::copy(dst, dst + n, line);
  }
}

// Filters rows [y0, y1) of a w x h plane (rows first) by k, zero outside, into `out`.
void filterRows(const float* in, float* out, uint32_t w, uint32_t y0, uint32_t y1,
                const Kernel1D& k) {
#pragma omp parallel if (size_t(w) * (y1 - y0) > kParallelCells)
  {
    std::vector<float> line(w);
#pragma omp for schedule(static)
    for (int64_t y = y0; y < int64_t(y1); ++y)
      filterLine(in + size_t(y) * w, out + size_t(y) * w, int(w), k, line.data());
  }
}

// Columns [x0, x1) of a w x h plane through the box passes, running sums down the rows (the
// passes stream through memory), from `data` by way of `scratch` (same size) back to `data`.
void boxColumns(float* data, float* scratch, uint32_t w, uint32_t h, uint32_t x0, uint32_t x1,
                const Kernel1D& k, double* acc) {
  float* from = data;
  float* to = scratch;
  for (int p = 0; p < kBoxPasses; ++p) {
    const int r = k.radius[p];
    const double inv = 1.0 / double(2 * r + 1);
    std::fill(acc + x0, acc + x1, 0.0);
    for (int j = 0; j <= r && j < int(h); ++j) {
      const float* row = from + size_t(j) * w;
      for (uint32_t x = x0; x < x1; ++x) acc[x] += row[x];
    }
    for (int y = 0; y < int(h); ++y) {
      float* dst = to + size_t(y) * w;
      for (uint32_t x = x0; x < x1; ++x) dst[x] = float(acc[x] * inv);
      if (y + r + 1 < int(h)) {
        const float* add = from + size_t(y + r + 1) * w;
        for (uint32_t x = x0; x < x1; ++x) acc[x] += add[x];
      }
      if (y - r >= 0) {
        const float* sub = from + size_t(y - r) * w;
        for (uint32_t x = x0; x < x1; ++x) acc[x] -= sub[x];
      }
    }
    std::swap(from, to);
  }
  if (from != data)
    for (uint32_t y = 0; y < h; ++y)
      std::copy(from + size_t(y) * w + x0, from + size_t(y) * w + x1, data + size_t(y) * w + x0);
}

// The same with taps: columns [x0, x1) of `data` into `scratch`, then back.
void tapColumns(float* data, float* scratch, uint32_t w, uint32_t h, uint32_t x0, uint32_t x1,
                const Kernel1D& k, double* acc) {
  const int r = int(k.taps.size() / 2);
  for (int y = 0; y < int(h); ++y) {
    std::fill(acc + x0, acc + x1, 0.0);
    const int lo = std::max(0, y - r), hi = std::min(int(h) - 1, y + r);
    for (int j = lo; j <= hi; ++j) {
      const double t = k.taps[size_t(j - y + r)];
      const float* row = data + size_t(j) * w;
      for (uint32_t x = x0; x < x1; ++x) acc[x] += t * row[x];
    }
    float* dst = scratch + size_t(y) * w;
    for (uint32_t x = x0; x < x1; ++x) dst[x] = float(acc[x]);
  }
  for (uint32_t y = 0; y < h; ++y)
    std::copy(scratch + size_t(y) * w + x0, scratch + size_t(y) * w + x1,
              data + size_t(y) * w + x0);
}

// Filters columns [x0, x1) of a w x h plane by k, zero outside, in place (scratch: w * h floats
// and w doubles).
void filterColumns(float* data, uint32_t w, uint32_t h, uint32_t from_x, uint32_t to_x,
                   const Kernel1D& k, std::vector<float>& scratch, std::vector<double>& acc) {
  scratch.resize(size_t(w) * h);
  acc.resize(w);
  const int64_t chunks = (int64_t(to_x - from_x) + kColumnChunk - 1) / kColumnChunk;
#pragma omp parallel for schedule(static) if (size_t(to_x - from_x) * h > kParallelCells)
  for (int64_t c = 0; c < chunks; ++c) {
    const uint32_t x0 = from_x + uint32_t(c) * kColumnChunk;
    const uint32_t x1 = std::min(to_x, x0 + kColumnChunk);
    if (k.boxes)
      boxColumns(data, scratch.data(), w, h, x0, x1, k, acc.data());
    else
      tapColumns(data, scratch.data(), w, h, x0, x1, k, acc.data());
  }
}

// The cell of every vertex (r * columns + c), or empty where the positions do not lie on the
// grid, one vertex a cell (a mesh whose grid is stale: then the mesh bake runs instead).
std::vector<uint32_t> vertexCells(const Mesh& mesh) {
  const HeightGrid& g = mesh.grid;
  std::vector<uint32_t> cell(mesh.vertexCount());
  std::vector<uint8_t> taken(size_t(g.columns) * g.rows, 0);
  for (uint32_t v = 0; v < mesh.vertexCount(); ++v) {
    const double fc = (double(mesh.positions[3 * size_t(v)]) - g.x0) / g.step_x;
    const double fr = (double(mesh.positions[3 * size_t(v) + 1]) - g.y0) / g.step_y;
    const double c = std::round(fc), r = std::round(fr);
    if (!(std::fabs(fc - c) < 0.25 && std::fabs(fr - r) < 0.25 && c >= 0.0 && r >= 0.0 &&
          c < double(g.columns) && r < double(g.rows)))
      return {};
    const uint32_t i = uint32_t(r) * g.columns + uint32_t(c);
    if (taken[i]) return {};
    taken[i] = 1;
    cell[v] = i;
  }
  return cell;
}

// The squares' vector areas as three planes of columns x rows floats, at the square's first
// cell (c, r): the square of cells (c, r), (c + 1, r), (c, r + 1), (c + 1, r + 1), turned up (+z)
// whatever the grid's orientation, as the loader winds its faces; 0 where a corner is missing.
struct Squares {
  std::vector<float> plane[3];
};

Squares squaresOf(const Mesh& mesh, const std::vector<uint32_t>& vertex_at) {
  const HeightGrid& g = mesh.grid;
  const uint32_t w = g.columns, h = g.rows;
  Squares square;
  for (auto& s : square.plane) s.assign(size_t(w) * h, 0.0f);
  for (uint32_t r = 0; r + 1 < h; ++r) {
    for (uint32_t c = 0; c + 1 < w; ++c) {
      const size_t i = size_t(r) * w + c;
      const uint32_t a = vertex_at[i], b = vertex_at[i + 1], cc = vertex_at[i + w],
                     d = vertex_at[i + w + 1];
      if (a == kInvalid || b == kInvalid || cc == kInvalid || d == kInvalid) continue;
      const glm::dvec3 pa(mesh.position(a)), pb(mesh.position(b)), pc(mesh.position(cc)),
          pd(mesh.position(d));
      glm::dvec3 va = 0.5 * glm::cross(pd - pa, pc - pb);
      if (va.z < 0.0) va = -va;
      square.plane[0][i] = float(va.x);
      square.plane[1][i] = float(va.y);
      square.plane[2][i] = float(va.z);
    }
  }
  return square;
}

std::vector<uint32_t> vertexAt(const Mesh& mesh, const std::vector<uint32_t>& cell_of) {
  std::vector<uint32_t> at(size_t(mesh.grid.columns) * mesh.grid.rows, kInvalid);
  for (uint32_t v = 0; v < mesh.vertexCount(); ++v) at[cell_of[v]] = v;
  return at;
}

// The cells whose fields a grid bake makes: the core and two cells round it (the faces the
// core's pixels lie on, and their neighbours), inside the window.
struct Region {
  uint32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool contains(uint32_t c, uint32_t r) const { return c >= x0 && c < x1 && r >= y0 && r < y1; }
};
constexpr uint32_t kRegionMargin = 2;
Region regionOf(const HeightGrid& g) {
  Region r;
  r.x0 = g.core_x0 > kRegionMargin ? g.core_x0 - kRegionMargin : 0;
  r.y0 = g.core_y0 > kRegionMargin ? g.core_y0 - kRegionMargin : 0;
  r.x1 = std::min(g.columns, g.core_x0 + g.core_width + kRegionMargin);
  r.y1 = std::min(g.rows, g.core_y0 + g.core_height + kRegionMargin);
  return r;
}

// The field of scale sigma (metres) at every vertex of the core's region, snorm16: the squares
// blurred, summed over the vertex's (up to) four squares, normalised; the vertex normal where
// that vanishes and outside the region.
std::vector<int16_t> fieldOf(const Mesh& mesh, const std::vector<uint32_t>& cell_of,
                             const Squares& square, double sigma,
                             const std::vector<float>& vertex_normals, std::vector<float>& scratch,
                             std::vector<double>& acc) {
  const HeightGrid& g = mesh.grid;
  const uint32_t w = g.columns, h = g.rows, vertex_count = mesh.vertexCount();
  // Reading a vertex from its four squares' centres, half a cell away on each axis, adds a
  // variance of a quarter cell^2: the squares are blurred by the rest.
  const auto less = [](double s) { return std::sqrt(std::max(s * s - 0.25, 0.25)); };
  const Kernel1D kx = kernelFor(less(sigma / std::fabs(g.step_x)));
  const Kernel1D ky = kernelFor(less(sigma / std::fabs(g.step_y)));
  // Only what the vertices of the region read: the squares of [rx0 - 1, rx1) x [ry0 - 1, ry1),
  // for which the column filter reads ky's support further up and down (a tile's core and two
  // cells round it: the rest of its window is only there for its reach).
  const Region region = regionOf(g);
  const uint32_t sx0 = region.x0 > 0 ? region.x0 - 1 : 0, sy0 = region.y0 > 0 ? region.y0 - 1 : 0;
  const uint32_t reach = uint32_t(ky.support());
  const uint32_t fy0 = sy0 > reach ? sy0 - reach : 0, fy1 = std::min(h, region.y1 + reach);
  std::vector<float> blurred[3];
  for (int k = 0; k < 3; ++k) {
    blurred[k].resize(size_t(w) * h);
    filterRows(square.plane[k].data(), blurred[k].data(), w, fy0, fy1, kx);
    filterColumns(blurred[k].data(), w, h, sx0, region.x1, ky, scratch, acc);
  }
  scratch = std::vector<float>();
  std::vector<int16_t> field(3 * size_t(vertex_count));
#pragma omp parallel for schedule(static) if (vertex_count > kParallelCells)
  for (int64_t vi = 0; vi < int64_t(vertex_count); ++vi) {
    const uint32_t v = uint32_t(vi);
    const uint32_t i = cell_of[v];
    const uint32_t c = i % w, r = i / w;
    if (!region.contains(c, r)) {
      // Outside the region a level is its reference surface (tilt 0).
      for (int k = 0; k < 3; ++k)
        field[3 * size_t(v) + k] = packFieldComponent(vertex_normals[3 * size_t(v) + k]);
      continue;
    }
    glm::dvec3 sum(0.0);
    for (uint32_t dr = 0; dr < 2; ++dr) {
      if (r < dr) continue;
      for (uint32_t dc = 0; dc < 2; ++dc) {
        if (c < dc) continue;
        const size_t j = size_t(r - dr) * w + (c - dc);
        sum += glm::dvec3(blurred[0][j], blurred[1][j], blurred[2][j]);
      }
    }
    const double len = glm::length(sum);
    const glm::dvec3 n =
        len > 1e-30 && std::isfinite(len)
            ? sum / len
            : glm::dvec3(vertex_normals[3 * size_t(v)], vertex_normals[3 * size_t(v) + 1],
                         vertex_normals[3 * size_t(v) + 2]);
    for (int k = 0; k < 3; ++k) field[3 * size_t(v) + k] = packFieldComponent(float(n[k]));
  }
  return field;
}

// SPEC §1's vertex normals as computeGeometry makes them (the same float sums in face order), and
// the faces' total area, without the adjacency, which only degenerate faces need: empty where
// there is one.
std::vector<float> gridVertexNormals(const Mesh& mesh, double& area) {
  std::vector<glm::vec3> sum(mesh.vertexCount(), glm::vec3(0.0f));
  area = 0.0;
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
    const uint32_t* t = &mesh.indices[3 * size_t(f)];
    const glm::vec3 p0 = mesh.position(t[0]), p1 = mesh.position(t[1]), p2 = mesh.position(t[2]);
    const glm::vec3 c = glm::cross(p1 - p0, p2 - p0);
    const float len = glm::length(c);
    if (!(len > 0.0f && std::isfinite(len))) return {};
    area += 0.5f * len;
    for (int k = 0; k < 3; ++k) sum[t[k]] += c;
  }
  std::vector<float> normals(3 * size_t(mesh.vertexCount()));
  for (uint32_t v = 0; v < mesh.vertexCount(); ++v) {
    const float len = glm::length(sum[v]);
    const glm::vec3 n = len > 0.0f && std::isfinite(len) ? sum[v] / len : glm::vec3(0, 0, 1);
    for (int k = 0; k < 3; ++k) normals[3 * size_t(v) + k] = n[k];
  }
  return normals;
}

bool inCore(const HeightGrid& g, uint32_t c, uint32_t r) {
  return c >= g.core_x0 && c < g.core_x0 + g.core_width && r >= g.core_y0 &&
         r < g.core_y0 + g.core_height;
}

// |u|'s histogram bin: the float's exponent and top 7 mantissa bits (128 bins an octave, 0.54%
// wide), from 2^-24 (bin 0 holds everything below) to 2^8.
constexpr uint32_t kTiltKeyLow = 0x33800000u >> 16;  // 2^-24
uint32_t tiltBin(float magnitude) {
  if (!(magnitude > 0.0f)) return 0;
  const uint32_t key = std::bit_cast<uint32_t>(magnitude) >> 16;
  if (key <= kTiltKeyLow) return 0;
  return std::min(key - kTiltKeyLow, kGridTiltBins - 1);
}
// The middle of bin b (its floats' midpoint).
double tiltOfBin(uint32_t b) {
  return double(std::bit_cast<float>(((b + kTiltKeyLow) << 16) | 0x8000u));
}

// G_l from level l's histogram of |u| (kGridTiltBins counts): P90 as the mesh bake's
// nth_element takes it, the value at rank floor(9 n / 10), to the bin.
double histogramGain(const uint64_t* counts, uint32_t l, uint32_t levels,
                     const BakeParams& params) {
  uint64_t n = 0;
  for (uint32_t b = 0; b < kGridTiltBins; ++b) n += counts[b];
  const uint64_t k90 = (9 * n) / 10;
  uint64_t below = 0;
  uint32_t b = 0;
  for (; b + 1 < kGridTiltBins; ++b) {
    if (below + counts[b] > k90) break;
    below += counts[b];
  }
  const double p90 = n == 0 || b == 0 ? 0.0 : tiltOfBin(b);
  return levelGain(l, levels, p90, params.adaptive);
}

// A grid bake's products (gridBake): the shading, or only the core's tilt histograms.
struct GridProducts {
  std::vector<LevelShading> shading;
  std::vector<uint64_t> tilt_counts;  // levels * kGridTiltBins
};

// SPEC §10's fields and levels. With tone false only the core's histograms are made.
GridProducts gridLevels(const Mesh& mesh, const std::vector<uint32_t>& cell_of,
                        const std::vector<float>& vertex_normals, const BakeParams& params,
                        bool tone, const ProgressCallback& progress) {
  const HeightGrid& g = mesh.grid;
  const uint32_t w = g.columns;
  const uint32_t vertex_count = mesh.vertexCount();
  const std::vector<double> sigma = gridLevelSigmas(g, params.hierarchy);
  const uint32_t levels = uint32_t(sigma.size());
  const Squares square = squaresOf(mesh, vertexAt(mesh, cell_of));

  GridProducts out;
  if (tone) out.shading.resize(levels);
  out.tilt_counts.assign(size_t(levels) * kGridTiltBins, 0);
  const std::vector<uint32_t> last_use = fieldLastUse(levels, params.adaptive);
  std::vector<std::vector<int16_t>> kept(levels + 1);
  std::vector<float> scratch;
  Tilts tilt;
  std::vector<double> acc;
  for (uint32_t l = 0; l < levels; ++l) {
    if (progress)
      progress("normal field " + std::to_string(l + 1) + " of " + std::to_string(levels),
               float(l) / float(levels));
    std::vector<int16_t> field =
        fieldOf(mesh, cell_of, square, sigma[l], vertex_normals, scratch, acc);

    const uint32_t d = detailField(l, params.adaptive);
    const uint64_t shadowed =
        d == 0 ? levelTilts(field.data(), vertex_normals.data(), vertex_count, params, tilt)
               : levelTilts(field.data(), kept[d].data(), vertex_count, params, tilt);
    uint64_t* counts = out.tilt_counts.data() + size_t(l) * kGridTiltBins;
    for (uint32_t v = 0; v < vertex_count; ++v)
      if (inCore(g, cell_of[v] % w, cell_of[v] / w)) ++counts[tiltBin(std::fabs(tilt[v]))];
    if (tone) {
      const double gain = params.grid_gains.empty() ? histogramGain(counts, l, levels, params)
                                                    : double(params.grid_gains[l]);
      out.shading[l] = toneLevel(l, gain, tilt, params);
      out.shading[l].shadow_fraction = float(double(shadowed) / double(vertex_count));
    }
    for (uint32_t k = 1; k <= l + 1; ++k)
      if (last_use[k] <= l) kept[k] = std::vector<int16_t>();
    if (last_use[l + 1] > l) kept[l + 1] = std::move(field);
  }
  return out;
}

// The blocks (block x block cells of the whole raster) of the window as weight parts (SPEC
// §8.4's magnification form): every face in the block of its square's first cell; core_only:
// the core's squares alone.
WeightParts blockParts(const Mesh& mesh, const std::vector<uint32_t>& cell_of,
                       const std::vector<double>& sigma, bool core_only, uint32_t block) {
  const HeightGrid& g = mesh.grid;
  const uint32_t bx0 = g.col0 / block, by0 = g.row0 / block;
  const uint32_t bw = (g.col0 + g.columns - 1) / block - bx0 + 1;
  const uint32_t bh = (g.row0 + g.rows - 1) / block - by0 + 1;
  struct Sum {
    glm::dvec3 weighted_centroid{0.0}, vector_area{0.0};
    double area = 0.0;
    uint32_t faces = 0;
  };
  std::vector<Sum> sums(size_t(bw) * bh);
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
    uint32_t c = ~0u, r = ~0u;
    glm::dvec3 p[3];
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh.indices[3 * size_t(f) + k];
      c = std::min(c, cell_of[v] % g.columns);
      r = std::min(r, cell_of[v] / g.columns);
      p[k] = glm::dvec3(mesh.position(v));
    }
    if (core_only && !inCore(g, c, r)) continue;
    Sum& s = sums[size_t((g.row0 + r) / block - by0) * bw + ((g.col0 + c) / block - bx0)];
    const glm::dvec3 va = 0.5 * glm::cross(p[1] - p[0], p[2] - p[0]);
    const double a = glm::length(va);
    s.weighted_centroid += a * (p[0] + p[1] + p[2]) / 3.0;
    s.vector_area += va;
    s.area += a;
    ++s.faces;
  }
  WeightParts parts;
  parts.level_count = uint32_t(sigma.size());
  for (double s : sigma) parts.level_area.push_back(float(kPi * s * s));
  for (const Sum& s : sums) {
    if (s.faces == 0) continue;
    const glm::dvec3 c = s.area > 0.0 ? s.weighted_centroid / s.area : glm::dvec3(0.0);
    for (int k = 0; k < 3; ++k) {
      parts.centroid.push_back(float(c[k]));
      parts.vector_area.push_back(float(s.vector_area[k]));
    }
    parts.area.push_back(float(s.area));
    parts.face_count.push_back(s.faces);
  }
  return parts;
}

// What gridNormalField and summariseGridCore start from: every vertex's cell and SPEC §1's
// vertex normals. std::invalid_argument (`who`: ...) for a mesh without a grid or off it.
struct GridInputs {
  std::vector<uint32_t> cell_of;
  std::vector<float> normals;
};

GridInputs gridInputs(const Mesh& mesh, const char* who) {
  if (!mesh.grid.present())
    throw std::invalid_argument(std::string(who) + ": the mesh is not a DEM's height field");
  GridInputs in;
  in.cell_of = vertexCells(mesh);
  if (in.cell_of.empty())
    throw std::invalid_argument(std::string(who) +
                                ": the mesh's vertices are not its grid's cells");
  double area = 0.0;
  in.normals = gridVertexNormals(mesh, area);
  if (in.normals.empty())
    in.normals = computeGeometry(mesh, buildFaceAdjacency(mesh)).vertex_normals;
  return in;
}

}  // namespace

std::vector<double> gridLevelSigmas(const HeightGrid& grid, const HierarchyParams& params) {
  const double cell = std::sqrt(std::fabs(grid.step_x * grid.step_y));
  const double area = double(grid.whole_columns) * double(grid.whole_rows) * cell * cell;
  std::vector<double> sigma;
  for (uint32_t l = 0; l < std::max(params.levels, 1u); ++l) {
    const double s = kGridSigma1 * cell * std::ldexp(1.0, int(l));
    sigma.push_back(s);
    if (area / (kPi * s * s) <= double(params.span_top_patches)) break;
  }
  return sigma;
}

uint32_t gridOverlapCells(const HeightGrid& grid, const HierarchyParams& params) {
  int support = 0;
  for (double s : gridLevelSigmas(grid, params)) {
    support = std::max(support, kernelFor(s / std::fabs(grid.step_x)).support());
    support = std::max(support, kernelFor(s / std::fabs(grid.step_y)).support());
  }
  // The square's own cell and the vertex's four squares; the view light's smoothed normals
  // (kViewLightSmoothingPasses rings) read less far.
  return uint32_t(std::max<int>(support, int(kViewLightSmoothingPasses)) + 2);
}

std::vector<float> gridGains(const std::vector<uint64_t>& tilt_counts, uint32_t levels,
                             const BakeParams& params) {
  if (tilt_counts.size() != size_t(levels) * kGridTiltBins)
    throw std::invalid_argument("gridGains: the histogram is not one of that many levels");
  std::vector<float> gains(levels);
  for (uint32_t l = 0; l < levels; ++l)
    gains[l] =
        float(histogramGain(tilt_counts.data() + size_t(l) * kGridTiltBins, l, levels, params));
  return gains;
}

std::vector<float> gridNormalField(const Mesh& mesh, double sigma) {
  const GridInputs in = gridInputs(mesh, "gridNormalField");
  const std::vector<uint32_t>& cell_of = in.cell_of;
  const std::vector<float>& normals = in.normals;
  std::vector<float> scratch;
  std::vector<double> acc;
  const std::vector<int16_t> field = fieldOf(
      mesh, cell_of, squaresOf(mesh, vertexAt(mesh, cell_of)), sigma, normals, scratch, acc);
  std::vector<float> out(field.size());
  for (size_t i = 0; i < field.size(); ++i) out[i] = float(field[i]) / kFieldComponentScale;
  return out;
}

GridCore summariseGridCore(const Mesh& mesh, const BakeParams& params) {
  validateBakeParams(params);
  mesh.validate();
  const GridInputs in = gridInputs(mesh, "summariseGridCore");
  const std::vector<uint32_t>& cell_of = in.cell_of;
  const std::vector<float>& normals = in.normals;
  const std::vector<double> sigma = gridLevelSigmas(mesh.grid, params.hierarchy);
  GridCore core;
  core.level_count = uint32_t(sigma.size());
  core.tilt_counts = gridLevels(mesh, cell_of, normals, params, false, {}).tilt_counts;
  core.parts = blockParts(mesh, cell_of, sigma, true, kCoreBlock);
  for (float a : core.parts.area) core.face_area += a;
  for (uint32_t n : core.parts.face_count) core.face_count += n;
  return core;
}

void GridCore::merge(const GridCore& other) {
  if (face_count == 0 && level_count == 0) {
    *this = other;
    return;
  }
  if (other.level_count != level_count)
    throw std::invalid_argument("GridCore::merge: tiles of different level counts");
  for (size_t i = 0; i < tilt_counts.size(); ++i) tilt_counts[i] += other.tilt_counts[i];
  const auto append = [](auto& to, const auto& from) {
    to.insert(to.end(), from.begin(), from.end());
  };
  append(parts.centroid, other.parts.centroid);
  append(parts.vector_area, other.parts.vector_area);
  append(parts.area, other.parts.area);
  append(parts.face_count, other.parts.face_count);
  face_area += other.face_area;
  face_count += other.face_count;
}

bool bakeOnGrid(const Mesh& mesh, const BakeParams& params, Bake& bake, BakeTimings& t,
                const BakeProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  auto lap = start;
  const auto next = [&] {
    const double s = seconds(lap);
    lap = std::chrono::steady_clock::now();
    return s;
  };
  const std::vector<uint32_t> cell_of = vertexCells(mesh);
  if (cell_of.empty()) return false;
  const std::vector<double> sigma = gridLevelSigmas(mesh.grid, params.hierarchy);
  if (!params.grid_gains.empty() && params.grid_gains.size() != sigma.size())
    throw Error("bake parameters: grid_gains holds " + std::to_string(params.grid_gains.size()) +
                " gains for a DEM of " + std::to_string(sigma.size()) + " levels");
  const auto report = [&](const std::string& stage, float done) {
    if (progress) progress(stage, done);
  };
  report("geometry", 0.0f);
  double area = 0.0;
  Geometry geometry;
  geometry.vertex_normals = gridVertexNormals(mesh, area);
  if (geometry.vertex_normals.empty()) {
    // A degenerate face (a DEM has none): SPEC §1's rule needs the adjacency.
    report("adjacency", 0.0f);
    const FaceAdjacency adjacency = buildFaceAdjacency(mesh);
    t.adjacency = next();
    geometry = computeGeometry(mesh, adjacency);
    area = 0.0;
    for (float a : geometry.face_areas) area += a;
    geometry.face_normals = std::vector<float>();
    geometry.face_areas = std::vector<float>();
    geometry.degenerate = std::vector<uint8_t>();
  }
  t.geometry = next();
  bake.mean_face_area = float(area / double(mesh.faceCount()));
  bake.weight_parts = blockParts(mesh, cell_of, sigma, false, kBlock);
  t.hierarchy = next();
  report("shading", 0.15f);
  const auto field_report = [&](const std::string& stage, float done) {
    report("shading: " + stage, 0.15f + 0.8f * done);
  };
  bake.shading = gridLevels(mesh, cell_of, geometry.vertex_normals, params, true,
                            progress ? ProgressCallback(field_report) : ProgressCallback())
                     .shading;
  t.shading = next();
  report("summaries", 0.95f);
  // A level of a grid bake is a disc of pi sigma^2: as many "patches" as such discs cover the
  // surface, each of that many faces (aer info's table).
  for (double s : sigma) {
    const double level_area = kPi * s * s;
    LevelSummary summary;
    summary.patch_count = uint32_t(std::max(1.0, std::round(area / level_area)));
    summary.dominant_count = summary.patch_count;
    summary.dominant_min = summary.dominant_max =
        uint32_t(std::max(1.0, std::round(level_area / bake.mean_face_area)));
    bake.summary.push_back(summary);
  }
  bake.params = params;
  bake.params.grid_gains.clear();
  bake.source_hash = hashMesh(mesh);
  bake.sphere = boundingSphere(mesh);
  bake.vertex_normals = std::move(geometry.vertex_normals);
  t.total = seconds(start);
  return true;
}

}  // namespace aer
