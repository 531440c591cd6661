// Image metrics of evaluate.hpp: per-class local contrast and the Laplacian noise figure, the
// numbers behind the paper's claims (§4, Figs. 8, 9; SPEC §7). Definitions in the header and in
// docs/evaluation.md. Box means come from summed-area tables (double precision, one table of
// I * support and one of support), so every window costs O(1) whatever its size.
#include "aer/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "aer/adjacency.hpp"
#include "aer/error.hpp"

namespace aer {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr uint8_t kBackground = 255;

// Summed-area table with a zero first row and column: (w + 1) x (h + 1).
struct Sat {
  uint32_t w = 0, h = 0;
  std::vector<double> s;
  double at(uint32_t x, uint32_t y) const { return s[size_t(y) * (w + 1) + x]; }
  // Sum over x in [x0, x1), y in [y0, y1).
  double box(uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1) const {
    return at(x1, y1) - at(x0, y1) - at(x1, y0) + at(x0, y0);
  }
};

template <class F>
Sat buildSat(uint32_t w, uint32_t h, F value) {
  Sat t;
  t.w = w;
  t.h = h;
  t.s.assign(size_t(w + 1) * (h + 1), 0.0);
  for (uint32_t y = 0; y < h; ++y) {
    double row = 0.0;
    for (uint32_t x = 0; x < w; ++x) {
      row += value(size_t(y) * w + x);
      t.s[size_t(y + 1) * (w + 1) + x + 1] = t.s[size_t(y) * (w + 1) + x + 1] + row;
    }
  }
  return t;
}

constexpr double kFar = 1e20;

// Exact squared Euclidean distance transform of one row or column (Felzenszwalb & Huttenlocher
// 2012): f holds 0 at the sites and kFar elsewhere on input, the squared distance to the nearest
// site on output.
void distanceTransform1d(std::vector<double>& f, std::vector<double>& d, std::vector<int>& v,
                         std::vector<double>& z) {
  const int n = static_cast<int>(f.size());
  d.resize(n);
  v.resize(n);
  z.resize(size_t(n) + 1);
  int k = 0;
  v[0] = 0;
  z[0] = -kFar;
  z[1] = kFar;
  for (int q = 1; q < n; ++q) {
    double sq = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * q - 2.0 * v[k]);
    while (sq <= z[k]) {
      --k;
      sq = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * q - 2.0 * v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = sq;
    z[k + 1] = kFar;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q] = double(q - v[k]) * (q - v[k]) + f[v[k]];
  }
  f.swap(d);
}

// In place over a width x height grid: columns, then rows.
void squaredDistanceTransform(std::vector<double>& grid, uint32_t width, uint32_t height) {
  std::vector<double> f, d, z;
  std::vector<int> v;
  f.resize(height);
  for (uint32_t x = 0; x < width; ++x) {
    for (uint32_t y = 0; y < height; ++y) f[y] = grid[size_t(y) * width + x];
    distanceTransform1d(f, d, v, z);
    for (uint32_t y = 0; y < height; ++y) grid[size_t(y) * width + x] = f[y];
  }
  f.resize(width);
  for (uint32_t y = 0; y < height; ++y) {
    for (uint32_t x = 0; x < width; ++x) f[x] = grid[size_t(y) * width + x];
    distanceTransform1d(f, d, v, z);
    for (uint32_t x = 0; x < width; ++x) grid[size_t(y) * width + x] = f[x];
  }
}

uint32_t windowFor(float diameter_px) {
  if (!(diameter_px > 0.0f)) return 0;
  // The odd number nearest D (of the two at distance 1 for an even D, the larger).
  const long half = long(std::floor(double(diameter_px) / 2.0));
  return static_cast<uint32_t>(std::max(3L, 2 * half + 1));
}

void checkSizes(const GreyImage& image, size_t mask_size, const char* what) {
  if (image.value.size() != size_t(image.width) * image.height || mask_size != image.value.size()) {
    throw std::invalid_argument(std::string("evaluate: ") + what +
                                " does not match the image size");
  }
}

}  // namespace

const char* featureClassName(uint32_t class_index) {
  static const char* const kNames[kFeatureClassCount] = {"small", "mid", "large"};
  return class_index < kFeatureClassCount ? kNames[class_index] : "?";
}

