// The web export (gltf.hpp): the .glb's layout and what its bytes decode to (meshoptimizer's own
// decoder), the page's assembly, and the weight vectors that the C++ and the web viewer's
// JavaScript (web/test) must both reproduce. The page in a real browser: tests/web/.
#include <gtest/gtest.h>
#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/camera_controller.hpp"
#include "aer/error.hpp"
#include "aer/generate.hpp"
#include "aer/gltf.hpp"
#include "aer/io.hpp"
#include "aer/weights.hpp"

namespace aer::web_test {
namespace {

using nlohmann::json;

const Bake& terrainBake() {
  static const Bake bake = bakeMesh(generateTerrain({.faces = 6000}), BakeParams{});
  return bake;
}
// The terrain at a fifth of its relief: seen from above its surface faces the camera on the whole
// (weights.hpp frameExposure's exposed range and bright share).
const Bake& flatTerrainBake() {
  static const Bake bake = [] {
    Mesh mesh = generateTerrain({.faces = 6000});
    for (size_t v = 0; v < mesh.vertexCount(); ++v) mesh.positions[3 * v + 2] *= 0.2f;
    return bakeMesh(mesh, BakeParams{});
  }();
  return bake;
}
const Bake& sphereBake() {
  static const Bake bake = bakeMesh(generateReliefSphere({.faces = 4000}), BakeParams{});
  return bake;
}
// A 40k terrain with base patches of one face and a top level of at most 4 patches: 8 levels, as
// a DEM's bake has, so that the shares of levels 5 and up and the share scale of 7 or 8 levels
// (weights.hpp kLargeLevelShare, resolveShareScale) are in the vectors too (the others have 4).
const Bake& eightLevelBake() {
  static const Bake bake = [] {
    BakeParams params;
    params.hierarchy.span_base_faces = 1;
    params.hierarchy.span_top_patches = 4;
    return bakeMesh(generateTerrain({.faces = 40000}), params);
  }();
  return bake;
}

// The relief sphere with its faces in a scattered order (face f moves to 7919 f mod F), as a scan's
// may come: meshoptimizer's cache order then encodes smaller than the file's own.
const Bake& scatteredBake() {
  static const Bake bake = [] {
    const Mesh source = generateReliefSphere({.faces = 4000});
    Mesh m = source;
    m.face_feature.clear();
    const size_t faces = source.faceCount();
    for (size_t f = 0; f < faces; ++f)
      for (int k = 0; k < 3; ++k)
        m.indices[3 * ((f * 7919) % faces) + k] = source.indices[3 * f + k];
    return bakeMesh(m, BakeParams{});
  }();
  return bake;
}

// A triangle started at its smallest corner: the index codec may start one at another corner
// (the winding stays).
std::array<uint32_t, 3> rotated(const uint32_t* t) {
  const int k = t[0] <= std::min(t[1], t[2]) ? 0 : t[1] <= t[2] ? 1 : 2;
  return {t[k], t[(k + 1) % 3], t[(k + 2) % 3]};
}

struct Glb {
  json doc;
  std::vector<uint8_t> bin;
};

Glb parseGlb(const std::vector<uint8_t>& bytes) {
  Glb out;
  uint32_t header[3];
  EXPECT_GE(bytes.size(), 20u);
  std::memcpy(header, bytes.data(), 12);
  EXPECT_EQ(header[0], 0x46546C67u);
  EXPECT_EQ(header[1], 2u);
  EXPECT_EQ(header[2], bytes.size());
  size_t at = 12;
  int chunk = 0;
  while (at + 8 <= bytes.size()) {
    uint32_t length, type;
    std::memcpy(&length, bytes.data() + at, 4);
    std::memcpy(&type, bytes.data() + at + 4, 4);
    EXPECT_EQ(length % 4, 0u);
    const uint8_t* data = bytes.data() + at + 8;
    if (chunk == 0) {
      EXPECT_EQ(type, 0x4E4F534Au);
      out.doc = json::parse(std::string(reinterpret_cast<const char*>(data), length));
    } else {
      EXPECT_EQ(type, 0x004E4942u);
      out.bin.assign(data, data + length);
    }
    at += 8 + length;
    ++chunk;
  }
  EXPECT_EQ(at, bytes.size());
  EXPECT_EQ(chunk, 2);
  return out;
}

// The bytes of an accessor's buffer view, decoded as a glTF reader with EXT_meshopt_compression
// does.
std::vector<uint8_t> viewBytes(const Glb& glb, int accessor_index) {
  const json& accessor = glb.doc["accessors"][accessor_index];
  const json& view = glb.doc["bufferViews"][accessor["bufferView"].get<int>()];
  if (view.contains("extensions")) {
    const json& ext = view["extensions"]["EXT_meshopt_compression"];
    const size_t count = ext["count"], stride = ext["byteStride"];
    const size_t offset = ext["byteOffset"], length = ext["byteLength"];
    EXPECT_EQ(ext["buffer"], 0);
    EXPECT_LE(offset + length, glb.bin.size());
    std::vector<uint8_t> out(count * stride);
    const std::string mode = ext["mode"];
    if (mode == "ATTRIBUTES") {
      EXPECT_EQ(
          meshopt_decodeVertexBuffer(out.data(), count, stride, glb.bin.data() + offset, length),
          0);
      if (ext.contains("filter") && ext["filter"] == "OCTAHEDRAL")
        meshopt_decodeFilterOct(out.data(), count, stride);
    } else {
      EXPECT_EQ(mode, "TRIANGLES");
      EXPECT_EQ(
          meshopt_decodeIndexBuffer(out.data(), count, stride, glb.bin.data() + offset, length), 0);
    }
    EXPECT_EQ(out.size(), view["byteLength"].get<size_t>());
    return out;
  }
  EXPECT_EQ(view["buffer"], 0);
  const size_t offset = view.value("byteOffset", size_t(0)), length = view["byteLength"];
  EXPECT_LE(offset + length, glb.bin.size());
  return {glb.bin.begin() + long(offset), glb.bin.begin() + long(offset + length)};
}

template <typename T>
std::vector<T> asArray(const std::vector<uint8_t>& bytes) {
  std::vector<T> out(bytes.size() / sizeof(T));
  std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
  return out;
}

// Unit normals from a view of 4 x int16 (compressed) or 3 x float.
std::vector<glm::vec3> normalsOf(const std::vector<uint8_t>& bytes, bool compressed) {
  std::vector<glm::vec3> out;
  if (compressed) {
    const std::vector<int16_t> q = asArray<int16_t>(bytes);
    for (size_t v = 0; v + 3 < q.size(); v += 4)
      out.push_back(glm::normalize(glm::vec3(q[v], q[v + 1], q[v + 2]) / 32767.0f));
  } else {
    const std::vector<float> f = asArray<float>(bytes);
    for (size_t v = 0; v + 2 < f.size(); v += 3) out.emplace_back(f[v], f[v + 1], f[v + 2]);
  }
  return out;
}

// own_order: whether the file keeps the mesh's own vertex order.
void expectRoundTrip(const Bake& bake, bool compress, bool* own_order = nullptr) {
  SCOPED_TRACE(compress ? "compressed" : "uncompressed");
  WebExportParams params;
  params.compress = compress;
  GlbOrder order;
  const Glb glb = parseGlb(encodeGlb(bake, params, &order));
  // The file's order: a permutation of the vertices, and the mesh's triangles (rotated to start at
  // their smallest corner, sorted), uncompressed in the mesh's own order.
  const uint32_t vertex_count = bake.mesh.vertexCount();
  ASSERT_EQ(order.new_vertex.size(), vertex_count);
  std::vector<uint32_t> old_vertex(vertex_count, kInvalid);
  for (uint32_t v = 0; v < vertex_count; ++v) {
    ASSERT_LT(order.new_vertex[v], vertex_count);
    ASSERT_EQ(old_vertex[order.new_vertex[v]], kInvalid) << "not a permutation";
    old_vertex[order.new_vertex[v]] = v;
  }
  {
    ASSERT_EQ(order.indices.size(), bake.mesh.indices.size());
    std::vector<std::array<uint32_t, 3>> mine, theirs;
    for (size_t f = 0; f < order.indices.size(); f += 3) {
      const uint32_t back[3] = {old_vertex[order.indices[f]], old_vertex[order.indices[f + 1]],
                                old_vertex[order.indices[f + 2]]};
      mine.push_back(rotated(back));
      theirs.push_back(rotated(&bake.mesh.indices[f]));
    }
    std::sort(mine.begin(), mine.end());
    std::sort(theirs.begin(), theirs.end());
    EXPECT_EQ(mine, theirs);
    if (!compress) {
      EXPECT_EQ(order.indices, bake.mesh.indices);
    }
  }
  const json& doc = glb.doc;
  EXPECT_EQ(doc["asset"]["version"], "2.0");
  if (compress) {
    EXPECT_EQ(doc["extensionsRequired"],
              json::array({"KHR_mesh_quantization", "EXT_meshopt_compression"}));
    EXPECT_EQ(doc["buffers"].size(), 2u);
  } else {
    EXPECT_FALSE(doc.contains("extensionsUsed"));
    EXPECT_EQ(doc["buffers"].size(), 1u);
  }
  EXPECT_EQ(doc["buffers"][0]["byteLength"], glb.bin.size());
  const json& primitive = doc["meshes"][0]["primitives"][0];
  const json& attributes = primitive["attributes"];
  const json& aer = doc["meshes"][0]["extras"]["aer"];
  const uint32_t vertices = bake.mesh.vertexCount();
  const uint32_t levels = bake.levelCount();
  EXPECT_EQ(aer["levels"], levels);
  EXPECT_EQ(aer["style"], "adaptive");

  // Positions: exact (float), or within half a quantisation step of the source.
  const json& node = doc["nodes"][0];
  const std::vector<uint8_t> pos = viewBytes(glb, attributes["POSITION"]);
  if (compress) {
    const std::vector<uint16_t> q = asArray<uint16_t>(pos);
    ASSERT_EQ(q.size(), 4 * size_t(vertices));
    const float s = node["scale"][0];
    const glm::vec3 t(node["translation"][0], node["translation"][1], node["translation"][2]);
    float worst = 0.0f;
    for (uint32_t v = 0; v < vertices; ++v)
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(t[c] + s * q[4 * size_t(order.new_vertex[v]) + c] -
                                         bake.mesh.positions[3 * v + c]));
    EXPECT_LE(worst, 0.5f * s * 1.001f + 1e-6f);
  } else {
    EXPECT_EQ(asArray<float>(pos), bake.mesh.positions);
    EXPECT_FALSE(node.contains("scale"));
  }
  // Normals and smoothed normals within 0.1 degrees (12-bit octahedral), or exact.
  const std::vector<float> smooth =
      smoothVertexNormals(bake.mesh, bake.vertex_normals, kViewLightSmoothingPasses);
  for (const auto& [name, source] :
       {std::pair<const char*, const std::vector<float>*>{"NORMAL", &bake.vertex_normals},
        {"_AER_SMOOTH_NORMAL", &smooth}}) {
    const std::vector<uint8_t> bytes = viewBytes(glb, attributes[name]);
    if (!compress) {
      EXPECT_EQ(asArray<float>(bytes), *source) << name;
      continue;
    }
    const std::vector<glm::vec3> n = normalsOf(bytes, compress);
    ASSERT_EQ(n.size(), vertices) << name;
    double worst = 0.0;
    for (uint32_t v = 0; v < vertices; ++v) {
      const glm::vec3 want((*source)[3 * v], (*source)[3 * v + 1], (*source)[3 * v + 2]);
      const glm::vec3 got = n[order.new_vertex[v]];
      worst = std::max(worst, std::acos(std::clamp(double(glm::dot(got, want)), -1.0, 1.0)));
    }
    EXPECT_LE(worst * 180.0 / 3.14159265358979, 0.1) << name;
  }
  // The levels' bytes and the indices: exact.
  ASSERT_EQ(aer["level_attributes"].size(), (levels + 3) / 4);
  for (uint32_t w = 0; w < (levels + 3) / 4; ++w) {
    const std::vector<uint8_t> bytes =
        viewBytes(glb, attributes[aer["level_attributes"][w].get<std::string>()]);
    ASSERT_EQ(bytes.size(), 4 * size_t(vertices));
    for (uint32_t c = 0; c < 4; ++c)
      for (uint32_t v = 0; v < vertices; ++v) {
        ASSERT_EQ(bytes[4 * size_t(order.new_vertex[v]) + c],
                  4 * w + c < levels ? bake.shading[4 * w + c].value[v] : 0)
            << "level " << 4 * w + c + 1 << " vertex " << v;
      }
  }
  // The triangles of the file's order; the index codec may start a triangle at another of its
  // corners (the winding stays).
  const std::vector<uint32_t> indices = asArray<uint32_t>(viewBytes(glb, primitive["indices"]));
  ASSERT_EQ(indices.size(), order.indices.size());
  for (size_t f = 0; f < indices.size(); f += 3) {
    ASSERT_EQ(rotated(&indices[f]), rotated(&order.indices[f])) << "face " << f / 3;
  }
  if (!compress) {
    EXPECT_EQ(indices, bake.mesh.indices);
  }
  // The weight parts: exact.
  const json& parts = aer["parts"];
  const WeightParts& wp = bake.weight_parts;
  EXPECT_EQ(parts["count"], wp.partCount());
  EXPECT_EQ(asArray<float>(viewBytes(glb, parts["centroid"])), wp.centroid);
  EXPECT_EQ(asArray<float>(viewBytes(glb, parts["vector_area"])), wp.vector_area);
  EXPECT_EQ(asArray<float>(viewBytes(glb, parts["area"])), wp.area);
  EXPECT_EQ(asArray<uint32_t>(viewBytes(glb, parts["face_count"])), wp.face_count);
  EXPECT_EQ(parts["level_area"].get<std::vector<float>>(), wp.level_area);
  EXPECT_EQ(aer["mean_face_area"].get<float>(), bake.mean_face_area);
  EXPECT_EQ(aer["modulation_mid"].get<float>(), bake.params.adaptive.mid);
  if (own_order) {
    *own_order = true;
    for (uint32_t v = 0; v < vertex_count; ++v) *own_order &= order.new_vertex[v] == v;
  }
}

TEST(Glb, DecodesToTheBake) {
  // The height field's rows encode smaller than the cache order; the scattered faces do not.
  bool own = false;
  expectRoundTrip(terrainBake(), true, &own);
  EXPECT_TRUE(own);
  expectRoundTrip(terrainBake(), false, &own);
  EXPECT_TRUE(own);
  expectRoundTrip(sphereBake(), true);
  expectRoundTrip(scatteredBake(), true, &own);
  EXPECT_FALSE(own);
  expectRoundTrip(scatteredBake(), false, &own);
  EXPECT_TRUE(own);
}

// aer reads its own .glb back (its glTF reader: assimp reads neither extension): the same
// triangles, positions within half a quantisation step; uncompressed, exactly what assimp reads.
TEST(Glb, LoadsBack) {
  for (const Bake* bake : {&terrainBake(), &scatteredBake()}) {
    GlbOrder order;
    const std::vector<uint8_t> glb = encodeGlb(*bake, {}, &order);
    const Mesh back = loadMeshFromMemory(
        std::string_view(reinterpret_cast<const char*>(glb.data()), glb.size()), ".glb", "glb");
    const Mesh& mesh = bake->mesh;
    ASSERT_EQ(back.vertexCount(), mesh.vertexCount());
    ASSERT_EQ(back.faceCount(), mesh.faceCount());
    const json node = parseGlb(glb).doc["nodes"][0];
    const float step = node["scale"][0];
    float worst = 0.0f;
    for (uint32_t v = 0; v < mesh.vertexCount(); ++v)
      worst = std::max(worst, glm::length(back.position(order.new_vertex[v]) - mesh.position(v)));
    EXPECT_LE(worst, 0.5f * std::sqrt(3.0f) * step * 1.01f);
    // The triangles, in the file's order and numbering.
    ASSERT_EQ(back.indices.size(), order.indices.size());
    for (size_t f = 0; f < back.indices.size(); f += 3) {
      ASSERT_EQ(rotated(&back.indices[f]), rotated(&order.indices[f])) << "face " << f / 3;
    }
  }
  const std::vector<uint8_t> plain = encodeGlb(terrainBake(), {.compress = false});
  const std::string path = ::testing::TempDir() + "aer-plain.glb";
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(plain.data()), std::streamsize(plain.size()));
  const Mesh by_assimp = loadMesh(path);
  const Mesh by_aer = loadMeshFromMemory(
      std::string_view(reinterpret_cast<const char*>(plain.data()), plain.size()), ".glb", "glb");
  EXPECT_EQ(by_assimp.positions, by_aer.positions);
  EXPECT_EQ(by_assimp.indices, by_aer.indices);
  EXPECT_EQ(by_aer.positions, terrainBake().mesh.positions);
  std::remove(path.c_str());
}

