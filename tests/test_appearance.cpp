// SPEC §11: a model's own colours and textures, read by every reader, kept through the weld and
// the .aer, and drawn by the renderer's albedo pass over every method's grey.
//
// Suites: AppearanceRead (files written here; textures made in code as PNG and JPEG),
// AppearanceBake (the bake does not see them), AppearanceRender (EGL context: hue, texture
// placement, grey bytes, the enhancement's contrast on colour).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/evaluate.hpp"
#include "aer/generate.hpp"
#include "aer/gltf.hpp"
#include "aer/image.hpp"
#include "aer/io.hpp"
#include "aer/render.hpp"
#include "test_meshes.hpp"

namespace aer::appearance_test {
namespace {

namespace fs = std::filesystem;

// A folder of its own per test, removed at the end.
class Folder {
 public:
  explicit Folder(const std::string& name)
      : path_(fs::path(::testing::TempDir()) /
              ("aer-appearance-" + std::to_string(::getpid()) + "-" + name)) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~Folder() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  void write(const std::string& name, const std::string& bytes) const {
    fs::create_directories(fs::path(file(name)).parent_path());
    std::ofstream out(file(name), std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
  }
  void write(const std::string& name, const std::vector<uint8_t>& bytes) const {
    write(name, std::string(bytes.begin(), bytes.end()));
  }

 private:
  fs::path path_;
};

// Four quadrants, rows top first: top-left red, top-right green, bottom-left blue, bottom-right
// yellow (each a saturated but not clipped colour).
constexpr uint8_t kQuadrant[4][3] = {{200, 40, 30}, {40, 180, 50}, {40, 60, 200}, {210, 190, 40}};
Image quadrants(uint32_t side) {
  Image image{side, side, std::vector<uint8_t>(size_t(4) * side * side, 255)};
  for (uint32_t y = 0; y < side; ++y)
    for (uint32_t x = 0; x < side; ++x) {
      const int q = (y >= side / 2 ? 2 : 0) + (x >= side / 2 ? 1 : 0);
      uint8_t* p = image.rgba.data() + 4 * (size_t(y) * side + x);
      for (int k = 0; k < 3; ++k) p[k] = kQuadrant[q][k];
    }
  return image;
}

// A square of n x n cells over [-1, 1]^2 at z = 0 as OBJ, with `vt` u = (x + 1) / 2,
// v = (y + 1) / 2 (OBJ's v up) and one material.
std::string squareObj(uint32_t n, const std::string& mtl, bool with_uv) {
  std::string s = mtl.empty() ? "" : "mtllib " + mtl + "\nusemtl m\n";
  for (uint32_t j = 0; j <= n; ++j)
    for (uint32_t i = 0; i <= n; ++i) {
      s += "v " + std::to_string(2.0 * i / n - 1.0) + " " + std::to_string(2.0 * j / n - 1.0) +
           " 0\n";
      if (with_uv)
        s += "vt " + std::to_string(double(i) / n) + " " + std::to_string(double(j) / n) + "\n";
    }
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t a = j * (n + 1) + i + 1, b = a + 1, c = a + n + 2, d = a + n + 1;
      if (with_uv) {
        s += "f " + std::to_string(a) + "/" + std::to_string(a) + " " + std::to_string(b) + "/" +
             std::to_string(b) + " " + std::to_string(c) + "/" + std::to_string(c) + " " +
             std::to_string(d) + "/" + std::to_string(d) + "\n";
      } else {
        s += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + " " +
             std::to_string(d) + "\n";
      }
    }
  return s;
}

// Hue in degrees of an RGB triple (HSV's), and its saturation.
double hueOf(double r, double g, double b) {
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b});
  if (mx - mn <= 0.0) return 0.0;
  double h = 0.0;
  if (mx == r) {
    h = 60.0 * std::fmod((g - b) / (mx - mn), 6.0);
  } else if (mx == g) {
    h = 60.0 * ((b - r) / (mx - mn) + 2.0);
  } else {
    h = 60.0 * ((r - g) / (mx - mn) + 4.0);
  }
  return h < 0.0 ? h + 360.0 : h;
}
double hueDistance(double a, double b) {
  const double d = std::fabs(a - b);
  return std::min(d, 360.0 - d);
}

Bake bakeOf(const Mesh& mesh) {
  return bakeMesh(mesh, defaultBakeParams(Style::kAdaptive));
}

