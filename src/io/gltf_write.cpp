// aer's bake as a glTF 2.0 binary (gltf.hpp). The layout is that of docs/web.md; web/src/glb.js
// reads it back. Compression follows what web viewers expect (gltfpack's conventions):
// KHR_mesh_quantization for the attribute types, EXT_meshopt_compression for the bytes.
#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <future>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aer/error.hpp"
#include "aer/gltf.hpp"
#include "aer/image.hpp"
#include "aer/version.hpp"

namespace aer {

namespace {

using Json = nlohmann::ordered_json;

// glTF's enumerations.
constexpr int kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123, kUnsignedInt = 5125,
              kFloat = 5126;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963, kTriangles = 4;
constexpr int kOctahedralBits = 12;  // ~0.03 degrees: far below a pixel's shading step

Json vec3Json(glm::vec3 v) {
  return Json::array({v.x, v.y, v.z});
}

// The binary chunk, and the buffer views and accessors that point into it.
class Builder {
 public:
  explicit Builder(bool compress) : compress_(compress) {}

  // A vertex stream of count elements of stride bytes (a multiple of 4).
  int vertexView(const std::vector<uint8_t>& raw, size_t count, size_t stride, const char* filter) {
    Json view;
    if (compress_) {
      std::vector<uint8_t> encoded(meshopt_encodeVertexBufferBound(count, stride));
      encoded.resize(
          meshopt_encodeVertexBuffer(encoded.data(), encoded.size(), raw.data(), count, stride));
      view = fallbackView(raw.size(), encoded, stride, count, "ATTRIBUTES", filter);
    } else {
      view = plainView(raw.data(), raw.size());
    }
    view["byteStride"] = stride;
    view["target"] = kArrayBuffer;
    views_.push_back(std::move(view));
    return int(views_.size()) - 1;
  }

  // Triangles of vertices numbered below vertex_count. The index codec's version is set once by
  // encodeGlb (meshoptimizer keeps it in a global).
  int indexView(const std::vector<uint32_t>& indices, size_t vertex_count) {
    const size_t bytes = indices.size() * sizeof(uint32_t);
    Json view;
    if (compress_) {
      std::vector<uint8_t> encoded(meshopt_encodeIndexBufferBound(indices.size(), vertex_count));
      encoded.resize(meshopt_encodeIndexBuffer(encoded.data(), encoded.size(), indices.data(),
                                               indices.size()));
      view = fallbackView(bytes, encoded, sizeof(uint32_t), indices.size(), "TRIANGLES", nullptr);
    } else {
      view = plainView(indices.data(), bytes);
    }
    view["target"] = kElementArrayBuffer;
    views_.push_back(std::move(view));
    return int(views_.size()) - 1;
  }

  // Data that is not a vertex stream (the weight parts): stored as is.
  int dataView(const void* data, size_t bytes) {
    views_.push_back(plainView(data, bytes));
    return int(views_.size()) - 1;
  }

  int accessor(Json a) {
    accessors_.push_back(std::move(a));
    return int(accessors_.size()) - 1;
  }