// Damaged files: every cut and many flipped bytes give aer::Error or a valid mesh, never a crash
// (the sanitizer build and the fuzzer check memory too).
TEST(Glb, DamagedFilesFailCleanly) {
  const std::vector<uint8_t> glb = encodeGlb(bakeMesh(generateTerrain({.faces = 200}), {}), {});
  const auto load = [](const std::vector<uint8_t>& bytes) {
    try {
      loadMeshFromMemory(
          std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), ".glb",
          "damaged")
          .validate();
      return true;
    } catch (const Error&) {
      return false;
    }
  };
  uint32_t refused = 0, cases = 0;
  for (size_t cut = 0; cut < glb.size(); cut += 7, ++cases)
    refused += !load(std::vector<uint8_t>(glb.begin(), glb.begin() + long(cut)));
  uint32_t state = 12345;
  for (int trial = 0; trial < 400; ++trial, ++cases) {
    std::vector<uint8_t> bytes = glb;
    for (int k = 0; k < 4; ++k) {
      state = state * 1664525u + 1013904223u;
      bytes[state % bytes.size()] ^= uint8_t(1u << (state >> 29));
    }
    refused += !load(bytes);
  }
  EXPECT_GT(refused, cases / 4);  // most cuts end inside the data
  // Extensions aer does not read are named.
  const std::string text =
      R"({"asset":{"version":"2.0"},"extensionsRequired":["KHR_draco_mesh_compression"]})";
  std::vector<uint8_t> draco(20 + (text.size() + 3) / 4 * 4, ' ');
  const uint32_t header[5] = {0x46546C67u, 2, uint32_t(draco.size()), uint32_t(draco.size() - 20),
                              0x4E4F534Au};
  std::memcpy(draco.data(), header, 20);
  std::memcpy(draco.data() + 20, text.data(), text.size());
  try {
    loadMeshFromMemory(std::string_view(reinterpret_cast<const char*>(draco.data()), draco.size()),
                       ".glb", "draco.glb");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "draco.glb: requires the glTF extension KHR_draco_mesh_compression, which aer does "
              "not read");
  }
}