Camera frontCamera(const Bake& bake, Projection projection = Projection::kPerspective) {
  OrbitParams orbit{.azimuth_deg = 30.0f,
                    .elevation_deg = 40.0f,
                    .distance = 3.0f,
                    .fov_deg = 40.0f,
                    .up = glm::vec3(0, 0, 1),
                    .projection = projection};
  return makeCamera(orbitPose(bake.sphere, orbit), bake.sphere);
}

// ------------------------------------------------------------------------------------------------
// AppearanceRead

TEST(AppearanceRead, PlyVertexColoursAsBytesAndAsFloats) {
  Folder dir("ply-vertex");
  const std::string header_u8 =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty "
      "float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nelement face "
      "1\nproperty list uchar int vertex_indices\nend_header\n";
  dir.write("u8.ply", header_u8 +
                          "0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 10 20 30\n"
                          "4 0 1 2 3\n");
  const Mesh u8 = loadMesh(dir.file("u8.ply"));
  ASSERT_EQ(u8.faceCount(), 2u);
  // The fan (0 1 2), (0 2 3): corners take their vertex's colour.
  const std::vector<uint8_t> expected = {255, 0, 0, 255, 0, 255, 0,   255, 0,  0,  255, 255,
                                         255, 0, 0, 255, 0, 0,   255, 255, 10, 20, 30,  255};
  EXPECT_EQ(u8.appearance.corner_colors, expected);
  EXPECT_FALSE(u8.appearance.textured());

  dir.write("f.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float "
            "y\nproperty float z\nproperty float red\nproperty float green\nproperty "
            "float blue\nproperty float alpha\nelement face 1\nproperty list uchar int "
            "vertex_indices\nend_header\n"
            "0 0 0 1 0.5 0 1\n1 0 0 0 1 0 0.5\n1 1 0 nan 0.2 0.2 1\n3 0 1 2\n");
  const Mesh f = loadMesh(dir.file("f.ply"));
  // NaN is black (found by the fuzzer in a glTF's float COLOR_0).
  const std::vector<uint8_t> floats = {255, 128, 0, 255, 0, 255, 0, 128, 0, 51, 51, 255};
  EXPECT_EQ(f.appearance.corner_colors, floats);
}

TEST(AppearanceRead, PlyFaceColoursAndPartialColoursWarn) {
  Folder dir("ply-face");
  dir.write("face.ply",
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
            "property float z\nelement face 2\nproperty list uchar int vertex_indices\nproperty "
            "uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"
            "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 200 10 10\n3 0 2 3 10 10 200\n");
  const Mesh m = loadMesh(dir.file("face.ply"));
  ASSERT_EQ(m.appearance.corner_colors.size(), 24u);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(m.appearance.corner_colors[4 * c], 200);
  for (int c = 3; c < 6; ++c) EXPECT_EQ(m.appearance.corner_colors[4 * c + 2], 200);

  dir.write("partial.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nproperty uchar red\nproperty uchar green\nelement face 1\n"
            "property list uchar int vertex_indices\nend_header\n"
            "0 0 0 1 2\n1 0 0 1 2\n1 1 0 1 2\n3 0 1 2\n");
  LoadStats stats;
  const Mesh partial = loadMesh(dir.file("partial.ply"), &stats);
  EXPECT_TRUE(partial.appearance.empty());
  ASSERT_EQ(stats.warnings.size(), 1u);
  EXPECT_NE(stats.warnings[0].find("red, green and blue but not all"), std::string::npos);
}

