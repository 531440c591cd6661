// glTF binaries with KHR_mesh_quantization and EXT_meshopt_compression (gltf_read.hpp). Every
// offset, count and index of the file is checked before it is used: the file may be hostile.
#include "gltf_read.hpp"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "aer/error.hpp"
#include "aer/io.hpp"
#include "aer/mesh.hpp"
#include "readers.hpp"

namespace aer::io {

namespace {

using nlohmann::json;

constexpr uint64_t kMaxElements = uint64_t{1} << 31;  // per accessor: more is not a mesh aer holds

[[noreturn]] void fail(const std::string& name, const std::string& why) {
  throw Error(name + ": " + why);
}

class Reader {
 public:
  Reader(const std::string& name, std::string_view bytes) : name_(name) {
    if (bytes.size() < 20 || bytes.compare(0, 4, "glTF") != 0) fail(name, "not a glTF binary");
    uint32_t header[3];
    std::memcpy(header, bytes.data(), 12);
    if (header[1] != 2) fail(name, "glTF binary version " + std::to_string(header[1]) + ", not 2");
    const size_t length = std::min<size_t>(header[2], bytes.size());
    size_t at = 12;
    bool have_json = false;
    while (at + 8 <= length) {
      uint32_t chunk[2];
      std::memcpy(chunk, bytes.data() + at, 8);
      if (chunk[0] > length - at - 8) fail(name, "a chunk runs past the end of the file");
      const std::string_view body = bytes.substr(at + 8, chunk[0]);
      if (chunk[1] == 0x4E4F534Au && !have_json) {
        doc_ = json::parse(body, nullptr, false);
        if (doc_.is_discarded() || !doc_.is_object()) fail(name, "cannot parse its JSON chunk");
        have_json = true;
      } else if (chunk[1] == 0x004E4942u && bin_.empty()) {
        bin_ = body;
      }
      at += 8 + size_t{chunk[0]};
    }
    if (!have_json) fail(name, "no JSON chunk");
    for (const char* key : {"accessors", "bufferViews", "buffers", "meshes", "nodes"})
      if (doc_.contains(key) && !doc_[key].is_array())
        fail(name, std::string(key) + " is not an array");
    if (doc_.contains("extensionsRequired") && doc_["extensionsRequired"].is_array())
      for (const json& e : doc_["extensionsRequired"])
        if (!e.is_string() || (e != "KHR_mesh_quantization" && e != "EXT_meshopt_compression"))
          fail(name, "requires the glTF extension " + (e.is_string() ? e.get<std::string>() : "?") +
                         ", which aer does not read");
  }

  GltfTriangles read() {
    GltfTriangles out;
    const json& nodes = list("nodes");
    std::vector<uint32_t> roots;
    if (doc_.contains("scenes") && doc_["scenes"].is_array() && !doc_["scenes"].empty()) {
      const size_t scene = index(doc_.value("scene", json(0)), doc_["scenes"].size(), "scene");
      const json& s = doc_["scenes"][scene];
      if (s.is_object() && s.contains("nodes"))
        for (const json& n : array(s["nodes"], "scene nodes"))
          roots.push_back(uint32_t(index(n, nodes.size(), "scene node")));
    } else {
      // No scene: every node that is no node's child.
      std::vector<uint8_t> child(nodes.size(), 0);
      for (const json& n : nodes)
        if (n.is_object() && n.contains("children"))
          for (const json& c : array(n["children"], "children"))
            child[index(c, nodes.size(), "child node")] = 1;
      for (uint32_t i = 0; i < nodes.size(); ++i)
        if (!child[i]) roots.push_back(i);
    }
    struct Pending {
      uint32_t node;
      glm::dmat4 parent;
    };
    std::vector<Pending> stack;
    for (auto r = roots.rbegin(); r != roots.rend(); ++r) stack.push_back({*r, glm::dmat4(1.0)});
    uint64_t visits = 0;
    while (!stack.empty()) {
      const Pending p = stack.back();
      stack.pop_back();
      // A node graph is a forest; a cycle or shared children would never end.
      if (++visits > nodes.size()) fail(name_, "the node graph is not a tree (a cycle?)");
      const json& node = nodes[p.node];
      if (!node.is_object()) fail(name_, "node " + std::to_string(p.node) + " is not an object");
      const glm::dmat4 global = p.parent * localMatrix(node);
      if (node.contains("children")) {
        const json& children = array(node["children"], "children");
        for (size_t c = children.size(); c-- > 0;)
          stack.push_back({uint32_t(index(children[c], nodes.size(), "child node")), global});
      }
      if (node.contains("mesh")) addMesh(out, index(node["mesh"], meshes().size(), "mesh"), global);
    }
    return out;
  }

