// Mesh input and PLY output (SPEC §1): every format reads back to the same welded triangle mesh,
// and every kind of bad file fails with an aer::Error naming the file and the reason.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <glm/geometric.hpp>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "aer/error.hpp"
#include "aer/io.hpp"
#include "common/random.hpp"
#include "test_meshes.hpp"

// fsync, interposed for this test binary: passes through, except that in a child process of the
// signal test it first sends the process SIGTERM, so the signal arrives at a known moment of
// writeFileAtomic (the temporary is written, not yet renamed).
namespace {
volatile std::sig_atomic_t g_term_at_fsync = 0;
}
extern "C" int fsync(int fd) {
  if (g_term_at_fsync) ::kill(::getpid(), SIGTERM);
  using Fsync = int (*)(int);
  static const Fsync real = reinterpret_cast<Fsync>(::dlsym(RTLD_NEXT, "fsync"));
  return real != nullptr ? real(fd) : 0;
}

namespace aer::io_test {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("aer-io-" + std::to_string(::getpid()) + "-" +
                                        info->test_suite_name() + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& bytes) const {
    const std::string p = path(name);
    std::ofstream out(p, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p;
  }
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path dir_;
};

std::string readBytes(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// ---- Writers for the formats aer does not write itself ------------------------------------------

std::string num(float v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", v);
  return buffer;
}

std::string vertexLine(const Mesh& m, uint32_t v, const char* prefix) {
  return prefix + num(m.positions[3 * v]) + " " + num(m.positions[3 * v + 1]) + " " +
         num(m.positions[3 * v + 2]) + "\n";
}

std::string asciiPly(const Mesh& m) {
  std::string s = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(m.vertexCount()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                  std::to_string(m.faceCount()) +
                  "\nproperty list uchar int vertex_indices\nend_header\n";
  for (uint32_t v = 0; v < m.vertexCount(); ++v) s += vertexLine(m, v, "");
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    s += "3 " + std::to_string(m.indices[3 * f]) + " " + std::to_string(m.indices[3 * f + 1]) +
         " " + std::to_string(m.indices[3 * f + 2]) + "\n";
  }
  return s;
}

std::string obj(const Mesh& m) {
  std::string s = "# test\n";
  for (uint32_t v = 0; v < m.vertexCount(); ++v) s += vertexLine(m, v, "v ");
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    s += "f " + std::to_string(m.indices[3 * f] + 1) + " " +
         std::to_string(m.indices[3 * f + 1] + 1) + " " + std::to_string(m.indices[3 * f + 2] + 1) +
         "\n";
  }
  return s;
}

std::string off(const Mesh& m) {
  std::string s = "OFF\n# comment\n" + std::to_string(m.vertexCount()) + " " +
                  std::to_string(m.faceCount()) + " 0\n";
  for (uint32_t v = 0; v < m.vertexCount(); ++v) s += vertexLine(m, v, "");
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    s += "3 " + std::to_string(m.indices[3 * f]) + " " + std::to_string(m.indices[3 * f + 1]) +
         " " + std::to_string(m.indices[3 * f + 2]) + "\n";
  }
  return s;
}

std::string asciiStl(const Mesh& m) {
  std::string s = "solid test\n";
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    s += "facet normal 0 0 0\nouter loop\n";
    for (int k = 0; k < 3; ++k) s += vertexLine(m, m.indices[3 * f + k], "vertex ");
    s += "endloop\nendfacet\n";
  }
  return s + "endsolid test\n";
}

void putU32(std::string& s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void putF32(std::string& s, float v) {
  putU32(s, std::bit_cast<uint32_t>(v));
}

std::string binaryStl(const Mesh& m) {
  std::string s(80, '\0');
  putU32(s, m.faceCount());
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    for (int k = 0; k < 3; ++k) putF32(s, 0.0f);
    for (int k = 0; k < 3; ++k) {
      for (int axis = 0; axis < 3; ++axis) putF32(s, m.positions[3 * m.indices[3 * f + k] + axis]);
    }
    s += std::string(2, '\0');
  }
  return s;
}

std::string base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t chunk = static_cast<uint8_t>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) chunk |= static_cast<uint8_t>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) chunk |= static_cast<uint8_t>(bytes[i + 2]);
    out += kAlphabet[(chunk >> 18) & 63];
    out += kAlphabet[(chunk >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(chunk >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[chunk & 63] : '=';
  }
  return out;
}

// glTF 2.0 with one mesh (uint32 indices, float positions) instanced by each node's "extra" JSON
// (e.g. a translation); the buffer either embedded as a data URI or left to a GLB BIN chunk.
struct GltfParts {
  std::string json;
  std::string bin;
};
GltfParts gltf(const Mesh& m, const std::vector<std::string>& node_extras, bool embed) {
  std::string bin;
  for (float v : m.positions) putF32(bin, v);
  const size_t index_offset = bin.size();
  for (uint32_t i : m.indices) putU32(bin, i);
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  for (uint32_t v = 0; v < m.vertexCount(); ++v) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], m.positions[3 * v + a]);
      hi[a] = std::max(hi[a], m.positions[3 * v + a]);
    }
  }
  std::string nodes, node_ids;
  for (size_t n = 0; n < node_extras.size(); ++n) {
    nodes += std::string(n ? "," : "") + "{\"mesh\":0" + node_extras[n] + "}";
    node_ids += std::string(n ? "," : "") + std::to_string(n);
  }
  const std::string uri =
      embed ? ",\"uri\":\"data:application/octet-stream;base64," + base64(bin) + "\"" : "";
  std::string json =
      "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[" + node_ids +
      "]}],\"nodes\":[" + nodes +
      "],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,"
      "\"mode\":4}]}],\"buffers\":[{\"byteLength\":" +
      std::to_string(bin.size()) + uri +
      "}],\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":" +
      std::to_string(index_offset) +
      ",\"target\":34962},{\"buffer\":0,\"byteOffset\":" + std::to_string(index_offset) +
      ",\"byteLength\":" + std::to_string(bin.size() - index_offset) +
      ",\"target\":34963}],\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":" +
      std::to_string(m.vertexCount()) + ",\"type\":\"VEC3\",\"min\":[" + num(lo[0]) + "," +
      num(lo[1]) + "," + num(lo[2]) + "],\"max\":[" + num(hi[0]) + "," + num(hi[1]) + "," +
      num(hi[2]) +
      "]},{\"bufferView\":1,\"componentType\":5125,\"count\":" + std::to_string(m.indices.size()) +
      ",\"type\":\"SCALAR\"}]}";
  return {json, bin};
}

// edit: changes the JSON chunk before it is laid out (for files that are wrong in one field).
std::string glb(const Mesh& m, const std::function<void(std::string&)>& edit = {}) {
  GltfParts parts = gltf(m, {""}, false);
  if (edit) edit(parts.json);
  while (parts.json.size() % 4) parts.json += ' ';
  while (parts.bin.size() % 4) parts.bin += '\0';
  std::string s = "glTF";
  putU32(s, 2);
  putU32(s, static_cast<uint32_t>(12 + 8 + parts.json.size() + 8 + parts.bin.size()));
  putU32(s, static_cast<uint32_t>(parts.json.size()));
  putU32(s, 0x4E4F534Au);  // "JSON"
  s += parts.json;
  putU32(s, static_cast<uint32_t>(parts.bin.size()));
  putU32(s, 0x004E4942u);  // "BIN\0"
  return s + parts.bin;
}

// ---- Comparing meshes up to vertex order
// ---------------------------------------------------------

// Each triangle as its three positions, rotated (not reflected, so winding counts) to start at its
// smallest corner; the sorted list is the same for any vertex numbering of the same surface.
std::vector<std::array<float, 9>> canonicalTriangles(const Mesh& m) {
  std::vector<std::array<float, 9>> triangles;
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    std::array<std::array<float, 3>, 3> corners;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = m.indices[3 * f + k];
      corners[k] = {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
    }
    const int first =
        static_cast<int>(std::min_element(corners.begin(), corners.end()) - corners.begin());
    std::array<float, 9> t;
    for (int k = 0; k < 3; ++k) {
      for (int a = 0; a < 3; ++a) t[3 * k + a] = corners[(first + k) % 3][a];
    }
    triangles.push_back(t);
  }
  std::sort(triangles.begin(), triangles.end());
  return triangles;
}

