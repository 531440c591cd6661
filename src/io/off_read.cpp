// OFF (SPEC §1), a reader of our own.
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

namespace {

// Own reader because assimp's OFF loader replaces an out-of-range index by the last vertex and
// reads a short face line's missing indices from the next line, both silently; SPEC §1 wants
// such files refused with a clear message. Handles the text variants [ST][C][N]OFF: one vertex
// per line (extra columns such as colours or normals ignored), one face per line.

RawMesh readOff(const std::string& path, std::string_view bytes, const ProgressCallback& progress) {
  const uint64_t file_size = bytes.size();
  TextCursor cursor(bytes, true);
  std::string_view keyword = cursor.token(true);
  if (keyword.size() < 3 || keyword.substr(keyword.size() - 3) != "OFF") {
    fail(path, "not an OFF file (expected the OFF keyword)");
  }
  if (keyword.find_first_of("4n") != std::string_view::npos) {
    fail(path, "unsupported OFF variant '" + std::string(keyword) + "' (only 3-D is read)");
  }
  std::string_view token = cursor.token(true);
  if (token == "BINARY") fail(path, "binary OFF is not supported");

  int64_t vertex_count = 0;
  int64_t face_count = 0;
  if (!parseInt(token, vertex_count) || !parseInt(cursor.token(true), face_count) ||
      vertex_count < 0 || face_count < 0) {
    fail(path, "line " + std::to_string(cursor.line()) +
                   ": expected the vertex and face counts after OFF");
  }
  if (vertex_count >= kInvalid) fail(path, "too many vertices");
  cursor.skipLine();  // the edge count, unused

  RawMesh raw;
  // A vertex line has at least six bytes ("0 0 0\n"), which bounds what the header may reserve.
  raw.positions.reserve(3 * static_cast<size_t>(std::min<uint64_t>(vertex_count, file_size / 6)));
  const auto share = [&] {
    return kReadShare * (1.0f - float(cursor.remaining()) / float(bytes.size()));
  };
  for (int64_t v = 0; v < vertex_count; ++v) {
    if ((uint64_t(v) & kProgressMask) == kProgressMask) report(progress, "reading", share());
    for (int axis = 0; axis < 3; ++axis) {
      const std::string_view coordinate = cursor.token(axis == 0);
      double value = 0.0;
      if (coordinate.empty()) {
        // The first coordinate may be on any later line, the others must share its line.
        fail(path, axis == 0 ? "truncated: expected " + std::to_string(vertex_count) +
                                   " vertices, found " + std::to_string(v)
                             : "line " + std::to_string(cursor.line()) + ": vertex " +
                                   std::to_string(v) + " has fewer than three coordinates");
      }
      if (!parseDouble(coordinate, value)) {
        fail(path, "line " + std::to_string(cursor.line()) + ": '" + std::string(coordinate) +
                       "' is not a number");
      }
      raw.positions.push_back(toFloat(value));
    }
    cursor.skipLine();
  }

  std::vector<uint32_t> corners;  // reused by every face
  for (int64_t f = 0; f < face_count; ++f) {
    if ((uint64_t(f) & kProgressMask) == kProgressMask) report(progress, "reading", share());
    const std::string_view count_token = cursor.token(true);
    int64_t corner_count = 0;
    if (count_token.empty()) {
      fail(path, "truncated: expected " + std::to_string(face_count) + " faces, found " +
                     std::to_string(f));
    }
    if (!parseInt(count_token, corner_count) || corner_count < 0 ||
        corner_count > static_cast<int64_t>(bytes.size())) {
      fail(path, "line " + std::to_string(cursor.line()) + ": bad corner count '" +
                     std::string(count_token) + "'");
    }
    corners.clear();
    for (int64_t i = 0; i < corner_count; ++i) {
      const std::string_view index_token = cursor.token(false);
      int64_t index = 0;
      if (index_token.empty() || !parseInt(index_token, index)) {
        fail(path, "line " + std::to_string(cursor.line()) + ": face " + std::to_string(f) +
                       " should list " + std::to_string(corner_count) + " vertex indices");
      }
      if (index < 0 || index >= vertex_count) {
        fail(path, "face " + std::to_string(f) + " has vertex index " + std::to_string(index) +
                       " out of range (" + std::to_string(vertex_count) + " vertices)");
      }
      corners.push_back(static_cast<uint32_t>(index));
    }
    appendFan(raw, static_cast<uint32_t>(corner_count), [&](uint32_t i) { return corners[i]; });
    cursor.skipLine();  // optional face colour
  }
  return raw;
}

}  // namespace

RawMesh readOffBytes(const std::string& path, std::string_view bytes,
                     const ProgressCallback& progress) {
  return readOff(path, bytes, progress);
}

}  // namespace aer::io
