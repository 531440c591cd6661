// Mesh input (SPEC §1): every format goes to one indexed triangle list, polygons fan-triangulated,
// identical positions welded (adjacency depends on it: STL gives every face corner its own
// vertex), unreferenced vertices dropped.
//
// [SECTION] file checks      existence, type, permission before anything parses
// [SECTION] text cursor      the small tokenizer shared by the OFF and ascii PLY readers
// [SECTION] PLY              a reader of our own: counts checked against the file, `feature` tag
// [SECTION] OFF              a reader of our own (assimp's clamps out-of-range indices silently)
// [SECTION] OBJ              a reader of our own (assimp's is slow on small files, no lines in
// errors) [SECTION] assimp           every other format; scene graph flattened with node transforms
// [SECTION] weld             identical positions merged, unreferenced vertices dropped
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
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
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "../common/mapped_file.hpp"
#include "aer/error.hpp"
#include "aer/io.hpp"
#include "gltf_read.hpp"

namespace aer {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw Error(path + ": " + why);
}

// Triangles as read, before welding; the output of every reader.
struct RawMesh {
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  std::vector<uint8_t> face_feature;  // per triangle, or empty
  uint64_t polygon_count = 0;         // faces of the file, any arity
  uint64_t point_line_count = 0;      // faces with fewer than three corners, skipped
  uint32_t polygons_triangulated = 0;
  std::vector<std::string> warnings;  // LoadStats::warnings
};

// Appends the fan (v0, vi, vi+1) of one polygon: SPEC §1 asks for fan triangulation, and doing it
// here rather than with aiProcess_Triangulate keeps triangles exactly as the file orders their
// corners (assimp rotates some triangles and ear-clips polygons of more than four corners).
template <typename IndexAt>
void appendFan(RawMesh& raw, uint32_t corner_count, IndexAt index_at) {
  ++raw.polygon_count;
  if (corner_count < 3) {
    ++raw.point_line_count;
    return;
  }
  if (corner_count > 3) ++raw.polygons_triangulated;
  const uint32_t first = index_at(0);
  for (uint32_t i = 1; i + 1 < corner_count; ++i) {
    raw.indices.push_back(first);
    raw.indices.push_back(index_at(i));
    raw.indices.push_back(index_at(i + 1));
  }
}

// Progress (progress.hpp): reading takes this share of a load, the checks and the weld the rest
// (measured on a 10M-face binary PLY); readers report every 2^18 elements.
constexpr float kReadShare = 0.6f;
constexpr float kCheckShare = 0.7f;
constexpr uint64_t kProgressMask = (uint64_t{1} << 18) - 1;
void report(const ProgressCallback& progress, const char* stage, float done) {
  if (progress) progress(stage, done);
}

// ------------------------------------------------------------------------------------------------
// [SECTION] file checks
// ------------------------------------------------------------------------------------------------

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

// The bytes of a file whose size checkReadableFile found (src/common/mapped_file.hpp); the size
// is checked again, since the file may have changed in between.
class FileBytes {
 public:
  FileBytes(const std::string& path, uintmax_t size) : file_(path) {
    if (file_.size() != size) fail(path, "cannot read: file changed while reading");
  }
  std::string_view view() const { return file_.view(); }

 private:
  MappedFile file_;
};

// ------------------------------------------------------------------------------------------------
// [SECTION] text cursor
// ------------------------------------------------------------------------------------------------

// Whitespace-separated tokens over an in-memory text. '#' starts a comment only where the format
// has comments (OFF), so the caller says so.
class TextCursor {
 public:
  TextCursor(std::string_view text, bool hash_comments, size_t first_line = 1)
      : text_(text), hash_comments_(hash_comments), line_(first_line) {}

  // Skips blanks; crosses line ends (and comment lines) only when asked.
  void skipBlanks(bool cross_lines) {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        ++pos_;
      } else if (c == '\n' && cross_lines) {
        ++pos_;
        ++line_;
      } else if (c == '#' && hash_comments_) {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else {
        break;
      }
    }
  }
  // The next token, or empty at the end of the text (or of the line when !cross_lines).
  std::string_view token(bool cross_lines) {
    skipBlanks(cross_lines);
    const size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_])) &&
           !(hash_comments_ && text_[pos_] == '#')) {
      ++pos_;
    }
    return text_.substr(start, pos_ - start);
  }
  void skipLine() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    if (pos_ < text_.size()) {
      ++pos_;
      ++line_;
    }
  }
  size_t line() const { return line_; }
  size_t remaining() const { return text_.size() - pos_; }

 private:
  std::string_view text_;
  bool hash_comments_;
  size_t pos_ = 0;
  size_t line_;
};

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

// ------------------------------------------------------------------------------------------------
// [SECTION] PLY
// ------------------------------------------------------------------------------------------------
// Our own reader rather than assimp's: assimp drops custom face properties (the `feature` tag of
// generated models), allocates whatever a header claims (2^31 faces in a 300-byte file), loops
// forever on some truncated headers, and fills short ascii face lines with zeros silently. Here
// every count is checked against the file size before anything is allocated, every read is
// bounds-checked, and anything malformed is an error naming what is wrong.

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };
enum class PlyType : uint8_t {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kFloat32,
  kFloat64
};

struct PlyProperty {
  std::string name;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;  // lists only
  PlyType type = PlyType::kFloat32;      // scalar type, or list item type
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  size_t body_offset = 0;      // first byte after the end_header line
  size_t body_first_line = 1;  // its line number, for messages about ascii data
};

constexpr size_t kMaxPlyHeaderBytes = 1 << 20;

size_t plyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

bool parsePlyType(std::string_view name, PlyType& type) {
  struct Entry {
    std::string_view name;
    PlyType type;
  };
  static constexpr Entry kTypes[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const Entry& entry : kTypes) {
    if (entry.name == name) {
      type = entry.type;
      return true;
    }
  }
  return false;
}