void expectSameSurface(const Mesh& expected, const Mesh& actual, const std::string& what) {
  EXPECT_EQ(actual.vertexCount(), expected.vertexCount()) << what;
  EXPECT_EQ(actual.faceCount(), expected.faceCount()) << what;
  EXPECT_EQ(canonicalTriangles(actual), canonicalTriangles(expected)) << what;
  EXPECT_NO_THROW(actual.validate()) << what;
}

// The error names the file and says why.
void expectLoadError(const std::string& p, const std::string& reason) {
  try {
    loadMesh(p);
    ADD_FAILURE() << p << ": expected an error containing '" << reason << "'";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(p), std::string::npos) << message;
    EXPECT_NE(message.find(reason), std::string::npos) << message;
  }
}

// ---- Formats
// -------------------------------------------------------------------------------------

using IoFormats = IoTest;

TEST_F(IoFormats, EveryFormatReadsBackTheSameSurface) {
  const std::vector<test::NamedMesh> meshes = {{"cube", test::cube()},
                                               {"grid", test::grid(4, 2, 2.0f)}};
  for (const auto& [name, mesh] : meshes) {
    GltfParts embedded = gltf(mesh, {""}, true);
    const std::vector<std::pair<std::string, std::string>> files = {
        {name + "-ascii.ply", asciiPly(mesh)},
        {name + ".obj", obj(mesh)},
        {name + ".off", off(mesh)},
        {name + "-ascii.stl", asciiStl(mesh)},
        {name + "-binary.stl", binaryStl(mesh)},
        {name + ".gltf", embedded.json},
        {name + ".glb", glb(mesh)}};
    for (const auto& [file, bytes] : files) {
      LoadStats stats;
      const Mesh loaded = loadMesh(write(file, bytes), &stats);
      expectSameSurface(mesh, loaded, file);
      EXPECT_EQ(stats.input_vertices - stats.welded_vertices - stats.unreferenced_vertices,
                loaded.vertexCount())
          << file;
      EXPECT_TRUE(loaded.face_feature.empty()) << file;
    }
    const std::string binary_ply = path(name + "-binary.ply");
    writePly(binary_ply, mesh);
    expectSameSurface(mesh, loadMesh(binary_ply), "binary ply");
  }
}

TEST_F(IoFormats, StlCornersWeldToTheCubesEightVertices) {
  const Mesh cube = test::cube();
  for (const auto& [file, bytes] : {std::pair{std::string("a.stl"), asciiStl(cube)},
                                    std::pair{std::string("b.stl"), binaryStl(cube)}}) {
    LoadStats stats;
    const Mesh loaded = loadMesh(write(file, bytes), &stats);
    EXPECT_EQ(loaded.vertexCount(), 8u);
    EXPECT_EQ(loaded.faceCount(), 12u);
    EXPECT_EQ(stats.input_vertices, 36u);
    EXPECT_EQ(stats.welded_vertices, 28u);
    EXPECT_EQ(stats.unreferenced_vertices, 0u);
  }
}

TEST_F(IoFormats, NegativeZeroWeldsWithZero) {
  const std::string p =
      write("z.stl",
            "solid z\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
            "vertex 0 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\n"
            "vertex -0 -0 -0\nvertex 0 -1 0\nvertex 1 0 0\nendloop\nendfacet\n"
            "endsolid z\n");
  const Mesh loaded = loadMesh(p);
  EXPECT_EQ(loaded.vertexCount(), 4u);
  EXPECT_EQ(loaded.indices[0], loaded.indices[3]);
}

// The weld against a reference made in the test: 6,000 vertices over 1,500 positions (their
// coordinates on a lattice, with 0.0 and -0.0 among them), in random order, 3,000 triangles of
// three distinct positions each, some vertices used by none. Welded ids follow the first
// occurrence in the file, a position keeps the bits of its first occurrence, and the vertices no
// triangle uses are dropped with the others' order kept: the weld's contract (SPEC §1), on more
// vertices than its probes run ahead.
TEST_F(IoFormats, WeldKeepsFirstOccurrencesInOrderOnAShuffledSoup) {
  SplitMix64 rng(2026);
  constexpr uint32_t kPositions = 1500, kVertices = 6000, kFaces = 3000;
  std::vector<std::array<float, 3>> position(kPositions);
  for (auto& q : position)
    for (float& c : q) {
      const uint32_t k = rng.integer(0, 40);
      c = k == 0 ? -0.0f : float(int(k) - 20) * 0.125f;  // -0.0, and 0.0 at k = 20
    }
  std::vector<uint32_t> of_vertex(kVertices);  // each vertex's position
  std::vector<std::vector<uint32_t>> vertices_at(kPositions);
  for (uint32_t v = 0; v < kVertices; ++v) {
    of_vertex[v] = rng.integer(0, kPositions - 1);
    vertices_at[of_vertex[v]].push_back(v);
  }
  // The exact key of the weld: bit patterns, -0.0 as 0.0.
  const auto key = [](const std::array<float, 3>& q) {
    std::array<uint32_t, 3> k{};
    for (int i = 0; i < 3; ++i) k[i] = q[i] == 0.0f ? 0u : std::bit_cast<uint32_t>(q[i]);
    return k;
  };
  std::vector<uint32_t> faces;
  while (faces.size() < 3 * size_t{kFaces}) {
    uint32_t corner[3];
    for (uint32_t& c : corner) {
      const auto& at = vertices_at[rng.integer(0, kPositions - 1)];
      c = at.empty() ? kVertices : at[rng.integer(0, uint32_t(at.size()) - 1)];
    }
    const auto k0 = key(position[of_vertex[std::min(corner[0], kVertices - 1)]]);
    const auto k1 = key(position[of_vertex[std::min(corner[1], kVertices - 1)]]);
    const auto k2 = key(position[of_vertex[std::min(corner[2], kVertices - 1)]]);
    if (corner[0] == kVertices || corner[1] == kVertices || corner[2] == kVertices || k0 == k1 ||
        k1 == k2 || k0 == k2)
      continue;
    faces.insert(faces.end(), corner, corner + 3);
  }

  // The reference: first occurrences by key, then the used ones renumbered in that order.
  std::map<std::array<uint32_t, 3>, uint32_t> welded_id;
  std::vector<uint32_t> welded_of(kVertices), first_of;
  for (uint32_t v = 0; v < kVertices; ++v) {
    const auto [it, inserted] =
        welded_id.emplace(key(position[of_vertex[v]]), uint32_t(first_of.size()));
    if (inserted) first_of.push_back(v);
    welded_of[v] = it->second;
  }
  std::vector<uint32_t> final_of(first_of.size(), UINT32_MAX);
  for (uint32_t c : faces) final_of[welded_of[c]] = 0;
  std::vector<float> expected_positions;
  uint32_t used = 0;
  for (uint32_t w = 0; w < first_of.size(); ++w) {
    if (final_of[w] == UINT32_MAX) continue;
    final_of[w] = used++;
    for (float c : position[of_vertex[first_of[w]]]) expected_positions.push_back(c);
  }
  ASSERT_LT(used, first_of.size());               // some positions unused
  ASSERT_LT(first_of.size(), size_t{kVertices});  // and duplicates
  std::vector<uint32_t> expected_indices;
  for (uint32_t c : faces) expected_indices.push_back(final_of[welded_of[c]]);

  std::ostringstream ply;
  ply << "ply\nformat ascii 1.0\nelement vertex " << kVertices
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << kFaces
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  char text[64];
  for (uint32_t v = 0; v < kVertices; ++v) {
    const auto& q = position[of_vertex[v]];
    std::snprintf(text, sizeof text, "%.9g %.9g %.9g\n", q[0], q[1], q[2]);
    ply << text;
  }
  for (size_t f = 0; f < faces.size(); f += 3)
    ply << "3 " << faces[f] << ' ' << faces[f + 1] << ' ' << faces[f + 2] << '\n';
  LoadStats stats;
  const Mesh loaded = loadMesh(write("soup.ply", ply.str()), &stats);
  EXPECT_EQ(loaded.indices, expected_indices);
  ASSERT_EQ(loaded.positions.size(), expected_positions.size());
  for (size_t i = 0; i < expected_positions.size(); ++i)
    ASSERT_EQ(std::bit_cast<uint32_t>(loaded.positions[i]),
              std::bit_cast<uint32_t>(expected_positions[i]))
        << "coordinate " << i;
  EXPECT_EQ(stats.welded_vertices, kVertices - first_of.size());
  EXPECT_EQ(stats.unreferenced_vertices, first_of.size() - used);
}

