// Binary little-endian PLY output. The bytes depend only on the mesh (fixed header comment, no
// timestamp or version), so equal meshes give byte-identical files (DESIGN "Determinism").
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "aer/error.hpp"
#include "aer/io.hpp"

namespace aer {

namespace {

// Appends values in little-endian order whatever the host is, so files are portable.
class LittleEndianBuffer {
 public:
  explicit LittleEndianBuffer(size_t reserve_bytes) { bytes_.reserve(reserve_bytes); }

  void text(const std::string& s) { bytes_.insert(bytes_.end(), s.begin(), s.end()); }
  void u8(uint8_t v) { bytes_.push_back(v); }
  void u32(uint32_t v) {
    if constexpr (std::endian::native == std::endian::big) v = swap32(v);
    const size_t at = bytes_.size();
    bytes_.resize(at + 4);
    std::memcpy(bytes_.data() + at, &v, 4);
  }
  void f32(float v) { u32(std::bit_cast<uint32_t>(v)); }

  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  static uint32_t swap32(uint32_t v) {
    return (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
  }
  std::vector<uint8_t> bytes_;
};

}  // namespace

void requirePlyName(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".ply") return;
  throw Error(path + ": aer writes meshes as PLY (.ply), not " +
              (ext.empty() ? std::string("a name without an extension") : "'" + ext + "'"));
}

void writePly(const std::string& path, const Mesh& mesh, const std::vector<uint8_t>& face_rgb,
              const std::vector<uint8_t>& vertex_rgb) {
  const uint32_t vertex_count = mesh.vertexCount();
  const uint32_t face_count = mesh.faceCount();
  const bool with_feature = !mesh.face_feature.empty();
  const bool with_rgb = !face_rgb.empty() && face_rgb.size() == 3 * static_cast<size_t>(face_count);
  const bool with_vertex_rgb =
      !vertex_rgb.empty() && vertex_rgb.size() == 3 * static_cast<size_t>(vertex_count);
  // A size mismatch is a caller bug; writing a file whose faces and tags disagree would hide it.
  if (with_feature && mesh.face_feature.size() != face_count) {
    throw Error(path + ": cannot write: face_feature has " +
                std::to_string(mesh.face_feature.size()) + " entries for " +
                std::to_string(face_count) + " faces");
  }
  if (!face_rgb.empty() && !with_rgb) {
    throw Error(path + ": cannot write: face colours have " + std::to_string(face_rgb.size()) +
                " bytes for " + std::to_string(face_count) + " faces");
  }
  if (!vertex_rgb.empty() && !with_vertex_rgb) {
    throw Error(path + ": cannot write: vertex colours have " + std::to_string(vertex_rgb.size()) +
                " bytes for " + std::to_string(vertex_count) + " vertices");
  }

  std::string header = "ply\nformat binary_little_endian 1.0\ncomment aer\n";
  header += "element vertex " + std::to_string(vertex_count) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (with_vertex_rgb) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  header += "element face " + std::to_string(face_count) + "\n";
  header += "property list uchar uint vertex_indices\n";
  if (with_feature) header += "property uchar feature\n";
  if (with_rgb) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  header += "end_header\n";

  const size_t face_bytes = 13 + (with_feature ? 1 : 0) + (with_rgb ? 3 : 0);
  const size_t vertex_bytes = 12 + (with_vertex_rgb ? 3 : 0);
  LittleEndianBuffer out(header.size() + vertex_bytes * vertex_count + face_bytes * face_count);
  out.text(header);
  for (uint32_t v = 0; v < vertex_count; ++v) {
    out.f32(mesh.positions[3 * size_t(v)]);
    out.f32(mesh.positions[3 * size_t(v) + 1]);
    out.f32(mesh.positions[3 * size_t(v) + 2]);
    if (with_vertex_rgb) {
      out.u8(vertex_rgb[3 * size_t(v)]);
      out.u8(vertex_rgb[3 * size_t(v) + 1]);
      out.u8(vertex_rgb[3 * size_t(v) + 2]);
    }
  }
  for (uint32_t f = 0; f < face_count; ++f) {
    out.u8(3);
    out.u32(mesh.indices[3 * f]);
    out.u32(mesh.indices[3 * f + 1]);
    out.u32(mesh.indices[3 * f + 2]);
    if (with_feature) out.u8(mesh.face_feature[f]);
    if (with_rgb) {
      out.u8(face_rgb[3 * f]);
      out.u8(face_rgb[3 * f + 1]);
      out.u8(face_rgb[3 * f + 2]);
    }
  }
  writeFileAtomic(path, out.bytes().data(), out.bytes().size());
}

}  // namespace aer