 private:
  // A top-level array of the document (checked to be one), or an empty one.
  const json& list(const char* key) {
    static const json empty = json::array();
    return doc_.contains(key) ? doc_[key] : empty;
  }
  const json& meshes() { return list("meshes"); }
  const json& array(const json& j, const char* what) {
    if (!j.is_array()) fail(name_, std::string(what) + " is not an array");
    return j;
  }
  size_t index(const json& j, size_t size, const char* what) {
    if (!j.is_number_unsigned() || j.get<uint64_t>() >= size)
      fail(name_, std::string(what) + " index out of range");
    return j.get<size_t>();
  }
  uint64_t number(const json& obj, const char* key, uint64_t fallback) {
    if (!obj.contains(key)) return fallback;
    if (!obj[key].is_number_unsigned()) fail(name_, std::string(key) + " is not a count");
    return obj[key].get<uint64_t>();
  }
  // (json::value of a field of another type throws its own exception, not a message of ours.)
  bool flag(const json& obj, const char* key, bool fallback) {
    if (!obj.contains(key)) return fallback;
    if (!obj[key].is_boolean()) fail(name_, std::string(key) + " is not true or false");
    return obj[key].get<bool>();
  }
  std::string text(const json& obj, const char* key, const std::string& fallback) {
    if (!obj.contains(key)) return fallback;
    if (!obj[key].is_string()) fail(name_, std::string(key) + " is not a string");
    return obj[key].get<std::string>();
  }

  glm::dmat4 localMatrix(const json& node) {
    const auto numbers = [&](const char* key, size_t n) {
      std::vector<double> v;
      for (const json& x : array(node[key], key)) {
        if (!x.is_number()) fail(name_, std::string("node ") + key + " holds a non-number");
        v.push_back(x.get<double>());
      }
      if (v.size() != n)
        fail(name_, std::string("node ") + key + " has " + std::to_string(v.size()) +
                        " numbers, not " + std::to_string(n));
      return v;
    };
    if (node.contains("matrix")) {
      const std::vector<double> m = numbers("matrix", 16);
      glm::dmat4 out;
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) out[c][r] = m[size_t(4 * c + r)];
      return out;
    }
    glm::dmat4 out(1.0);
    if (node.contains("translation")) {
      const std::vector<double> t = numbers("translation", 3);
      out[3] = glm::dvec4(t[0], t[1], t[2], 1.0);
    }
    if (node.contains("rotation")) {
      const std::vector<double> q = numbers("rotation", 4);  // x, y, z, w
      out = out * glm::mat4_cast(glm::normalize(glm::dquat(q[3], q[0], q[1], q[2])));
    }
    if (node.contains("scale")) {
      const std::vector<double> s = numbers("scale", 3);
      out[0] *= s[0];
      out[1] *= s[1];
      out[2] *= s[2];
    }
    return out;
  }