TEST_F(IoFormats, PolygonsAreFanTriangulated) {
  // A quad and a pentagon: 2 + 3 triangles, fans from each polygon's first corner.
  const std::string p = write("poly.obj",
                              "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 3 0 0\nv 3 1 0\n"
                              "v 2.5 2 0\nv 2 1 0\nf 1 2 3 4\nf 5 6 7 8 9\n");
  LoadStats stats;
  const Mesh loaded = loadMesh(p, &stats);
  ASSERT_EQ(loaded.faceCount(), 5u);
  EXPECT_EQ(loaded.vertexCount(), 9u);
  EXPECT_EQ(stats.polygons_triangulated, 2u);
  const std::vector<uint32_t> fans = {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7, 4, 7, 8};
  EXPECT_EQ(loaded.indices, fans);

  // The same in OFF and ascii PLY.
  const std::string off_path = write("poly.off",
                                     "OFF\n9 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n3 0 0\n3 1 0\n"
                                     "2.5 2 0\n2 1 0\n4 0 1 2 3\n5 4 5 6 7 8\n");
  EXPECT_EQ(loadMesh(off_path).indices, fans);
  const std::string ply_path =
      write("poly.ply",
            "ply\nformat ascii 1.0\nelement vertex 9\nproperty float x\nproperty float y\n"
            "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
            "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n3 0 0\n3 1 0\n2.5 2 0\n2 1 0\n"
            "4 0 1 2 3\n5 4 5 6 7 8\n");
  EXPECT_EQ(loadMesh(ply_path).indices, fans);
}

TEST_F(IoFormats, UnreferencedVerticesAreDroppedInOrder) {
  // Vertex 1 is used by no face; the others keep their order.
  const std::string ply = write("u.ply",
                                "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\n"
                                "property float y\nproperty float z\nelement face 2\n"
                                "property list uchar int vertex_indices\nend_header\n"
                                "0 0 0\n9 9 9\n1 0 0\n1 1 0\n0 1 0\n3 0 2 3\n3 0 3 4\n");
  LoadStats stats;
  const Mesh loaded = loadMesh(ply, &stats);
  EXPECT_EQ(loaded.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}));
  EXPECT_EQ(loaded.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(stats.input_vertices, 5u);
  EXPECT_EQ(stats.unreferenced_vertices, 1u);
  EXPECT_EQ(stats.welded_vertices, 0u);

  const std::string off_path =
      write("u.off", "OFF\n5 2 0\n0 0 0\n9 9 9\n1 0 0\n1 1 0\n0 1 0\n3 0 2 3\n3 0 3 4\n");
  EXPECT_EQ(loadMesh(off_path).positions, loaded.positions);
}

