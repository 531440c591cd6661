// Every format aer does not parse itself, through assimp: the scene graph flattened with its
// node transforms; and what assimp 5.2 cannot read of glTF.
#include <assimp/material.h>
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
struct DeclaredPrimitive {
  uint64_t triangles = 0;
  uint64_t vertices = 0;  // its POSITION count
};
std::vector<DeclaredPrimitive> gltfDeclaredTriangles(const std::string& path, uintmax_t file_size) {
  const nlohmann::json j = gltfJson(path, file_size);
  std::vector<DeclaredPrimitive> out;
  if (j.is_discarded() || !j.is_object() || !j.contains("meshes")) return out;
  // Every field checked for its type: json::value of a field of another type throws.
  const nlohmann::json accessors = j.contains("accessors") && j["accessors"].is_array()
                                       ? j["accessors"]
                                       : nlohmann::json::array();
  auto count = [&](const nlohmann::json& index) -> uint64_t {
    if (!index.is_number_unsigned() || index.get<uint64_t>() >= accessors.size()) return 0;
    const nlohmann::json& a = accessors[index.get<size_t>()];
    if (!a.is_object() || !a.contains("count") || !a["count"].is_number_unsigned()) return 0;
    return a["count"].get<uint64_t>();
  };
  for (const nlohmann::json& mesh : j["meshes"]) {
    if (!mesh.is_object() || !mesh.contains("primitives")) continue;
    for (const nlohmann::json& primitive : mesh["primitives"]) {
      if (!primitive.is_object()) continue;
      const int mode = primitive.contains("mode") && primitive["mode"].is_number_integer()
                           ? primitive["mode"].get<int>()
                           : 4;
      uint64_t n = 0, vertices = 0;
      if (primitive.contains("attributes") && primitive["attributes"].is_object() &&
          primitive["attributes"].contains("POSITION"))
        vertices = count(primitive["attributes"]["POSITION"]);
      n = primitive.contains("indices") ? count(primitive["indices"]) : vertices;
      out.push_back({mode == 4 ? n / 3 : (mode == 5 || mode == 6) && n >= 3 ? n - 2 : 0, vertices});
    }
  }
  return out;
}

TextureWrap wrapOf(int mode) {
  if (mode == aiTextureMapMode_Clamp || mode == aiTextureMapMode_Decal)
    return TextureWrap::kClampToEdge;
  if (mode == aiTextureMapMode_Mirror) return TextureWrap::kMirroredRepeat;
  return TextureWrap::kRepeat;
}

// What one aiMaterial shows (SPEC §11): its constant colour and base-colour texture.
struct AssimpMaterial {
  uint8_t factor[4] = {255, 255, 255, 255};
  uint16_t texture = kNoTexture;
  unsigned uv_set = 0;
};