GreyImage greyImage(const Image& image, int channel) {
  GreyImage out;
  out.width = image.width;
  out.height = image.height;
  out.value.resize(size_t(image.width) * image.height);
  for (size_t i = 0; i < out.value.size(); ++i) {
    const uint8_t* p = image.rgba.data() + 4 * i;
    out.value[i] = channel >= 0 ? float(p[channel]) / 255.0f
                                : float(int(p[0]) + int(p[1]) + int(p[2])) / (3.0f * 255.0f);
  }
  return out;
}

std::vector<uint32_t> featureComponents(const Mesh& mesh, const FaceAdjacency& adjacency) {
  const uint32_t faces = mesh.faceCount();
  std::vector<uint32_t> component(faces, kInvalid);
  if (mesh.face_feature.size() != faces || adjacency.faceCount() != faces) return component;
  std::vector<uint32_t> stack;
  uint32_t next = 0;
  for (uint32_t seed = 0; seed < faces; ++seed) {
    const uint8_t c = mesh.face_feature[seed];
    if (c == 0 || component[seed] != kInvalid) continue;
    component[seed] = next;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const uint32_t f = stack.back();
      stack.pop_back();
      for (uint32_t g : adjacency.neighbours(f)) {
        if (component[g] == kInvalid && mesh.face_feature[g] == c) {
          component[g] = next;
          stack.push_back(g);
        }
      }
    }
    ++next;
  }
  return component;
}