// Assimp would hand a file to its PLY reader by extension or when it starts with "ply"; all such
// files come here instead.
bool looksLikePly(const std::string& ext, std::string_view prefix) {
  if (ext == ".ply") return true;
  if (prefix.size() < 3) return false;
  for (size_t i = 0; i < 3; ++i) {
    if (std::tolower(static_cast<unsigned char>(prefix[i])) != "ply"[i]) return false;
  }
  return true;
}

// Names as PLY writers make them; a mangled header line ("element  4294967295vertex 25") is
// refused rather than guessed at.
bool isPlyName(std::string_view name) {
  if (name.empty() || !(std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_')) {
    return false;
  }
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

PlyHeader parsePlyHeader(const std::string& path, std::string_view prefix,
                         std::vector<std::string>& warnings) {
  auto bad = [&](size_t line, const std::string& why) {
    fail(path, "malformed PLY header, line " + std::to_string(line) + ": " + why);
  };
  {
    std::string_view magic = prefix.substr(0, prefix.find('\n'));
    if (!magic.empty() && magic.back() == '\r') magic.remove_suffix(1);
    if (magic != "ply" && magic != "PLY") fail(path, "not a PLY file (no 'ply' magic line)");
  }
  PlyHeader header;
  bool have_format = false;
  size_t pos = 0;
  for (size_t line_number = 1;; ++line_number) {
    const size_t end = prefix.find('\n', pos);
    if (end == std::string_view::npos) {
      fail(path, prefix.size() >= kMaxPlyHeaderBytes ? "PLY header longer than 1 MiB"
                                                     : "PLY header has no end_header line");
    }
    std::string_view line = prefix.substr(pos, end - pos);
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);

    TextCursor words(line, false);
    const std::string_view keyword = words.token(false);
    if (line_number == 1) continue;  // the magic, checked above
    if (keyword.empty() || keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "end_header") {
      header.body_offset = pos;
      header.body_first_line = line_number + 1;
      break;
    }
    if (keyword == "format") {
      const std::string_view format = words.token(false);
      if (format == "ascii") {
        header.format = PlyFormat::kAscii;
      } else if (format == "binary_little_endian") {
        header.format = PlyFormat::kBinaryLittleEndian;
      } else if (format == "binary_big_endian") {
        header.format = PlyFormat::kBinaryBigEndian;
      } else {
        bad(line_number, "unknown format '" + std::string(format) + "'");
      }
      if (words.token(false) != "1.0" || !words.token(false).empty()) {
        bad(line_number, "expected 'format <encoding> 1.0'");
      }
      have_format = true;
    } else if (keyword == "element") {
      PlyElement element;
      element.name = std::string(words.token(false));
      int64_t count = 0;
      if (!isPlyName(element.name) || !parseInt(words.token(false), count) || count < 0 ||
          !words.token(false).empty()) {
        bad(line_number, "expected 'element <name> <count>'");
      }
      element.count = static_cast<uint64_t>(count);
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) bad(line_number, "property before any element");
      PlyProperty property;
      std::string_view type_name = words.token(false);
      if (type_name == "list") {
        property.is_list = true;
        if (!parsePlyType(words.token(false), property.count_type)) {
          bad(line_number, "unknown list count type");
        }
        type_name = words.token(false);
      }
      if (!parsePlyType(type_name, property.type)) {
        bad(line_number, "unknown property type '" + std::string(type_name) + "'");
      }
      if (property.is_list &&
          (property.count_type == PlyType::kFloat32 || property.count_type == PlyType::kFloat64)) {
        bad(line_number, "list count type must be an integer type");
      }
      property.name = std::string(words.token(false));
      if (!isPlyName(property.name) || !words.token(false).empty()) {
        bad(line_number,
            "expected 'property <type> <name>' or 'property list <type> <type> <name>'");
      }
      header.elements.back().properties.push_back(std::move(property));
    } else {
      // As the readers users trust (assimp, MeshLab's): a line of no known keyword is skipped.
      // Blender 2.47 wrote "Created by Blender3D 247 - www.blender.org, source file: ..." with
      // no `comment` in front.
      std::string shown(line.substr(0, 60));
      if (line.size() > 60) shown += "...";
      warnings.push_back("PLY header line " + std::to_string(line_number) +
                         " skipped (unknown keyword '" + std::string(keyword.substr(0, 40)) +
                         "'): " + shown);
    }
  }
  if (!have_format) fail(path, "malformed PLY header: no format line");
  return header;
}

// Refuses headers whose counts the file cannot hold, so that no allocation is sized from them.
// Every binary entry takes at least its fixed-size part; every ascii entry at least one token (two
// bytes with its separator) per property.
void checkPlyCounts(const std::string& path, const PlyHeader& header, uintmax_t file_size) {
  const uint64_t body_bytes = file_size - header.body_offset;
  uint64_t remaining = header.format == PlyFormat::kAscii ? (body_bytes + 1) / 2 : body_bytes;
  bool has_faces = false;
  for (const PlyElement& element : header.elements) {
    if (element.count == 0) continue;
    if (element.properties.empty()) {
      fail(path, "PLY element '" + element.name + "' has entries but no properties");
    }
    uint64_t entry_min = 0;
    for (const PlyProperty& property : element.properties) {
      if (header.format == PlyFormat::kAscii) {
        entry_min += 1;
      } else {
        entry_min += plyTypeSize(property.is_list ? property.count_type : property.type);
      }
    }
    if (element.count > remaining / entry_min) {
      fail(path, "truncated: the header declares " + std::to_string(element.count) + " " +
                     element.name + " entries, more than the file's " + std::to_string(body_bytes) +
                     " bytes of data can hold");
    }
    remaining -= element.count * entry_min;
    if (element.name == "vertex" && element.count >= kInvalid) {
      fail(path, "too many vertices (" + std::to_string(element.count) + ")");
    }
    if (element.name == "face" || element.name == "tristrips") has_faces = true;
  }
  if (!has_faces) fail(path, "no faces");
}

