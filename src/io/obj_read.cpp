// OBJ (SPEC §1), a reader of our own.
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

// Own reader: assimp's OBJ loader takes milliseconds for a three-line file (it clears large
// buffers per load), gives every face corner a vertex of its own, and reports index errors
// without a line. Reads `v` (x y z; a w or colour columns after them ignored) and `f` (corners
// "i", "i/t", "i//n", "i/t/n"; 1-based, negative counting back from the last `v` so far; any arity,
// fan-triangulated); `l` and `p` are counted as faces without a surface; every other statement
// of the format (vt, vn, g, o, s, usemtl, mtllib, curves ...) is skipped, as every OBJ reader
// does; a line ending in a backslash continues on the next. A keyword OBJ does not have is
// skipped with a warning; bytes no text file has (NUL and other control characters) are an error.

bool isObjStatement(std::string_view keyword) {
  static constexpr std::string_view kKnown[] = {
      "v",        "vt",   "vn",         "vp",        "f",      "fo",     "l",      "p",
      "g",        "o",    "s",          "mg",        "usemtl", "mtllib", "usemap", "maplib",
      "cstype",   "deg",  "bmat",       "step",      "curv",   "curv2",  "surf",   "parm",
      "trim",     "hole", "scrv",       "sp",        "end",    "con",    "bevel",  "c_interp",
      "d_interp", "lod",  "shadow_obj", "trace_obj", "ctech",  "stech",  "call",   "csh"};
  for (std::string_view known : kKnown)
    if (keyword == known) return true;
  return false;
}

RawMesh readObj(const std::string& path, std::string_view bytes, const ProgressCallback& progress) {
  RawMesh raw;
  std::vector<uint32_t> corners;  // reused by every face
  uint64_t skipped = 0;
  size_t first_skipped_line = 0;
  std::string first_skipped;
  size_t line_number = 0;
  size_t pos = 0;
  std::string joined;  // a line continued with backslashes, put together
  uint64_t lines_read = 0;
  while (pos < bytes.size()) {
    ++line_number;
    const size_t start_line = line_number;
    size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view line = bytes.substr(pos, end - pos);
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!line.empty() && line.back() == '\\') {
      joined.assign(line.substr(0, line.size() - 1));
      while (pos < bytes.size()) {
        ++line_number;
        size_t next = bytes.find('\n', pos);
        if (next == std::string_view::npos) next = bytes.size();
        std::string_view more = bytes.substr(pos, next - pos);
        pos = next + 1;
        if (!more.empty() && more.back() == '\r') more.remove_suffix(1);
        const bool again = !more.empty() && more.back() == '\\';
        joined.push_back(' ');
        joined.append(more.substr(0, more.size() - (again ? 1 : 0)));
        if (!again) break;
      }
      line = joined;
    }
    if ((++lines_read & kProgressMask) == kProgressMask)
      report(progress, "reading",
             kReadShare * float(double(std::min(pos, bytes.size())) / double(bytes.size())));
    for (const char c : line) {
      const unsigned char u = static_cast<unsigned char>(c);
      if (u < 0x20 && c != '\t' && c != '\f' && c != '\v')
        fail(path, "cannot parse: line " + std::to_string(start_line) +
                       " holds binary data (byte " + std::to_string(u) + "): not an OBJ text file");
    }
    TextCursor cursor(line, true, start_line);
    const std::string_view keyword = cursor.token(false);
    if (keyword.empty()) continue;  // blank or comment
    if (keyword == "v") {
      for (int axis = 0; axis < 3; ++axis) {
        const std::string_view token = cursor.token(false);
        double value = 0.0;
        if (token.empty())
          fail(path, "line " + std::to_string(start_line) + ": vertex " +
                         std::to_string(raw.positions.size() / 3 + 1) +
                         " has fewer than three coordinates");
        if (!parseDouble(token, value))
          fail(path, "line " + std::to_string(start_line) + ": '" + std::string(token) +
                         "' is not a number");
        raw.positions.push_back(toFloat(value));
      }
      if (raw.positions.size() / 3 >= kInvalid) fail(path, "too many vertices");
    } else if (keyword == "f" || keyword == "fo" || keyword == "l" || keyword == "p") {
      const bool surface = keyword == "f" || keyword == "fo";
      corners.clear();
      const int64_t defined = static_cast<int64_t>(raw.positions.size() / 3);
      for (std::string_view token = cursor.token(false); !token.empty();
           token = cursor.token(false)) {
        const std::string_view index_text = token.substr(0, token.find('/'));
        int64_t index = 0;
        if (!parseInt(index_text, index))
          fail(path, "cannot parse: line " + std::to_string(start_line) + ": '" +
                         std::string(token) + "' is not a vertex index");
        if (index == 0)
          fail(path, "cannot parse: line " + std::to_string(start_line) +
                         ": vertex index 0 (OBJ counts vertices from 1)");
        // Negative: relative to the vertices so far; positive: 1-based, checked once all are read.
        const int64_t resolved = index < 0 ? defined + index : index - 1;
        if (resolved < 0 || resolved >= int64_t{kInvalid})
          fail(path, "line " + std::to_string(start_line) + ": vertex index " +
                         std::to_string(index) + " out of range (" + std::to_string(defined) +
                         " vertices so far)");
        corners.push_back(static_cast<uint32_t>(resolved));
      }
      if (surface) {
        appendFan(raw, static_cast<uint32_t>(corners.size()),
                  [&](uint32_t i) { return corners[i]; });
      } else {
        ++raw.polygon_count;
        ++raw.point_line_count;
      }
    } else if (!isObjStatement(keyword)) {
      if (skipped++ == 0) {
        first_skipped_line = start_line;
        first_skipped = std::string(keyword.substr(0, 40));
      }
    }
  }
  // Forward references are legal in practice (some exporters write faces first): indices are
  // checked against every vertex of the file, 1-based as written.
  const uint64_t vertex_count = raw.positions.size() / 3;
  for (size_t i = 0; i < raw.indices.size(); ++i)
    if (raw.indices[i] >= vertex_count)
      fail(path, "face " + std::to_string(i / 3) + " has vertex index " +
                     std::to_string(uint64_t{raw.indices[i]} + 1) + " out of range (" +
                     std::to_string(vertex_count) + " vertices)");
  if (skipped > 0)
    raw.warnings.push_back(std::to_string(skipped) + " line" + (skipped == 1 ? "" : "s") +
                           " of no OBJ statement skipped (the first, line " +
                           std::to_string(first_skipped_line) + ", starts with '" + first_skipped +
                           "')");
  return raw;
}

}  // namespace

RawMesh readObjBytes(const std::string& path, std::string_view bytes,
                     const ProgressCallback& progress) {
  return readObj(path, bytes, progress);
}

}  // namespace aer::io