TEST_F(IoFormats, OffVariantsCommentsAndColours) {
  // Counts on the keyword's line, comments anywhere, colours after vertices and faces.
  const std::string p = write("c.off",
                              "COFF 4 2 0 # counts here\n# a comment line\n\n"
                              "0 0 0 255 0 0 255\n1 0 0 0 255 0 255 # trailing\n"
                              "1 1 0 0 0 255 255\n0 1 0 9 9 9 9\n3 0 1 2 0.5 0.5 0.5\n"
                              "# between faces\n3 0 2 3\n");
  const Mesh loaded = loadMesh(p);
  EXPECT_EQ(loaded.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}));
  EXPECT_EQ(loaded.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  expectLoadError(write("short.off", "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n"),
                  "line 4: vertex 1 has fewer than three coordinates");
  expectLoadError(write("few.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                  "truncated: expected 2 faces, found 1");
  expectLoadError(write("4d.off", "4OFF\n3 1 0\n0 0 0 0\n1 0 0 0\n0 1 0 0\n3 0 1 2\n"),
                  "unsupported OFF variant");
}

TEST_F(IoFormats, PointsAndLinesBesideFacesAreSkipped) {
  const std::string p = write("mixed.obj",
                              "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nv 6 6 6\n"
                              "f 1 2 3\nl 4 5\np 4\n");
  LoadStats stats;
  const Mesh loaded = loadMesh(p, &stats);
  EXPECT_EQ(loaded.faceCount(), 1u);
  EXPECT_EQ(loaded.vertexCount(), 3u);
}

TEST_F(IoFormats, GltfNodeTransformsAreAppliedToEachInstance) {
  Mesh triangle;
  triangle.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  triangle.indices = {0, 1, 2};
  const GltfParts parts =
      gltf(triangle, {"", ",\"translation\":[10,0,0]", ",\"scale\":[-1,1,1]"}, true);
  const Mesh loaded = loadMesh(write("instances.gltf", parts.json));
  ASSERT_EQ(loaded.faceCount(), 3u);
  // The mirror (x -> -x) keeps (0,0,0) and (0,1,0), which weld with the plain instance: 3 + 3 + 1.
  EXPECT_EQ(loaded.vertexCount(), 7u);
  bool found_shifted = false;
  for (uint32_t v = 0; v < loaded.vertexCount(); ++v) {
    found_shifted |= loaded.position(v) == glm::vec3(11, 0, 0);
  }
  EXPECT_TRUE(found_shifted);
  // Mirroring must not turn the face over: every instance still faces +z.
  for (uint32_t f = 0; f < loaded.faceCount(); ++f) {
    const glm::vec3 a = loaded.position(loaded.indices[3 * f]);
    const glm::vec3 b = loaded.position(loaded.indices[3 * f + 1]);
    const glm::vec3 c = loaded.position(loaded.indices[3 * f + 2]);
    const glm::vec3 e1 = b - a, e2 = c - a;
    EXPECT_GT(e1.x * e2.y - e1.y * e2.x, 0.0f) << "face " << f;
  }
}

// ---- PLY writer and the feature property --------------------------------------------------------

using IoPly = IoTest;

TEST_F(IoPly, WriterRoundTripsPositionsIndicesAndFeaturesExactly) {
  for (const auto& [name, original] : test::allKinds()) {
    Mesh mesh = original;
    mesh.face_feature.resize(mesh.faceCount());
    for (uint32_t f = 0; f < mesh.faceCount(); ++f)
      mesh.face_feature[f] = static_cast<uint8_t>(f % 4);
    const std::string p = path(name + ".ply");
    writePly(p, mesh);
    LoadStats stats;
    const Mesh loaded = loadMesh(p, &stats);
    // Test meshes have no duplicate or unused vertices, so nothing moves.
    EXPECT_EQ(loaded.positions, mesh.positions) << name;
    EXPECT_EQ(loaded.indices, mesh.indices) << name;
    EXPECT_EQ(loaded.face_feature, mesh.face_feature) << name;
    EXPECT_EQ(stats.welded_vertices, 0u) << name;
  }
}

TEST_F(IoPly, LargeGridKeepsFaceOrderAndFeatures) {
  // Many faces and colours after the tag: order and tags hold beyond a handful of faces.
  Mesh mesh = test::grid(60, 40, 3.0f);
  mesh.face_feature.resize(mesh.faceCount());
  for (uint32_t f = 0; f < mesh.faceCount(); ++f)
    mesh.face_feature[f] = static_cast<uint8_t>((f * 7 / 3) % 4);
  std::vector<uint8_t> rgb(3 * mesh.faceCount());
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>(i * 31);
  const std::string p = path("grid.ply");
  writePly(p, mesh, rgb);
  const Mesh loaded = loadMesh(p);
  EXPECT_EQ(loaded.positions, mesh.positions);
  EXPECT_EQ(loaded.indices, mesh.indices);
  EXPECT_EQ(loaded.face_feature, mesh.face_feature);
}

TEST_F(IoPly, OutputIsDeterministicWithTheDocumentedHeader) {
  Mesh mesh = test::tetrahedron();
  mesh.face_feature = {0, 1, 2, 3};
  const std::vector<uint8_t> rgb(12, 200);
  writePly(path("a.ply"), mesh, rgb);
  writePly(path("b.ply"), mesh, rgb);
  const std::string a = readBytes(path("a.ply"));
  EXPECT_EQ(a, readBytes(path("b.ply")));
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment aer\nelement vertex 4\n"
      "property float x\nproperty float y\nproperty float z\nelement face 4\n"
      "property list uchar uint vertex_indices\nproperty uchar feature\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  EXPECT_EQ(a.substr(0, header.size()), header);
  EXPECT_EQ(a.size(), header.size() + 4 * 12 + 4 * (13 + 1 + 3));
  // Without tags or colours the header says so.
  writePly(path("plain.ply"), test::tetrahedron());
  const std::string plain = readBytes(path("plain.ply"));
  EXPECT_EQ(plain.find("feature"), std::string::npos);
  EXPECT_EQ(plain.find("red"), std::string::npos);
  EXPECT_EQ(listing(), (std::vector<std::string>{"a.ply", "b.ply", "plain.ply"}));
}

TEST_F(IoPly, VertexColoursAreWrittenAndSkippedOnReading) {
  // Per-vertex colours sit after x y z on each vertex; the reader keeps the geometry exact and the
  // byte layout is the documented one (12 + 3 bytes per vertex, 13 + 3 per face with both).
  const Mesh mesh = test::tetrahedron();
  const std::vector<uint8_t> vrgb{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}, frgb(12, 99);
  writePly(path("v.ply"), mesh, frgb, vrgb);
  const std::string bytes = readBytes(path("v.ply"));
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment aer\nelement vertex 4\n"
      "property float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nelement face 4\n"
      "property list uchar uint vertex_indices\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  ASSERT_EQ(bytes.substr(0, header.size()), header);
  ASSERT_EQ(bytes.size(), header.size() + 4 * (12 + 3) + 4 * (13 + 3));
  for (int v = 0; v < 4; ++v) {
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(uint8_t(bytes[header.size() + 15 * v + 12 + c]), vrgb[3 * v + c]) << v << " " << c;
  }
  const Mesh loaded = loadMesh(path("v.ply"));
  EXPECT_EQ(loaded.positions, mesh.positions);
  EXPECT_EQ(loaded.indices, mesh.indices);
  // A colour array of the wrong size is a caller bug: nothing is written.
  EXPECT_THROW(writePly(path("bad.ply"), mesh, {}, std::vector<uint8_t>(5, 0)), Error);
  EXPECT_EQ(listing(), (std::vector<std::string>{"v.ply"}));
}

TEST_F(IoPly, WriterRejectsMismatchedFeatureSize) {
  Mesh mesh = test::tetrahedron();
  mesh.face_feature = {1, 2};
  EXPECT_THROW(writePly(path("x.ply"), mesh), Error);
  EXPECT_TRUE(listing().empty());
}

TEST_F(IoPly, FeatureIsReadFromAsciiAndBigEndianFiles) {
  // A quad tagged 2 becomes two triangles tagged 2; the int count type and an extra property
  // after the tag must not confuse the reader.
  const std::string ascii =
      write("f.ply",
            "ply\nformat ascii 1.0\ncomment x\nelement vertex 5\nproperty float x\n"
            "property float y\nproperty float z\nelement face 3\n"
            "property list int int vertex_indices\nproperty uchar feature\nproperty float q\n"
            "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n4 0 1 2 3 2 0.5\n3 1 4 2 3 0.5\n"
            "3 0 4 1 1 0.5\n");
  const Mesh a = loadMesh(ascii);
  EXPECT_EQ(a.face_feature, (std::vector<uint8_t>{2, 2, 3, 1}));
  EXPECT_EQ(a.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 1, 4, 2, 0, 4, 1}));

  auto be32 = [](std::string& s, uint32_t v) {
    for (int i = 3; i >= 0; --i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  std::string big =
      "ply\nformat binary_big_endian 1.0\nelement vertex 5\nproperty float x\n"
      "property float y\nproperty float z\nelement face 3\n"
      "property list uchar int vertex_indices\nproperty uchar feature\nend_header\n";
  const float positions[15] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0, 0};
  for (float v : positions) be32(big, std::bit_cast<uint32_t>(v));
  const std::vector<std::vector<uint32_t>> faces = {{0, 1, 2, 3}, {1, 4, 2}, {0, 4, 1}};
  const uint8_t tags[3] = {2, 3, 1};
  for (size_t f = 0; f < faces.size(); ++f) {
    big.push_back(static_cast<char>(faces[f].size()));
    for (uint32_t i : faces[f]) be32(big, i);
    big.push_back(static_cast<char>(tags[f]));
  }
  const Mesh b = loadMesh(write("big.ply", big));
  EXPECT_EQ(b.face_feature, a.face_feature);
  EXPECT_EQ(b.indices, a.indices);
  EXPECT_EQ(b.positions, a.positions);
}

// Binary vertices whose x, y, z are float32 among other scalars, and triangles of one-byte counts
// and 32-bit indices, are taken record by record (ply_read.cpp's fast paths; a quad hands the
// rest of the faces to the general path): the same mesh as the same file in ASCII and in the
// other byte order (the general path), -0.0 and the feature tags kept, the same message for an
// index out of range; a file cut short is truncation.
TEST_F(IoPly, RecordsReadAsInEveryEncoding) {
  const float xyz[5][3] = {{0.0f, -0.0f, 1e-30f},
                           {1.5f, -2.25f, 3e8f},
                           {-7.0f, 0.1f, 2.0f},
                           {4.0f, 5.0f, -6.0f},
                           {0.3f, 0.7f, 0.9f}};
  const std::vector<std::vector<uint32_t>> faces = {{0, 1, 2}, {1, 3, 2}, {0, 2, 4, 3}, {2, 3, 4}};
  auto header = [](const char* format) {
    return std::string("ply\nformat ") + format +
           " 1.0\nelement vertex 5\nproperty uchar flag\nproperty float x\nproperty double "
           "weight\nproperty float y\nproperty short id\nproperty float z\nproperty int tail\n"
           "element face 4\nproperty list uchar int vertex_indices\nproperty uchar feature\n"
           "end_header\n";
  };
  std::string ascii = header("ascii"), little = header("binary_little_endian"),
              big = header("binary_big_endian");
  auto put = [](std::string& out, const void* value, size_t size, bool reverse) {
    const char* bytes = static_cast<const char*>(value);
    for (size_t i = 0; i < size; ++i) out += bytes[reverse ? size - 1 - i : i];
  };
  char text[160];
  for (uint32_t v = 0; v < 5; ++v) {
    const uint8_t flag = uint8_t(v * 3);
    const double weight = 0.5 * v - 1.0;
    const int16_t id = int16_t(-100 * int(v));
    const int32_t tail = 1 << v;
    std::snprintf(text, sizeof text, "%u %.9g %.17g %.9g %d %.9g %d\n", unsigned(flag), xyz[v][0],
                  weight, xyz[v][1], int(id), xyz[v][2], int(tail));
    ascii += text;
    for (auto [out, reverse] : {std::pair{&little, false}, std::pair{&big, true}}) {
      put(*out, &flag, 1, reverse);
      put(*out, &xyz[v][0], 4, reverse);
      put(*out, &weight, 8, reverse);
      put(*out, &xyz[v][1], 4, reverse);
      put(*out, &id, 2, reverse);
      put(*out, &xyz[v][2], 4, reverse);
      put(*out, &tail, 4, reverse);
    }
  }
  for (size_t k = 0; k < faces.size(); ++k) {
    const uint8_t n = uint8_t(faces[k].size()), feature = uint8_t(k);
    ascii += std::to_string(n);
    for (uint32_t i : faces[k]) ascii += ' ' + std::to_string(i);
    ascii += ' ' + std::to_string(k) + '\n';
    for (auto [out, reverse] : {std::pair{&little, false}, std::pair{&big, true}}) {
      put(*out, &n, 1, reverse);
      for (uint32_t i : faces[k]) put(*out, &i, 4, reverse);
      put(*out, &feature, 1, reverse);
    }
  }
  std::vector<uint32_t> bits;
  for (const auto& v : xyz)
    for (float c : v) bits.push_back(std::bit_cast<uint32_t>(c));
  for (const auto& [name, bytes] :
       {std::pair{std::string("f-ascii.ply"), ascii},
        std::pair{std::string("f-little.ply"), little}, std::pair{std::string("f-big.ply"), big}}) {
    const Mesh loaded = loadMesh(write(name, bytes));
    std::vector<uint32_t> got;
    for (float c : loaded.positions) got.push_back(std::bit_cast<uint32_t>(c));
    EXPECT_EQ(got, bits) << name;
    EXPECT_EQ(loaded.indices, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2, 0, 2, 4, 0, 4, 3, 2, 3, 4}))
        << name;
    EXPECT_EQ(loaded.face_feature, (std::vector<uint8_t>{0, 1, 2, 2, 3})) << name;
  }
  // Vertex 7 of 5 in the second triangle: the fast path's message is the general path's.
  std::string messages[2];
  for (int k = 0; k < 2; ++k) {
    std::string bad = k == 0 ? little : big;
    const size_t body =
        header(k == 0 ? "binary_little_endian" : "binary_big_endian").size() + 5 * 27;
    bad[body + 14 + 1 + (k == 0 ? 8 : 11)] = 7;  // the second triangle's last index: 2 -> 7
    try {
      loadMesh(write("f-bad.ply", bad));
      ADD_FAILURE() << "an index out of range loaded";
    } catch (const Error& e) {
      messages[k] = e.what();
    }
  }
  EXPECT_NE(messages[0].find("face 1 has vertex index 7 out of range (5 vertices)"),
            std::string::npos)
      << messages[0];
  EXPECT_EQ(messages[0].substr(messages[0].find(": ")), messages[1].substr(messages[1].find(": ")));
  // Cut inside the fourth vertex's record (header, three records of 27 bytes, ten more).
  const std::string cut = little.substr(0, header("binary_little_endian").size() + 3 * 27 + 10);
  try {
    loadMesh(write("f-cut.ply", cut));
    ADD_FAILURE() << "a cut record loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

TEST_F(IoPly, OtherPropertiesAndElementsAreSkipped) {
  // Doubles, per-vertex normals and colours, a list on the vertices, an element before the
  // faces, an extra list on the faces, the face element before the vertices, `vertex_index`.
  std::string binary =
      "ply\nformat binary_little_endian 1.0\nobj_info made by hand\nelement face 2\n"
      "property list uchar float texcoord\nproperty list int uint vertex_index\n"
      "property int flags\nelement material 2\nproperty uchar ambient_red\n"
      "property float shine\nelement vertex 4\nproperty double x\nproperty float nx\n"
      "property double y\nproperty list uchar short tags\nproperty double z\n"
      "property uchar red\nend_header\n";
  auto put = [&](const void* value, size_t size) {
    binary.append(static_cast<const char*>(value), size);
  };
  const std::vector<std::vector<uint32_t>> faces = {{0, 1, 2}, {0, 2, 3}};
  for (const auto& face : faces) {
    const uint8_t texcoords = 2;
    const float uv[2] = {0.5f, 0.25f};
    put(&texcoords, 1);
    put(uv, sizeof uv);
    const int32_t n = 3;
    put(&n, 4);
    put(face.data(), 12);
    const int32_t flags = -7;
    put(&flags, 4);
  }
  binary += std::string(2 * 5, '\x11');  // the materials
  const double xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5}, {0, 1, 0.5}};
  for (const auto& v : xyz) {
    const float nx = 9.0f;
    const uint8_t tag_count = static_cast<uint8_t>(&v - xyz);
    const int16_t tags[3] = {1, 2, 3};
    put(&v[0], 8);
    put(&nx, 4);
    put(&v[1], 8);
    put(&tag_count, 1);
    put(tags, 2 * tag_count);
    put(&v[2], 8);
    binary += '\xff';
  }
  const Mesh loaded = loadMesh(write("rich.ply", binary));
  EXPECT_EQ(loaded.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0.5f, 0, 1, 0.5f}));
  EXPECT_EQ(loaded.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_TRUE(loaded.face_feature.empty());

  const std::string ascii =
      write("rich-ascii.ply",
            "ply\r\nformat ascii 1.0\r\nelement vertex 4\r\nproperty double x\r\n"
            "property float nx\r\nproperty double y\r\nproperty list uchar short tags\r\n"
            "property double z\r\nelement edge 1\r\nproperty int vertex1\r\n"
            "property int vertex2\r\nelement face 2\r\nproperty list uchar int vertex_indices\r\n"
            "end_header\r\n0 9 0 0 0\r\n1 9 0 1 1 0\r\n1 9 1 2 1 2 0.5\r\n"
            "0 9 1 3 1 2 3 0.5\r\n0 1\r\n3 0 1 2\r\n3 0 2 3\r\n");
  const Mesh from_ascii = loadMesh(ascii);
  EXPECT_EQ(from_ascii.positions, loaded.positions);
  EXPECT_EQ(from_ascii.indices, loaded.indices);
}