// One PLY scalar or list count, read from either body encoding. Every read is bounds-checked; a
// short body is reported as truncation, never read past.
class PlyBodyReader {
 public:
  PlyBodyReader(const std::string& path, const PlyHeader& header, std::string_view body)
      : path_(path),
        format_(header.format),
        body_(body),
        text_(body, false, header.body_first_line) {}

  double readScalar(PlyType type) {
    if (format_ == PlyFormat::kAscii) {
      const std::string_view token = text_.token(true);
      if (token.empty()) truncated();
      double value = 0.0;
      if (!parseDouble(token, value)) {
        fail(path_, "line " + std::to_string(text_.line()) + ": '" + std::string(token) +
                        "' is not a number");
      }
      return value;
    }
    const size_t size = plyTypeSize(type);
    if (body_.size() - pos_ < size) truncated();
    uint8_t bytes[8];
    std::memcpy(bytes, body_.data() + pos_, size);
    pos_ += size;
    const bool swap =
        (format_ == PlyFormat::kBinaryBigEndian) == (std::endian::native == std::endian::little);
    if (swap) std::reverse(bytes, bytes + size);
    switch (type) {
      case PlyType::kInt8:
        return static_cast<int8_t>(bytes[0]);
      case PlyType::kUint8:
        return bytes[0];
      case PlyType::kInt16:
        return load<int16_t>(bytes);
      case PlyType::kUint16:
        return load<uint16_t>(bytes);
      case PlyType::kInt32:
        return load<int32_t>(bytes);
      case PlyType::kUint32:
        return load<uint32_t>(bytes);
      case PlyType::kFloat32:
        return load<float>(bytes);
      case PlyType::kFloat64:
        return load<double>(bytes);
    }
    return 0.0;
  }

  // A list length, checked against what the rest of the body can hold.
  uint32_t readListCount(PlyType type) {
    const double count = readScalar(type);
    // Each item takes at least one byte, so a longer list cannot be in the file.
    if (!(count >= 0.0) || count != std::floor(count) || count > static_cast<double>(remaining())) {
      fail(path_, "PLY list length " + formatNumber(count) + " is invalid or exceeds the file");
    }
    return static_cast<uint32_t>(count);
  }

  // Skips a whole element of fixed-size binary entries in one step.
  bool trySkipFixed(const PlyElement& element) {
    if (format_ == PlyFormat::kAscii) return false;
    uint64_t entry_bytes = 0;
    for (const PlyProperty& property : element.properties) {
      if (property.is_list) return false;
      entry_bytes += plyTypeSize(property.type);
    }
    if (entry_bytes != 0 && element.count > (body_.size() - pos_) / entry_bytes) truncated();
    pos_ += static_cast<size_t>(element.count * entry_bytes);
    return true;
  }

  void skipValues(PlyType type, uint32_t n) {
    if (format_ == PlyFormat::kAscii) {
      for (uint32_t i = 0; i < n; ++i) readScalar(type);
      return;
    }
    const size_t bytes = plyTypeSize(type) * static_cast<size_t>(n);
    if (remaining() < bytes) truncated();
    pos_ += bytes;
  }

  // Binary in this machine's byte order: values can be copied as they are.
  bool nativeBinary() const {
    return format_ == (std::endian::native == std::endian::little ? PlyFormat::kBinaryLittleEndian
                                                                  : PlyFormat::kBinaryBigEndian);
  }
  size_t bytesLeft() const { return remaining(); }
  // The next n bytes of a binary body (truncated() when fewer remain), consumed.
  const char* take(size_t n) {
    if (body_.size() - pos_ < n) truncated();
    const char* at = body_.data() + pos_;
    pos_ += n;
    return at;
  }

  // Share of the body read so far, in [0, 1] (for progress reports).
  float share() const {
    return body_.empty() ? 1.0f : 1.0f - float(remaining()) / float(body_.size());
  }

  void skipEntry(const PlyElement& element) {
    for (const PlyProperty& property : element.properties) {
      skipValues(property.type, property.is_list ? readListCount(property.count_type) : 1);
    }
  }

 private:
  template <typename T>
  static double load(const uint8_t* bytes) {
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    return static_cast<double>(value);
  }
  size_t remaining() const {
    return format_ == PlyFormat::kAscii ? text_.remaining() : body_.size() - pos_;
  }
  [[noreturn]] void truncated() const { fail(path_, "truncated PLY data"); }

  const std::string& path_;
  PlyFormat format_;
  std::string_view body_;
  size_t pos_ = 0;   // binary position
  TextCursor text_;  // ascii position
};

bool isVertexIndexList(const PlyProperty& property) {
  return property.is_list && (property.name == "vertex_indices" || property.name == "vertex_index");
}

// Position of a named scalar property in an element, or kInvalid.
uint32_t findScalar(const PlyElement& element, std::string_view name) {
  for (size_t i = 0; i < element.properties.size(); ++i) {
    if (!element.properties[i].is_list && element.properties[i].name == name) {
      return static_cast<uint32_t>(i);
    }
  }
  return kInvalid;
}

