// SPEC §11: sampling a mesh's appearance on the CPU (appearance.hpp).
#include "aer/appearance.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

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

void sampleTexture(const Texture& texture, float u, float v, float rgb[3]) {
  // Texel centres at (i + 0.5) / n, as GL's linear filter places them.
  const double x = double(u) * texture.width - 0.5, y = double(v) * texture.height - 0.5;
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