TEST(Glb, SameBytesEveryTime) {
  EXPECT_EQ(encodeGlb(terrainBake(), {}), encodeGlb(terrainBake(), {}));
}

TEST(Glb, CompressedIsSmaller) {
  const size_t packed = encodeGlb(terrainBake(), {}).size();
  const size_t plain = encodeGlb(terrainBake(), {.compress = false}).size();
  EXPECT_LT(packed * 3, plain);
  // The terrain's bytes per face: far below the 16 of the web export's budget.
  EXPECT_LT(double(packed) / terrainBake().mesh.faceCount(), 12.0);
}

TEST(Glb, PaperStyleIsRefused) {
  const Bake paper = bakeMesh(generateTerrain({.faces = 2000}), defaultBakeParams(Style::kPaper));
  try {
    encodeGlb(paper, {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--style adaptive"), std::string::npos) << e.what();
  }
}

TEST(Glb, HomeViewAndCameraTravel) {
  WebExportParams params;
  params.home.azimuth_deg = 75.0f;
  params.camera = CameraPose{.eye = {1, -3, 2}, .target = {0, 0, 0.1f}};
  const json aer = parseGlb(encodeGlb(terrainBake(), params)).doc["meshes"][0]["extras"]["aer"];
  EXPECT_EQ(aer["home"]["azimuth_deg"], 75.0);
  EXPECT_EQ(aer["camera"]["eye"], json::array({1.0, -3.0, 2.0}));
  EXPECT_TRUE(
      parseGlb(encodeGlb(terrainBake(), {})).doc["meshes"][0]["extras"]["aer"]["camera"].is_null());
}

TEST(Web, Base64IsRfc4648) {
  const auto b64 = [](const std::string& s) {
    return base64Encode({reinterpret_cast<const uint8_t*>(s.data()), s.size()});
  };
  EXPECT_EQ(b64(""), "");
  EXPECT_EQ(b64("f"), "Zg==");
  EXPECT_EQ(b64("fo"), "Zm8=");
  EXPECT_EQ(b64("foo"), "Zm9v");
  EXPECT_EQ(b64("foob"), "Zm9vYg==");
  EXPECT_EQ(b64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(b64("foobar"), "Zm9vYmFy");
  const std::vector<uint8_t> all = {0xFB, 0xFF, 0x00, 0x3E, 0x3F};
  EXPECT_EQ(base64Encode(all), "+/8APj8=");
}

TEST(Web, PageHoldsModelAndScript) {
  const std::vector<uint8_t> glb = encodeGlb(terrainBake(), {});
  const std::string html = viewerHtml(glb, "a <b> & \"c\"");
  EXPECT_NE(html.find("<title>a &lt;b&gt; &amp; &quot;c&quot;</title>"), std::string::npos);
  EXPECT_NE(html.find(base64Encode(glb)), std::string::npos);
  EXPECT_EQ(html.find("AER_MODEL_BASE64"), std::string::npos);
  EXPECT_EQ(html.find("/* AER_SCRIPT */"), std::string::npos);
  const std::string script = viewerScript();
  EXPECT_NE(html.find(script), std::string::npos);
  // One classic script: no module syntax left at the start of a line.
  std::istringstream lines(script);
  for (std::string line; std::getline(lines, line);) {
    EXPECT_FALSE(line.starts_with("import ")) << line;
    EXPECT_FALSE(line.starts_with("export ")) << line;
  }
  for (const char* name : {"function frameWeights", "class CameraController", "MeshoptDecoder",
                           "async function readGlb", "class Renderer"})
    EXPECT_NE(script.find(name), std::string::npos) << name;
}

// ---- The weight vectors (tests/data/weight_vectors.json), shared with web/test.

json floats(const std::vector<float>& v) {
  return json(v);
}
std::vector<float> floatsOf(const json& j) {
  return j.get<std::vector<float>>();
}

json modelJson(const std::string& name, const Bake& bake) {
  const WeightParts& p = bake.weight_parts;
  return {{"name", name},
          {"mean_face_area", bake.mean_face_area},
          {"sphere",
           {{"center", {bake.sphere.center.x, bake.sphere.center.y, bake.sphere.center.z}},
            {"radius", bake.sphere.radius}}},
          {"parts",
           {{"count", p.partCount()},
            {"centroid", floats(p.centroid)},
            {"vector_area", floats(p.vector_area)},
            {"area", floats(p.area)},
            {"face_count", p.face_count},
            {"level_area", floats(p.level_area)}}}};
}

struct VectorModel {
  WeightParts parts;
  float mean_face_area;
  BoundingSphere sphere;
};
VectorModel modelOf(const json& j) {
  VectorModel m;
  const json& p = j["parts"];
  m.parts.centroid = floatsOf(p["centroid"]);
  m.parts.vector_area = floatsOf(p["vector_area"]);
  m.parts.area = floatsOf(p["area"]);
  m.parts.face_count = p["face_count"].get<std::vector<uint32_t>>();
  m.parts.level_area = floatsOf(p["level_area"]);
  m.parts.level_count = uint32_t(m.parts.level_area.size());
  m.mean_face_area = j["mean_face_area"];
  m.sphere.center = {j["sphere"]["center"][0], j["sphere"]["center"][1], j["sphere"]["center"][2]};
  m.sphere.radius = j["sphere"]["radius"];
  return m;
}

WeightParams paramsOf(const json& j) {
  WeightParams w;
  w.scale = parseWeightScale(j["scale"].get<std::string>());
  w.view_floor = j["view_floor"];
  w.band_target = j["band_target"];
  w.band_view_target = j["band_view_target"];
  w.band_width = j["band_width"];
  w.resolve_low = j["resolve_low"];
  w.resolve_high = j["resolve_high"];
  w.resolve_contrast = j["resolve_contrast"];
  w.resolve_bound = j["resolve_bound"];
  w.view_mix_px = j["view_mix_px"];
  return w;
}
json paramsJson(const WeightParams& w) {
  return {{"scale", weightScaleName(w.scale)}, {"view_floor", w.view_floor},
          {"band_target", w.band_target},      {"band_view_target", w.band_view_target},
          {"band_width", w.band_width},        {"resolve_low", w.resolve_low},
          {"resolve_high", w.resolve_high},    {"resolve_contrast", w.resolve_contrast},
          {"resolve_bound", w.resolve_bound},  {"view_mix_px", w.view_mix_px}};
}

json weightsJson(const FrameWeights& w) {
  return {{"level_area", w.level_area},
          {"level_visible", w.level_visible},
          {"level_weight", w.level_weight},
          {"level_blend", w.level_blend},
          {"view_area", w.view_area},
          {"object_area", w.object_area},
          {"view_weight", w.view_weight},
          {"view_blend", w.view_blend},
          {"all_zero", w.all_zero},
          {"gains", w.gains},
          {"bound", w.bound},
          {"exposure", w.exposure},
          {"bright_share", w.bright_share},
          {"view_mix_px", w.view_mix_px}};
}

json poseJson(const CameraPose& pose) {
  return json::parse(cameraPoseToJson(pose));
}

// The cases: orbits from inside the model to far away, an orthographic view, a view of nothing,
// two window shapes, every weight curve and a view floor; then orbit poses, framing distances and
// a controller's drags.
json makeVectors() {
  json out;
  out["about"] =
      "Weight vectors shared by tests/test_web.cpp (the C++) and web/test/weights.test.mjs (the "
      "web viewer): inputs and what src/render/weights.cpp computes from them. Regenerate with "
      "AER_WRITE_WEIGHT_VECTORS=tests/data/weight_vectors.json build/tests/aer_tests "
      "--gtest_filter=Web.WeightVectors.";
  out["models"] = {modelJson("terrain 6k", terrainBake()),
                   modelJson("relief sphere 4k", sphereBake()),
                   modelJson("terrain 6k, a fifth of the relief", flatTerrainBake()),
                   modelJson("terrain 40k, 8 levels", eightLevelBake())};
  json cases = json::array();
  const Bake* bakes[4] = {&terrainBake(), &sphereBake(), &flatTerrainBake(), &eightLevelBake()};
  // resolve: the default (SPEC §9); band: SPEC §8.4's, kept for comparison.
  WeightParams resolve, band, linear, log, floored, resolve_wide;
  band.scale = WeightScale::kBand;
  floored.scale = WeightScale::kBand;
  resolve_wide.resolve_low = 0.5f;
  resolve_wide.resolve_high = 9.0f;
  resolve_wide.resolve_contrast = 0.2f;
  linear.scale = WeightScale::kLinear;
  log.scale = WeightScale::kLog;
  floored.view_floor = 0.3f;
  const std::pair<uint32_t, uint32_t> sizes[] = {{256, 256}, {640, 360}};
  for (int m = 0; m < 4; ++m) {
    const Bake& bake = *bakes[m];
    for (float distance : {0.6f, 1.2f, 2.0f, 3.07f, 8.0f, 40.0f}) {
      for (const auto& [w, h] : sizes) {
        for (const WeightParams* params :
             {&resolve, &band, &linear, &log, &floored, &resolve_wide}) {
          if (params != &resolve && params != &band &&
              (w != 256 || (distance != 1.2f && distance != 8.0f)))
            continue;
          const CameraPose pose = orbitPose(bake.sphere, {.azimuth_deg = 30.0f + 20.0f * m,
                                                          .elevation_deg = 35.0f,
                                                          .distance = distance,
                                                          .up = bake.params.up});
          const Camera camera = makeCamera(pose, bake.sphere);
          cases.push_back(
              {{"model", m},
               {"camera", poseJson(pose)},
               {"width", w},
               {"height", h},
               {"params", paramsJson(*params)},
               {"expected", weightsJson(computeFrameWeights(bake, camera, w, h, *params))}});
        }
      }
    }
    // Orthographic, and a camera looking away (nothing visible).
    const CameraPose ortho = orbitPose(
        bake.sphere,
        {.distance = 3.0f, .up = bake.params.up, .projection = Projection::kOrthographic});
    CameraPose away = orbitPose(bake.sphere, {.distance = 3.0f, .up = bake.params.up});
    away.target = away.eye + (away.eye - bake.sphere.center);
    // From straight above, orthographic, and from 70 degrees: the surface faces the camera on the
    // whole, where the exposure and the bright bound move (weights.hpp frameExposure).
    const CameraPose top = orbitPose(bake.sphere, {.elevation_deg = 90.0f,
                                                   .distance = 3.0f,
                                                   .up = bake.params.up,
                                                   .projection = Projection::kOrthographic});
    const CameraPose steep =
        orbitPose(bake.sphere, {.elevation_deg = 70.0f, .distance = 2.0f, .up = bake.params.up});
    for (const CameraPose& pose : {ortho, away, top, steep}) {
      const Camera camera = makeCamera(pose, bake.sphere);
      cases.push_back({{"model", m},
                       {"camera", poseJson(pose)},
                       {"width", 300},
                       {"height", 200},
                       {"params", paramsJson(resolve)},
                       {"expected", weightsJson(computeFrameWeights(bake, camera, 300, 200))}});
    }
  }
  out["cases"] = cases;

  json orbits = json::array();
  const BoundingSphere sphere{{0.1f, -0.2f, 0.3f}, 1.7f};
  for (const glm::vec3 up : {glm::vec3(0, 0, 1), glm::vec3(0, 1, 0), glm::vec3(1, 0, 0)})
    for (float az : {0.0f, 30.0f, -125.0f})
      for (float el : {-40.0f, 30.0f, 95.0f}) {
        const OrbitParams p{
            .azimuth_deg = az,
            .elevation_deg = el,
            .distance = 2.5f,
            .fov_deg = 35.0f,
            .up = up,
            .projection = el > 90.0f ? Projection::kOrthographic : Projection::kPerspective};
        orbits.push_back({{"sphere", {{"center", {0.1f, -0.2f, 0.3f}}, {"radius", 1.7f}}},
                          {"params",
                           {{"azimuth_deg", az},
                            {"elevation_deg", el},
                            {"distance", 2.5f},
                            {"fov_deg", 35.0f},
                            {"up", {up.x, up.y, up.z}},
                            {"projection", projectionName(p.projection)}}},
                          {"pose", poseJson(orbitPose(sphere, p))}});
      }
  out["orbits"] = orbits;
  json framing = json::array();
  for (float fov : {20.0f, 40.0f, 90.0f})
    for (float aspect : {0.5f, 1.0f, 16.0f / 9.0f})
      framing.push_back(
          {{"fov_deg", fov}, {"aspect", aspect}, {"distance", framingDistance(fov, aspect)}});
  out["framing"] = framing;

  // A controller session: drags, a pan, wheel steps, as camera_controller.hpp takes them.
  CameraController controller(sphere, {.distance = 3.0f});
  json steps = json::array();
  const auto record = [&](json step) {
    step["pose"] = poseJson(controller.pose());
    steps.push_back(step);
  };
  controller.pointerDown(PointerButton::kLeft, false, 100, 100);
  controller.pointerMove(160, 130, 400);
  controller.pointerMove(90, 400, 400);  // past the pole's limit
  controller.pointerUp(PointerButton::kLeft);
  record({{"down", {0, false, 100, 100}}, {"moves", {{160, 130}, {90, 400}}}, {"up", 0}});
  controller.pointerDown(PointerButton::kLeft, true, 10, 10);
  controller.pointerMove(50, -20, 400);
  controller.pointerUp(PointerButton::kLeft);
  record({{"down", {0, true, 10, 10}}, {"moves", {{50, -20}}}, {"up", 0}});
  controller.zoom(3.0f);
  record({{"zoom", 3.0}});
  controller.zoom(-200.0f);  // to the far limit
  record({{"zoom", -200.0}});
  out["controller"] = {{"sphere", {{"center", {0.1f, -0.2f, 0.3f}}, {"radius", 1.7f}}},
                       {"home", poseJson(controller.homePose())},
                       {"viewport_height", 400},
                       {"steps", steps}};
  // weights.hpp viewFloorFaces on a small relief sphere (web/src/render.js viewFloorOrder).
  {
    const Bake bake = bakeMesh(generateReliefSphere({.faces = 600}), BakeParams{});
    const std::vector<float> smooth =
        smoothVertexNormals(bake.mesh, bake.vertex_normals, kViewLightSmoothingPasses);
    out["view_floor"] = {{"positions", bake.mesh.positions},
                         {"normals", bake.vertex_normals},
                         {"smooth_normals", smooth},
                         {"indices", bake.mesh.indices},
                         {"floor", viewFloorFaces(bake.mesh, bake.vertex_normals, smooth)}};
  }
  return out;
}

void expectNear(const json& got, const json& want, const std::string& what) {
  if (want.is_object()) {
    ASSERT_TRUE(got.is_object()) << what;
    ASSERT_EQ(got.size(), want.size()) << what;
    for (const auto& [key, value] : want.items()) {
      ASSERT_TRUE(got.contains(key)) << what << "." << key;
      expectNear(got[key], value, what + "." + key);
    }
  } else if (want.is_array()) {
    ASSERT_EQ(got.size(), want.size()) << what;
    for (size_t i = 0; i < want.size(); ++i)
      expectNear(got[i], want[i], what + "[" + std::to_string(i) + "]");
  } else if (want.is_number_float()) {
    const double g = got, w = want;
    EXPECT_LE(std::abs(g - w), 1e-6 + 1e-5 * std::abs(w)) << what << ": " << g << " vs " << w;
  } else {
    EXPECT_EQ(got, want) << what;
  }
}

TEST(Web, WeightVectors) {
  const json vectors = makeVectors();
  if (const char* path = std::getenv("AER_WRITE_WEIGHT_VECTORS")) {
    std::ofstream(path) << vectors.dump(1) << "\n";
    GTEST_SKIP() << "wrote " << path;
  }
  std::ifstream in(std::string(AER_TEST_DATA) + "/weight_vectors.json");
  ASSERT_TRUE(in) << "tests/data/weight_vectors.json";
  const json stored = json::parse(in);
  // The stored models are this build's bakes of the same meshes; then every stored case must come
  // out of computeFrameWeights again from the stored inputs.
  ASSERT_EQ(stored["cases"].size(), vectors["cases"].size());
  std::vector<VectorModel> models;
  for (const json& m : stored["models"]) models.push_back(modelOf(m));
  for (const json& c : stored["cases"]) {
    const VectorModel& m = models[c["model"].get<size_t>()];
    const Camera camera = makeCamera(cameraPoseFromJson(c["camera"].dump(), "case"), m.sphere);
    const FrameWeights w = computeFrameWeights(m.parts, m.mean_face_area, m.sphere, camera,
                                               c["width"], c["height"], paramsOf(c["params"]));
    expectNear(weightsJson(w), c["expected"], c["camera"].dump());
  }
  expectNear(vectors["orbits"], stored["orbits"], "orbits");
  expectNear(vectors["framing"], stored["framing"], "framing");
  expectNear(vectors["controller"], stored["controller"], "controller");
  expectNear(vectors["view_floor"], stored["view_floor"], "view_floor");
  // Both kinds of face, so that the web's split is tested on each.
  const std::vector<uint8_t> floor = vectors["view_floor"]["floor"];
  const size_t with = size_t(std::count(floor.begin(), floor.end(), uint8_t{1}));
  EXPECT_GT(with, 0u);
  EXPECT_LT(with, floor.size());
  // And the expectations themselves are what this build computes.
  expectNear(vectors["cases"], stored["cases"], "cases");
}

}  // namespace
}  // namespace aer::web_test