// Reads the vertex positions, the faces (fan-triangulated) and the optional `feature` face tag,
// in file order; other elements and properties are skipped.
RawMesh readPly(const std::string& path, const PlyHeader& header, std::string_view bytes,
                const ProgressCallback& progress) {
  const auto vertex_element = std::find_if(header.elements.begin(), header.elements.end(),
                                           [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex_element == header.elements.end()) fail(path, "PLY file has no vertex element");
  const uint32_t axis_property[3] = {findScalar(*vertex_element, "x"),
                                     findScalar(*vertex_element, "y"),
                                     findScalar(*vertex_element, "z")};
  if (std::find(axis_property, axis_property + 3, kInvalid) != axis_property + 3) {
    fail(path, "PLY vertex element lacks an x, y or z property");
  }
  // checkPlyCounts bounded it below kInvalid.
  const uint64_t vertex_count = vertex_element->count;

  PlyBodyReader reader(path, header, bytes.substr(header.body_offset));
  RawMesh raw;
  bool have_vertices = false;
  bool have_faces = false;
  for (auto element = header.elements.begin();
       element != header.elements.end() && !(have_vertices && have_faces); ++element) {
    if (element == vertex_element) {
      have_vertices = true;
      // checkPlyCounts bounded every count by the file size, so reservations from it are too.
      raw.positions.resize(3 * static_cast<size_t>(vertex_count));
      for (uint64_t v = 0; v < vertex_count; ++v) {
        if ((v & kProgressMask) == kProgressMask)
          report(progress, "reading", kReadShare * reader.share());
        for (uint32_t p = 0; p < element->properties.size(); ++p) {
          const PlyProperty& property = element->properties[p];
          if (property.is_list) {
            reader.skipValues(property.type, reader.readListCount(property.count_type));
            continue;
          }
          const double value = reader.readScalar(property.type);
          for (int axis = 0; axis < 3; ++axis) {
            if (axis_property[axis] == p) raw.positions[3 * v + axis] = toFloat(value);
          }
        }
      }
    } else if (element->name == "face" && !have_faces) {
      have_faces = true;
      const auto index_list =
          std::find_if(element->properties.begin(), element->properties.end(), isVertexIndexList);
      if (index_list == element->properties.end()) {
        fail(path, "PLY face element lacks a vertex_indices list");
      }
      const uint32_t feature_property = findScalar(*element, "feature");
      if (feature_property != kInvalid) raw.face_feature.reserve(element->count);
      raw.indices.reserve(3 * static_cast<size_t>(element->count));
      std::vector<uint32_t> corners;  // reused by every face
      // The layout of nearly every binary PLY (aer's, MeshLab's, Blender's): a one-byte corner
      // count and 32-bit indices in this machine's byte order, copied without per-value
      // conversion; the other properties go through the general path below.
      const bool fast_list =
          reader.nativeBinary() && plyTypeSize(index_list->count_type) == 1 &&
          (index_list->type == PlyType::kInt32 || index_list->type == PlyType::kUint32);
      const bool signed_count = index_list->count_type == PlyType::kInt8;
      const bool signed_index = index_list->type == PlyType::kInt32;
      for (uint64_t f = 0; f < element->count; ++f) {
        if ((f & kProgressMask) == kProgressMask)
          report(progress, "reading", kReadShare * reader.share());
        double feature = 0.0;
        for (uint32_t p = 0; p < element->properties.size(); ++p) {
          const PlyProperty& property = element->properties[p];
          if (!property.is_list) {
            const double value = reader.readScalar(property.type);
            if (p == feature_property) feature = value;
            continue;
          }
          if (&property == &*index_list && fast_list) {
            const char* count_at = reader.take(1);
            const int n = signed_count ? int(static_cast<int8_t>(*count_at))
                                       : int(static_cast<uint8_t>(*count_at));
            if (n < 0 || size_t(n) > reader.bytesLeft())
              fail(path,
                   "PLY list length " + std::to_string(n) + " is invalid or exceeds the file");
            corners.resize(size_t(n));
            const char* at = reader.take(4 * size_t(n));
            if (n > 0) std::memcpy(corners.data(), at, 4 * size_t(n));
            for (const uint32_t index : corners) {
              if (index >= vertex_count) {
                const int64_t value =
                    signed_index ? int64_t(static_cast<int32_t>(index)) : int64_t(index);
                fail(path, "face " + std::to_string(f) + " has vertex index " +
                               std::to_string(value) + " out of range (" +
                               std::to_string(vertex_count) + " vertices)");
              }
            }
            continue;
          }
          const uint32_t n = reader.readListCount(property.count_type);
          if (&property != &*index_list) {
            reader.skipValues(property.type, n);
            continue;
          }
          corners.clear();
          for (uint32_t i = 0; i < n; ++i) {
            const double index = reader.readScalar(property.type);
            if (!(index >= 0.0 && index < static_cast<double>(vertex_count)) ||
                index != std::floor(index)) {
              fail(path, "face " + std::to_string(f) + " has vertex index " + formatNumber(index) +
                             " out of range (" + std::to_string(vertex_count) + " vertices)");
            }
            corners.push_back(static_cast<uint32_t>(index));
          }
        }
        appendFan(raw, static_cast<uint32_t>(corners.size()),
                  [&](uint32_t i) { return corners[i]; });
        if (feature_property == kInvalid) continue;
        if (!(feature >= 0.0 && feature <= 3.0 && feature == std::floor(feature))) {
          fail(path, "face " + std::to_string(f) + " has feature " + formatNumber(feature) +
                         " (expected 0 to 3)");
        }
        // One tag per triangle of this face's fan.
        raw.face_feature.resize(raw.indices.size() / 3, static_cast<uint8_t>(feature));
      }
    } else if (element->name == "tristrips" && !have_faces) {
      // Triangle strips, as Stanford's range-scan tools wrote them (igea.ply, the Stanford
      // scans): one list of vertex indices per entry, -1 ending a strip; triangle k of a strip is
      // (s[k], s[k+1], s[k+2]), every other one with two corners swapped to keep the winding.
      // Triangles with a repeated corner only stitch strips together and are not faces. (Assimp
      // 5.2 reads such a file as a single triangle.)
      have_faces = true;
      const auto index_list =
          std::find_if(element->properties.begin(), element->properties.end(), isVertexIndexList);
      if (index_list == element->properties.end())
        fail(path, "PLY tristrips element lacks a vertex_indices list");
      std::vector<uint32_t> strip;
      auto flush = [&] {
        for (size_t k = 0; k + 2 < strip.size(); ++k) {
          uint32_t a = strip[k], b = strip[k + 1], c = strip[k + 2];
          if (a == b || b == c || a == c) continue;
          if (k % 2 == 1) std::swap(a, b);
          raw.indices.insert(raw.indices.end(), {a, b, c});
          ++raw.polygon_count;
        }
        strip.clear();
      };
      for (uint64_t e = 0; e < element->count; ++e) {
        if ((e & kProgressMask) == kProgressMask)
          report(progress, "reading", kReadShare * reader.share());
        for (uint32_t p = 0; p < element->properties.size(); ++p) {
          const PlyProperty& property = element->properties[p];
          if (!property.is_list) {
            reader.readScalar(property.type);
            continue;
          }
          const uint32_t n = reader.readListCount(property.count_type);
          if (&property != &*index_list) {
            reader.skipValues(property.type, n);
            continue;
          }
          for (uint32_t i = 0; i < n; ++i) {
            const double index = reader.readScalar(property.type);
            if (index == -1.0) {
              flush();
              continue;
            }
            if (!(index >= 0.0 && index < static_cast<double>(vertex_count)) ||
                index != std::floor(index)) {
              fail(path, "triangle strip " + std::to_string(e) + " has vertex index " +
                             formatNumber(index) + " out of range (" +
                             std::to_string(vertex_count) + " vertices)");
            }
            strip.push_back(static_cast<uint32_t>(index));
          }
          flush();
        }
      }
    } else if (!reader.trySkipFixed(*element)) {
      for (uint64_t i = 0; i < element->count; ++i) reader.skipEntry(*element);
    }
  }
  return raw;
}

// ------------------------------------------------------------------------------------------------
// [SECTION] OFF
// ------------------------------------------------------------------------------------------------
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

// ------------------------------------------------------------------------------------------------
// [SECTION] OBJ
// ------------------------------------------------------------------------------------------------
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

// ------------------------------------------------------------------------------------------------
// [SECTION] assimp
// ------------------------------------------------------------------------------------------------

std::string trimmed(std::string s) {
  const auto is_space = [](unsigned char c) { return std::isspace(c) != 0; };
  while (!s.empty() && is_space(static_cast<unsigned char>(s.back()))) s.pop_back();
  size_t start = 0;
  while (start < s.size() && is_space(static_cast<unsigned char>(s[start]))) ++start;
  return s.substr(start);
}

// A glTF's JSON (a .glb's first chunk, or the whole .gltf); discarded when it cannot be read.
nlohmann::json gltfJson(const std::string& path, uintmax_t file_size) {
  // A .glb's JSON chunk comes first, after 20 bytes of headers: read only that.
  const std::string head =
      readPrefix(path, static_cast<size_t>(std::min<uintmax_t>(file_size, 20)));
  std::string bytes;
  std::string_view json;
  if (head.size() == 20 && head.compare(0, 4, "glTF") == 0) {
    uint32_t length = 0, type = 0;
    std::memcpy(&length, head.data() + 12, 4);
    std::memcpy(&type, head.data() + 16, 4);
    if (type != 0x4E4F534Au || length > file_size - 20) return nlohmann::json::value_t::discarded;
    bytes = readPrefix(path, 20 + size_t{length});
    json = std::string_view(bytes).substr(20);
  } else {
    bytes = readWholeFile(path, file_size);
    json = bytes;
  }
  return nlohmann::json::parse(json, nullptr, false);
}

// The first extension a glTF requires that assimp 5.2 cannot read, or "".
std::string unreadableGltfExtension(const std::string& path, uintmax_t file_size) {
  const nlohmann::json j = gltfJson(path, file_size);
  if (j.is_discarded() || !j.is_object() || !j.contains("extensionsRequired") ||
      !j["extensionsRequired"].is_array())
    return "";
  for (const nlohmann::json& e : j["extensionsRequired"])
    if (e.is_string() && (e == "EXT_meshopt_compression" || e == "KHR_mesh_quantization" ||
                          e == "KHR_draco_mesh_compression"))
      return e.get<std::string>();
  return "";
}

// glTF: the triangles each primitive declares, in the order assimp makes one aiMesh per primitive
// (meshes in order, their primitives in order): indices count / 3 (or, without indices, the
// POSITION count / 3) for triangles, count - 2 for strips and fans, 0 for points and lines. Assimp
// 5.2 drops a triangle that names a vertex out of range without a word; comparing with what it
// kept finds them. Empty when the JSON cannot be read (assimp has read it, so that does not
// happen for a file it accepted, but nothing here may fail on its own).
std::vector<uint64_t> gltfDeclaredTriangles(const std::string& path, uintmax_t file_size) {
  const nlohmann::json j = gltfJson(path, file_size);
  std::vector<uint64_t> out;
  if (j.is_discarded() || !j.is_object() || !j.contains("meshes")) return out;
  const nlohmann::json accessors = j.value("accessors", nlohmann::json::array());
  auto count = [&](const nlohmann::json& index) -> uint64_t {
    if (!index.is_number_unsigned() || index.get<uint64_t>() >= accessors.size()) return 0;
    return accessors[index.get<size_t>()].value("count", uint64_t{0});
  };
  for (const nlohmann::json& mesh : j["meshes"]) {
    if (!mesh.is_object() || !mesh.contains("primitives")) continue;
    for (const nlohmann::json& primitive : mesh["primitives"]) {
      if (!primitive.is_object()) continue;
      const int mode = primitive.value("mode", 4);
      uint64_t n = 0;
      if (primitive.contains("indices")) {
        n = count(primitive["indices"]);
      } else if (primitive.contains("attributes") && primitive["attributes"].contains("POSITION")) {
        n = count(primitive["attributes"]["POSITION"]);
      }
      out.push_back(mode == 4 ? n / 3 : (mode == 5 || mode == 6) && n >= 3 ? n - 2 : 0);
    }
  }
  return out;
}

// The scene's meshes merged into one, each instance transformed by its node's global matrix.
// memory: the file's bytes when they are in memory already (loadMeshFromMemory, STL only), else
// assimp reads the file at path.
RawMesh readWithAssimp(const std::string& path, uintmax_t file_size,
                       const std::string_view* memory) {
  Assimp::Importer importer;
  // Only geometry matters: no post-processing at all. aiProcess_JoinIdenticalVertices costs about
  // three times the parse itself (weld() is far cheaper), and triangulation is appendFan's fan.
  const aiScene* scene = memory != nullptr
                             ? importer.ReadFileFromMemory(memory->data(), memory->size(), 0, "stl")
                             : importer.ReadFile(path, 0);
  if (scene == nullptr) {
    const std::string message = trimmed(importer.GetErrorString());
    if (message.rfind("No suitable reader found", 0) == 0) {
      fail(path, "unknown mesh format '" + lowerExtension(path) +
                     "' (readable: ply, obj, off, stl, gltf, glb and the other assimp formats)");
    }
    const std::string ext = lowerExtension(path);
    if (memory == nullptr && (ext == ".gltf" || ext == ".glb")) {
      const std::string extension = unreadableGltfExtension(path, file_size);
      if (extension == "KHR_draco_mesh_compression")
        fail(path, "needs the glTF extension " + extension + ", which aer does not read");
      if (!extension.empty())
        fail(path, "needs the glTF extension " + extension +
                       ", which aer reads only in a .glb that holds its data");
    }
    fail(path, "cannot parse: " + (message.empty() ? std::string("unknown error") : message));
  }
  const std::string ext = lowerExtension(path);
  if (memory == nullptr && (ext == ".gltf" || ext == ".glb")) {
    const std::vector<uint64_t> declared = gltfDeclaredTriangles(path, file_size);
    if (declared.size() == scene->mNumMeshes) {
      for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
        const aiMesh* mesh = scene->mMeshes[m];
        const bool triangles =
            (mesh->mPrimitiveTypes & (aiPrimitiveType_POINT | aiPrimitiveType_LINE)) == 0;
        if (triangles && mesh->mNumFaces < declared[m])
          fail(path, "primitive " + std::to_string(m) + ": " +
                         std::to_string(declared[m] - mesh->mNumFaces) + " of its " +
                         std::to_string(declared[m]) +
                         " triangles have a vertex index out of range (" +
                         std::to_string(mesh->mNumVertices) + " vertices)");
      }
    }
  }

  RawMesh raw;
  if (scene->mRootNode == nullptr) return raw;
  struct Pending {
    const aiNode* node;
    aiMatrix4x4 parent;
  };
  // An explicit stack: a hostile file can nest nodes deeper than the call stack allows.
  std::vector<Pending> stack{{scene->mRootNode, aiMatrix4x4()}};
  uint64_t vertex_total = 0;
  while (!stack.empty()) {
    const Pending pending = stack.back();
    stack.pop_back();
    const aiMatrix4x4 global = pending.parent * pending.node->mTransformation;
    for (unsigned c = pending.node->mNumChildren; c-- > 0;) {
      stack.push_back({pending.node->mChildren[c], global});
    }
    // Exact test (IsIdentity() has a tolerance): untransformed files keep their exact floats.
    const bool identity = global == aiMatrix4x4();
    // A mirroring transform turns counter-clockwise faces clockwise; swap two corners to keep
    // the winding (and so the face normals) pointing the way the file meant.
    const bool mirrored = global.Determinant() < 0.0f;
    for (unsigned m = 0; m < pending.node->mNumMeshes; ++m) {
      const unsigned mesh_index = pending.node->mMeshes[m];
      if (mesh_index >= scene->mNumMeshes)
        fail(path, "cannot parse: node refers to a missing mesh");
      const aiMesh* mesh = scene->mMeshes[mesh_index];
      // Point and line meshes (an OBJ's `p` and `l` lines, glTF lines) carry no surface.
      constexpr unsigned kSurface = aiPrimitiveType_TRIANGLE | aiPrimitiveType_POLYGON;
      if (mesh->mPrimitiveTypes != 0 && (mesh->mPrimitiveTypes & kSurface) == 0) {
        raw.polygon_count += mesh->mNumFaces;
        raw.point_line_count += mesh->mNumFaces;
        continue;
      }
      const uint32_t base = static_cast<uint32_t>(vertex_total);
      vertex_total += mesh->mNumVertices;
      if (vertex_total >= kInvalid) fail(path, "too many vertices");
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D p = identity ? mesh->mVertices[v] : global * mesh->mVertices[v];
        raw.positions.push_back(p.x);
        raw.positions.push_back(p.y);
        raw.positions.push_back(p.z);
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        for (unsigned i = 0; i < face.mNumIndices; ++i) {
          if (face.mIndices[i] >= mesh->mNumVertices) {
            fail(path, "face " + std::to_string(raw.polygon_count) + " has vertex index " +
                           std::to_string(face.mIndices[i]) + " out of range (" +
                           std::to_string(mesh->mNumVertices) + " vertices)");
          }
        }
        const size_t first_index = raw.indices.size();
        appendFan(raw, face.mNumIndices, [&](uint32_t i) { return base + face.mIndices[i]; });
        if (mirrored) {
          for (size_t t = first_index; t < raw.indices.size(); t += 3) {
            std::swap(raw.indices[t + 1], raw.indices[t + 2]);
          }
        }
      }
    }
  }
  return raw;
}