TEST(AppearanceRead, ObjVertexColoursTimesTheMaterialsKd) {
  Folder dir("obj-colours");
  dir.write("m.mtl", "newmtl m\nKd 1 0.5 0.5\n");
  dir.write("c.obj",
            "mtllib m.mtl\nv 0 0 0 1 1 1\nv 1 0 0 0 1 0\nv 1 1 0 1 0 0\nusemtl m\nf 1 2 3\n");
  const Mesh m = loadMesh(dir.file("c.obj"));
  const std::vector<uint8_t> expected = {255, 128, 128, 255, 0, 128, 0, 255, 255, 0, 0, 255};
  EXPECT_EQ(m.appearance.corner_colors, expected);
  // Colours in 0..255, as some exporters write them.
  dir.write("b.obj", "v 0 0 0 255 0 0\nv 1 0 0 0 255 0\nv 1 1 0 0 0 255\nf 1 2 3\n");
  const Mesh b = loadMesh(dir.file("b.obj"));
  EXPECT_EQ(b.appearance.corner_colors[0], 255);
  EXPECT_EQ(b.appearance.corner_colors[5], 255);
  // Five numbers: neither x y z w nor x y z r g b.
  dir.write("five.obj", "v 0 0 0 1 2\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
  LoadStats stats;
  const Mesh five = loadMesh(dir.file("five.obj"), &stats);
  EXPECT_TRUE(five.appearance.empty());
  ASSERT_EQ(stats.warnings.size(), 1u);
  EXPECT_NE(stats.warnings[0].find("five numbers"), std::string::npos);
}

TEST(AppearanceRead, ObjTextureAcrossSeamsKeepsOneVertexPerPosition) {
  Folder dir("obj-texture");
  const Image texture = quadrants(16);
  dir.write("t.png", encodePng(texture));
  dir.write("t.mtl", "newmtl m\nKd 0.5 0.5 0.5\nmap_Kd -s 1 1 1 t.png\n");
  // Two triangles sharing an edge whose vertices have a different vt on each side (a seam).
  dir.write("seam.obj",
            "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
            "vt 0 0\nvt 0.5 0\nvt 0.5 1\nvt 0.5 0\nvt 1 0\nvt 1 1\nvt 0.5 1\n"
            "usemtl m\nf 1/1 2/2 3/3\nf 1/4 3/6 4/7\n");
  const Mesh m = loadMesh(dir.file("seam.obj"));
  EXPECT_EQ(m.vertexCount(), 4u);  // welded by position, as without the texture
  ASSERT_TRUE(m.appearance.textured());
  ASSERT_EQ(m.appearance.textures.size(), 1u);
  EXPECT_EQ(m.appearance.textures[0].rgba, texture.rgba);
  EXPECT_EQ(m.appearance.textures[0].mime, "image/png");
  const std::vector<float> uvs = {0, 1, 0.5f, 1, 0.5f, 0, 0.5f, 1, 1, 0, 0.5f, 0};  // v flipped
  ASSERT_EQ(m.appearance.corner_uvs.size(), uvs.size());
  for (size_t i = 0; i < uvs.size(); ++i)
    EXPECT_NEAR(m.appearance.corner_uvs[i], uvs[i], 1e-6) << "at " << i;
  EXPECT_EQ(m.appearance.face_texture, (std::vector<uint16_t>{0, 0}));
  // With a texture Kd is not applied (the texture is shown as it is): no colours at all.
  EXPECT_TRUE(m.appearance.corner_colors.empty());
  // The first texture coordinate on a later corner: the corners before it name none (0, 0).
  dir.write("late.obj",
            "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0.5 0.25\n"
            "usemtl m\nf 1 2 3\nf 1 3/1 4\n");
  const Mesh late = loadMesh(dir.file("late.obj"));
  const std::vector<float> late_uvs = {0, 0, 0, 0, 0, 0, 0, 0, 0.5f, 0.75f, 0, 0};
  EXPECT_EQ(late.appearance.corner_uvs, late_uvs);
}

TEST(AppearanceRead, TextureProblemsAreWarningsNeverFailures) {
  Folder dir("bad-textures");
  const std::vector<uint8_t> png = encodePng(quadrants(8));
  const std::vector<uint8_t> jpeg = encodeJpeg(quadrants(64));
  dir.write("inside/truncated.jpg",
            std::vector<uint8_t>(jpeg.begin(), jpeg.begin() + long(jpeg.size() / 8)));
  dir.write("outside.png", png);
  // A PNG header that says 0 x 0.
  std::vector<uint8_t> zero = png;
  std::fill(zero.begin() + 16, zero.begin() + 24, uint8_t{0});
  dir.write("inside/zero.png", zero);
  const std::string mtl =
      "newmtl missing\nKd 1 0 0\nmap_Kd nowhere.png\n"
      "newmtl truncated\nKd 0 1 0\nmap_Kd truncated.jpg\n"
      "newmtl outside\nKd 0 0 1\nmap_Kd ../outside.png\n"
      "newmtl zero\nKd 1 1 0\nmap_Kd zero.png\n";
  dir.write("inside/m.mtl", mtl);
  std::string obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\n";
  for (const char* name : {"missing", "truncated", "outside", "zero"})
    obj += std::string("usemtl ") + name + "\nf 1/1 2/2 3/3\n";
  // Not-a-number texture coordinates on a fifth face of a good texture: drawn without it.
  dir.write("inside/good.png", png);
  dir.write("inside/g.mtl", "newmtl good\nmap_Kd good.png\n");
  obj += "mtllib g.mtl\nvt nan 0\nusemtl good\nf 1/4 2/2 3/3\nf 1/1 2/2 3/3\n";
  dir.write("inside/model.obj", obj);
  LoadStats stats;
  const Mesh m = loadMesh(dir.file("inside/model.obj"), &stats);
  ASSERT_EQ(m.faceCount(), 6u);
  std::string all;
  for (const std::string& w : stats.warnings) all += w + "\n";
  for (const char* expected :
       {"'nowhere.png': no such file", "'truncated.jpg': cannot decode",
        "'../outside.png': outside the model's folder", "'zero.png': cannot decode",
        "not finite: drawn without the texture"})
    EXPECT_NE(all.find(expected), std::string::npos) << expected << " in\n" << all;
  // The faces whose texture failed keep their material's colour; only the good one is textured.
  const Appearance& a = m.appearance;
  ASSERT_EQ(a.textures.size(), 1u);
  EXPECT_EQ(a.face_texture,
            (std::vector<uint16_t>{kNoTexture, kNoTexture, kNoTexture, kNoTexture, kNoTexture, 0}));
  const uint8_t kd[4][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 0}};
  for (int f = 0; f < 4; ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a.corner_colors[12 * f + k], kd[f][k]) << f;
  // A model read from memory has no folder: nothing beside it is read, whatever the cwd holds.
  LoadStats memory;
  const Mesh from_memory = loadMeshFromMemory(obj, ".obj", dir.file("inside/model.obj"), &memory);
  EXPECT_TRUE(from_memory.appearance.textures.empty());
  ASSERT_FALSE(memory.warnings.empty());
  EXPECT_NE(memory.warnings[0].find("not read from a file"), std::string::npos);
}