  // A buffer view's bytes: the BIN chunk's, or decoded by meshoptimizer. Decoded views are kept.
  std::string_view view(size_t v) {
    const json& views = list("bufferViews");
    if (v >= views.size() || !views[v].is_object()) fail(name_, "buffer view index out of range");
    const json& bv = views[v];
    if (bv.contains("extensions") && bv["extensions"].is_object() &&
        bv["extensions"].contains("EXT_meshopt_compression")) {
      auto cached = decoded_.find(v);
      if (cached != decoded_.end()) return cached->second;
      const json& ext = bv["extensions"]["EXT_meshopt_compression"];
      if (!ext.is_object()) fail(name_, "EXT_meshopt_compression is not an object");
      const std::string_view source = bufferRange(ext, "compressed buffer view");
      const uint64_t count = number(ext, "count", 0), stride = number(ext, "byteStride", 0);
      if (count > kMaxElements || stride == 0 || stride > 256)
        fail(name_, "compressed buffer view: count or byteStride out of range");
      std::string& out = decoded_[v];
      out.resize(count * stride);
      const std::string mode = text(ext, "mode", std::string());
      const std::string filter = text(ext, "filter", "NONE");
      auto* dst = reinterpret_cast<unsigned char*>(out.data());
      const auto* src = reinterpret_cast<const unsigned char*>(source.data());
      int rc = -1;
      if (mode == "ATTRIBUTES") {
        if (stride % 4 != 0)
          fail(name_, "compressed attributes of a byteStride not a multiple of 4");
        rc = meshopt_decodeVertexBuffer(dst, count, stride, src, source.size());
        if (rc == 0 && filter == "OCTAHEDRAL" && (stride == 4 || stride == 8))
          meshopt_decodeFilterOct(dst, count, stride);
        else if (rc == 0 && filter == "QUATERNION" && stride == 8)
          meshopt_decodeFilterQuat(dst, count, stride);
        else if (rc == 0 && filter == "EXPONENTIAL")
          meshopt_decodeFilterExp(dst, count, stride);
        else if (rc == 0 && filter != "NONE")
          fail(name_, "compressed buffer view: filter " + filter + " of byteStride " +
                          std::to_string(stride) + " is not meshoptimizer's");
      } else if (mode == "TRIANGLES" || mode == "INDICES") {
        if (stride != 2 && stride != 4) fail(name_, "compressed indices of byteStride not 2 or 4");
        if (mode == "TRIANGLES" && count % 3 != 0)
          fail(name_, "compressed triangles not in threes");
        rc = mode == "TRIANGLES"
                 ? meshopt_decodeIndexBuffer(dst, count, stride, src, source.size())
                 : meshopt_decodeIndexSequence(dst, count, stride, src, source.size());
      } else {
        fail(name_, "compressed buffer view of unknown mode \"" + mode + "\"");
      }
      if (rc != 0) fail(name_, "a compressed buffer view does not decode (damaged?)");
      return out;
    }
    return bufferRange(bv, "buffer view");
  }

  // The bytes [byteOffset, byteOffset + byteLength) of the buffer an object names: only the BIN
  // chunk has data (external and data-URI buffers are not read).
  std::string_view bufferRange(const json& obj, const char* what) {
    const json& buffers = list("buffers");
    const size_t b = index(obj.value("buffer", json(0)), buffers.size(), "buffer");
    if (buffers[b].is_object() && buffers[b].contains("uri"))
      fail(name_, "external or data-URI buffers are not read (a .glb that holds its data is)");
    if (b != 0) fail(name_, std::string(what) + " in a buffer that holds no data");
    const uint64_t offset = number(obj, "byteOffset", 0), length = number(obj, "byteLength", 0);
    if (offset > bin_.size() || length > bin_.size() - offset)
      fail(name_, std::string(what) + " runs past the binary chunk");
    return bin_.substr(offset, length);
  }

