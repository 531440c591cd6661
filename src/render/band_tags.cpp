// Band tags for any height field (evaluate.hpp heightBandTags, SPEC §9): the height rasterised
// over the ground plane, differences of Gaussians per band, their local RMS, and each face's class
// at its centroid.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <string>
#include <vector>

#include "aer/baselines.hpp"
#include "aer/error.hpp"
#include "aer/evaluate.hpp"

namespace aer {

namespace {

// A raster of values and weights (1 where a triangle covered the cell): normalised convolution
// keeps uncovered cells out of every blur.
struct Raster {
  uint32_t w = 0, h = 0;
  std::vector<float> value, weight;
};

// One box pass of radius r along rows (dx = 1) or columns, clipped at the borders.
void boxPass(std::vector<float>& a, uint32_t w, uint32_t h, uint32_t r, bool rows,
             std::vector<float>& line, std::vector<double>& prefix) {
  const uint32_t n = rows ? w : h, lines = rows ? h : w;
  line.resize(n);
  prefix.resize(n + 1);
  for (uint32_t k = 0; k < lines; ++k) {
    auto at = [&](uint32_t i) -> float& {
      return rows ? a[size_t(k) * w + i] : a[size_t(i) * w + k];
    };
    prefix[0] = 0.0;
    for (uint32_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + double(at(i));
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t lo = i > r ? i - r : 0, hi = std::min(n, i + r + 1);
      line[i] = float((prefix[hi] - prefix[lo]) / double(2 * r + 1));
    }
    for (uint32_t i = 0; i < n; ++i) at(i) = line[i];
  }
}

// A Gaussian of standard deviation sigma (cells): below 3 cells a sampled kernel of radius
// ceil(3 sigma), above it three box passes each way (Wells 1986: box radius r with 3 passes has
// variance ((2r + 1)^2 - 1) / 4), whose cost does not grow with sigma.
void gaussian(std::vector<float>& a, uint32_t w, uint32_t h, double sigma) {
  if (!(sigma > 0.0)) return;
  if (sigma < 3.0) {
    const int radius = int(std::ceil(3.0 * sigma));
    std::vector<double> kernel(size_t(2 * radius + 1));
    for (int i = -radius; i <= radius; ++i)
      kernel[size_t(i + radius)] = std::exp(-double(i * i) / (2.0 * sigma * sigma));
    std::vector<float> out(a.size());
    for (int pass = 0; pass < 2; ++pass) {
      const bool rows = pass == 0;
      const int n = int(rows ? w : h), lines = int(rows ? h : w);
      for (int k = 0; k < lines; ++k)
        for (int i = 0; i < n; ++i) {
          double sum = 0.0, weight = 0.0;
          for (int d = -radius; d <= radius; ++d) {
            const int q = i + d;
            if (q < 0 || q >= n) continue;
            const size_t at = rows ? size_t(k) * w + size_t(q) : size_t(q) * w + size_t(k);
            sum += kernel[size_t(d + radius)] * double(a[at]);
            weight += kernel[size_t(d + radius)];
          }
          out[rows ? size_t(k) * w + size_t(i) : size_t(i) * w + size_t(k)] = float(sum / weight);
        }
      a.swap(out);
    }
    return;
  }
  const double side = std::sqrt(4.0 * sigma * sigma + 1.0);
  const uint32_t r = static_cast<uint32_t>(std::round((side - 1.0) / 2.0));
  std::vector<float> line;
  std::vector<double> prefix;
  for (int pass = 0; pass < 3; ++pass) {
    boxPass(a, w, h, r, true, line, prefix);
    boxPass(a, w, h, r, false, line, prefix);
  }
}

// The normalised blur of the raster's values: sum(G v m) / sum(G m) on covered cells.
std::vector<float> blurred(const Raster& r, const std::vector<float>& v, double sigma) {
  std::vector<float> num(v.size()), den = r.weight;
  for (size_t i = 0; i < v.size(); ++i) num[i] = v[i] * r.weight[i];
  gaussian(num, r.w, r.h, sigma);
  gaussian(den, r.w, r.h, sigma);
  for (size_t i = 0; i < v.size(); ++i) num[i] = den[i] > 1e-6f ? num[i] / den[i] : 0.0f;
  return num;
}

float medianEdge(const Mesh& mesh) {
  std::vector<float> edges;
  edges.reserve(mesh.indices.size());
  for (uint32_t f = 0; f < mesh.faceCount(); ++f)
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 a = mesh.position(mesh.indices[3 * size_t(f) + k]),
                      b = mesh.position(mesh.indices[3 * size_t(f) + (k + 1) % 3]);
      const float d = glm::distance(a, b);
      if (d > 0.0f && std::isfinite(d)) edges.push_back(d);
    }
  if (edges.empty()) return 0.0f;
  std::nth_element(edges.begin(), edges.begin() + long(edges.size() / 2), edges.end());
  return edges[edges.size() / 2];
}

}  // namespace