TEST(AppearanceRead, GltfColoursAndTexturesThroughAssimp) {
  // Khronos glTF sample models (tests/data/appearance/README.md): COLOR_0 alone, and a
  // baseColorTexture with its factor.
  const std::string data = std::string(AER_TEST_DATA) + "/appearance/";
  const Mesh box = loadMesh(data + "BoxVertexColors.glb");
  EXPECT_FALSE(box.appearance.corner_colors.empty());
  EXPECT_FALSE(box.appearance.textured());
  const Mesh uv = loadMesh(data + "TextureCoordinateTest.glb");
  ASSERT_TRUE(uv.appearance.textured());
  ASSERT_EQ(uv.appearance.textures.size(), 1u);
  EXPECT_FALSE(uv.appearance.textures[0].encoded.empty());  // kept for export as stored
  for (float x : uv.appearance.corner_uvs) EXPECT_TRUE(x >= -0.01f && x <= 1.01f) << x;
}

TEST(AppearanceRead, PerFaceAndPerVertexColoursSampleTheTextureWithItsWrapModes) {
  // What aer export -o shaded.ply multiplies by: the corners' colours times the texture at their
  // UVs, averaged per face or vertex; UVs far outside [0, 1] wrap (or clamp) to the same texel.
  Mesh mesh = test::grid(1, 1);
  Appearance& a = mesh.appearance;
  a.textures.push_back({"q", 16, 16, quadrants(16).rgba, {}, ""});
  a.face_texture = {0, 0};
  // Face 0 samples the top-left quadrant at u, v = 0.25 + 1e6 (repeat); face 1 the bottom-right
  // at 0.75 - 3 (repeat), then with clamp-to-edge at 5, 5.
  a.corner_uvs.assign(12, 0.0f);
  for (int c = 0; c < 3; ++c) {
    a.corner_uvs[2 * c] = a.corner_uvs[2 * c + 1] = 0.25f + 1e6f;
    a.corner_uvs[6 + 2 * c] = a.corner_uvs[6 + 2 * c + 1] = 0.75f - 3.0f;
  }
  mesh.validate();
  std::vector<uint8_t> faces = appearanceColours(mesh, false);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(faces[k], kQuadrant[0][k]);
    EXPECT_EQ(faces[3 + k], kQuadrant[3][k]);
  }
  a.textures[0].wrap_s = a.textures[0].wrap_t = TextureWrap::kClampToEdge;
  for (int c = 0; c < 3; ++c) a.corner_uvs[6 + 2 * c] = a.corner_uvs[6 + 2 * c + 1] = 5.0f;
  faces = appearanceColours(mesh, false);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(faces[3 + k], kQuadrant[3][k]);
  EXPECT_EQ(appearanceColours(mesh, true).size(), size_t(3) * mesh.vertexCount());
}

// ------------------------------------------------------------------------------------------------
// AppearanceBake

