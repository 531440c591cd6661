#pragma once
// 8-bit RGBA images and PNG output (stb_image_write). No OpenGL here.
// Errors (error.hpp): aer::Error from the writers and encoders ("<path>: <why>" for an unknown
// extension or a write that fails; an empty or inconsistent image); the pixel functions do not
// throw.
#include <cstdint>
#include <string>
#include <vector>

namespace aer {

// rgba holds 4 * width * height bytes, rows top first, channels R, G, B, A.
struct Image {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<uint8_t> rgba;

  const uint8_t* pixel(uint32_t x, uint32_t y) const {
    return rgba.data() + 4 * (size_t(y) * width + x);
  }
};

// Box filter by an integer factor: every output pixel is the rounded mean of factor x factor input
// pixels. The input's width and height must be multiples of factor.
Image downsampleBox(const Image& image, uint32_t factor);

// PNG bytes of the image (RGBA, 8 bits per channel). Throws aer::Error if encoding fails.
std::vector<uint8_t> encodePng(const Image& image);
// Encodes in memory, then writes atomically (io.hpp writeFileAtomic): no partial file on failure.
void writePng(const std::string& path, const Image& image);

// The image formats aer writes, named by the output's extension (case-insensitive): .png, or
// .jpg / .jpeg (baseline JPEG, quality 95, the alpha channel dropped).
enum class ImageFormat { kPng, kJpeg };
// Throws aer::Error "<path>: aer writes images as PNG (.png) or JPEG (.jpg, .jpeg), not '<ext>'"
// for any other extension (none included).
ImageFormat imageFormatFor(const std::string& path);
// JPEG bytes of the image. Throws aer::Error if encoding fails.
std::vector<uint8_t> encodeJpeg(const Image& image, int quality = 95);
// Writes the image in the format of the path's extension (imageFormatFor), atomically.
void writeImage(const std::string& path, const Image& image);

}  // namespace aer