std::array<float, 3> defaultBandWidths(const Mesh& mesh) {
  const float e = medianEdge(mesh);
  return {2.0f * e, 10.0f * e, 50.0f * e};
}

bool isHeightField(const Mesh& mesh, glm::vec3 up) {
  if (mesh.faceCount() == 0) return false;
  up = glm::normalize(up);
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
    const glm::vec3 a = mesh.position(mesh.indices[3 * size_t(f)]),
                    b = mesh.position(mesh.indices[3 * size_t(f) + 1]),
                    c = mesh.position(mesh.indices[3 * size_t(f) + 2]);
    const glm::vec3 n = glm::cross(b - a, c - a);
    if (glm::dot(n, n) > 0.0f && !(glm::dot(n, up) > 0.0f)) return false;
  }
  return true;
}

std::vector<uint8_t> heightBandTags(const Mesh& mesh, glm::vec3 up,
                                    const std::array<float, 3>& widths) {
  for (int k = 0; k < 3; ++k)
    if (!(widths[k] > 0.0f) || !std::isfinite(widths[k]) || (k > 0 && !(widths[k] > widths[k - 1])))
      throw Error("band widths must be positive and increasing");
  const uint32_t faces = mesh.faceCount();
  if (faces == 0) throw Error("band tags: the mesh has no faces");
  const GroundFrame frame = groundFrame(up);
  // Ground coordinates and height of every vertex.
  const uint32_t vertices = mesh.vertexCount();
  std::vector<float> gx(vertices), gy(vertices), gz(vertices);
  float x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (uint32_t v = 0; v < vertices; ++v) {
    const glm::vec3 p = mesh.position(v);
    gx[v] = glm::dot(p, frame.east);
    gy[v] = glm::dot(p, frame.north);
    gz[v] = glm::dot(p, frame.up);
    x0 = std::min(x0, gx[v]), x1 = std::max(x1, gx[v]);
    y0 = std::min(y0, gy[v]), y1 = std::max(y1, gy[v]);
  }
  double cell = medianEdge(mesh);
  if (!(cell > 0.0)) cell = std::max(double(x1 - x0), double(y1 - y0)) / 256.0;
  if (!(cell > 0.0)) cell = 1.0;
  constexpr double kMaxCells = 16.0 * 1024 * 1024;
  const double extent_cells = (double(x1 - x0) / cell + 1.0) * (double(y1 - y0) / cell + 1.0);
  if (extent_cells > kMaxCells) cell *= std::sqrt(extent_cells / kMaxCells);
  Raster r;
  r.w = static_cast<uint32_t>(std::floor(double(x1 - x0) / cell)) + 1;
  r.h = static_cast<uint32_t>(std::floor(double(y1 - y0) / cell)) + 1;
  r.value.assign(size_t(r.w) * r.h, 0.0f);
  r.weight.assign(size_t(r.w) * r.h, 0.0f);
  // Cell (i, j) holds the ground point (x0 + (i + 0.5) cell, y0 + (j + 0.5) cell): each triangle
  // writes its interpolated height at the cell centres it covers.
  for (uint32_t f = 0; f < faces; ++f) {
    const uint32_t* idx = mesh.indices.data() + 3 * size_t(f);
    double px[3], py[3], pz[3];
    for (int k = 0; k < 3; ++k) {
      px[k] = (double(gx[idx[k]]) - x0) / cell - 0.5;
      py[k] = (double(gy[idx[k]]) - y0) / cell - 0.5;
      pz[k] = gz[idx[k]];
    }
    const double det = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
    if (!(std::abs(det) > 1e-12)) continue;
    const int i0 = std::max(0, int(std::ceil(std::min({px[0], px[1], px[2]}))));
    const int i1 = std::min(int(r.w) - 1, int(std::floor(std::max({px[0], px[1], px[2]}))));
    const int j0 = std::max(0, int(std::ceil(std::min({py[0], py[1], py[2]}))));
    const int j1 = std::min(int(r.h) - 1, int(std::floor(std::max({py[0], py[1], py[2]}))));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double b1 = ((i - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (j - py[0])) / det;
        const double b2 = ((px[1] - px[0]) * (j - py[0]) - (i - px[0]) * (py[1] - py[0])) / det;
        const double b0 = 1.0 - b1 - b2;
        if (b0 < -1e-9 || b1 < -1e-9 || b2 < -1e-9) continue;
        const size_t c = size_t(j) * r.w + size_t(i);
        r.value[c] = float(b0 * pz[0] + b1 * pz[1] + b2 * pz[2]);
        r.weight[c] = 1.0f;
      }
  }
  // Band energies, their local RMS, normalised by their own 80th percentile.
  const size_t cells = r.value.size();
  std::vector<std::vector<float>> energy(3);
  std::array<float, 3> threshold{};
  for (int k = 0; k < 3; ++k) {
    const double s = double(widths[k]) / cell;
    // The slope of the band, |grad (G(w / 6) - G(w / 3)) * z|: a difference of Gaussians of
    // the height (SPEC §9) taken as a gradient, so that features of equal slope give equal
    // energies in their own bands (on the height itself the taller, larger features leak into
    // every finer band and win it), and a feature's flanks count as much as its crest.
    const double sigma = s / 3.0;
    const std::vector<float> fine = blurred(r, r.value, s / 6.0),
                             coarse = blurred(r, r.value, sigma);
    std::vector<float> square(cells, 0.0f);
    for (uint32_t j = 1; j + 1 < r.h; ++j)
      for (uint32_t i = 1; i + 1 < r.w; ++i) {
        const size_t c = size_t(j) * r.w + i;
        if (r.weight[c - 1] == 0.0f || r.weight[c + 1] == 0.0f || r.weight[c - r.w] == 0.0f ||
            r.weight[c + r.w] == 0.0f)
          continue;
        const auto band = [&](size_t q) { return double(fine[q]) - double(coarse[q]); };
        const double slope_x = (band(c + 1) - band(c - 1)) / (2.0 * cell),
                     slope_y = (band(c + r.w) - band(c - r.w)) / (2.0 * cell);
        square[c] = float(slope_x * slope_x + slope_y * slope_y);
      }
    std::vector<float> rms = blurred(r, square, sigma);
    std::vector<float> covered;
    covered.reserve(cells);
    for (size_t c = 0; c < cells; ++c) {
      rms[c] = std::sqrt(std::max(rms[c], 0.0f));
      if (r.weight[c] > 0.0f) covered.push_back(rms[c]);
    }
    if (!covered.empty()) {
      const size_t at = std::min(covered.size() - 1, covered.size() * 8 / 10);
      std::nth_element(covered.begin(), covered.begin() + long(at), covered.end());
      threshold[size_t(k)] = covered[at];
    }
    energy[size_t(k)] = std::move(rms);
  }
  std::vector<uint8_t> tags(faces, uint8_t(Feature::kNone));
  for (uint32_t f = 0; f < faces; ++f) {
    const uint32_t* idx = mesh.indices.data() + 3 * size_t(f);
    const double x = (double(gx[idx[0]]) + gx[idx[1]] + gx[idx[2]]) / 3.0 - x0,
                 y = (double(gy[idx[0]]) + gy[idx[1]] + gy[idx[2]]) / 3.0 - y0;
    const uint32_t i = std::min(r.w - 1, uint32_t(std::max(0.0, std::floor(x / cell)))),
                   j = std::min(r.h - 1, uint32_t(std::max(0.0, std::floor(y / cell))));
    const size_t c = size_t(j) * r.w + i;
    // The largest energy over its band's 80th percentile, if that is at least 1.
    size_t best = 0;
    for (size_t k = 1; k < 3; ++k)
      if (energy[k][c] * threshold[best] > energy[best][c] * threshold[k]) best = k;
    if (energy[best][c] > 0.0f && energy[best][c] >= threshold[best]) tags[f] = uint8_t(best + 1);
  }
  return tags;
}

}  // namespace aer
