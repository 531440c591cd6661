// PLY (SPEC §1), a reader of our own: counts checked against the file, the `feature` tag kept.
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
  size_t body_offset = 0;                  // first byte after the end_header line
  size_t body_first_line = 1;              // its line number, for messages about ascii data
  std::vector<std::string> texture_files;  // `comment TextureFile <name>` (MeshLab's), in order
};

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
    if (keyword == "comment" && words.token(false) == "TextureFile") {
      // The rest of the line, blanks and all: the texture's file name.
      std::string_view name = line.substr(line.find("TextureFile") + 11);
      while (!name.empty() && (name.front() == ' ' || name.front() == '\t')) name.remove_prefix(1);
      while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.remove_suffix(1);
      if (!name.empty()) header.texture_files.emplace_back(name);
      continue;
    }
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
    return nativeScalar(reinterpret_cast<const char*>(bytes), type);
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

  // The next n bytes of a binary body, not consumed, or nullptr when fewer remain.
  const char* peek(size_t n) const {
    return body_.size() - pos_ < n ? nullptr : body_.data() + pos_;
  }

  // A scalar of `type` in this machine's byte order at `at`, as readScalar gives it.
  static double nativeScalar(const char* at, PlyType type) {
    uint8_t bytes[8];
    std::memcpy(bytes, at, plyTypeSize(type));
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

// The first of the names that is a scalar property of the element, or kInvalid.
uint32_t findAnyScalar(const PlyElement& element, std::initializer_list<std::string_view> names) {
  for (std::string_view name : names) {
    const uint32_t p = findScalar(element, name);
    if (p != kInvalid) return p;
  }
  return kInvalid;
}

// A colour component as a byte: integer types as they are (clamped to 0..255), floating-point
// ones in [0, 1].
uint8_t plyColourByte(PlyType type, double value) {
  if (type == PlyType::kFloat32 || type == PlyType::kFloat64) return colourByte(value);
  return colourByte(value / 255.0);  // integers: 0..255 as they are, clamped
}

// The colour properties (SPEC §11) of an element: red, green, blue and optional alpha (or
// MeshLab's diffuse_ forms); present when all three colours are.
struct PlyColour {
  uint32_t channel[4] = {kInvalid, kInvalid, kInvalid, kInvalid};
  bool present() const { return channel[0] != kInvalid; }
  bool partial = false;  // some of red, green and blue but not all: no colour, and a warning
  explicit PlyColour(const PlyElement& e) {
    channel[0] = findAnyScalar(e, {"red", "diffuse_red", "r"});
    channel[1] = findAnyScalar(e, {"green", "diffuse_green", "g"});
    channel[2] = findAnyScalar(e, {"blue", "diffuse_blue", "b"});
    channel[3] = findAnyScalar(e, {"alpha", "diffuse_alpha", "a"});
    const int found =
        (channel[0] != kInvalid) + (channel[1] != kInvalid) + (channel[2] != kInvalid);
    partial = found > 0 && found < 3;
    if (found < 3) channel[0] = channel[1] = channel[2] = channel[3] = kInvalid;
  }
  void warnIfPartial(const PlyElement& e, RawMesh& raw) const {
    if (partial)
      raw.warnings.push_back("the " + e.name +
                             " element has some of red, green and blue but not all three: its "
                             "colours are not read");
  }
  // Stores property p's value if it is a channel of this colour.
  void take(uint32_t p, PlyType type, double value, uint8_t* rgba) const {
    for (int k = 0; k < 4; ++k)
      if (channel[k] == p) rgba[k] = plyColourByte(type, value);
  }
};

// Reads the vertex positions, the faces (fan-triangulated), the optional `feature` face tag and
// the appearance (vertex or face colours; vertex u v / s t / texture_u texture_v, or MeshLab's
// face `texcoord` list and `texnumber`, with its `comment TextureFile` textures), in file order;
// other elements and properties are skipped.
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
      const PlyColour colour(*element);
      colour.warnIfPartial(*element, raw);
      const uint32_t uv_property[2] = {
          findAnyScalar(*element, {"texture_u", "u", "s", "texture_s"}),
          findAnyScalar(*element, {"texture_v", "v", "t", "texture_t"})};
      const bool vertex_uv = uv_property[0] != kInvalid && uv_property[1] != kInvalid;
      if (colour.present()) raw.vertex_colors.assign(4 * static_cast<size_t>(vertex_count), 255);
      if (vertex_uv) raw.vertex_uvs.assign(2 * static_cast<size_t>(vertex_count), 0.0f);
      // The vertices of nearly every binary PLY: records of scalars in this machine's byte order
      // with x, y and z as float32, nothing else read from them. The coordinates are copied from
      // their offsets in each record, through the same toFloat as the general path below (which
      // converted every property of every vertex by its type: at 5M vertices 0.2 s of the load).
      bool fast_vertices = reader.nativeBinary() && !colour.present() && !vertex_uv;
      size_t record = 0, offset[3] = {0, 0, 0};
      for (uint32_t p = 0; p < element->properties.size() && fast_vertices; ++p) {
        const PlyProperty& property = element->properties[p];
        if (property.is_list) fast_vertices = false;
        for (int axis = 0; axis < 3; ++axis) {
          if (axis_property[axis] != p) continue;
          if (property.type != PlyType::kFloat32) fast_vertices = false;
          offset[axis] = record;
        }
        record += plyTypeSize(property.type);
      }
      for (uint64_t v = 0; v < vertex_count && fast_vertices; ++v) {
        if ((v & kProgressMask) == kProgressMask)
          report(progress, "reading", kReadShare * reader.share());
        const char* at = reader.take(record);
        for (int axis = 0; axis < 3; ++axis) {
          float value;
          std::memcpy(&value, at + offset[axis], sizeof value);
          raw.positions[3 * v + axis] = toFloat(value);
        }
      }
      for (uint64_t v = 0; v < vertex_count && !fast_vertices; ++v) {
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
          if (colour.present()) colour.take(p, property.type, value, &raw.vertex_colors[4 * v]);
          if (vertex_uv && uv_property[0] == p) raw.vertex_uvs[2 * v] = float(value);
          // PLY's v, like OBJ's, grows upward from the image's bottom row.
          if (vertex_uv && uv_property[1] == p) raw.vertex_uvs[2 * v + 1] = float(1.0 - value);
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
      const PlyColour colour(*element);
      colour.warnIfPartial(*element, raw);
      const auto texcoord =
          std::find_if(element->properties.begin(), element->properties.end(),
                       [](const PlyProperty& q) { return q.is_list && q.name == "texcoord"; });
      const bool face_uv = texcoord != element->properties.end();
      const uint32_t texnumber = findScalar(*element, "texnumber");
      std::vector<float> face_uvs;  // this face's texcoord list
      uint8_t face_rgba[4] = {255, 255, 255, 255};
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
      // Faces of that layout that are triangles, with no list but the indices and nothing read
      // from them but the feature tag (aer's own files, most scanners'): records of one size,
      // taken whole while their corner count is 3; the first other face, and every face after it,
      // goes through the general path below. The general path per property and value was 0.25 s
      // of a 10M-face load.
      bool fast_triangles = fast_list && !colour.present() && !face_uv && texnumber == kInvalid;
      size_t record = 0, count_offset = 0, feature_offset = 0;
      for (uint32_t p = 0; p < element->properties.size(); ++p) {
        const PlyProperty& property = element->properties[p];
        if (&property == &*index_list) {
          count_offset = record;
          record += 1 + 3 * 4;
        } else if (property.is_list) {
          fast_triangles = false;
        } else {
          if (p == feature_property) feature_offset = record;
          record += plyTypeSize(property.type);
        }
      }
      const PlyType feature_type = feature_property == kInvalid
                                       ? PlyType::kUint8
                                       : element->properties[feature_property].type;
      uint64_t fast_count = 0;
      for (; fast_triangles && fast_count < element->count; ++fast_count) {
        const uint64_t f = fast_count;
        if ((f & kProgressMask) == kProgressMask)
          report(progress, "reading", kReadShare * reader.share());
        const char* at = reader.peek(record);
        if (at == nullptr || at[count_offset] != 3) break;
        reader.take(record);
        uint32_t corner[3];
        std::memcpy(corner, at + count_offset + 1, sizeof corner);
        for (const uint32_t index : corner) {
          if (index >= vertex_count) {
            const int64_t value =
                signed_index ? int64_t(static_cast<int32_t>(index)) : int64_t(index);
            fail(path, "face " + std::to_string(f) + " has vertex index " + std::to_string(value) +
                           " out of range (" + std::to_string(vertex_count) + " vertices)");
          }
        }
        ++raw.polygon_count;
        raw.indices.insert(raw.indices.end(), corner, corner + 3);
        if (feature_property == kInvalid) continue;
        const double feature = PlyBodyReader::nativeScalar(at + feature_offset, feature_type);
        if (!(feature >= 0.0 && feature <= 3.0 && feature == std::floor(feature))) {
          fail(path, "face " + std::to_string(f) + " has feature " + formatNumber(feature) +
                         " (expected 0 to 3)");
        }
        raw.face_feature.push_back(static_cast<uint8_t>(feature));
      }
      for (uint64_t f = fast_count; f < element->count; ++f) {
        if ((f & kProgressMask) == kProgressMask)
          report(progress, "reading", kReadShare * reader.share());
        double feature = 0.0, texture_number = 0.0;
        for (uint32_t p = 0; p < element->properties.size(); ++p) {
          const PlyProperty& property = element->properties[p];
          if (!property.is_list) {
            const double value = reader.readScalar(property.type);
            if (p == feature_property) feature = value;
            if (p == texnumber) texture_number = value;
            if (colour.present()) colour.take(p, property.type, value, face_rgba);
            continue;
          }
          if (face_uv && &property == &*texcoord) {
            const uint32_t n = reader.readListCount(property.count_type);
            face_uvs.clear();
            for (uint32_t i = 0; i < n; ++i)
              face_uvs.push_back(float(reader.readScalar(property.type)));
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
        const size_t first_triangle = raw.indices.size() / 3;
        appendFan(raw, static_cast<uint32_t>(corners.size()),
                  [&](uint32_t i) { return corners[i]; });
        const size_t triangles = raw.indices.size() / 3 - first_triangle;
        if (colour.present()) {
          for (size_t k = 0; k < 3 * triangles; ++k)
            raw.corner_colors.insert(raw.corner_colors.end(), face_rgba, face_rgba + 4);
        }
        if (face_uv) {
          // u v per corner of the polygon; a list of another length gives the face no texture.
          const bool fits = face_uvs.size() == 2 * corners.size() &&
                            std::isfinite(texture_number) && texture_number >= 0.0 &&
                            texture_number < 65535.0;
          for (size_t k = 0; k < triangles; ++k) {
            const size_t fan[3] = {0, k + 1, k + 2};
            for (size_t c : fan) {
              raw.corner_uvs.push_back(fits ? face_uvs[2 * c] : 0.0f);
              raw.corner_uvs.push_back(fits ? 1.0f - face_uvs[2 * c + 1] : 0.0f);
            }
            raw.face_texture.push_back(fits ? static_cast<uint16_t>(texture_number) : kNoTexture);
          }
        }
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

// The textures of MeshLab's `comment TextureFile` lines, for the faces' texnumber (face
// texcoord) or, with vertex u v, the first of them for every face.
void plyTextures(const std::string& path, const PlyHeader& header, RawMesh& raw) {
  const bool vertex_uv = !raw.vertex_uvs.empty();
  if (!raw.corner_uvs.empty() || vertex_uv) {
    if (header.texture_files.empty()) {
      raw.face_texture.clear();  // coordinates without an image: nothing to show
      return;
    }
    std::vector<uint16_t> id_of;
    for (const std::string& name : header.texture_files) {
      if (id_of.size() >= kMaxTextures) break;
      Texture texture;
      std::string why;
      if (readTextureFile(path, name, texture, why)) {
        id_of.push_back(static_cast<uint16_t>(raw.textures.size()));
        raw.textures.push_back(std::move(texture));
      } else {
        id_of.push_back(kNoTexture);
        raw.warnings.push_back(why + ": faces drawn without it");
      }
    }
    if (raw.corner_uvs.empty()) raw.face_texture.assign(raw.indices.size() / 3, 0);
    for (uint16_t& t : raw.face_texture) t = t < id_of.size() ? id_of[t] : kNoTexture;
  }
}

}  // namespace

bool claimsPly(const std::string& ext, std::string_view prefix) {
  return looksLikePly(ext, prefix);
}

RawMesh readPlyBytes(const std::string& path, std::string_view bytes,
                     const ProgressCallback& progress) {
  std::vector<std::string> warnings;
  const PlyHeader header = parsePlyHeader(path, bytes.substr(0, kMaxPlyHeaderBytes), warnings);
  checkPlyCounts(path, header, bytes.size());
  RawMesh raw = readPly(path, header, bytes, progress);
  plyTextures(path, header, raw);
  raw.warnings.insert(raw.warnings.begin(), warnings.begin(), warnings.end());
  return raw;
}

}  // namespace aer::io