  struct Accessor {
    std::string_view bytes;  // from the first element
    uint64_t count = 0, stride = 0;
    int component = 0;
    int components = 0;
    bool normalized = false;
  };
  Accessor accessor(const json& index_json) {
    const json& accessors = list("accessors");
    const json& a = accessors[index(index_json, accessors.size(), "accessor")];
    if (!a.is_object()) fail(name_, "an accessor is not an object");
    if (a.contains("sparse")) fail(name_, "sparse accessors are not read");
    if (!a.contains("bufferView")) fail(name_, "an accessor without a buffer view");
    Accessor out;
    out.count = number(a, "count", 0);
    if (out.count > kMaxElements) fail(name_, "an accessor of too many elements");
    out.component = int(number(a, "componentType", 0));
    out.normalized = flag(a, "normalized", false);
    const std::string type = text(a, "type", std::string());
    out.components = type == "SCALAR" ? 1
                     : type == "VEC2" ? 2
                     : type == "VEC3" ? 3
                     : type == "VEC4" ? 4
                                      : 0;
    const int size = out.component == 5120 || out.component == 5121   ? 1
                     : out.component == 5122 || out.component == 5123 ? 2
                     : out.component == 5125 || out.component == 5126 ? 4
                                                                      : 0;
    if (out.components == 0 || size == 0) fail(name_, "an accessor of unknown type");
    const size_t v = index(a["bufferView"], list("bufferViews").size(), "buffer view");
    const std::string_view bytes = view(v);
    const json& bv = list("bufferViews")[v];
    const uint64_t element = uint64_t(size) * out.components;
    out.stride = number(bv, "byteStride", element);
    if (bv.contains("extensions") && bv["extensions"].contains("EXT_meshopt_compression") &&
        !bv.contains("byteStride"))
      out.stride = number(bv["extensions"]["EXT_meshopt_compression"], "byteStride", element);
    const uint64_t offset = number(a, "byteOffset", 0);
    if (out.count > 0 && (offset > bytes.size() || out.stride < element ||
                          (out.count - 1) * out.stride + element > bytes.size() - offset))
      fail(name_, "an accessor runs past its buffer view");
    out.bytes = bytes.substr(std::min<uint64_t>(offset, bytes.size()));
    return out;
  }

  // Element i's component c as a double, glTF's normalisation applied.
  static double component(const Accessor& a, uint64_t i, int c) {
    const char* p = a.bytes.data() + i * a.stride;
    switch (a.component) {
      case 5120: {
        int8_t x;
        std::memcpy(&x, p + c, 1);
        return a.normalized ? std::max(x / 127.0, -1.0) : x;
      }
      case 5121: {
        uint8_t x;
        std::memcpy(&x, p + c, 1);
        return a.normalized ? x / 255.0 : x;
      }
      case 5122: {
        int16_t x;
        std::memcpy(&x, p + 2 * c, 2);
        return a.normalized ? std::max(x / 32767.0, -1.0) : x;
      }
      case 5123: {
        uint16_t x;
        std::memcpy(&x, p + 2 * c, 2);
        return a.normalized ? x / 65535.0 : x;
      }
      case 5125: {
        uint32_t x;
        std::memcpy(&x, p + 4 * c, 4);
        return x;
      }
      default: {
        float x;
        std::memcpy(&x, p + 4 * c, 4);
        return x;
      }
    }
  }

