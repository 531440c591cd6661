#pragma once
// The mesh readers behind loadMesh (load.cpp holds the registry of formats: which reader takes a
// file, by its extension and first bytes): one file per format, each giving the triangles as read
// (RawMesh), which load.cpp checks and welds (weld.cpp). Internal to src/io.
// Errors: every reader throws aer::Error "<path>: <why>" (fail) on anything it cannot read.
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "../common/mapped_file.hpp"
#include "aer/error.hpp"
#include "aer/io.hpp"
#include "aer/mesh.hpp"
#include "aer/progress.hpp"

namespace aer::io {

[[noreturn]] inline void fail(const std::string& path, const std::string& why) {
  throw Error(path + ": " + why);
}

// Triangles as read, before welding; the output of every reader.
struct RawMesh {
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  std::vector<uint8_t> face_feature;  // per triangle, or empty
  // Appearance (SPEC §11, aer/appearance.hpp), each optional: per input vertex (PLY, glTF) or per
  // triangle corner (OBJ's vt, a PLY face colour); a corner array wins over a vertex one. The
  // weld turns them into the mesh's per-corner Appearance.
  std::vector<uint8_t> vertex_colors;  // RGBA, 4 per vertex
  std::vector<float> vertex_uvs;       // 2 per vertex
  std::vector<uint8_t> corner_colors;  // RGBA, 12 per triangle
  std::vector<float> corner_uvs;       // 6 per triangle
  std::vector<uint16_t> face_texture;  // per triangle (kNoTexture or an index into textures)
  std::vector<Texture> textures;
  uint64_t polygon_count = 0;     // faces of the file, any arity
  uint64_t point_line_count = 0;  // faces with fewer than three corners, skipped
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
inline constexpr float kReadShare = 0.6f;
inline constexpr float kCheckShare = 0.7f;
inline constexpr uint64_t kProgressMask = (uint64_t{1} << 18) - 1;
inline void report(const ProgressCallback& progress, const char* stage, float done) {
  if (progress) progress(stage, done);
}

// ---- file checks (read_common.cpp)
// Turns the usual user mistakes into plain messages before a parser reports something cryptic;
// returns the file's size (> 0).
uintmax_t checkReadableFile(const std::string& path);
// Reads at most max_bytes from the start of the file (the whole file when max_bytes is larger).
std::string readPrefix(const std::string& path, size_t max_bytes);
std::string readWholeFile(const std::string& path, uintmax_t size);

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

// ---- text (read_common.cpp)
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
std::string formatNumber(double value);
bool parseInt(std::string_view token, int64_t& value);
bool parseDouble(std::string_view token, double& value);
// A coordinate read as double, as float: beyond float's range it becomes +-infinity (which the
// finite check then reports) rather than undefined behaviour.
float toFloat(double value);

// ---- the readers: bytes is the whole file (mapped or in memory), path names it in errors.
// PLY (ply_read.cpp): by its magic whatever the name, as assimp would; the header is looked for
// in the first kMaxPlyHeaderBytes.
inline constexpr size_t kMaxPlyHeaderBytes = 1 << 20;
bool claimsPly(const std::string& ext, std::string_view prefix);
RawMesh readPlyBytes(const std::string& path, std::string_view bytes,
                     const ProgressCallback& progress);
// OFF (off_read.cpp) and OBJ (obj_read.cpp).
RawMesh readOffBytes(const std::string& path, std::string_view bytes,
                     const ProgressCallback& progress);
RawMesh readObjBytes(const std::string& path, std::string_view bytes,
                     const ProgressCallback& progress);
// assimp (assimp_read.cpp): every other format. memory: the file's bytes when they are in memory
// already (STL only), else assimp reads the file at path.
RawMesh readAssimp(const std::string& path, uintmax_t file_size, const std::string_view* memory);
// The glTF extension a .glb needs that assimp 5.2 cannot read, or "".
std::string gltfExtensionAssimpLacks(const std::string& path, uintmax_t file_size);

// DEM rasters (dem_read.cpp, SPEC §10): whether GDAL (when it can be loaded) recognises the file
// as a raster, and the raster read as a height-field mesh (no weld needed: the cells are
// distinct), info and warnings filled in.
bool claimsRaster(const std::string& path);
// header_only: fill info from the raster's header, read no cell, return an empty mesh.
Mesh readDem(const std::string& path, const LoadOptions& options, DemInfo& info,
             std::vector<std::string>& warnings, const ProgressCallback& progress,
             bool header_only = false);

// ---- textures (texture_read.cpp, stb_image; decodeTexture is aer/io.hpp's)
// A texture file that a model names (OBJ's map_Kd, a .gltf's uri), as the model wrote it:
// resolved against the model's folder, and read only at or below it (issue 28: a model from
// elsewhere must not make aer read, and an export embed, files outside its own folder; an
// absolute path or one through ".." that leaves the folder is refused with a warning). When the
// path as written does not exist, its file name alone is looked for in the model's folder (OBJ
// exporters often write the absolute path of the author's machine). On any failure: false and a
// warning in `why` that names the file.
// While one lives on this thread, resolveModelFile refuses every file: a model read from memory
// (loadMeshFromMemory) has no folder, whatever its name says.
class NoFilesBeside {
 public:
  NoFilesBeside();
  ~NoFilesBeside();
  NoFilesBeside(const NoFilesBeside&) = delete;
  NoFilesBeside& operator=(const NoFilesBeside&) = delete;
};
// The path rule alone (for MTL files too): found is the file to read.
bool resolveModelFile(const std::string& model_path, const std::string& written,
                      std::filesystem::path& found, std::string& why);
bool readTextureFile(const std::string& model_path, const std::string& written, Texture& texture,
                     std::string& why);

// A colour component in [0, 1] as a byte (rounded; clamped, NaN as 0).
uint8_t colourByte(double unit_value);
// A linear colour component (glTF's COLOR_0 and factors) as the sRGB-encoded byte of SPEC §11.
uint8_t linearToSrgbByte(double linear);

// weld.cpp: identical positions merged, unreferenced vertices dropped; fills stats' counts.
Mesh weldRaw(RawMesh&& raw, LoadStats& stats);

}  // namespace aer::io