TEST_F(IoPly, MalformedStructureIsNamed) {
  const std::string vertices =
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  expectLoadError(write("no-xyz.ply",
                        "ply\nformat ascii 1.0\nelement vertex 3\n"
                        "property float x\nproperty float y\nelement face 1\n"
                        "property list uchar int vertex_indices\nend_header\n" +
                            body),
                  "lacks an x, y or z");
  expectLoadError(write("no-list.ply", "ply\nformat ascii 1.0\n" + vertices +
                                           "element face 1\nproperty int a\nend_header\n" + body),
                  "lacks a vertex_indices list");
  expectLoadError(
      write("strips-range.ply", "ply\nformat ascii 1.0\n" + vertices +
                                    "element tristrips 1\nproperty list int int "
                                    "vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2 3\n"),
      "triangle strip 0 has vertex index 3 out of range");
  expectLoadError(
      write("format.ply", "ply\nformat binary_middle_endian 1.0\n" + vertices + "end_header\n"),
      "unknown format");
  expectLoadError(write("name.ply",
                        "ply\nformat ascii 1.0\nelement  4294967295vertex 25\n"
                        "end_header\n"),
                  "expected 'element <name> <count>'");
  expectLoadError(write("word.ply", "ply\nformat ascii 1.0\n" + vertices +
                                        "element face 1\nproperty list uchar int vertex_indices\n"
                                        "end_header\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n"),
                  "line 11: 'x' is not a number");
  expectLoadError(write("frac.ply", "ply\nformat ascii 1.0\n" + vertices +
                                        "element face 1\nproperty list uchar int vertex_indices\n"
                                        "end_header\n" +
                                        body.substr(0, 18) + "3 0 1.5 2\n"),
                  "out of range");
}