TEST(AppearanceBake, TheSameMeshWithAndWithoutItsTextureBakesTheSameLevels) {
  Folder dir("bake");
  dir.write("t.png", encodePng(quadrants(32)));
  dir.write("t.mtl", "newmtl m\nmap_Kd t.png\n");
  // A bumpy square, with and without texture coordinates (a seam down the middle: the left half
  // maps to one half of the texture, the right half to the other).
  auto bumpy = [](bool uv) {
    std::string s = uv ? "mtllib t.mtl\nusemtl m\n" : "";
    const uint32_t n = 24;
    for (uint32_t j = 0; j <= n; ++j)
      for (uint32_t i = 0; i <= n; ++i) {
        const double x = 2.0 * i / n - 1.0, y = 2.0 * j / n - 1.0;
        s += "v " + std::to_string(x) + " " + std::to_string(y) + " " +
             std::to_string(0.15 * std::sin(5 * x) * std::cos(4 * y)) + "\n";
        s += "vt " + std::to_string(i < n / 2 ? 0.25 * i / (n / 2) : 0.5 + 0.5 * i / n) + " " +
             std::to_string(double(j) / n) + "\n";
      }
    for (uint32_t j = 0; j < n; ++j)
      for (uint32_t i = 0; i < n; ++i) {
        const uint32_t a = j * (n + 1) + i + 1, b = a + 1, c = a + n + 2, d = a + n + 1;
        auto corner = [&](uint32_t v) {
          return std::to_string(v) + (uv ? "/" + std::to_string(v) : std::string());
        };
        s += "f " + corner(a) + " " + corner(b) + " " + corner(c) + " " + corner(d) + "\n";
      }
    return s;
  };
  dir.write("with.obj", bumpy(true));
  dir.write("without.obj", bumpy(false));
  const Mesh with = loadMesh(dir.file("with.obj")), without = loadMesh(dir.file("without.obj"));
  ASSERT_TRUE(with.appearance.textured());
  ASSERT_TRUE(without.appearance.empty());
  EXPECT_EQ(with.positions, without.positions);
  EXPECT_EQ(with.indices, without.indices);
  for (Style style : {Style::kAdaptive, Style::kPaper}) {
    const Bake a = bakeMesh(with, defaultBakeParams(style));
    const Bake b = bakeMesh(without, defaultBakeParams(style));
    ASSERT_EQ(a.levelCount(), b.levelCount());
    for (uint32_t l = 0; l < a.levelCount(); ++l)
      EXPECT_EQ(a.shading[l].value, b.shading[l].value) << "level " << l + 1;
    EXPECT_EQ(a.vertex_normals, b.vertex_normals);
  }
}

TEST(AppearanceBake, TheAerFileKeepsColoursAndTextures) {
  Folder dir("aer");
  const std::vector<uint8_t> jpeg = encodeJpeg(quadrants(16));
  dir.write("t.jpg", jpeg);
  dir.write("t.mtl", "newmtl m\nmap_Kd t.jpg\n");
  dir.write("m.obj", squareObj(4, "t.mtl", true));
  const Bake bake = bakeOf(loadMesh(dir.file("m.obj")));
  EXPECT_EQ(aerFormatVersion(bake), kAerFormatVersionAppearance);
  const std::vector<uint8_t> bytes = serializeAer(bake);
  const Bake back = deserializeAer(bytes.data(), bytes.size(), "m.aer");
  const Appearance &a = bake.mesh.appearance, &b = back.mesh.appearance;
  EXPECT_EQ(a.corner_uvs, b.corner_uvs);
  EXPECT_EQ(a.face_texture, b.face_texture);
  ASSERT_EQ(b.textures.size(), 1u);
  EXPECT_EQ(b.textures[0].encoded, jpeg);  // the JPEG as it was, decoded again on reading
  EXPECT_EQ(b.textures[0].rgba, a.textures[0].rgba);
  EXPECT_EQ(serializeAer(back), bytes);
  // A bake without colours is written as before.
  const Bake plain = bakeOf(test::uvSphere(8, 12));
  EXPECT_EQ(aerFormatVersion(plain), kAerFormatVersion);
  // A damaged APPR section is an error, not a crash (flags byte after the section header).
  std::vector<uint8_t> bad = bytes;
  const std::string tag = "APPR";
  const auto at = std::search(bad.begin(), bad.end(), tag.begin(), tag.end());
  ASSERT_NE(at, bad.end());
  *(at + 12) = 7;
  EXPECT_THROW(deserializeAer(bad.data(), bad.size(), "bad.aer"), Error);
}