// ------------------------------------------------------------------------------------------------
// [SECTION] weld
// ------------------------------------------------------------------------------------------------

// The bit pattern that identifies a coordinate for welding: exact equality, with -0.0 == 0.0.
inline uint32_t weldKey(float coordinate) {
  const uint32_t bits = std::bit_cast<uint32_t>(coordinate);
  return bits == 0x80000000u ? 0u : bits;
}

inline uint64_t hashKey(uint32_t x, uint32_t y, uint32_t z) {
  uint64_t h = x * 0x9E3779B97F4A7C15ull;
  h ^= (y + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full;
  h ^= (z + 0x165667B19E3779F9ull) * 0x27D4EB2F165667C5ull;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 32;
  return h;
}

// Welds identical positions (SPEC §1: adjacency needs shared vertices) and drops vertices no face
// uses. Vertices keep the order of their first occurrence, so a file without duplicates comes
// back unchanged, and the result does not depend on hash-table layout.
Mesh weld(RawMesh&& raw, LoadStats& stats) {
  const uint32_t input_count = static_cast<uint32_t>(raw.positions.size() / 3);

  // Open addressing, load factor <= 1/2. A slot holds the welded id and the high half of its
  // hash, so that a probe touches one cache line and the position itself (the key, read where
  // it is at the welded vertex's first occurrence) is fetched only when the hashes agree: a
  // weld of 5M vertices is bound by one cache miss per vertex.
  size_t capacity = 16;
  while (capacity < 2 * static_cast<size_t>(input_count)) capacity *= 2;
  const uint64_t mask = capacity - 1;
  constexpr uint64_t kEmpty = ~uint64_t{0};
  std::vector<uint64_t> table(capacity, kEmpty);
  std::vector<uint32_t> first_of;  // welded id -> first input vertex
  first_of.reserve(input_count);
  std::vector<uint32_t> welded_of(input_count);
  const float* p = raw.positions.data();
  for (uint32_t v = 0; v < input_count; ++v) {
    const uint32_t x = weldKey(p[3 * size_t{v}]);
    const uint32_t y = weldKey(p[3 * size_t{v} + 1]);
    const uint32_t z = weldKey(p[3 * size_t{v} + 2]);
    const uint64_t h = hashKey(x, y, z);
    const uint64_t tag = h & 0xFFFFFFFF00000000ull;
    for (uint64_t slot = h & mask;; slot = (slot + 1) & mask) {
      const uint64_t entry = table[slot];
      if (entry == kEmpty) {
        const uint32_t new_id = static_cast<uint32_t>(first_of.size());
        table[slot] = tag | new_id;
        first_of.push_back(v);
        welded_of[v] = new_id;
        break;
      }
      if ((entry & 0xFFFFFFFF00000000ull) != tag) continue;
      const uint32_t id = static_cast<uint32_t>(entry);
      const float* q = p + 3 * size_t{first_of[id]};
      if (weldKey(q[0]) == x && weldKey(q[1]) == y && weldKey(q[2]) == z) {
        welded_of[v] = id;
        break;
      }
    }
  }
  const uint32_t welded_count = static_cast<uint32_t>(first_of.size());
  table = {};

  // The usual case of PLY and OFF files: no duplicate and no unused vertex, so nothing moves.
  if (welded_count == input_count) {
    std::vector<uint8_t> used(input_count, 0);
    for (const uint32_t index : raw.indices) used[index] = 1;
    if (std::find(used.begin(), used.end(), uint8_t{0}) == used.end()) {
      Mesh mesh;
      mesh.positions = std::move(raw.positions);
      mesh.indices = std::move(raw.indices);
      mesh.face_feature = std::move(raw.face_feature);
      stats.input_vertices = input_count;
      stats.polygons_triangulated = raw.polygons_triangulated;
      return mesh;
    }
  }

  // Referenced welded vertices get final ids in welded order.
  std::vector<uint32_t> final_of(welded_count, kInvalid);
  for (uint32_t& index : raw.indices) {
    index = welded_of[index];
    final_of[index] = 0;
  }
  Mesh mesh;
  uint32_t final_count = 0;
  for (uint32_t w = 0; w < welded_count; ++w) {
    if (final_of[w] == kInvalid) continue;
    final_of[w] = final_count++;
  }
  mesh.positions.resize(3 * static_cast<size_t>(final_count));
  for (uint32_t w = 0; w < welded_count; ++w) {
    if (final_of[w] == kInvalid) continue;
    std::memcpy(&mesh.positions[3 * static_cast<size_t>(final_of[w])],
                &raw.positions[3 * static_cast<size_t>(first_of[w])], 3 * sizeof(float));
  }
  for (uint32_t& index : raw.indices) index = final_of[index];
  mesh.indices = std::move(raw.indices);
  mesh.face_feature = std::move(raw.face_feature);

  stats.input_vertices = input_count;
  stats.welded_vertices = input_count - welded_count;
  stats.unreferenced_vertices = welded_count - final_count;
  stats.polygons_triangulated = raw.polygons_triangulated;
  return mesh;
}

}  // namespace