TEST_F(IoPly, TriangleStripsAreTheirTriangles) {
  // Stanford's scans (igea.ply) store strips: -1 ends one, every other triangle swaps two corners
  // to keep the winding, and a triangle with a repeated corner only stitches two strips.
  const std::string p = write("strips.ply",
                              "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\n"
                              "property float y\nproperty float z\nelement tristrips 1\n"
                              "property list int int vertex_indices\nend_header\n"
                              "0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 0 0\n2 1 0\n"
                              "9 0 1 2 3 3 -1 1 4 3\n");
  const Mesh mesh = loadMesh(p);
  // Strip 0 1 2 3 3: (0 1 2), (2 1 3), then (2 3 3) and (3 3 ...) stitch; strip 1 4 3: (1 4 3).
  EXPECT_EQ(mesh.indices, (std::vector<uint32_t>{0, 1, 2, 2, 1, 3, 1, 4, 3}));
  // Every triangle faces +z, as the strip's first one does.
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
    const glm::vec3 a = mesh.position(mesh.indices[3 * f]),
                    b = mesh.position(mesh.indices[3 * f + 1]),
                    c = mesh.position(mesh.indices[3 * f + 2]);
    EXPECT_GT(glm::cross(b - a, c - a).z, 0.0f) << "face " << f;
  }
}