TEST(AppearanceBake, TheGlbExportCarriesColoursAndTexturesBack) {
  // aer export -o model.glb (SPEC §11): COLOR_0 (linear, 16 bits), TEXCOORD_0 and one primitive
  // per texture with its image as the model stored it; aer's own reader gives them back (the
  // colours to the byte, the texture's pixels exactly), compressed and not.
  Folder dir("glb");
  const std::vector<uint8_t> png = encodePng(quadrants(16));
  dir.write("t.png", png);
  dir.write("t.mtl", "newmtl m\nmap_Kd t.png\nnewmtl red\nKd 0.8 0.2 0.1\n");
  std::string obj = squareObj(6, "t.mtl", true);
  // A second square beside it, in a colour of its own and without a texture.
  obj += "v 2 0 0\nv 3 0 0\nv 3 1 0\nusemtl red\nf 50 51 52\n";
  dir.write("m.obj", obj);
  const Bake bake = bakeOf(loadMesh(dir.file("m.obj")));
  const Appearance& a = bake.mesh.appearance;
  ASSERT_TRUE(a.textured());
  ASSERT_FALSE(a.corner_colors.empty());
  for (bool compress : {true, false}) {
    SCOPED_TRACE(compress ? "compressed" : "plain");
    WebExportParams params;
    params.compress = compress;
    const std::vector<uint8_t> glb = encodeGlb(bake, params);
    const Mesh back = loadMeshFromMemory(
        std::string_view(reinterpret_cast<const char*>(glb.data()), glb.size()), ".glb", "m.glb");
    ASSERT_EQ(back.faceCount(), bake.mesh.faceCount());
    const Appearance& b = back.appearance;
    ASSERT_EQ(b.textures.size(), 1u);
    EXPECT_EQ(b.textures[0].encoded, png);
    EXPECT_EQ(b.textures[0].rgba, a.textures[0].rgba);
    // Faces keep their order within a texture group: the textured ones first, then the red.
    size_t textured = 0;
    for (uint16_t t : b.face_texture) textured += t == 0;
    EXPECT_EQ(textured, size_t(72));
    EXPECT_EQ(b.face_texture.back(), kNoTexture);
    const uint8_t* red = &b.corner_colors[b.corner_colors.size() - 4];
    EXPECT_EQ(int(red[0]), 204);
    EXPECT_EQ(int(red[1]), 51);
    EXPECT_EQ(int(red[2]), 26);
    for (size_t c = 0; c < 3 * textured; ++c) {
      EXPECT_EQ(b.corner_colors[4 * c], 255);
      EXPECT_GE(b.corner_uvs[2 * c], 0.0f);
      EXPECT_LE(b.corner_uvs[2 * c], 1.0f);
    }
  }
  // --no-colour: the grey export of before.
  WebExportParams grey;
  grey.colour = false;
  const std::vector<uint8_t> plain = encodeGlb(bake, grey);
  EXPECT_TRUE(loadMeshFromMemory(
                  std::string_view(reinterpret_cast<const char*>(plain.data()), plain.size()),
                  ".glb", "p.glb")
                  .appearance.empty());
}

// ------------------------------------------------------------------------------------------------
// AppearanceRender

class AppearanceRender : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    context_ = createHeadlessContext();
    renderer_ = std::make_unique<Renderer>(*context_);
  }
  static void TearDownTestSuite() {
    renderer_.reset();
    context_.reset();
  }
  static Renderer& renderer() { return *renderer_; }
  static Image draw(const Bake& bake, const Camera& camera, RenderParams params) {
    renderer().upload(bake);
    if (params.method == Method::kExaggerated) prepareMethod(renderer(), bake, params.method);
    return renderer().render(camera, params);
  }

 private:
  static inline std::unique_ptr<GlContext> context_;
  static inline std::unique_ptr<Renderer> renderer_;
};

constexpr Method kAllMethods[] = {Method::kLambert,     Method::kAer,
                                  Method::kExaggerated, Method::kRadianceScaling,
                                  Method::kHillshade,   Method::kHillshadeMulti};