  void addMesh(GltfTriangles& out, size_t m, const glm::dmat4& global) {
    const json& mesh = meshes()[m];
    if (!mesh.is_object() || !mesh.contains("primitives")) return;
    const bool mirrored = glm::determinant(glm::dmat3(global)) < 0.0;
    for (const json& prim : array(mesh["primitives"], "primitives")) {
      if (!prim.is_object() || !prim.contains("attributes") || !prim["attributes"].is_object() ||
          !prim["attributes"].contains("POSITION"))
        continue;
      const Accessor pos = accessor(prim["attributes"]["POSITION"]);
      if (pos.components != 3 || pos.component == 5125) fail(name_, "POSITION is not a 3-vector");
      const uint64_t mode = number(prim, "mode", 4);
      std::vector<uint32_t> corners;
      if (prim.contains("indices")) {
        const Accessor idx = accessor(prim["indices"]);
        if (idx.components != 1 ||
            (idx.component != 5121 && idx.component != 5123 && idx.component != 5125))
          fail(name_, "indices are not unsigned scalars");
        corners.resize(idx.count);
        for (uint64_t i = 0; i < idx.count; ++i) {
          const double k = component(idx, i, 0);
          if (k >= double(pos.count))
            fail(name_, "index " + std::to_string(uint64_t(k)) + " out of range (" +
                            std::to_string(pos.count) + " vertices)");
          corners[i] = uint32_t(k);
        }
      } else {
        corners.resize(pos.count);
        for (uint64_t i = 0; i < pos.count; ++i) corners[i] = uint32_t(i);
      }
      const uint64_t base = out.positions.size() / 3;
      if (base + pos.count >= kInvalid) fail(name_, "too many vertices");
      appearance(out, prim, pos.count, base);
      for (uint64_t i = 0; i < pos.count; ++i) {
        const glm::dvec4 p = global * glm::dvec4(component(pos, i, 0), component(pos, i, 1),
                                                 component(pos, i, 2), 1.0);
        out.positions.push_back(float(p.x));
        out.positions.push_back(float(p.y));
        out.positions.push_back(float(p.z));
      }
      const uint16_t face_texture = primitive_texture_;
      const auto triangle = [&](uint32_t a, uint32_t b, uint32_t c) {
        ++out.polygon_count;
        if (!out.face_texture.empty() || face_texture != kNoTexture) {
          out.face_texture.resize(out.indices.size() / 3, kNoTexture);
          out.face_texture.push_back(face_texture);
        }
        if (mirrored) std::swap(b, c);
        out.indices.push_back(uint32_t(base + a));
        out.indices.push_back(uint32_t(base + b));
        out.indices.push_back(uint32_t(base + c));
      };
      const size_t n = corners.size();
      if (mode == 4) {
        for (size_t i = 0; i + 2 < n; i += 3) triangle(corners[i], corners[i + 1], corners[i + 2]);
      } else if (mode == 5) {  // strip: every other triangle turned to keep the winding
        for (size_t i = 0; i + 2 < n; ++i)
          i % 2 == 0 ? triangle(corners[i], corners[i + 1], corners[i + 2])
                     : triangle(corners[i + 1], corners[i], corners[i + 2]);
      } else if (mode == 6) {  // fan
        for (size_t i = 1; i + 1 < n; ++i) triangle(corners[0], corners[i], corners[i + 1]);
      } else if (mode <= 3) {  // points and lines: no surface
        const uint64_t items = mode == 0   ? n
                               : mode == 1 ? n / 2
                               : mode == 2 ? n
                               : n > 0     ? n - 1
                                           : 0;
        out.polygon_count += items;
        out.point_line_count += items;
      } else {
        fail(name_, "primitive mode " + std::to_string(mode) + " is not glTF's");
      }
    }
  }

  // The glTF texture's image decoded (once), or kNoTexture with a warning.
  uint16_t texture(size_t t) {
    auto known = texture_of_.find(t);
    if (known != texture_of_.end()) return known->second;
    uint16_t id = kNoTexture;
    const json& textures = list("textures");
    const json& tex = textures[t];
    Texture out;
    out.name = "embedded #" + std::to_string(t);
    std::string why = "no image";
    if (tex.is_object() && tex.contains("source") && out_->textures.size() < kMaxTextures) {
      const json& images = list("images");
      const size_t i = index(tex["source"], images.size(), "image");
      if (images[i].is_object() && images[i].contains("bufferView")) {
        const std::string_view bytes =
            view(index(images[i]["bufferView"], list("bufferViews").size(), "buffer view"));
        if (decodeTexture(bytes, out, why)) {
          if (tex.contains("sampler")) {
            const json& samplers = list("samplers");
            const json& sm = samplers[index(tex["sampler"], samplers.size(), "sampler")];
            auto wrap = [&](const char* key) {
              const uint64_t w = sm.is_object() ? number(sm, key, 10497) : 10497;
              return w == 33071   ? TextureWrap::kClampToEdge
                     : w == 33648 ? TextureWrap::kMirroredRepeat
                                  : TextureWrap::kRepeat;
            };
            out.wrap_s = wrap("wrapS");
            out.wrap_t = wrap("wrapT");
          }
          id = uint16_t(out_->textures.size());
          out_->textures.push_back(std::move(out));
        }
      } else {
        why = "an image outside the file (uri) is not read";
      }
    }
    if (id == kNoTexture)
      out_->warnings.push_back("texture " + std::to_string(t) + ": " + why +
                               ": faces drawn in the material's colour");
    texture_of_[t] = id;
    return id;
  }

