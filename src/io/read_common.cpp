// What every mesh reader shares (readers.hpp): the file checks that turn user mistakes into plain
// messages, and number parsing for the text formats.
#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "readers.hpp"

namespace aer::io {

// Turns the usual user mistakes into plain messages before a parser reports something cryptic.
uintmax_t checkReadableFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found) fail(path, "no such file");
  if (ec) fail(path, "cannot read: " + ec.message());
  if (status.type() == fs::file_type::directory) fail(path, "is a directory, not a mesh file");
  if (status.type() != fs::file_type::regular) fail(path, "not a regular file");
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) fail(path, std::string("cannot read: ") + std::strerror(errno));
  std::fclose(file);
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) fail(path, "cannot read: " + ec.message());
  if (size == 0) fail(path, "empty file");
  return size;
}

// Reads at most max_bytes from the start of the file (the whole file when max_bytes is larger).
std::string readPrefix(const std::string& path, size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot read: ") + std::strerror(errno));
  std::string bytes(max_bytes, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(max_bytes));
  bytes.resize(static_cast<size_t>(in.gcount()));
  if (in.bad()) fail(path, "cannot read: I/O error");
  return bytes;
}

std::string readWholeFile(const std::string& path, uintmax_t size) {
  if (size > std::numeric_limits<size_t>::max() / 2) fail(path, "file too large");
  std::string bytes = readPrefix(path, static_cast<size_t>(size));
  if (bytes.size() != size) fail(path, "cannot read: file changed while reading");
  return bytes;
}

// Numbers read as double from a file, printed the way the file most likely wrote them.
std::string formatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

bool parseInt(std::string_view token, int64_t& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size() && !token.empty();
}

// Accepts what printf writes, including "nan" and "inf", so those reach the non-finite check and
// get its message rather than a parse error.
bool parseDouble(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const char* const last = token.data() + token.size();
  const auto [end, ec] = std::from_chars(token.data(), last, value);
  if (token.empty() || end != last) return false;
  if (ec == std::errc::result_out_of_range) {
    // from_chars leaves the value unset; strtod gives +-HUGE_VAL for overflow, ~0 for underflow.
    value = std::strtod(std::string(token).c_str(), nullptr);
    return true;
  }
  return ec == std::errc();
}

// Converting a double beyond the float range is undefined behaviour; such a coordinate becomes
// infinite and so fails the non-finite check like any other.
float toFloat(double value) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (value > kMax) return std::numeric_limits<float>::infinity();
  if (value < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(value);
}

}  // namespace aer::io