// Largest coordinate magnitude accepted (see the check in loadMesh).
constexpr float kMaxCoordinate = 1e9f;

namespace {

// The formats aer parses itself, from bytes in memory: PLY (by its magic, whatever the name, as
// assimp would), OFF and OBJ.
bool ownFormat(const std::string& ext, std::string_view prefix) {
  return ext == ".off" || ext == ".obj" || looksLikePly(ext, prefix);
}

RawMesh readOwnFormat(const std::string& path, std::string_view bytes, const std::string& ext,
                      const ProgressCallback& progress) {
  const std::string_view prefix = bytes.substr(0, kMaxPlyHeaderBytes);
  if (looksLikePly(ext, prefix)) {
    std::vector<std::string> warnings;
    const PlyHeader header = parsePlyHeader(path, prefix, warnings);
    checkPlyCounts(path, header, bytes.size());
    RawMesh raw = readPly(path, header, bytes, progress);
    raw.warnings = std::move(warnings);
    return raw;
  }
  if (ext == ".off") return readOff(path, bytes, progress);
  return readObj(path, bytes, progress);
}

// Every reader's output is checked and welded here.
Mesh finishLoad(const std::string& path, RawMesh&& raw, LoadStats* stats,
                const ProgressCallback& progress) {
  if (raw.indices.empty()) {
    fail(path, raw.polygon_count > 0 ? "no triangles (only points or lines)" : "no faces");
  }
  report(progress, "checking", kReadShare);
  // SPEC §1: non-finite coordinates are an error, even on a vertex no face uses. Checked before
  // welding, so N is the file's vertex number for PLY, OFF and OBJ (for STL, assimp's: one
  // vertex per face corner).
  for (size_t i = 0; i < raw.positions.size(); ++i) {
    if (!std::isfinite(raw.positions[i])) {
      fail(path, "vertex " + std::to_string(i / 3) + " has a non-finite coordinate");
    }
    // Finite but huge coordinates overflow the float geometry downstream (issue 10, found by
    // tests/data/bad/coords_1e30.obj: every face turned "degenerate", then the camera's lookAt
    // overflowed). Below 1e9 the longest possible edge is 2e9, so the squared length of a face's
    // cross product (at most 3 * (8e18)^2) and every squared distance stay finite.
    if (std::fabs(raw.positions[i]) > kMaxCoordinate) {
      fail(path, "vertex " + std::to_string(i / 3) + " has coordinate " +
                     formatNumber(raw.positions[i]) +
                     ": coordinates too large (the limit is 1e9; areas and normals would overflow "
                     "in single precision), rescale the mesh");
    }
  }
  // Each reader checks its indices as it reads them; this is the net under all of them, which
  // weld() relies on.
  const uint32_t vertex_count = static_cast<uint32_t>(raw.positions.size() / 3);
  for (size_t i = 0; i < raw.indices.size(); ++i) {
    if (raw.indices[i] >= vertex_count) {
      fail(path, "face " + std::to_string(i / 3) + " has vertex index " +
                     std::to_string(raw.indices[i]) + " out of range (" +
                     std::to_string(vertex_count) + " vertices)");
    }
  }

  report(progress, "welding", kCheckShare);
  LoadStats local_stats;
  local_stats.warnings = std::move(raw.warnings);
  Mesh mesh = weld(std::move(raw), local_stats);
  if (stats != nullptr) *stats = local_stats;
  report(progress, "done", 1.0f);
  return mesh;
}

// The triangles of io::readGlb as the other readers give them.
RawMesh fromGltf(io::GltfTriangles&& t) {
  RawMesh raw;
  raw.positions = std::move(t.positions);
  raw.indices = std::move(t.indices);
  raw.polygon_count = t.polygon_count;
  raw.point_line_count = t.point_line_count;
  return raw;
}

}  // namespace