// The scene's materials, their textures read (embedded, or files beside the model under the path
// rule of readTextureFile) into raw.textures; a texture that cannot be read is a warning.
std::vector<AssimpMaterial> assimpMaterials(const std::string& path, const aiScene* scene,
                                            bool gltf, RawMesh& raw) {
  std::vector<AssimpMaterial> out(scene->mNumMaterials);
  std::vector<std::pair<std::string, uint16_t>> texture_of;
  for (unsigned m = 0; m < scene->mNumMaterials; ++m) {
    const aiMaterial* material = scene->mMaterials[m];
    AssimpMaterial& a = out[m];
    aiColor4D colour(1.0f, 1.0f, 1.0f, 1.0f);
    bool have_colour = material->Get(AI_MATKEY_BASE_COLOR, colour) == AI_SUCCESS;
    if (!have_colour) have_colour = material->Get(AI_MATKEY_COLOR_DIFFUSE, colour) == AI_SUCCESS;
    if (have_colour) {
      const float rgba[4] = {colour.r, colour.g, colour.b, colour.a};
      for (int k = 0; k < 4; ++k)
        a.factor[k] = k < 3 && gltf ? linearToSrgbByte(rgba[k]) : colourByte(rgba[k]);
    }
    aiTextureType type = aiTextureType_BASE_COLOR;
    if (material->GetTextureCount(type) == 0) type = aiTextureType_DIFFUSE;
    if (material->GetTextureCount(type) == 0) continue;
    aiString name;
    unsigned uv_set = 0;
    aiTextureMapMode modes[2] = {aiTextureMapMode_Wrap, aiTextureMapMode_Wrap};
    if (material->GetTexture(type, 0, &name, nullptr, &uv_set) != AI_SUCCESS) continue;
    material->Get(AI_MATKEY_MAPPINGMODE_U(type, 0), modes[0]);
    material->Get(AI_MATKEY_MAPPINGMODE_V(type, 0), modes[1]);
    a.uv_set = uv_set;
    const std::string key = std::string(name.C_Str()) + "#" + std::to_string(int(modes[0])) + "," +
                            std::to_string(int(modes[1]));
    auto known = std::find_if(texture_of.begin(), texture_of.end(),
                              [&](const auto& t) { return t.first == key; });
    if (known != texture_of.end()) {
      a.texture = known->second;
      continue;
    }
    if (raw.textures.size() >= kMaxTextures) continue;
    Texture texture;
    std::string why;
    bool ok = false;
    if (const aiTexture* embedded = scene->GetEmbeddedTexture(name.C_Str())) {
      texture.name = name.C_Str()[0] == '*' ? "embedded #" + std::string(name.C_Str() + 1)
                                            : std::string(name.C_Str());
      if (embedded->mHeight == 0) {
        ok = decodeTexture(
            std::string_view(reinterpret_cast<const char*>(embedded->pcData), embedded->mWidth),
            texture, why);
      } else if (embedded->mWidth > 0) {
        texture.width = embedded->mWidth;
        texture.height = embedded->mHeight;
        texture.rgba.resize(size_t(4) * texture.width * texture.height);
        for (size_t i = 0; i < size_t(texture.width) * texture.height; ++i) {
          const aiTexel& t = embedded->pcData[i];
          const uint8_t rgba[4] = {t.r, t.g, t.b, t.a};
          std::memcpy(&texture.rgba[4 * i], rgba, 4);
        }
        ok = true;
      }
      if (!ok) why = "texture " + texture.name + ": " + (why.empty() ? "empty" : why);
    } else {
      ok = readTextureFile(path, name.C_Str(), texture, why);
    }
    uint16_t id = kNoTexture;
    if (ok) {
      texture.wrap_s = wrapOf(modes[0]);
      texture.wrap_t = wrapOf(modes[1]);
      id = static_cast<uint16_t>(raw.textures.size());
      raw.textures.push_back(std::move(texture));
    } else {
      raw.warnings.push_back(why + ": faces drawn in the material's colour");
    }
    texture_of.emplace_back(key, id);
    a.texture = id;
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
    const std::vector<DeclaredPrimitive> declared = gltfDeclaredTriangles(path, file_size);
    if (declared.size() == scene->mNumMeshes) {
      for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
        const aiMesh* mesh = scene->mMeshes[m];
        const bool triangles =
            (mesh->mPrimitiveTypes & (aiPrimitiveType_POINT | aiPrimitiveType_LINE)) == 0;
        // Only where the aiMesh is surely this primitive: assimp does not always keep the
        // file's order (TextureSettingsTest.glb).
        if (triangles && mesh->mNumVertices == declared[m].vertices &&
            mesh->mNumFaces < declared[m].triangles)
          fail(path, "primitive " + std::to_string(m) + ": " +
                         std::to_string(declared[m].triangles - mesh->mNumFaces) + " of its " +
                         std::to_string(declared[m].triangles) +
                         " triangles have a vertex index out of range (" +
                         std::to_string(mesh->mNumVertices) + " vertices)");
      }
    }
  }

  RawMesh raw;
  if (scene->mRootNode == nullptr) return raw;
  const bool gltf = ext == ".gltf" || ext == ".glb";
  const std::vector<AssimpMaterial> materials = assimpMaterials(path, scene, gltf, raw);
  // Appearance arrays are made once some mesh has something to show (a colour, a texture, a
  // material that is not white), with white and no texture for the vertices and faces before.
  bool coloured = false, textured = false;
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
      // SPEC §11: the vertex colour times the material's factor, and the texture's coordinates.
      const AssimpMaterial* material =
          mesh->mMaterialIndex < materials.size() ? &materials[mesh->mMaterialIndex] : nullptr;
      const bool has_factor =
          material != nullptr &&
          std::any_of(material->factor, material->factor + 3, [](uint8_t b) { return b != 255; });
      const aiColor4D* colours = mesh->mColors[0];
      const bool has_texture = material != nullptr && material->texture != kNoTexture &&
                               material->uv_set < AI_MAX_NUMBER_OF_TEXTURECOORDS &&
                               mesh->mTextureCoords[material->uv_set] != nullptr;
      if ((colours != nullptr || has_factor) && !coloured) {
        raw.vertex_colors.assign(4 * size_t(base), 255);
        coloured = true;
      }
      if (coloured) {
        for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
          float c[4] = {1.0f, 1.0f, 1.0f, 1.0f};
          if (colours != nullptr)
            c[0] = colours[v].r, c[1] = colours[v].g, c[2] = colours[v].b, c[3] = colours[v].a;
          for (int k = 0; k < 4; ++k) {
            const uint32_t vertex =
                k < 3 && gltf ? linearToSrgbByte(c[k]) : colourByte(double(c[k]));
            const uint32_t factor = material != nullptr ? material->factor[k] : 255;
            raw.vertex_colors.push_back(static_cast<uint8_t>((vertex * factor + 127) / 255));
          }
        }
      }
      if (has_texture && !textured) {
        raw.vertex_uvs.assign(2 * size_t(base), 0.0f);
        raw.face_texture.assign(raw.indices.size() / 3, kNoTexture);
        textured = true;
      }
      if (textured) {
        const aiVector3D* uv = has_texture ? mesh->mTextureCoords[material->uv_set] : nullptr;
        for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
          // assimp's v grows upward (OpenGL's); Appearance's from the image's top row.
          raw.vertex_uvs.push_back(uv != nullptr ? uv[v].x : 0.0f);
          raw.vertex_uvs.push_back(uv != nullptr ? 1.0f - uv[v].y : 0.0f);
        }
      }
      const uint16_t face_texture = has_texture ? material->texture : kNoTexture;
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
        if (textured) raw.face_texture.resize(raw.indices.size() / 3, face_texture);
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