  // SPEC §11: the primitive's COLOR_0 times its material's factor, and its base colour texture
  // with that texture's coordinates, into out's per-vertex arrays (made once some primitive has
  // any, white and (0, 0) for the vertices before); sets primitive_texture_ for its triangles.
  void appearance(GltfTriangles& out, const json& prim, uint64_t count, uint64_t base) {
    out_ = &out;
    primitive_texture_ = kNoTexture;
    double factor[4] = {1.0, 1.0, 1.0, 1.0};
    uint64_t tex_coord = 0;
    const json& materials = list("materials");
    if (prim.contains("material")) {
      const json& m = materials[index(prim["material"], materials.size(), "material")];
      if (m.is_object() && m.contains("pbrMetallicRoughness") &&
          m["pbrMetallicRoughness"].is_object()) {
        const json& pbr = m["pbrMetallicRoughness"];
        if (pbr.contains("baseColorFactor") && pbr["baseColorFactor"].is_array() &&
            pbr["baseColorFactor"].size() == 4)
          for (int k = 0; k < 4; ++k)
            if (pbr["baseColorFactor"][k].is_number()) factor[k] = pbr["baseColorFactor"][k];
        if (pbr.contains("baseColorTexture") && pbr["baseColorTexture"].is_object() &&
            pbr["baseColorTexture"].contains("index")) {
          const json& info = pbr["baseColorTexture"];
          tex_coord = number(info, "texCoord", 0);
          primitive_texture_ = texture(index(info["index"], list("textures").size(), "texture"));
        }
      }
    }
    const json& attributes = prim["attributes"];
    const std::string uv_name = "TEXCOORD_" + std::to_string(tex_coord);
    if (primitive_texture_ != kNoTexture && !attributes.contains(uv_name)) {
      out.warnings.push_back("a textured primitive has no " + uv_name +
                             ": drawn in the material's colour");
      primitive_texture_ = kNoTexture;
    }
    const bool coloured = attributes.contains("COLOR_0") ||
                          std::any_of(factor, factor + 3, [](double f) { return f != 1.0; });
    if (coloured && !any_colour_) {
      out.vertex_colors.assign(4 * size_t(base), 255);
      any_colour_ = true;
    }
    if (any_colour_) {
      Accessor colour;
      const bool has_colour = attributes.contains("COLOR_0");
      if (has_colour) {
        colour = accessor(attributes["COLOR_0"]);
        if ((colour.components != 3 && colour.components != 4) || colour.count < count)
          fail(name_, "COLOR_0 is not a 3- or 4-vector per vertex");
      }
      for (uint64_t i = 0; i < count; ++i)
        for (int k = 0; k < 4; ++k) {
          const double c = has_colour && k < int(colour.components) ? component(colour, i, k) : 1.0;
          out.vertex_colors.push_back(k < 3 ? linearToSrgbByte(c * factor[k])
                                            : colourByte(c * factor[k]));
        }
    }
    if (primitive_texture_ != kNoTexture && !any_uv_) {
      out.vertex_uvs.assign(2 * size_t(base), 0.0f);
      any_uv_ = true;
    }
    if (any_uv_) {
      Accessor uv;
      const bool has_uv = primitive_texture_ != kNoTexture;
      if (has_uv) {
        uv = accessor(attributes[uv_name]);
        if (uv.components != 2 || uv.count < count) fail(name_, uv_name + " is not a 2-vector");
      }
      for (uint64_t i = 0; i < count; ++i) {
        out.vertex_uvs.push_back(has_uv ? float(component(uv, i, 0)) : 0.0f);
        out.vertex_uvs.push_back(has_uv ? float(component(uv, i, 1)) : 0.0f);
      }
    }
  }

  GltfTriangles* out_ = nullptr;
  uint16_t primitive_texture_ = kNoTexture;
  bool any_colour_ = false, any_uv_ = false;  // some primitive so far had colours, a texture
  std::unordered_map<size_t, uint16_t> texture_of_;

  const std::string& name_;
  json doc_;
  std::string_view bin_;
  std::unordered_map<size_t, std::string> decoded_;
};

}  // namespace

GltfTriangles readGlb(const std::string& name, std::string_view bytes) {
  Reader reader(name, bytes);
  return reader.read();
}

}  // namespace aer::io