TEST_F(AppearanceRender, ShadingScalesAColourAndKeepsItsHue) {
  // SPEC §11: out = albedo * s on the encoded values, so every channel scales alike: the hue of
  // each pixel is the albedo's wherever no channel is clipped and the pixel is bright enough for
  // 8-bit rounding not to move it (max - min >= 40: a channel's half step then moves the hue by
  // at most 2.2 degrees).
  Mesh mesh = test::uvSphere(24, 32);
  const uint8_t albedo[3] = {230, 140, 60};
  mesh.appearance.corner_colors.resize(size_t(12) * mesh.faceCount());
  for (size_t c = 0; c < size_t(3) * mesh.faceCount(); ++c) {
    std::copy(albedo, albedo + 3, &mesh.appearance.corner_colors[4 * c]);
    mesh.appearance.corner_colors[4 * c + 3] = 255;
  }
  const Bake bake = bakeOf(mesh);
  const double expected = hueOf(albedo[0], albedo[1], albedo[2]);
  for (Method method : kAllMethods) {
    SCOPED_TRACE(methodName(method));
    RenderParams params{.method = method, .width = 96, .height = 96, .ssaa = 2};
    params.background = glm::vec3(0.0f);
    const Image image = draw(bake, frontCamera(bake), params);
    uint32_t checked = 0, grey = 0;
    double worst = 0.0;
    for (size_t i = 0; i < size_t(image.width) * image.height; ++i) {
      const uint8_t* p = image.rgba.data() + 4 * i;
      const int low = std::min({p[0], p[1], p[2]}), high = std::max({p[0], p[1], p[2]});
      // Every lit pixel is coloured (mixed with the black background at the silhouette it keeps
      // its saturation): none that the albedo pass missed.
      if (high >= 60 && (high - low) * 10 < 6 * high) ++grey;
      if (high - low < 40 || high >= 250) continue;
      worst = std::max(worst, hueDistance(hueOf(p[0], p[1], p[2]), expected));
      ++checked;
    }
    EXPECT_GT(checked, 1000u);
    EXPECT_EQ(grey, 0u);
    EXPECT_LE(worst, 3.0);  // degrees
  }
}

TEST_F(AppearanceRender, TheTextureLiesWhereItsCoordinatesSay) {
  // The textured square seen from straight above, orthographic, north up: each quadrant of the
  // image shows that quadrant of the texture (OBJ's v up), for every method, with its hue.
  Folder dir("render-texture");
  dir.write("t.png", encodePng(quadrants(64)));
  dir.write("t.mtl", "newmtl m\nmap_Kd t.png\n");
  dir.write("sq.obj", squareObj(8, "t.mtl", true));
  const Bake bake = bakeOf(loadMesh(dir.file("sq.obj")));
  CameraPose pose;
  pose.eye = glm::vec3(0, 0, 5);
  pose.target = glm::vec3(0);
  pose.up = glm::vec3(0, 1, 0);
  pose.projection = Projection::kOrthographic;
  pose.ortho_height = 2.0f;
  const Camera camera = makeCamera(pose, bake.sphere);
  for (Method method : kAllMethods) {
    SCOPED_TRACE(methodName(method));
    const Image image = draw(bake, camera, {.method = method, .width = 64, .height = 64});
    // Every pixel 3 px or more from a quadrant's edge (where the bilinear filter mixes two) has
    // its quadrant's hue, within 3 degrees, unless a channel clips or the pixel is too dark for
    // 8-bit rounding (max - min < 40).
    uint32_t checked = 0;
    for (uint32_t y = 3; y + 3 < 64; ++y)
      for (uint32_t x = 3; x + 3 < 64; ++x) {
        if ((x >= 29 && x < 35) || (y >= 29 && y < 35)) continue;
        const int q = (y >= 32 ? 2 : 0) + (x >= 32 ? 1 : 0);
        const uint8_t* p = image.pixel(x, y);
        const int low = std::min({p[0], p[1], p[2]}), high = std::max({p[0], p[1], p[2]});
        if (high - low < 40 || high >= 250) continue;
        ++checked;
        EXPECT_LE(hueDistance(hueOf(p[0], p[1], p[2]),
                              hueOf(kQuadrant[q][0], kQuadrant[q][1], kQuadrant[q][2])),
                  3.0)
            << "pixel " << x << "," << y << ": " << int(p[0]) << " " << int(p[1]) << " "
            << int(p[2]);
      }
    EXPECT_GT(checked, 2000u);
  }
}

