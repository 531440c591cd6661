// Base-colour textures (SPEC §11) through stb_image (stb_image_impl.cpp), and the rule for the
// files a model names.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

#include "readers.hpp"

#define STBI_NO_STDIO
#include <stb/stb_image.h>  // its implementation: stb_image_impl.cpp

namespace aer::io {

inline bool startsWith(std::string_view bytes, std::string_view magic) {
  return bytes.size() >= magic.size() && bytes.substr(0, magic.size()) == magic;
}

uint8_t colourByte(double unit_value) {
  // NaN (a file's "nan", a float colour's bits) is black: clamp would pass it through.
  if (!(unit_value > 0.0)) return 0;
  if (unit_value >= 1.0) return 255;
  return static_cast<uint8_t>(unit_value * 255.0 + 0.5);
}

uint8_t linearToSrgbByte(double linear) {
  const double c = std::clamp(linear, 0.0, 1.0);  // NaN passes: colourByte makes it 0
  return colourByte(c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055);
}

}  // namespace aer::io

namespace aer {

bool decodeTexture(std::string_view bytes, Texture& texture, std::string& why) {
  if (bytes.empty()) {
    why = "empty image";
    return false;
  }
  if (bytes.size() > size_t(INT32_MAX)) {
    why = "image file too large";
    return false;
  }
  int width = 0, height = 0, channels = 0;
  stbi_uc* pixels = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()),
                                          int(bytes.size()), &width, &height, &channels, 4);
  if (pixels == nullptr) {
    why = std::string("cannot decode the image (") + stbi_failure_reason() + ")";
    return false;
  }
  if (width <= 0 || height <= 0) {
    stbi_image_free(pixels);
    why = "the image is " + std::to_string(width) + "x" + std::to_string(height);
    return false;
  }
  texture.width = uint32_t(width);
  texture.height = uint32_t(height);
  texture.rgba.assign(pixels, pixels + size_t(4) * texture.width * texture.height);
  stbi_image_free(pixels);
  texture.encoded.clear();
  texture.mime.clear();
  if (io::startsWith(bytes, "\x89PNG\r\n\x1a\n")) texture.mime = "image/png";
  if (io::startsWith(bytes, "\xff\xd8\xff")) texture.mime = "image/jpeg";
  if (!texture.mime.empty()) texture.encoded.assign(bytes.begin(), bytes.end());
  return true;
}

}  // namespace aer

namespace aer::io {

namespace {
thread_local int t_no_files_beside = 0;
}  // namespace

NoFilesBeside::NoFilesBeside() {
  ++t_no_files_beside;
}
NoFilesBeside::~NoFilesBeside() {
  --t_no_files_beside;
}

bool resolveModelFile(const std::string& model_path, const std::string& written,
                      std::filesystem::path& found, std::string& why) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // A model read from memory (loadMeshFromMemory) has no folder: nothing beside it is read.
  if (t_no_files_beside > 0) {
    why = "'" + written + "': the model is not read from a file, so nothing beside it is";
    return false;
  }
  std::string name = written;
  std::replace(name.begin(), name.end(), '\\', '/');  // Windows exporters' separators
  const fs::path folder =
      fs::weakly_canonical(fs::absolute(fs::path(model_path)).parent_path(), ec);
  auto inside = [&](const fs::path& p) {
    std::error_code e;
    const fs::path resolved = fs::weakly_canonical(p, e);
    if (e) return false;
    auto f = folder.begin(), r = resolved.begin();
    for (; f != folder.end(); ++f, ++r)
      if (r == resolved.end() || *f != *r) return false;
    return true;
  };
  fs::path candidate = fs::path(name).is_absolute() ? fs::path(name) : folder / name;
  bool refused = false;
  if (fs::exists(candidate, ec) && !inside(candidate)) {
    refused = true;
    candidate.clear();
  }
  if (candidate.empty() || !fs::is_regular_file(candidate, ec)) {
    // The file name alone, in the model's folder.
    const fs::path alone = folder / fs::path(name).filename();
    if (!fs::path(name).filename().empty() && fs::is_regular_file(alone, ec) && inside(alone)) {
      candidate = alone;
    } else {
      why = "'" + written + "': " +
            (refused ? "outside the model's folder, not read" : "no such file beside the model");
      return false;
    }
  }
  found = candidate;
  return true;
}

bool readTextureFile(const std::string& model_path, const std::string& written, Texture& texture,
                     std::string& why) {
  namespace fs = std::filesystem;
  std::error_code ec;
  texture.name = written;
  fs::path candidate;
  if (!resolveModelFile(model_path, written, candidate, why)) {
    why = "texture " + why;
    return false;
  }
  const uintmax_t size = fs::file_size(candidate, ec);
  if (ec) {
    why = "texture '" + written + "': cannot read (" + ec.message() + ")";
    return false;
  }
  std::string bytes;
  try {
    bytes = readWholeFile(candidate.string(), size);
  } catch (const Error& e) {
    why = "texture '" + written + "': " + e.what();
    return false;
  }
  std::string decode_why;
  if (!decodeTexture(bytes, texture, decode_why)) {
    why = "texture '" + written + "': " + decode_why;
    return false;
  }
  return true;
}

}  // namespace aer::io