Mesh loadMesh(const std::string& path, LoadStats* stats, const ProgressCallback& progress) {
  const uintmax_t file_size = checkReadableFile(path);
  report(progress, "reading", 0.0f);
  const std::string ext = lowerExtension(path);
  // The commands send a file with the .aer magic to readAer; one named .aer that lands here has
  // lost its magic (issue 10: "unknown mesh format '.aer'" did not say the file is damaged).
  if (ext == ".aer") {
    fail(path, "corrupted or not an aer file (it does not start with the aer magic)");
  }
  const std::string prefix =
      readPrefix(path, static_cast<size_t>(std::min<uintmax_t>(file_size, kMaxPlyHeaderBytes)));
  if (ownFormat(ext, prefix)) {
    const FileBytes file(path, file_size);
    return finishLoad(path, readOwnFormat(path, file.view(), ext, progress), stats, progress);
  }
  // assimp 5.2 reads neither quantised nor meshopt-compressed glTF (aer export's, gltfpack's).
  if (ext == ".glb") {
    const std::string needs = unreadableGltfExtension(path, file_size);
    if (needs == "EXT_meshopt_compression" || needs == "KHR_mesh_quantization") {
      const FileBytes file(path, file_size);
      return finishLoad(path, fromGltf(io::readGlb(path, file.view())), stats, progress);
    }
  }
  return finishLoad(path, readWithAssimp(path, file_size, nullptr), stats, progress);
}

Mesh loadMeshFromMemory(std::string_view bytes, const std::string& extension,
                        const std::string& name, LoadStats* stats) {
  std::string ext = lowerExtension(
      "x" + (extension.empty() || extension[0] == '.' ? extension : "." + extension));
  if (bytes.empty()) fail(name, "empty file");
  if (ownFormat(ext, bytes.substr(0, kMaxPlyHeaderBytes)))
    return finishLoad(name, readOwnFormat(name, bytes, ext, {}), stats, {});
  if (ext == ".stl") return finishLoad(name, readWithAssimp(name, bytes.size(), &bytes), stats, {});
  if (ext == ".glb") return finishLoad(name, fromGltf(io::readGlb(name, bytes)), stats, {});
  fail(name, "cannot read '" + ext +
                 "' from memory (PLY, OFF, OBJ, STL and GLB can be; load the file instead)");
}

}  // namespace aer