EvalLayout evalLayout(std::span<const uint32_t> ids, uint32_t width, uint32_t height,
                      std::span<const uint8_t> face_feature,
                      std::span<const uint32_t> face_component) {
  const size_t n = size_t(width) * height;
  if (ids.size() != n)
    throw std::invalid_argument("evaluate: the ID image does not have width x height pixels");
  if (!face_component.empty() && face_component.size() != face_feature.size()) {
    throw std::invalid_argument("evaluate: face components and face features differ in size");
  }
  EvalLayout out;
  out.width = width;
  out.height = height;
  out.pixel_class.assign(n, kBackground);
  for (size_t i = 0; i < n; ++i) {
    if (ids[i] == 0) continue;
    const uint32_t f = ids[i] - 1;
    if (f >= face_feature.size()) {
      throw std::invalid_argument("evaluate: pixel shows face " + std::to_string(f) + " but only " +
                                  std::to_string(face_feature.size()) + " faces have feature tags");
    }
    const uint8_t c = face_feature[f];
    if (c > kFeatureClassCount)
      throw Error("evaluate: face " + std::to_string(f) + " has feature tag " + std::to_string(c));
    out.pixel_class[i] = c;
    ++out.covered_pixels;
  }
  auto covered = [&](long x, long y) {
    return x >= 0 && y >= 0 && x < long(width) && y < long(height) &&
           out.pixel_class[size_t(y) * width + x] != kBackground;
  };
  out.interior.assign(n, 0);
  out.plain.assign(n, 0);
  for (uint32_t y = 0; y < height; ++y) {
    for (uint32_t x = 0; x < width; ++x) {
      bool inside = covered(x, y);
      for (int dy = -1; dy <= 1 && inside; ++dy)
        for (int dx = -1; dx <= 1 && inside; ++dx) inside = covered(long(x) + dx, long(y) + dy);
      const size_t i = size_t(y) * width + x;
      out.interior[i] = inside;
    }
  }
  // The Laplacian's stencil must see interior pixels only: a supersampled image's pixels next to
  // the silhouette mix in the background although their centres are covered.
  auto plainAt = [&](uint32_t x, uint32_t y) {
    const size_t i = size_t(y) * width + x;
    return out.interior[i] && out.pixel_class[i] == 0;
  };
  for (uint32_t y = 1; y + 1 < height; ++y) {
    for (uint32_t x = 1; x + 1 < width; ++x) {
      if (plainAt(x, y) && plainAt(x - 1, y) && plainAt(x + 1, y) && plainAt(x, y - 1) &&
          plainAt(x, y + 1)) {
        out.plain[size_t(y) * width + x] = 1;
        ++out.plain_pixels;
      }
    }
  }

  // Components: a label per pixel, from the mesh's components or by 4-connected flood fill.
  std::vector<uint32_t> label(n, kInvalid);
  std::vector<uint8_t> label_class;  // per label: Feature 1..3
  if (!face_component.empty()) {
    uint32_t count = 0;
    for (uint32_t c : face_component)
      if (c != kInvalid) count = std::max(count, c + 1);
    label_class.assign(count, 0);
    for (size_t i = 0; i < n; ++i) {
      if (ids[i] == 0) continue;
      const uint32_t f = ids[i] - 1;
      if (face_component[f] == kInvalid || face_feature[f] == 0) continue;
      label[i] = face_component[f];
      label_class[label[i]] = face_feature[f];
    }
  } else {
    std::vector<size_t> stack;
    for (size_t seed = 0; seed < n; ++seed) {
      const uint8_t c = out.pixel_class[seed];
      if (label[seed] != kInvalid || c == 0 || c == kBackground) continue;
      const uint32_t id = static_cast<uint32_t>(label_class.size());
      label_class.push_back(c);
      label[seed] = id;
      stack.assign(1, seed);
      while (!stack.empty()) {
        const size_t i = stack.back();
        stack.pop_back();
        const long x = long(i % width), y = long(i / width);
        const long nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
        for (int k = 0; k < 4; ++k) {
          if (nx[k] < 0 || ny[k] < 0 || nx[k] >= long(width) || ny[k] >= long(height)) continue;
          const size_t j = size_t(ny[k]) * width + size_t(nx[k]);
          if (label[j] == kInvalid && out.pixel_class[j] == c) {
            label[j] = id;
            stack.push_back(j);
          }
        }
      }
    }
  }

  // Inscribed diameter of each component: 2 max_p e(p) + 1, e(p) the Euclidean distance from p
  // to the nearest boundary pixel (a pixel with a 4-neighbour of another label, or on the image
  // edge). The nearest pixel outside p's component lies beyond its own boundary, so e(p) + 1 is
  // p's distance to the outside: a disc or square of side s gives s, a band of width t gives t.
  std::vector<double> dist2(n);
  for (uint32_t y = 0; y < height; ++y) {
    for (uint32_t x = 0; x < width; ++x) {
      const size_t i = size_t(y) * width + x;
      const bool edge = x == 0 || y == 0 || x + 1 == width || y + 1 == height;
      const bool boundary = edge || label[i - 1] != label[i] || label[i + 1] != label[i] ||
                            label[i - width] != label[i] || label[i + width] != label[i];
      dist2[i] = boundary ? 0.0 : kFar;
    }
  }
  squaredDistanceTransform(dist2, width, height);
  const size_t labels = label_class.size();
  std::vector<double> max_dist2(labels, 0.0);
  std::vector<uint32_t> pixels(labels, 0);
  for (size_t i = 0; i < n; ++i) {
    if (label[i] == kInvalid) continue;
    max_dist2[label[i]] = std::max(max_dist2[label[i]], dist2[i]);
    ++pixels[label[i]];
  }
  for (uint32_t k = 0; k < kFeatureClassCount; ++k) {
    FeatureScale& s = out.scale[k];
    // (diameter, pixels) of every component of the class that shows.
    std::vector<std::pair<double, uint32_t>> shown;
    uint64_t total = 0;
    for (size_t c = 0; c < labels; ++c) {
      if (label_class[c] != k + 1 || pixels[c] == 0) continue;
      shown.push_back({2.0 * std::sqrt(max_dist2[c]) + 1.0, pixels[c]});
      total += pixels[c];
    }
    s.components = static_cast<uint32_t>(shown.size());
    if (!shown.empty()) {
      // Pixel-weighted median: the diameter of the component the middle pixel belongs to when
      // the class's pixels are ordered by their component's diameter.
      std::sort(shown.begin(), shown.end());
      uint64_t seen = 0;
      for (const auto& [d, p] : shown) {
        seen += p;
        if (2 * seen >= total) {
          s.diameter_px = static_cast<float>(d);
          break;
        }
      }
      s.window_px = windowFor(s.diameter_px);
    }
    for (size_t i = 0; i < n; ++i) s.mask_pixels += out.interior[i] && out.pixel_class[i] == k + 1;
  }
  return out;
}