TEST_F(IoPly, UnknownHeaderLinesAreSkippedWithAWarning) {
  // Blender 2.47 wrote its banner without the `comment` keyword; assimp and MeshLab skip it.
  const std::string p =
      write("blender.ply",
            "ply\nformat ascii 1.0\n"
            "Created by Blender3D 247 - www.blender.org, source file: 'cube.blend'\n"
            "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar uint vertex_indices\nend_header\n"
            "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  LoadStats stats;
  const Mesh mesh = loadMesh(p, &stats);
  EXPECT_EQ(mesh.faceCount(), 1u);
  ASSERT_EQ(stats.warnings.size(), 1u);
  EXPECT_NE(stats.warnings[0].find("line 3"), std::string::npos) << stats.warnings[0];
  EXPECT_NE(stats.warnings[0].find("'Created'"), std::string::npos) << stats.warnings[0];
  LoadStats clean;
  loadMesh(write("clean.ply",
                 "ply\nformat ascii 1.0\ncomment fine\nobj_info also fine\n"
                 "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                 "element face 1\nproperty list uchar uint vertex_indices\nend_header\n"
                 "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
           &clean);
  EXPECT_TRUE(clean.warnings.empty());
}

// tests/data/odd/: files as real writers make them (tests/data/odd/make-odd.py says which), each
// a tetrahedron or a cube; EXPECTED lists every file with its vertex and face counts.
TEST(IoCorpus, EveryOddButLegalFileLoads) {
  const fs::path dir = fs::path(AER_TEST_DATA) / "odd";
  std::ifstream expected(dir / "EXPECTED");
  ASSERT_TRUE(expected) << dir;
  std::vector<std::string> listed;
  std::string line;
  while (std::getline(expected, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name;
    uint32_t vertices = 0, faces = 0;
    ASSERT_TRUE(fields >> name >> vertices >> faces) << line;
    SCOPED_TRACE(name);
    listed.push_back(name);
    const Mesh mesh = loadMesh((dir / name).string());
    EXPECT_EQ(mesh.vertexCount(), vertices);
    EXPECT_EQ(mesh.faceCount(), faces);
    // Closed and consistently wound: every edge shared by two faces running opposite ways.
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (uint32_t f = 0; f < mesh.faceCount(); ++f)
      for (int k = 0; k < 3; ++k)
        ++edges[{mesh.indices[3 * f + k], mesh.indices[3 * f + (k + 1) % 3]}];
    if (name != "tristrips.ply") {  // three of the tetrahedron's four faces
      for (const auto& [edge, count] : edges) {
        EXPECT_EQ(count, 1) << edge.first << "-" << edge.second;
        EXPECT_EQ(edges.count({edge.second, edge.first}), 1u) << edge.first << "-" << edge.second;
      }
    }
    // glTF: the node transforms (scale 2 under a translation of 1 along x) are applied.
    if (name == "node_transforms.gltf") {
      float lo = 1e9f, hi = -1e9f;
      for (uint32_t v = 0; v < mesh.vertexCount(); ++v)
        lo = std::min(lo, mesh.position(v).x), hi = std::max(hi, mesh.position(v).x);
      EXPECT_EQ(lo, 2.0f);
      EXPECT_EQ(hi, 4.0f);
    }
  }
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name == "EXPECTED" || name == "make-odd.py") continue;
    EXPECT_NE(std::find(listed.begin(), listed.end(), name), listed.end())
        << name << " is not in EXPECTED";
  }
}

TEST_F(IoPly, FeatureOutsideZeroToThreeIsAnError) {
  const std::string p = write("f.ply",
                              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                              "property float y\nproperty float z\nelement face 1\n"
                              "property list uchar int vertex_indices\nproperty uchar feature\n"
                              "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 7\n");
  expectLoadError(p, "feature");
}

// ---- Bad input
// -----------------------------------------------------------------------------------

using IoErrors = IoTest;

TEST_F(IoErrors, MissingFileDirectoryAndPermission) {
  expectLoadError(path("missing.ply"), "no such file");
  fs::create_directories(path("sub.ply"));
  expectLoadError(path("sub.ply"), "directory");
  const std::string locked = write("locked.obj", obj(test::tetrahedron()));
  fs::permissions(locked, fs::perms::none);
  if (::geteuid() != 0) expectLoadError(locked, "Permission denied");  // root reads anything
}

TEST_F(IoErrors, UnknownFormatAndEmptyFile) {
  std::string garbage;
  for (int i = 0; i < 512; ++i) garbage.push_back(static_cast<char>((i * 7919 + 13) & 0xff));
  expectLoadError(write("points.xyz", garbage), "unknown mesh format");
  expectLoadError(write("empty.ply", ""), "empty file");
  expectLoadError(write("empty.obj", ""), "empty file");
}

TEST_F(IoErrors, ParseErrorsAndFilesWithoutFaces) {
  std::string garbage;
  for (int i = 0; i < 512; ++i) garbage.push_back(static_cast<char>((i * 7919 + 13) & 0xff));
  expectLoadError(write("garbage.ply", garbage), "not a PLY file");
  // Assimp's reader loops forever on this truncated header.
  expectLoadError(write("cut.ply", "ply\xec\nformat binary_big_endian 1.0\nelement vertex 3\n"),
                  "not a PLY file");
  expectLoadError(write("cut2.ply", "ply\nformat binary_big_endian 1.0\nelement face 3\nprop"),
                  "no end_header");
  // PLY is recognised by content too (as assimp would), so the same checks apply.
  expectLoadError(write("ply.stl", "ply\nformat ascii 1.0\nelement vertex 3\n"), "no end_header");
  // Binary bytes are no OBJ text; text of unknown statements is skipped (with a warning).
  expectLoadError(write("garbage.obj", garbage), "cannot parse: line 1 holds binary data");
  expectLoadError(write("words.obj", "hello world\nthis is not\nan OBJ file\n"), "no faces");
  LoadStats skipped;
  const Mesh triangle = loadMesh(write("odd.obj",
                                       "# made by hand\nv 0 0 0\nbogus 1 2\nv 1 0 0\r\nv 0 1 0\n"
                                       "vt 0 0\ng part\nusemtl x\nf 1/1 2/1 \\\n 3/1\nnonsense\n"),
                                 &skipped);
  EXPECT_EQ(triangle.indices, (std::vector<uint32_t>{0, 1, 2}));
  ASSERT_EQ(skipped.warnings.size(), 1u);
  EXPECT_EQ(skipped.warnings[0],
            "2 lines of no OBJ statement skipped (the first, line 3, starts with 'bogus')");
  expectLoadError(write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
                  "cannot parse: line 4: vertex index 0 (OBJ counts vertices from 1)");
  expectLoadError(write("short.obj", "v 0 0 0\nv 1 0\n"),
                  "line 2: vertex 2 has fewer than three coordinates");
  expectLoadError(write("back.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n"),
                  "line 3: vertex index -3 out of range (2 vertices so far)");
  expectLoadError(write("word.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n"),
                  "cannot parse: line 4: 'x' is not a vertex index");
  // Faces may name vertices defined further down (some exporters write them first).
  EXPECT_EQ(loadMesh(write("forward.obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n")).faceCount(), 1u);
  expectLoadError(write("garbage.off", garbage), "not an OFF file");
  expectLoadError(write("header.ply",
                        "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                        "property float y\nproperty float z\nend_header\n"),
                  "no faces");
  expectLoadError(write("lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n"), "no triangles");
  expectLoadError(write("bad-header.ply",
                        "ply\nformat ascii 1.0\nelement vertex 3\nproperty"
                        " quaternion x\nend_header\n"),
                  "unknown property type");
  expectLoadError(write("no-end.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"), "end_header");
}

TEST_F(IoErrors, GlbFieldsOfTheWrongTypeAreErrors) {
  // A fuzzer's find: an accessor's "normalized" of another type than boolean threw the JSON
  // library's own exception past the loader's messages (aer's own glTF reader, which
  // loadMeshFromMemory and compressed files use). Each such field is an error of ours.
  const auto withField = [](const std::string& field) {
    return [field](std::string& json) {
      const size_t accessors = json.find("\"accessors\"");
      ASSERT_NE(accessors, std::string::npos);
      json.insert(json.find('{', accessors) + 1, field + ",");
    };
  };
  const auto expectError = [](const std::string& bytes, const std::string& reason) {
    try {
      loadMeshFromMemory(bytes, ".glb", "wrong.glb");
      ADD_FAILURE() << "expected an error containing '" << reason << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
    }
  };
  EXPECT_NO_THROW(loadMeshFromMemory(glb(test::cube()), ".glb", "right.glb"));
  expectError(glb(test::cube(), withField("\"normalized\":\"yes\"")),
              "normalized is not true or false");
  expectError(glb(test::cube(),
                  [](std::string& json) {
                    // The first accessor's type, a number instead of "VEC3" or "SCALAR".
                    const size_t at = json.find("\"type\":\"", json.find("\"accessors\""));
                    ASSERT_NE(at, std::string::npos);
                    const size_t end = json.find('"', at + 8);
                    json.replace(at, end + 1 - at, "\"type\":3");
                  }),
              "type is not a string");
}

TEST_F(IoErrors, HeaderOnlyPlyIsTruncated) {
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  expectLoadError(write("header-only.ply", header), "truncated");
  std::string body(36, '\0');  // the vertices, and no byte left for the face
  expectLoadError(write("short.ply", header + body), "truncated");
  // Cut short inside the face: the size check passes (a face could be a single byte), the reader
  // finds the end.
  body += '\3';
  putU32(body, 0);
  expectLoadError(write("short2.ply", header + body + std::string(4, '\0')), "truncated");
}

TEST_F(IoErrors, NonFiniteCoordinates) {
  expectLoadError(write("nan.ply",
                        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                        "property float y\nproperty float z\nelement face 1\n"
                        "property list uchar int vertex_indices\nend_header\n"
                        "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"),
                  "vertex 1 has a non-finite coordinate");
  expectLoadError(write("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 1 nan\nf 1 2 3\n"),
                  "has a non-finite coordinate");
  expectLoadError(write("inf.off", "OFF\n3 1 0\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n"),
                  "vertex 1 has a non-finite coordinate");
  Mesh mesh = test::tetrahedron();
  mesh.positions[4] = std::numeric_limits<float>::infinity();
  writePly(path("inf.ply"), mesh);
  expectLoadError(path("inf.ply"), "vertex 1 has a non-finite coordinate");
}

TEST_F(IoErrors, IndexOutOfRange) {
  expectLoadError(write("i.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"), "out of range");
  expectLoadError(write("i.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), "out of range");
  expectLoadError(write("neg.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n"), "out of range");
  expectLoadError(write("i.ply",
                        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                        "property float y\nproperty float z\nelement face 1\n"
                        "property list uchar int vertex_indices\nend_header\n"
                        "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
                  "out of range");
  Mesh mesh = test::tetrahedron();
  mesh.indices[5] = 1000;
  writePly(path("i-binary.ply"), mesh);
  expectLoadError(path("i-binary.ply"), "face 1 has vertex index 1000 out of range (4 vertices)");
  // The binary fast path (one-byte counts, 32-bit indices copied as they are) names a negative
  // signed index as the file holds it, and a list running past the end as truncated.
  const auto binaryTriangle = [&](const std::string& name, const char* index_type, int32_t last,
                                  bool cut) {
    std::string bytes = std::string("ply\nformat binary_little_endian 1.0\nelement vertex 3\n") +
                        "property float x\nproperty float y\nproperty float z\nelement face 1\n" +
                        "property list uchar " + index_type + " vertex_indices\nend_header\n";
    const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    bytes.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
    bytes.push_back(3);
    const int32_t corners[3] = {0, 1, last};
    bytes.append(reinterpret_cast<const char*>(corners), cut ? 8 : 12);
    return write(name, bytes);
  };
  expectLoadError(binaryTriangle("neg.ply", "int", -1, false),
                  "face 0 has vertex index -1 out of range");
  expectLoadError(binaryTriangle("big.ply", "uint", 3, false),
                  "face 0 has vertex index 3 out of range");
  expectLoadError(binaryTriangle("cut.ply", "int", 2, true), "truncated PLY data");
  EXPECT_EQ(loadMesh(binaryTriangle("ok.ply", "uint32", 2, false)).faceCount(), 1u);
  // A face of no corners (found by the fuzzer: an empty copy through a null pointer).
  std::string empty_face =
      std::string("ply\nformat binary_little_endian 1.0\nelement vertex 3\n") +
      "property float x\nproperty float y\nproperty float z\nelement face 1\n" +
      "property list uchar int vertex_indices\nend_header\n" + std::string(36, '\0');
  empty_face.push_back('\0');
  expectLoadError(write("empty-face.ply", empty_face), "no triangles");
}

// Progress (progress.hpp): a load reports stages in order with shares that never fall, ending
// with ("done", 1); a write reports its bytes and, when the callback throws, leaves nothing.
TEST_F(IoFormats, LoadAndWriteReportProgress) {
  const Mesh grid = test::grid(400, 400);  // 320k faces: a report while reading faces
  writePly(path("grid.ply"), grid);
  std::vector<std::pair<std::string, float>> reports;
  const Mesh back = loadMesh(path("grid.ply"), nullptr, [&](const std::string& stage, float done) {
    reports.push_back({stage, done});
  });
  EXPECT_EQ(back.indices, grid.indices);
  ASSERT_GE(reports.size(), 4u);
  EXPECT_EQ(reports.front(), (std::pair<std::string, float>{"reading", 0.0f}));
  EXPECT_EQ(reports.back(), (std::pair<std::string, float>{"done", 1.0f}));
  for (size_t i = 1; i < reports.size(); ++i)
    EXPECT_GE(reports[i].second, reports[i - 1].second) << i;
  EXPECT_TRUE(std::any_of(reports.begin(), reports.end(),
                          [](const auto& r) { return r.first == "reading" && r.second > 0.0f; }));
  EXPECT_TRUE(std::any_of(reports.begin(), reports.end(),
                          [](const auto& r) { return r.first == "welding"; }));

  const std::string big(40u << 20, 'x');  // three 16 MB chunks
  std::vector<float> shares;
  writeFileAtomic(path("big.bin"), big.data(), big.size(),
                  [&](const std::string& stage, float done) {
                    if (stage == "writing") shares.push_back(done);
                  });
  EXPECT_EQ(shares, (std::vector<float>{0.0f, 0.4f, 0.8f}));
  EXPECT_EQ(fs::file_size(path("big.bin")), big.size());
  for (const char* when : {"writing", "syncing"}) {
    EXPECT_THROW(writeFileAtomic(path("stopped.bin"), big.data(), big.size(),
                                 [&](const std::string& stage, float) {
                                   if (stage == when) throw Error("stop");
                                 }),
                 Error);
    EXPECT_FALSE(fs::exists(path("stopped.bin"))) << when;
  }
  EXPECT_EQ(listing(), (std::vector<std::string>{"big.bin", "grid.ply"}));
}

TEST_F(IoErrors, HugeCountsInAHeaderAllocateNothing) {
  // 2^31 faces, a few bytes of body: refused from the header, before any reader sizes a buffer.
  const std::string counts[] = {"2147483648", "4294967296", "18446744073709551615"};
  for (const std::string format : {"binary_little_endian", "ascii"}) {
    for (const std::string& count : counts) {
      std::string bytes = "ply\nformat " + format +
                          " 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face " +
                          count +
                          "\nproperty list uchar int vertex_indices\nproperty uchar feature\n"
                          "end_header\n";
      bytes += std::string(60, '\1');
      const std::string p = write("huge.ply", bytes);
      EXPECT_THROW(loadMesh(p), Error) << format << " " << count;
    }
  }
  expectLoadError(write("huge-v.ply",
                        "ply\nformat binary_little_endian 1.0\nelement vertex 2147483648\n"
                        "property float x\nproperty float y\nproperty float z\nelement face 1\n"
                        "property list uchar int vertex_indices\nend_header\n" +
                            std::string(64, '\0')),
                  "truncated");
  expectLoadError(write("huge.off", "OFF\n2147483647 2147483647 0\n0 0 0\n"), "truncated");
  // A list claiming 255 indices where the file ends.
  expectLoadError(write("long-list.ply",
                        "ply\nformat binary_little_endian 1.0\nelement vertex 0\n"
                        "property float x\nproperty float y\nproperty float z\nelement face 1\n"
                        "property list uchar int vertex_indices\nproperty uchar feature\n"
                        "end_header\n\xff\x01\x02"),
                  "exceeds the file");
}

// ---- Atomic output
// -------------------------------------------------------------------------------

using IoAtomic = IoTest;

TEST_F(IoAtomic, ReplacesTheTargetAndLeavesNoTemporary) {
  const std::string p = path("out.bin");
  writeFileAtomic(p, "first", 5);
  writeFileAtomic(p, "second!", 7);
  EXPECT_EQ(readBytes(p), "second!");
  EXPECT_EQ(listing(), std::vector<std::string>{"out.bin"});
  writeFileAtomic(path("empty.bin"), nullptr, 0);
  EXPECT_EQ(fs::file_size(path("empty.bin")), 0u);
}

TEST_F(IoAtomic, AStreamedWriteIsItsPiecesInOrderAndAFailureLeavesNothing) {
  // writeFileAtomicStreamed (writeAer streams a bake: no second copy of a 295 MB file).
  const std::string p = path("streamed.bin");
  const std::string big(20u << 20, 'y');  // more than one 16 MB chunk in one piece
  std::vector<float> shares;
  writeFileAtomicStreamed(
      p, 3 + big.size() + 4,
      [&](const ChunkWriter& write) {
        write("abc", 3);
        write(big.data(), big.size());
        write("wxyz", 4);
      },
      [&](const std::string& stage, float done) {
        if (stage == "writing") shares.push_back(done);
      });
  EXPECT_EQ(readBytes(p), "abc" + big + "wxyz");
  ASSERT_EQ(shares.size(), 4u);  // before each piece, and before the big one's second chunk
  for (size_t i = 1; i < shares.size(); ++i) EXPECT_GE(shares[i], shares[i - 1]);
  // A producer that fails half way, and a progress that stops it: nothing left, the old file
  // untouched, the exception passed on.
  EXPECT_THROW(writeFileAtomicStreamed(p, 10,
                                       [&](const ChunkWriter& write) {
                                         write("12345", 5);
                                         throw std::runtime_error("half way");
                                       }),
               std::runtime_error);
  for (const char* when : {"writing", "syncing"})
    EXPECT_THROW(writeFileAtomicStreamed(
                     p, 3, [&](const ChunkWriter& write) { write("new", 3); },
                     [&](const std::string& stage, float) {
                       if (stage == when) throw Error("stop");
                     }),
                 Error)
        << when;
  EXPECT_EQ(readBytes(p), "abc" + big + "wxyz");
  EXPECT_EQ(listing(), std::vector<std::string>{"streamed.bin"});
}

// In a child process: optionally the cleanup handlers, then a write that SIGTERM interrupts at its
// fsync. Returns the child's wait status.
int writeUnderSigterm(const std::string& target, bool handlers) {
  const pid_t child = ::fork();
  if (child == 0) {
    if (handlers) installWriteCleanupHandlers();
    g_term_at_fsync = 1;
    try {
      writeFileAtomic(target, "interrupted", 11);
    } catch (...) {
    }
    ::_exit(0);  // not reached when the signal ends the process
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  return status;
}

TEST_F(IoAtomic, ASignalInTheMiddleOfAWriteLeavesNothingWithTheHandlers) {
  // Without the handlers SIGTERM ends the process with the temporary file left: the case.
  int status = writeUnderSigterm(path("plain.bin"), false);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
  const std::vector<std::string> left = listing();
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].rfind("plain.bin.tmp-", 0), 0u) << left[0];
  fs::remove(dir_ / left[0]);
  // With them the process still dies of SIGTERM, and the temporary is gone.
  status = writeUnderSigterm(path("clean.bin"), true);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
  EXPECT_TRUE(listing().empty());
  // Nothing pending outside a write: removing is a no-op, and later writes work as before.
  removePendingTempFile();
  writeFileAtomic(path("after.bin"), "ok", 2);
  EXPECT_EQ(listing(), std::vector<std::string>{"after.bin"});
}

TEST_F(IoAtomic, MissingDirectoryThrowsAndLeavesNothing) {
  const std::string p = path("no/such/dir/out.ply");
  try {
    writeFileAtomic(p, "x", 1);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  EXPECT_THROW(writePly(p, test::cube()), Error);
  EXPECT_TRUE(listing().empty());
  // A directory in the way of the target is refused too, and survives.
  fs::create_directories(path("taken"));
  EXPECT_THROW(writeFileAtomic(path("taken"), "x", 1), Error);
  EXPECT_EQ(listing(), std::vector<std::string>{"taken"});
}

// checkWritablePath refuses, writing nothing, what writeFileAtomic would refuse before its first
// byte, and lets through what it writes.
TEST_F(IoAtomic, CheckWritablePathRefusesWhatTheWriteWouldAndWritesNothing) {
  auto refusal = [](const std::string& p) -> std::string {
    try {
      checkWritablePath(p);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(refusal("").find("empty output path"), std::string::npos);
  EXPECT_NE(refusal(path("no/such/out.aer")).find("does not exist"), std::string::npos);
  fs::create_directories(path("taken"));
  EXPECT_NE(refusal(path("taken")).find("is a directory"), std::string::npos);
  ASSERT_EQ(::mkfifo(path("fifo.png").c_str(), 0600), 0);
  EXPECT_NE(refusal(path("fifo.png")).find("not a regular file"), std::string::npos);
  EXPECT_EQ(refusal(path("new.aer")), "");
  writeFileAtomic(path("old.aer"), "x", 1);
  EXPECT_EQ(refusal(path("old.aer")), "");  // an existing file is replaced: allowed
  std::vector<std::string> expected{"fifo.png", "old.aer", "taken"};
  std::vector<std::string> left = listing();
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, expected);
  // A folder this process may not create files in: refused as mkstemp would be (root passes
  // permission bits, so only where they apply).
  fs::create_directories(path("ro"));
  fs::permissions(path("ro"), fs::perms::owner_read | fs::perms::owner_exec);
  if (::geteuid() != 0)
    EXPECT_NE(refusal(path("ro/x.aer")).find("ermission denied"), std::string::npos);
  else
    EXPECT_EQ(refusal(path("ro/x.aer")), "");
  fs::permissions(path("ro"), fs::perms::owner_all);
}

}  // namespace
}  // namespace aer::io_test