TEST_F(AppearanceRender, WithoutColourEveryMethodDrawsTodaysGreyBytes) {
  Folder dir("grey");
  dir.write("t.png", encodePng(quadrants(32)));
  dir.write("t.mtl", "newmtl m\nmap_Kd t.png\n");
  dir.write("with.obj", squareObj(12, "t.mtl", true));
  dir.write("without.obj", squareObj(12, "", false));
  Mesh with = loadMesh(dir.file("with.obj")), without = loadMesh(dir.file("without.obj"));
  // Some relief, the same in both.
  for (Mesh* m : {&with, &without})
    for (uint32_t v = 0; v < m->vertexCount(); ++v)
      m->positions[3 * v + 2] = 0.2f * std::sin(3.0f * m->positions[3 * v]);
  const Bake a = bakeOf(with), b = bakeOf(without);
  for (Method method : kAllMethods) {
    SCOPED_TRACE(methodName(method));
    RenderParams grey{.method = method, .width = 80, .height = 64, .ssaa = 2};
    grey.colour = false;
    RenderParams coloured = grey;
    coloured.colour = true;
    const Image plain = draw(b, frontCamera(b), coloured);  // no appearance: colour changes nothing
    EXPECT_EQ(draw(a, frontCamera(a), grey).rgba, plain.rgba);
    EXPECT_NE(draw(a, frontCamera(a), coloured).rgba, plain.rgba);
  }
}

TEST_F(AppearanceRender, TheEnhancementReadsOnColourAsOnGrey) {
  // Issue 28: on a generated model given a random (smooth) texture, the local contrast of the
  // coloured render's luminance is at least 0.9 of the grey render's for each feature class.
  Mesh mesh = generateTerrain(TerrainParams{});
  const uint32_t side = 128;
  Image texture{side, side, std::vector<uint8_t>(size_t(4) * side * side, 255)};
  uint64_t state = 7;
  auto next = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53);
  };
  double cells[9][9][3];
  for (auto& row : cells)
    for (auto& cell : row)
      for (double& c : cell) c = 0.35 + 0.65 * next();
  for (uint32_t y = 0; y < side; ++y)
    for (uint32_t x = 0; x < side; ++x) {
      const double fx = 8.0 * x / side, fy = 8.0 * y / side;
      const int ix = int(fx), iy = int(fy);
      const double tx = fx - ix, ty = fy - iy;
      for (int k = 0; k < 3; ++k) {
        const double v = (1 - ty) * ((1 - tx) * cells[iy][ix][k] + tx * cells[iy][ix + 1][k]) +
                         ty * ((1 - tx) * cells[iy + 1][ix][k] + tx * cells[iy + 1][ix + 1][k]);
        texture.rgba[4 * (size_t(y) * side + x) + k] = uint8_t(std::lround(255.0 * v));
      }
    }
  const BoundingBox box = boundingBox(mesh);
  Appearance& a = mesh.appearance;
  a.corner_uvs.resize(size_t(6) * mesh.faceCount());
  for (size_t c = 0; c < size_t(3) * mesh.faceCount(); ++c) {
    const glm::vec3 p = mesh.position(mesh.indices[c]);
    a.corner_uvs[2 * c] = (p.x - box.min.x) / (box.max.x - box.min.x);
    a.corner_uvs[2 * c + 1] = (p.y - box.min.y) / (box.max.y - box.min.y);
  }
  a.face_texture.assign(mesh.faceCount(), 0);
  a.textures.push_back({"random", side, side, texture.rgba, {}, ""});
  const Bake bake = bakeOf(mesh);
  renderer().upload(bake);
  const Camera camera = frontCamera(bake);
  const uint32_t w = 256, h = 256;
  const std::vector<uint32_t> ids = renderer().renderFaceIds(camera, w, h);
  const EvalLayout layout = evalLayout(ids, w, h, bake.mesh.face_feature);
  auto luminance = [&](const Image& image) {
    GreyImage g{image.width, image.height, std::vector<float>(size_t(w) * h)};
    for (size_t i = 0; i < g.value.size(); ++i) {
      const uint8_t* p = image.rgba.data() + 4 * i;
      g.value[i] = float((0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]) / 255.0);
    }
    return g;
  };
  RenderParams params{.method = Method::kAer, .width = w, .height = h, .ssaa = 2};
  params.colour = false;
  const ImageMetrics grey = evaluateImage(luminance(renderer().render(camera, params)), layout);
  params.colour = true;
  const ImageMetrics colour = evaluateImage(luminance(renderer().render(camera, params)), layout);
  for (uint32_t k = 0; k < kFeatureClassCount; ++k) {
    SCOPED_TRACE(featureClassName(k));
    ASSERT_GT(grey.contrast[k].pixels, 100u);
    EXPECT_GE(colour.contrast[k].contrast, 0.9 * grey.contrast[k].contrast);
  }
}

}  // namespace
}  // namespace aer::appearance_test
