// Every format aer does not parse itself, through assimp: the scene graph flattened with its
// node transforms; and what assimp 5.2 cannot read of glTF.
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

#include "readers.hpp"

namespace aer::io {

namespace {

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

}  // namespace

RawMesh readAssimp(const std::string& path, uintmax_t file_size, const std::string_view* memory) {
  return readWithAssimp(path, file_size, memory);
}

std::string gltfExtensionAssimpLacks(const std::string& path, uintmax_t file_size) {
  return unreadableGltfExtension(path, file_size);
}

}  // namespace aer::io
