// Image filtering and PNG / JPEG output. stb_image_write's implementation lives in this file only,
// with static linkage, so nothing else in the program can clash with it.
#include "aer/image.hpp"

#include <cassert>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb/stb_image_write.h>

#include "aer/error.hpp"
#include "aer/io.hpp"

namespace aer {

Image downsampleBox(const Image& image, uint32_t factor) {
  assert(factor > 0 && image.width % factor == 0 && image.height % factor == 0);
  if (factor == 1) return image;
  Image out;
  out.width = image.width / factor;
  out.height = image.height / factor;
  out.rgba.resize(size_t(4) * out.width * out.height);
  const uint32_t n = factor * factor;
  for (uint32_t y = 0; y < out.height; ++y) {
    for (uint32_t x = 0; x < out.width; ++x) {
      uint32_t sum[4] = {0, 0, 0, 0};
      for (uint32_t dy = 0; dy < factor; ++dy) {
        const uint8_t* row = image.pixel(x * factor, y * factor + dy);
        for (uint32_t dx = 0; dx < factor; ++dx)
          for (int c = 0; c < 4; ++c) sum[c] += row[4 * dx + c];
      }
      uint8_t* o = out.rgba.data() + 4 * (size_t(y) * out.width + x);
      for (int c = 0; c < 4; ++c) o[c] = static_cast<uint8_t>((sum[c] + n / 2) / n);
    }
  }
  return out;
}

namespace {
void appendBytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<uint8_t>*>(context);
  const auto* bytes = static_cast<const uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}
}  // namespace

std::vector<uint8_t> encodePng(const Image& image) {
  if (image.width == 0 || image.height == 0 ||
      image.rgba.size() != size_t(4) * image.width * image.height) {
    throw Error("cannot encode PNG: empty or inconsistent image");
  }
  std::vector<uint8_t> out;
  const int ok = stbi_write_png_to_func(appendBytes, &out, int(image.width), int(image.height), 4,
                                        image.rgba.data(), int(4 * image.width));
  if (!ok)
    throw Error("cannot encode PNG (" + std::to_string(image.width) + "x" +
                std::to_string(image.height) + ")");
  return out;
}

void writePng(const std::string& path, const Image& image) {
  const std::vector<uint8_t> bytes = encodePng(image);
  writeFileAtomic(path, bytes.data(), bytes.size());
}

ImageFormat imageFormatFor(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".png") return ImageFormat::kPng;
  if (ext == ".jpg" || ext == ".jpeg") return ImageFormat::kJpeg;
  throw Error(path + ": aer writes images as PNG (.png) or JPEG (.jpg, .jpeg), not " +
              (ext.empty() ? std::string("a name without an extension") : "'" + ext + "'"));
}

std::vector<uint8_t> encodeJpeg(const Image& image, int quality) {
  if (image.width == 0 || image.height == 0 ||
      image.rgba.size() != size_t(4) * image.width * image.height) {
    throw Error("cannot encode JPEG: empty or inconsistent image");
  }
  // stb's JPEG writer takes RGB or grey; drop the alpha.
  std::vector<uint8_t> rgb(size_t(3) * image.width * image.height);
  for (size_t i = 0, n = size_t(image.width) * image.height; i < n; ++i)
    for (int c = 0; c < 3; ++c) rgb[3 * i + c] = image.rgba[4 * i + c];
  std::vector<uint8_t> out;
  const int ok = stbi_write_jpg_to_func(appendBytes, &out, int(image.width), int(image.height), 3,
                                        rgb.data(), quality);
  if (!ok)
    throw Error("cannot encode JPEG (" + std::to_string(image.width) + "x" +
                std::to_string(image.height) + ")");
  return out;
}

void writeImage(const std::string& path, const Image& image) {
  const std::vector<uint8_t> bytes =
      imageFormatFor(path) == ImageFormat::kJpeg ? encodeJpeg(image) : encodePng(image);
  writeFileAtomic(path, bytes.data(), bytes.size());
}

}  // namespace aer