  void finish(Json& root) {
    root["accessors"] = accessors_;
    root["bufferViews"] = views_;
    Json buffers = Json::array();
    buffers.push_back({{"byteLength", bin_.size()}});
    if (compress_) {
      // The views' uncompressed bytes live in a buffer with no data at all: a reader without
      // the extension has nothing to read (the extension is required).
      buffers.push_back({{"byteLength", std::max<size_t>(fallback_size_, 4)},
                         {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
    }
    root["buffers"] = buffers;
  }

  std::vector<uint8_t>& bin() { return bin_; }

 private:
  size_t append(const void* data, size_t bytes) {
    const size_t offset = bin_.size();
    bin_.resize(offset + bytes);
    if (bytes > 0) std::memcpy(bin_.data() + offset, data, bytes);
    bin_.resize((bin_.size() + 3) & ~size_t(3), 0);  // every view 4-aligned
    return offset;
  }
  Json plainView(const void* data, size_t bytes) {
    const size_t offset = append(data, bytes);
    return {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}};
  }
  Json fallbackView(size_t raw_bytes, const std::vector<uint8_t>& encoded, size_t stride,
                    size_t count, const char* mode, const char* filter) {
    const size_t offset = append(encoded.data(), encoded.size());
    Json ext = {{"buffer", 0},          {"byteOffset", offset}, {"byteLength", encoded.size()},
                {"byteStride", stride}, {"count", count},       {"mode", mode}};
    if (filter) ext["filter"] = filter;
    Json view = {{"buffer", 1},
                 {"byteOffset", fallback_size_},
                 {"byteLength", raw_bytes},
                 {"extensions", {{"EXT_meshopt_compression", ext}}}};
    fallback_size_ += (raw_bytes + 3) & ~size_t(3);
    return view;
  }

  bool compress_;
  size_t fallback_size_ = 0;
  std::vector<uint8_t> bin_;
  Json views_ = Json::array();
  Json accessors_ = Json::array();
};

// Unit vectors as 4 x int16, octahedral (meshopt_encodeFilterOct: w = 0) or, uncompressed, as
// 3 x float.
std::vector<uint8_t> normalStream(const std::vector<float>& normals, bool compress) {
  const size_t n = normals.size() / 3;
  if (!compress) {
    std::vector<uint8_t> raw(normals.size() * sizeof(float));
    std::memcpy(raw.data(), normals.data(), raw.size());
    return raw;
  }
  std::vector<float> four(4 * n);
  for (size_t v = 0; v < n; ++v) {
    glm::vec3 d(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
    const float len = glm::length(d);
    d = len > 0.0f && std::isfinite(len) ? d / len : glm::vec3(0.0f, 0.0f, 1.0f);
    four[4 * v] = d.x;
    four[4 * v + 1] = d.y;
    four[4 * v + 2] = d.z;
    four[4 * v + 3] = 0.0f;
  }
  std::vector<uint8_t> raw(8 * n);
  meshopt_encodeFilterOct(raw.data(), n, 8, kOctahedralBits, four.data());
  return raw;
}

Json normalAccessor(int view, size_t count, bool compress) {
  if (compress)
    return {{"bufferView", view},
            {"componentType", kShort},
            {"normalized", true},
            {"count", count},
            {"type", "VEC3"}};
  return {{"bufferView", view}, {"componentType", kFloat}, {"count", count}, {"type", "VEC3"}};
}

// A vertex stream in the file's order: element v of `in` (stride bytes) goes to new_vertex[v].
std::vector<uint8_t> permuted(const std::vector<uint8_t>& in, size_t stride,
                              const std::vector<uint32_t>& new_vertex) {
  std::vector<uint8_t> out(in.size());
  for (size_t v = 0; v < new_vertex.size(); ++v)
    std::memcpy(out.data() + new_vertex[v] * stride, in.data() + v * stride, stride);
  return out;
}

void appendChunk(std::vector<uint8_t>& out, uint32_t type, const uint8_t* data, size_t size,
                 uint8_t pad) {
  const uint32_t padded = uint32_t((size + 3) & ~size_t(3));
  const uint32_t header[2] = {padded, type};
  const size_t at = out.size();
  out.resize(at + 8 + padded, pad);
  std::memcpy(out.data() + at, header, 8);
  if (size > 0) std::memcpy(out.data() + at + 8, data, size);
}

GlbOrder identityOrder(const Mesh& mesh) {
  GlbOrder order;
  order.indices = mesh.indices;
  order.new_vertex.resize(mesh.vertexCount());
  for (uint32_t v = 0; v < mesh.vertexCount(); ++v) order.new_vertex[v] = v;
  return order;
}

// meshoptimizer's vertex cache order of the faces, then the vertices in the order the faces first
// use them (kept as they are when some vertex is used by no face).
GlbOrder cacheOrder(const Mesh& mesh) {
  GlbOrder order = identityOrder(mesh);
  const size_t vertices = mesh.vertexCount();
  meshopt_optimizeVertexCache(order.indices.data(), mesh.indices.data(), mesh.indices.size(),
                              vertices);
  std::vector<uint32_t> remap(vertices);
  if (meshopt_optimizeVertexFetchRemap(remap.data(), order.indices.data(), order.indices.size(),
                                       vertices) == vertices) {
    meshopt_remapIndexBuffer(order.indices.data(), order.indices.data(), order.indices.size(),
                             remap.data());
    order.new_vertex = std::move(remap);
  }
  return order;
}

// The vertex streams in the mesh's own order, and what describes them: everything that does not
// depend on the order the file stores the mesh in, made once for both orders encodeGlb tries.
struct Streams {
  std::vector<uint8_t> position;
  size_t position_stride = 12;
  Json position_accessor;  // componentType, count, type, min, max
  Json node;               // the mesh's node, with the dequantising transform when compressed
  std::vector<uint8_t> normal, smooth;
  size_t normal_stride = 12;
  std::vector<std::vector<uint8_t>> levels;  // 4 bytes per vertex: levels 4 w + 0..3 of word w
  // SPEC §11, when the mesh has an appearance (the bake is then drawBake's): COLOR_0 as glTF has
  // it (linear, 16-bit), TEXCOORD_0, the faces' groups by texture, and the textures.
  std::vector<uint8_t> color, uv;
  std::vector<DrawSplit::Group> groups;
  const std::vector<Texture>* textures = nullptr;
};

// The bake over the draw split's vertices (SPEC §11): each draw vertex takes its mesh vertex's
// position, normal and shading values, the faces come in group order; smooth receives the welded
// mesh's smoothed normals (the view light's, which the split's seams must not change), gathered
// the same way. Weight parts, sphere and parameters as the bake's.
Bake drawBake(const Bake& bake, const DrawSplit& split, std::vector<float>& smooth) {
  const Mesh& mesh = bake.mesh;
  const std::vector<float> welded =
      smoothVertexNormals(mesh, bake.vertex_normals, kViewLightSmoothingPasses);
  Bake out;
  out.params = bake.params;
  out.weight_parts = bake.weight_parts;
  out.mean_face_area = bake.mean_face_area;
  out.sphere = bake.sphere;
  out.mesh.positions = gatherVertices(mesh.positions, 3, split.source);
  out.mesh.indices = split.indices;
  out.vertex_normals = gatherVertices(bake.vertex_normals, 3, split.source);
  smooth = gatherVertices(welded, 3, split.source);
  out.shading.resize(bake.shading.size());
  for (size_t l = 0; l < bake.shading.size(); ++l) {
    out.shading[l].exposure = bake.shading[l].exposure;
    out.shading[l].value = gatherVertices(bake.shading[l].value, 1, split.source);
  }
  return out;
}

// sRGB-encoded 8 bits to glTF's linear COLOR_0, 16 bits (enough to give the byte back exactly).
uint16_t linearShort(uint8_t encoded) {
  const double c = encoded / 255.0;
  const double linear = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  return uint16_t(std::lround(linear * 65535.0));
}

Streams makeStreams(const Bake& bake, const WebExportParams& params,
                    const std::vector<float>* smooth = nullptr) {
  const Mesh& mesh = bake.mesh;
  const size_t vertices = mesh.vertexCount();
  const bool compress = params.compress;
  Streams s;
  s.node = {{"mesh", 0}, {"name", params.name}};
  // POSITION: quantised to 16 bits over the box's largest side, one scale for all three axes so
  // that the node's transform leaves normals alone.
  const BoundingBox box = boundingBox(mesh);
  s.position_accessor = {{"componentType", kFloat}, {"count", vertices}, {"type", "VEC3"}};
  if (compress) {
    const glm::vec3 extent = box.max - box.min;
    const float side = std::max({extent.x, extent.y, extent.z});
    const float scale = side > 0.0f ? side / 65535.0f : 1.0f;
    s.position_stride = 8;
    s.position.resize(8 * vertices);
    std::array<uint16_t, 3> lo{65535, 65535, 65535}, hi{0, 0, 0};
    for (size_t v = 0; v < vertices; ++v) {
      uint16_t q[4] = {0, 0, 0, 0};
      for (int c = 0; c < 3; ++c) {
        const float t = (mesh.positions[3 * v + c] - box.min[c]) / scale;
        q[c] = uint16_t(std::clamp(std::lround(t), 0L, 65535L));
        lo[c] = std::min(lo[c], q[c]);
        hi[c] = std::max(hi[c], q[c]);
      }
      std::memcpy(s.position.data() + 8 * v, q, 8);
    }
    s.position_accessor["componentType"] = kUnsignedShort;
    s.position_accessor["min"] = Json::array({lo[0], lo[1], lo[2]});
    s.position_accessor["max"] = Json::array({hi[0], hi[1], hi[2]});
    s.node["translation"] = vec3Json(box.min);
    s.node["scale"] = Json::array({scale, scale, scale});
  } else {
    s.position.resize(mesh.positions.size() * sizeof(float));
    std::memcpy(s.position.data(), mesh.positions.data(), s.position.size());
    s.position_accessor["min"] = vec3Json(box.min);
    s.position_accessor["max"] = vec3Json(box.max);
  }
  s.normal_stride = compress ? 8 : 12;
  s.normal = normalStream(bake.vertex_normals, compress);
  // SPEC §8.4: the view light's far-away normal, as the renderer uploads it.
  s.smooth = normalStream(
      smooth ? *smooth : smoothVertexNormals(mesh, bake.vertex_normals, kViewLightSmoothingPasses),
      compress);
  const uint32_t levels = bake.levelCount();
  for (uint32_t w = 0; w < (levels + 3) / 4; ++w) {
    std::vector<uint8_t>& raw = s.levels.emplace_back(4 * vertices, 0);
    for (uint32_t c = 0; c < 4 && 4 * w + c < levels; ++c) {
      const std::vector<uint8_t>& value = bake.shading[4 * w + c].value;
      for (size_t v = 0; v < vertices; ++v) raw[4 * v + c] = value[v];
    }
  }
  return s;
}

// The whole file for the streams stored in `order` (own_order: the identity).
std::vector<uint8_t> encodeInOrder(const Bake& bake, const WebExportParams& params,
                                   const Streams& s, const GlbOrder& order, bool own_order) {
  const uint32_t levels = bake.levelCount();
  const WeightParts& parts = bake.weight_parts;
  const size_t vertices = bake.mesh.vertexCount();
  const bool compress = params.compress;
  Builder b(compress);
  std::vector<uint8_t> scratch;
  const auto inOrder = [&](const std::vector<uint8_t>& raw,
                           size_t stride) -> const std::vector<uint8_t>& {
    if (own_order) return raw;
    scratch = permuted(raw, stride, order.new_vertex);
    return scratch;
  };
  Json attributes;
  Json position = {{"bufferView", b.vertexView(inOrder(s.position, s.position_stride), vertices,
                                               s.position_stride, nullptr)}};
  position.update(s.position_accessor);
  attributes["POSITION"] = b.accessor(position);
  const char* oct = compress ? "OCTAHEDRAL" : nullptr;
  attributes["NORMAL"] = b.accessor(normalAccessor(
      b.vertexView(inOrder(s.normal, s.normal_stride), vertices, s.normal_stride, oct), vertices,
      compress));
  attributes["_AER_SMOOTH_NORMAL"] = b.accessor(normalAccessor(
      b.vertexView(inOrder(s.smooth, s.normal_stride), vertices, s.normal_stride, oct), vertices,
      compress));
  // The levels' bytes, four per attribute, level 4 w + c in component c of _AER_LEVELS_w.
  Json level_names = Json::array();
  for (size_t w = 0; w < s.levels.size(); ++w) {
    const std::string name = "_AER_LEVELS_" + std::to_string(w);
    attributes[name] =
        b.accessor({{"bufferView", b.vertexView(inOrder(s.levels[w], 4), vertices, 4, nullptr)},
                    {"componentType", kUnsignedByte},
                    {"normalized", true},
                    {"count", vertices},
                    {"type", "VEC4"}});
    level_names.push_back(name);
  }
  if (!s.color.empty())
    attributes["COLOR_0"] =
        b.accessor({{"bufferView", b.vertexView(inOrder(s.color, 8), vertices, 8, nullptr)},
                    {"componentType", kUnsignedShort},
                    {"normalized", true},
                    {"count", vertices},
                    {"type", "VEC4"}});
  if (!s.uv.empty())
    attributes["TEXCOORD_0"] =
        b.accessor({{"bufferView", b.vertexView(inOrder(s.uv, 8), vertices, 8, nullptr)},
                    {"componentType", kFloat},
                    {"count", vertices},
                    {"type", "VEC2"}});
  // One primitive per texture group (SPEC §11), all over the same vertices; a single one without
  // an appearance, as before.
  Json primitives = Json::array();
  Json materials = Json::array();
  Json images = Json::array(), samplers = Json::array(), textures = Json::array();
  const Json white_material = {
      {"name", "aer albedo"},
      {"pbrMetallicRoughness",
       {{"baseColorFactor", {params.albedo.x, params.albedo.y, params.albedo.z, 1.0f}},
        {"metallicFactor", 0.0f},
        {"roughnessFactor", 1.0f}}}};
  std::vector<DrawSplit::Group> groups = s.groups;
  if (groups.empty()) groups.push_back({0, order.indices.size() / 3, kNoTexture});
  std::vector<int> texture_index;  // Texture -> glTF texture, made on first use
  if (s.textures) texture_index.assign(s.textures->size(), -1);
  std::vector<std::vector<uint8_t>> png_of;  // textures stored as PNG for want of their bytes
  for (const DrawSplit::Group& g : groups) {
    const std::vector<uint32_t> slice(order.indices.begin() + long(3 * g.first_face),
                                      order.indices.begin() + long(3 * (g.first_face + g.faces)));
    const int group_indices = b.accessor({{"bufferView", b.indexView(slice, vertices)},
                                          {"componentType", kUnsignedInt},
                                          {"count", slice.size()},
                                          {"type", "SCALAR"}});
    Json material = white_material;
    if (g.texture != kNoTexture && s.textures) {
      int& t = texture_index[g.texture];
      if (t < 0) {
        const Texture& texture = (*s.textures)[g.texture];
        std::vector<uint8_t> bytes = texture.encoded;
        std::string mime = texture.mime;
        if (bytes.empty()) {
          bytes = encodePng({texture.width, texture.height, texture.rgba});
          mime = "image/png";
        }
        images.push_back({{"bufferView", b.dataView(bytes.data(), bytes.size())},
                          {"mimeType", mime},
                          {"name", texture.name}});
        auto wrap = [](TextureWrap w) {
          return w == TextureWrap::kClampToEdge      ? 33071
                 : w == TextureWrap::kMirroredRepeat ? 33648
                                                     : 10497;
        };
        samplers.push_back({{"magFilter", 9729},
                            {"minFilter", 9987},
                            {"wrapS", wrap(texture.wrap_s)},
                            {"wrapT", wrap(texture.wrap_t)}});
        textures.push_back({{"source", images.size() - 1}, {"sampler", samplers.size() - 1}});
        t = int(textures.size()) - 1;
      }
      material["name"] = "aer albedo, texture " + std::to_string(g.texture);
      material["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", t}};
    }
    materials.push_back(material);
    primitives.push_back({{"attributes", attributes},
                          {"indices", group_indices},
                          {"material", materials.size() - 1},
                          {"mode", kTriangles}});
  }

  // SPEC §8.4's weight parts: centroid and vector area (VEC3), world area, face count.
  const uint32_t part_count = parts.partCount();
  const auto addFloats = [&](const std::vector<float>& v, const char* type, size_t n) {
    const int view = b.dataView(v.data(), v.size() * sizeof(float));
    return b.accessor(
        {{"bufferView", view}, {"componentType", kFloat}, {"count", n}, {"type", type}});
  };
  Json part_json = {{"count", part_count},
                    {"centroid", addFloats(parts.centroid, "VEC3", part_count)},
                    {"vector_area", addFloats(parts.vector_area, "VEC3", part_count)},
                    {"area", addFloats(parts.area, "SCALAR", part_count)}};
  part_json["face_count"] =
      b.accessor({{"bufferView", b.dataView(parts.face_count.data(), part_count * 4)},
                  {"componentType", kUnsignedInt},
                  {"count", part_count},
                  {"type", "SCALAR"}});
  part_json["level_area"] = parts.level_area;
  const WeightParams& w = params.weights;
  Json home = {{"azimuth_deg", params.home.azimuth_deg},
               {"elevation_deg", params.home.elevation_deg},
               {"distance", params.home.distance},
               {"fov_deg", params.home.fov_deg},
               {"projection", projectionName(params.home.projection)}};
  Json aer = {
      {"format", 1},
      {"style", styleName(bake.params.style)},
      {"levels", levels},
      {"level_attributes", level_names},
      {"smooth_normal_attribute", "_AER_SMOOTH_NORMAL"},
      {"modulation_mid", bake.params.adaptive.mid},
      {"tone_floor", bake.params.adaptive.floor},
      {"mean_face_area", bake.mean_face_area},
      {"sphere", {{"center", vec3Json(bake.sphere.center)}, {"radius", bake.sphere.radius}}},
      {"up", vec3Json(bake.params.up)},
      {"weights",
       {{"scale", weightScaleName(w.scale)},
        {"view_floor", w.view_floor},
        {"band_target", w.band_target},
        {"band_view_target", w.band_view_target},
        {"band_width", w.band_width},
        {"resolve_low", w.resolve_low},
        {"resolve_high", w.resolve_high},
        {"resolve_contrast", w.resolve_contrast},
        {"resolve_bound", w.resolve_bound},
        {"view_mix_px", w.view_mix_px}}},
      {"parts", part_json},
      {"home", home},
      {"camera", params.camera ? Json::parse(cameraPoseToJson(*params.camera)) : Json(nullptr)},
      {"albedo", vec3Json(params.albedo)},
      {"background", vec3Json(params.background)},
  };

  Json root;
  root["asset"] = {{"version", "2.0"}, {"generator", std::string("aer ") + kVersion}};
  if (compress) {
    root["extensionsUsed"] = {"KHR_mesh_quantization", "EXT_meshopt_compression"};
    root["extensionsRequired"] = {"KHR_mesh_quantization", "EXT_meshopt_compression"};
  }
  root["scene"] = 0;
  root["scenes"] = Json::array({{{"nodes", {0}}}});
  root["nodes"] = Json::array({s.node});
  root["materials"] = materials;
  if (!images.empty()) {
    root["images"] = images;
    root["samplers"] = samplers;
    root["textures"] = textures;
  }
  root["meshes"] = Json::array(
      {{{"name", params.name}, {"primitives", primitives}, {"extras", {{"aer", aer}}}}});
  b.finish(root);

  const std::string json = root.dump();
  const std::vector<uint8_t>& bin = b.bin();
  std::vector<uint8_t> out(12);
  appendChunk(out, 0x4E4F534Au /* JSON */, reinterpret_cast<const uint8_t*>(json.data()),
              json.size(), ' ');
  appendChunk(out, 0x004E4942u /* BIN */, bin.data(), bin.size(), 0);
  const uint32_t header[3] = {0x46546C67u /* glTF */, 2, uint32_t(out.size())};
  std::memcpy(out.data(), header, 12);
  return out;
}

}  // namespace

std::vector<uint8_t> encodeGlb(const Bake& bake, const WebExportParams& params,
                               GlbOrder* order_out) {
  if (!bake.perVertex())
    throw Error(
        "the web export carries the adaptive style (per-vertex values); this bake is the "
        "paper style: bake it with --style adaptive");
  const uint32_t levels = bake.levelCount();
  if (levels == 0 || levels > kMaxLevels)
    throw Error("a bake of " + std::to_string(levels) + " levels cannot be exported (1 to " +
                std::to_string(kMaxLevels) + ")");
  if (!bake.weight_parts.magnificationForm())
    throw Error("the bake's weight parts are not of the adaptive style's form");
  if (!bake.mesh.appearance.empty() && params.colour) {
    // SPEC §11: the mesh split where its corners' colours or texture coordinates differ, faces
    // grouped by texture, one primitive a group. Stored in that order (the vertex cache order
    // would mix the groups).
    const DrawSplit split = splitForDrawing(bake.mesh);
    std::vector<float> smooth;
    const Bake draw = drawBake(bake, split, smooth);
    Streams streams = makeStreams(draw, params, &smooth);
    const size_t n = split.source.size();
    if (!bake.mesh.appearance.corner_colors.empty()) {
      streams.color.resize(8 * n);
      for (size_t i = 0; i < 4 * n; ++i) {
        const uint16_t c =
            i % 4 == 3 ? uint16_t(split.colors[i] * 257) : linearShort(split.colors[i]);
        std::memcpy(streams.color.data() + 2 * i, &c, 2);
      }
    }
    if (!split.uvs.empty()) {
      streams.uv.resize(split.uvs.size() * sizeof(float));
      std::memcpy(streams.uv.data(), split.uvs.data(), streams.uv.size());
    }
    streams.groups = split.groups;
    streams.textures = &bake.mesh.appearance.textures;
    if (params.compress) meshopt_encodeIndexVersion(1);
    GlbOrder order = identityOrder(draw.mesh);
    std::vector<uint8_t> out = encodeInOrder(draw, params, streams, order, true);
    if (order_out) *order_out = std::move(order);
    return out;
  }
  const Streams streams = makeStreams(bake, params);
  GlbOrder order = identityOrder(bake.mesh);
  if (!params.compress || bake.mesh.indices.empty()) {
    std::vector<uint8_t> out = encodeInOrder(bake, params, streams, order, true);
    if (order_out) *order_out = std::move(order);
    return out;
  }
  meshopt_encodeIndexVersion(1);  // decodable by meshoptimizer 0.14 and later, as glTF asks
  // The codecs' best order differs by mesh: a scan's faces come in scan order (the cache order
  // saves 20-40%), a height field's in rows (its own order is 6% smaller). Both, on two threads;
  // the smaller wins (the mesh's own on a tie).
  GlbOrder cache;
  std::future<std::vector<uint8_t>> reordered = std::async(std::launch::async, [&] {
    cache = cacheOrder(bake.mesh);
    return encodeInOrder(bake, params, streams, cache, false);
  });
  std::vector<uint8_t> out = encodeInOrder(bake, params, streams, order, true);
  std::vector<uint8_t> other = reordered.get();
  if (other.size() < out.size()) {
    out = std::move(other);
    order = std::move(cache);
  }
  if (order_out) *order_out = std::move(order);
  return out;
}

std::string base64Encode(std::span<const uint8_t> bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const uint32_t n = uint32_t(bytes[i]) << 16 | uint32_t(bytes[i + 1]) << 8 | bytes[i + 2];
    out += kAlphabet[n >> 18];
    out += kAlphabet[(n >> 12) & 63];
    out += kAlphabet[(n >> 6) & 63];
    out += kAlphabet[n & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const uint32_t n = uint32_t(bytes[i]) << 16 | (two ? uint32_t(bytes[i + 1]) << 8 : 0u);
    out += kAlphabet[n >> 18];
    out += kAlphabet[(n >> 12) & 63];
    out += two ? kAlphabet[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace aer