ContrastValue localContrast(const GreyImage& image, std::span<const uint8_t> mask,
                            std::span<const uint8_t> support, uint32_t window_px) {
  checkSizes(image, mask.size(), "the mask");
  checkSizes(image, support.size(), "the support");
  if (window_px == 0 || window_px % 2 == 0)
    throw Error("evaluate: the window must be an odd number of pixels");
  const uint32_t w = image.width, h = image.height;
  ContrastValue out;
  double sum = 0.0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    sum += image.value[i];
    ++out.pixels;
  }
  if (out.pixels == 0) {
    out.contrast = out.rms = out.mean = kNaN;
    return out;
  }
  out.mean = sum / out.pixels;
  const Sat value =
      buildSat(w, h, [&](size_t i) { return support[i] ? double(image.value[i]) : 0.0; });
  const Sat count = buildSat(w, h, [&](size_t i) { return support[i] ? 1.0 : 0.0; });
  const uint32_t r = window_px / 2;
  double sq = 0.0;
  for (uint32_t y = 0; y < h; ++y) {
    const uint32_t y0 = y >= r ? y - r : 0, y1 = std::min(h, y + r + 1);
    for (uint32_t x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (!mask[i]) continue;
      const uint32_t x0 = x >= r ? x - r : 0, x1 = std::min(w, x + r + 1);
      const double k = count.box(x0, y0, x1, y1);
      // A mask pixel outside the support is its own mean's only sample when the box holds none.
      const double mu = k > 0.5 ? value.box(x0, y0, x1, y1) / k : double(image.value[i]);
      const double d = double(image.value[i]) - mu;
      sq += d * d;
    }
  }
  out.rms = std::sqrt(sq / out.pixels);
  out.contrast = out.mean > 0.0 ? out.rms / out.mean : kNaN;
  return out;
}

NoiseValue laplacianNoise(const GreyImage& image, std::span<const uint8_t> mask) {
  checkSizes(image, mask.size(), "the mask");
  const uint32_t w = image.width, h = image.height;
  NoiseValue out;
  double sum = 0.0, sq = 0.0;
  for (uint32_t y = 0; y < h; ++y) {
    for (uint32_t x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (!mask[i]) continue;
      if (x == 0 || y == 0 || x + 1 == w || y + 1 == h) {
        throw Error(
            "evaluate: a noise pixel lies on the image border (its Laplacian needs 4 neighbours)");
      }
      const float* v = image.value.data();
      const double l = 4.0 * v[i] - v[i - 1] - v[i + 1] - v[i - w] - v[i + w];
      sq += l * l;
      sum += v[i];
      ++out.pixels;
    }
  }
  if (out.pixels == 0) {
    out.noise = out.energy = out.mean = kNaN;
    return out;
  }
  out.mean = sum / out.pixels;
  out.energy = sq / out.pixels;
  out.noise = out.mean > 0.0 ? std::sqrt(out.energy) / out.mean : kNaN;
  return out;
}

ImageMetrics evaluateImage(const GreyImage& image, const EvalLayout& layout) {
  if (image.width != layout.width || image.height != layout.height) {
    throw Error("evaluate: the image and the ID image differ in size");
  }
  ImageMetrics out;
  const size_t n = size_t(layout.width) * layout.height;
  std::vector<uint8_t> support(n), mask(n);
  for (size_t i = 0; i < n; ++i) support[i] = layout.pixel_class[i] != kBackground;
  for (uint32_t k = 0; k < kFeatureClassCount; ++k) {
    for (size_t i = 0; i < n; ++i) mask[i] = layout.interior[i] && layout.pixel_class[i] == k + 1;
    const uint32_t window = layout.scale[k].window_px;
    if (window == 0) {
      out.contrast[k].contrast = out.contrast[k].rms = out.contrast[k].mean = kNaN;
      continue;
    }
    out.contrast[k] = localContrast(image, mask, support, window);
  }
  out.noise = laplacianNoise(image, layout.plain);
  return out;
}

std::vector<uint8_t> silhouetteMask(const Image& image, const uint8_t background_rgb[3]) {
  const size_t n = size_t(image.width) * image.height;
  std::vector<uint8_t> out(n);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* p = image.rgba.data() + 4 * i;
    out[i] = p[0] != background_rgb[0] || p[1] != background_rgb[1] || p[2] != background_rgb[2];
  }
  return out;
}

}  // namespace aer
