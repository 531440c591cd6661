// SPEC §11: sampling a mesh's appearance on the CPU (appearance.hpp).
#include "aer/appearance.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <vector>

#include "aer/error.hpp"
#include "aer/mesh.hpp"

namespace aer {

namespace {

// A texel index along one axis of n texels, for a texel coordinate i (any integer).
uint32_t wrapIndex(int64_t i, uint32_t n, TextureWrap wrap) {
  const int64_t size = int64_t(n);
  switch (wrap) {
    case TextureWrap::kClampToEdge:
      return uint32_t(std::clamp<int64_t>(i, 0, size - 1));
    case TextureWrap::kMirroredRepeat: {
      const int64_t period = 2 * size;
      int64_t m = ((i % period) + period) % period;
      return uint32_t(m < size ? m : period - 1 - m);
    }
    case TextureWrap::kRepeat:
      break;
  }
  return uint32_t(((i % size) + size) % size);
}

}  // namespace

DrawSplit splitForDrawing(const Mesh& mesh) {
  const Appearance& a = mesh.appearance;
  const uint32_t faces = mesh.faceCount(), vertices = mesh.vertexCount();
  const size_t corners = size_t(3) * faces;
  const bool coloured = !a.corner_colors.empty(), textured = a.textured();
  DrawSplit out;
  // The variants of a vertex are chained from first[v], so a vertex without seams costs one
  // comparison; made_from: the corner each draw vertex was made from.
  std::vector<uint32_t> first(vertices, kInvalid), next, made_from;
  std::vector<uint32_t> corner_vertex(corners);
  auto same = [&](size_t c, uint32_t d) {
    const size_t e = made_from[d];
    if (coloured && std::memcmp(&a.corner_colors[4 * c], &a.corner_colors[4 * e], 4) != 0)
      return false;
    return !textured || (std::bit_cast<uint32_t>(a.corner_uvs[2 * c]) ==
                             std::bit_cast<uint32_t>(a.corner_uvs[2 * e]) &&
                         std::bit_cast<uint32_t>(a.corner_uvs[2 * c + 1]) ==
                             std::bit_cast<uint32_t>(a.corner_uvs[2 * e + 1]));
  };
  for (size_t c = 0; c < corners; ++c) {
    const uint32_t v = mesh.indices[c];
    uint32_t d = first[v];
    while (d != kInvalid && !same(c, d)) d = next[d];
    if (d == kInvalid) {
      if (out.source.size() >= size_t(kInvalid) - 1)
        throw Error("mesh too large to draw its colours (vertex ids overflow)");
      d = static_cast<uint32_t>(out.source.size());
      out.source.push_back(v);
      made_from.push_back(uint32_t(c));
      next.push_back(first[v]);
      first[v] = d;
    }
    corner_vertex[c] = d;
  }
  const size_t n = out.source.size();
  out.colors.assign(4 * n, 255);
  if (textured) out.uvs.resize(2 * n);
  for (size_t d = 0; d < n; ++d) {
    if (coloured) std::memcpy(&out.colors[4 * d], &a.corner_colors[4 * size_t(made_from[d])], 4);
    if (textured)
      std::memcpy(&out.uvs[2 * d], &a.corner_uvs[2 * size_t(made_from[d])], 2 * sizeof(float));
  }
  // Counting sort of the faces by texture; untextured faces last.
  const size_t groups = a.textures.size() + 1;
  auto groupOf = [&](uint32_t f) {
    const uint16_t t = textured ? a.face_texture[f] : kNoTexture;
    return t == kNoTexture ? groups - 1 : size_t(t);
  };
  std::vector<size_t> start(groups + 1, 0);
  for (uint32_t f = 0; f < faces; ++f) ++start[groupOf(f) + 1];
  for (size_t g = 0; g < groups; ++g) start[g + 1] += start[g];
  out.indices.resize(corners);
  std::vector<size_t> at(start.begin(), start.end() - 1);
  for (uint32_t f = 0; f < faces; ++f) {
    const size_t slot = 3 * at[groupOf(f)]++;
    for (int k = 0; k < 3; ++k) out.indices[slot + k] = corner_vertex[3 * size_t(f) + k];
  }
  for (size_t g = 0; g < groups; ++g)
    if (start[g + 1] > start[g])
      out.groups.push_back(
          {start[g], start[g + 1] - start[g], g + 1 == groups ? kNoTexture : uint16_t(g)});
  return out;
}

// A coordinate brought into one period of its wrap mode (repeat 1, mirrored repeat 2; clamped
// otherwise), so that texel indices stay small whatever the file's UVs; the same texel.
static double reduced(double t, TextureWrap wrap) {
  if (!std::isfinite(t)) return 0.0;
  if (wrap == TextureWrap::kClampToEdge) return std::clamp(t, 0.0, 1.0);
  const double period = wrap == TextureWrap::kMirroredRepeat ? 2.0 : 1.0;
  return t - period * std::floor(t / period);
}

void sampleTexture(const Texture& texture, float u, float v, float rgb[3]) {
  // Texel centres at (i + 0.5) / n, as GL's linear filter places them.
  const double x = reduced(u, texture.wrap_s) * texture.width - 0.5,
               y = reduced(v, texture.wrap_t) * texture.height - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const double tx = x - fx, ty = y - fy;
  const int64_t ix = int64_t(fx), iy = int64_t(fy);
  rgb[0] = rgb[1] = rgb[2] = 0.0f;
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const uint32_t cx = wrapIndex(ix + dx, texture.width, texture.wrap_s);
      const uint32_t cy = wrapIndex(iy + dy, texture.height, texture.wrap_t);
      const double w = (dx ? tx : 1.0 - tx) * (dy ? ty : 1.0 - ty);
      const uint8_t* p = texture.rgba.data() + 4 * (size_t(cy) * texture.width + cx);
      for (int k = 0; k < 3; ++k) rgb[k] += float(w * p[k]);
    }
}

std::vector<uint8_t> appearanceColours(const Mesh& mesh, bool per_vertex) {
  const Appearance& a = mesh.appearance;
  const size_t faces = mesh.faceCount();
  const size_t count = per_vertex ? mesh.vertexCount() : faces;
  std::vector<uint8_t> out(3 * count, 255);
  if (a.empty()) return out;
  std::vector<float> sum(3 * count, 0.0f);
  std::vector<uint32_t> corners(count, 0);
  for (size_t c = 0; c < 3 * faces; ++c) {
    const size_t f = c / 3;
    float colour[3] = {255.0f, 255.0f, 255.0f};
    if (!a.corner_colors.empty())
      for (int k = 0; k < 3; ++k) colour[k] = a.corner_colors[4 * c + k];
    if (a.textured() && a.face_texture[f] != kNoTexture) {
      float texel[3];
      sampleTexture(a.textures[a.face_texture[f]], a.corner_uvs[2 * c], a.corner_uvs[2 * c + 1],
                    texel);
      for (int k = 0; k < 3; ++k) colour[k] *= texel[k] / 255.0f;
    }
    const size_t at = per_vertex ? mesh.indices[c] : f;
    for (int k = 0; k < 3; ++k) sum[3 * at + k] += colour[k];
    ++corners[at];
  }
  for (size_t i = 0; i < count; ++i)
    if (corners[i] > 0)
      for (int k = 0; k < 3; ++k)
        out[3 * i + k] =
            uint8_t(std::lround(std::clamp(sum[3 * i + k] / corners[i], 0.0f, 255.0f)));
  return out;
}

}  // namespace aer
