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
// without a line. Reads `v` (x y z; a w after them ignored; with six numbers or more, the last
// three of them the vertex's colour, in [0, 1] or [0, 255]), `vt` (u v), `f` (corners "i", "i/t",
// "i//n", "i/t/n"; 1-based, negative counting back from the last `v` or `vt` so far; any arity,
// fan-triangulated), `mtllib` and `usemtl` (SPEC §11: a material's Kd colour and map_Kd texture,
// mtl_read below); `l` and `p` are counted as faces without a surface; every other statement of
// the format (vn, g, o, s, curves ...) is skipped, as every OBJ reader does; a line ending in a
// backslash continues on the next. A keyword OBJ does not have is skipped with a warning; bytes
// no text file has (NUL and other control characters) are an error. A material library or a
// texture that cannot be read is a warning (the faces keep the material's colour, or white),
// never a failure of the load.

// One material of an MTL file: its diffuse colour and texture (index into RawMesh::textures, or
// kNoTexture).
struct ObjMaterial {
  uint8_t kd[4] = {255, 255, 255, 255};
  uint16_t texture = kNoTexture;
};

// The rest of a line after its keyword's options (map_Kd -s 1 1 1 -clamp on file.jpg): the file
// name, which may hold spaces.
std::string mapFileName(TextCursor& cursor) {
  // Options of MTL map statements and how many values each takes.
  static constexpr std::pair<std::string_view, int> kOptions[] = {
      {"-blendu", 1}, {"-blendv", 1},  {"-bm", 1},  {"-boost", 1}, {"-cc", 1},
      {"-clamp", 1},  {"-imfchan", 1}, {"-mm", 2},  {"-o", 3},     {"-s", 3},
      {"-t", 3},      {"-texres", 1},  {"-type", 1}};
  std::string rest;
  for (std::string_view token = cursor.token(false); !token.empty(); token = cursor.token(false)) {
    int skip = -1;
    if (rest.empty())
      for (const auto& [name, values] : kOptions)
        if (token == name) skip = values;
    if (skip >= 0) {
      // -o, -s and -t take one to three numbers: skip those that parse.
      for (int k = 0; k < skip; ++k) {
        const std::string_view value = cursor.token(false);
        double number = 0.0;
        if (skip == 3 && k > 0 && !parseDouble(value, number)) {
          rest.assign(value);
          break;
        }
      }
      continue;
    }
    if (!rest.empty()) rest.push_back(' ');
    rest.append(token);
  }
  return rest;
}

void readMtl(const std::string& obj_path, const std::string& written, RawMesh& raw,
             std::vector<std::pair<std::string, ObjMaterial>>& materials,
             std::vector<std::pair<std::string, uint16_t>>& texture_of) {
  std::filesystem::path file;
  std::string why;
  if (!resolveModelFile(obj_path, written, file, why)) {
    raw.warnings.push_back("material library " + why + ": faces drawn white");
    return;
  }
  std::string bytes;
  try {
    std::error_code ec;
    const uintmax_t size = std::filesystem::file_size(file, ec);
    if (ec) throw Error(ec.message());
    bytes = readWholeFile(file.string(), size);
  } catch (const Error& e) {
    raw.warnings.push_back("material library '" + written + "': " + e.what());
    return;
  }
  ObjMaterial* current = nullptr;
  TextCursor cursor(bytes, true);
  while (cursor.remaining() > 0) {
    const std::string_view keyword = cursor.token(false);
    if (keyword == "newmtl") {
      std::string name;
      for (std::string_view t = cursor.token(false); !t.empty(); t = cursor.token(false)) {
        if (!name.empty()) name.push_back(' ');
        name.append(t);
      }
      materials.emplace_back(name, ObjMaterial{});
      current = &materials.back().second;
    } else if (current != nullptr && keyword == "Kd") {
      double rgb[3] = {1.0, 1.0, 1.0};
      bool ok = true;
      for (double& c : rgb) ok = ok && parseDouble(cursor.token(false), c);
      if (ok)
        for (int k = 0; k < 3; ++k) current->kd[k] = colourByte(rgb[k]);
    } else if (current != nullptr && keyword == "map_Kd") {
      const std::string name = mapFileName(cursor);
      if (name.empty()) continue;
      auto known = std::find_if(texture_of.begin(), texture_of.end(),
                                [&](const auto& t) { return t.first == name; });
      if (known != texture_of.end()) {
        current->texture = known->second;
      } else if (raw.textures.size() < kMaxTextures) {
        Texture texture;
        std::string texture_why;
        uint16_t id = kNoTexture;
        if (readTextureFile(obj_path, name, texture, texture_why)) {
          id = static_cast<uint16_t>(raw.textures.size());
          raw.textures.push_back(std::move(texture));
        } else {
          raw.warnings.push_back(texture_why + ": faces drawn in the material's colour");
        }
        texture_of.emplace_back(name, id);
        current->texture = id;
      }
    }
    cursor.skipLine();
  }
}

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
  std::vector<uint32_t> corners;    // reused by every face
  std::vector<uint32_t> corner_vt;  // kInvalid: the corner names no texture coordinate
  std::vector<float> vt;            // u, v per `vt`, v as the file has it (0 at the bottom)
  std::vector<uint8_t> colors;      // RGB per `v`, while any vertex has one
  bool any_color = false;
  std::vector<std::pair<std::string, ObjMaterial>> materials;
  std::vector<std::pair<std::string, uint16_t>> texture_of;  // map_Kd name -> texture
  std::vector<uint16_t> face_material;                       // per triangle, or empty
  uint16_t material = kNoTexture;                            // usemtl's, index into materials
  bool any_material = false;
  bool any_uv = false;                // some corner has named a texture coordinate
  std::vector<uint32_t> triangle_vt;  // once any_uv: per triangle corner its vt, or kInvalid
  uint64_t odd_vertices = 0;          // `v` with five numbers: neither x y z w nor x y z r g b
  size_t first_odd_vertex = 0;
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
      // x y z [w] or x y z r g b: the colour columns after the coordinates.
      double extra[4];
      int count = 0;
      for (std::string_view token = cursor.token(false); !token.empty() && count < 4;
           token = cursor.token(false)) {
        if (!parseDouble(token, extra[count]))
          fail(path, "line " + std::to_string(start_line) + ": '" + std::string(token) +
                         "' is not a number");
        ++count;
      }
      const size_t vertex = raw.positions.size() / 3 - 1;
      if (count == 2 && odd_vertices++ == 0) first_odd_vertex = start_line;
      if (count >= 3) {
        if (!any_color) colors.assign(3 * vertex, 255);
        any_color = true;
        const double* c = extra + (count - 3);
        const bool bytes_scale = c[0] > 1.0 || c[1] > 1.0 || c[2] > 1.0;
        for (int k = 0; k < 3; ++k) colors.push_back(colourByte(bytes_scale ? c[k] / 255.0 : c[k]));
      } else if (any_color) {
        colors.insert(colors.end(), {255, 255, 255});
      }
    } else if (keyword == "vt") {
      double uv[2] = {0.0, 0.0};
      for (double& x : uv) {
        const std::string_view token = cursor.token(false);
        if (token.empty()) break;  // "vt u" alone: v is 0
        if (!parseDouble(token, x))
          fail(path, "line " + std::to_string(start_line) + ": '" + std::string(token) +
                         "' is not a number");
      }
      vt.push_back(static_cast<float>(uv[0]));
      vt.push_back(static_cast<float>(uv[1]));
    } else if (keyword == "mtllib") {
      // Names separated by blanks; a name with blanks in it is tried whole as well.
      std::string whole;
      std::vector<std::string> names;
      for (std::string_view t = cursor.token(false); !t.empty(); t = cursor.token(false)) {
        names.emplace_back(t);
        if (!whole.empty()) whole.push_back(' ');
        whole.append(t);
      }
      std::filesystem::path found;
      std::string why;
      if (names.size() > 1 && resolveModelFile(path, whole, found, why)) names = {whole};
      for (const std::string& name : names) readMtl(path, name, raw, materials, texture_of);
    } else if (keyword == "usemtl") {
      std::string name;
      for (std::string_view t = cursor.token(false); !t.empty(); t = cursor.token(false)) {
        if (!name.empty()) name.push_back(' ');
        name.append(t);
      }
      material = kNoTexture;
      for (size_t m = 0; m < materials.size(); ++m)
        if (materials[m].first == name) material = static_cast<uint16_t>(m);
      if (material != kNoTexture && !any_material) {
        face_material.assign(raw.indices.size() / 3, kNoTexture);
        any_material = true;
      }
    } else if (keyword == "f" || keyword == "fo" || keyword == "l" || keyword == "p") {
      const bool surface = keyword == "f" || keyword == "fo";
      corners.clear();
      corner_vt.clear();
      const int64_t defined = static_cast<int64_t>(raw.positions.size() / 3);
      const int64_t defined_vt = static_cast<int64_t>(vt.size() / 2);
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
        // The texture coordinate: the second field of i/t, i/t/n.
        uint32_t t_index = kInvalid;
        const size_t slash = token.find('/');
        if (slash != std::string_view::npos) {
          std::string_view t_text = token.substr(slash + 1);
          t_text = t_text.substr(0, t_text.find('/'));
          int64_t t = 0;
          if (!t_text.empty()) {
            if (!parseInt(t_text, t) || t == 0)
              fail(path, "cannot parse: line " + std::to_string(start_line) + ": '" +
                             std::string(token) + "' has no texture coordinate index");
            const int64_t r = t < 0 ? defined_vt + t : t - 1;
            if (r < 0 || r >= int64_t{kInvalid})
              fail(path, "line " + std::to_string(start_line) + ": texture coordinate index " +
                             std::to_string(t) + " out of range (" + std::to_string(defined_vt) +
                             " so far)");
            t_index = static_cast<uint32_t>(r);
          }
        }
        corner_vt.push_back(t_index);
      }
      if (surface) {
        const size_t first_triangle = raw.indices.size() / 3;
        appendFan(raw, static_cast<uint32_t>(corners.size()),
                  [&](uint32_t i) { return corners[i]; });
        const size_t triangles = raw.indices.size() / 3 - first_triangle;
        for (size_t k = 0; k < triangles; ++k) {
          const uint32_t fan[3] = {0, uint32_t(k + 1), uint32_t(k + 2)};
          // Corner vt indices once some face names one, the corners before naming none.
          if (!any_uv &&
              std::any_of(fan, fan + 3, [&](uint32_t c) { return corner_vt[c] != kInvalid; })) {
            any_uv = true;
            triangle_vt.assign(raw.indices.size() - 3 * (triangles - k), kInvalid);
          }
          if (any_uv)
            for (const uint32_t c : fan) triangle_vt.push_back(corner_vt[c]);
          if (any_material) face_material.push_back(material);
        }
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
  // Texture coordinates, checked against every `vt` of the file as vertex indices are.
  const size_t vt_count = vt.size() / 2;
  if (any_uv) {
    triangle_vt.resize(raw.indices.size(), kInvalid);
    raw.corner_uvs.assign(2 * raw.indices.size(), 0.0f);
    for (size_t c = 0; c < triangle_vt.size(); ++c) {
      const uint32_t t = triangle_vt[c];
      if (t == kInvalid) continue;
      if (t >= vt_count)
        fail(path, "face " + std::to_string(c / 3) + " has texture coordinate index " +
                       std::to_string(uint64_t{t} + 1) + " out of range (" +
                       std::to_string(vt_count) + " texture coordinates)");
      raw.corner_uvs[2 * c] = vt[2 * size_t(t)];
      // OBJ's v grows upward; Appearance's downward from the image's top row.
      raw.corner_uvs[2 * c + 1] = 1.0f - vt[2 * size_t(t) + 1];
    }
  }
  // Colours: the vertex's colour times its material's Kd, unless the material has a texture
  // (which is shown as it is, as MeshLab and Sketchfab show it).
  if (any_material || any_color) {
    if (any_color && colors.size() < raw.positions.size()) colors.resize(raw.positions.size(), 255);
    raw.corner_colors.resize(4 * raw.indices.size());
    if (any_material) raw.face_texture.assign(raw.indices.size() / 3, kNoTexture);
    for (size_t c = 0; c < raw.indices.size(); ++c) {
      const uint16_t m = any_material ? face_material[c / 3] : kNoTexture;
      const ObjMaterial* mat = m == kNoTexture ? nullptr : &materials[m].second;
      const bool textured = mat != nullptr && mat->texture != kNoTexture;
      uint8_t* out = &raw.corner_colors[4 * c];
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = any_color ? colors[3 * size_t(raw.indices[c]) + k] : 255;
        const uint32_t kd = mat != nullptr && !textured ? mat->kd[k] : 255;
        out[k] = static_cast<uint8_t>((v * kd + 127) / 255);
      }
      out[3] = 255;
      if (textured && !raw.corner_uvs.empty()) raw.face_texture[c / 3] = mat->texture;
    }
  }
  if (odd_vertices > 0)
    raw.warnings.push_back(std::to_string(odd_vertices) + " vertex line" +
                           (odd_vertices == 1 ? "" : "s") +
                           " with five numbers, neither x y z w nor x y z r g b (the first, line " +
                           std::to_string(first_odd_vertex) + "): the last two ignored");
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
