// Camera, per-frame weights (SPEC §5) and the headless OpenGL renderer (llvmpipe on CPU machines).
//
// Suites: Weights* (eq. 2 and the frame's blend, no GL), Camera* (orbit, clip planes, JSON, no
// GL), Render* (EGL context; images compared against the CPU formula of SPEC §5, the ID pass,
// the per-frame size estimate against the exact per-face measure).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <glm/vec4.hpp>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/generate.hpp"
#include "aer/hierarchy.hpp"
#include "aer/image.hpp"
#include "aer/io.hpp"
#include "aer/render.hpp"
#include "aer/weights.hpp"
#include "gl/draw_triangles.hpp"
#include "test_meshes.hpp"

namespace aer::render_test {
namespace {

// ------------------------------------------------------------------------------------------------
// Helpers

glm::vec3 at3(const std::vector<float>& a, size_t i) {
  return {a[3 * i], a[3 * i + 1], a[3 * i + 2]};
}

uint64_t splitmix(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// A Bake made by hand: real vertex normals and sphere, pseudo-random shading bytes, and weight
// parts that are single faces, runs of 4^l consecutive faces making one (dominant) patch of level
// l.
Bake handBake(const Mesh& mesh, uint32_t levels, uint64_t seed = 1) {
  Bake bake;
  bake.params = defaultBakeParams(Style::kPaper);  // per-face shading, SPEC §5's weight parts
  bake.mesh = mesh;
  const FaceAdjacency adjacency = buildFaceAdjacency(mesh);
  const Geometry geometry = computeGeometry(mesh, adjacency);
  bake.vertex_normals = geometry.vertex_normals;
  bake.sphere = boundingSphere(mesh);
  double area_sum = 0.0;
  for (float a : geometry.face_areas) area_sum += a;
  bake.mean_face_area = static_cast<float>(area_sum / mesh.faceCount());
  const uint32_t faces = mesh.faceCount();
  WeightParts& parts = bake.weight_parts;
  for (uint32_t f = 0; f < faces; ++f) {
    const glm::vec3 c =
        (mesh.position(mesh.indices[3 * f]) + mesh.position(mesh.indices[3 * f + 1]) +
         mesh.position(mesh.indices[3 * f + 2])) /
        3.0f;
    const glm::vec3 va = geometry.face_areas[f] * geometry.faceNormal(f);
    for (int k = 0; k < 3; ++k) {
      parts.centroid.push_back(c[k]);
      parts.vector_area.push_back(va[k]);
    }
    parts.face_count.push_back(1);
  }
  parts.level_count = levels;
  uint64_t state = seed;
  for (uint32_t l = 0; l < levels; ++l) {
    LevelShading s;
    s.value.resize(faces);
    for (uint8_t& v : s.value) v = static_cast<uint8_t>(splitmix(state) >> 56);
    bake.shading.push_back(std::move(s));
    const uint32_t run = 1u << (2 * l);
    for (uint32_t f = 0; f < faces; ++f) parts.level_patch.push_back(f / run);
    const uint32_t patches = (faces + run - 1) / run;
    parts.dominant_count.push_back(patches);
    bake.summary.push_back({.patch_count = patches,
                            .dominant_min = 1,
                            .dominant_max = run,
                            .dominant_count = patches});
  }
  parts.validate(faces);
  return bake;
}

// A bumpy height field: curved enough that vertex normals vary inside faces.
Mesh bumpyGrid(uint32_t n) {
  return test::heightGrid(
      n, [](float x, float y) { return 0.25f * std::sin(3.0f * x) * std::cos(2.0f * y); });
}

GlContext& sharedContext() {
  static std::unique_ptr<GlContext> context = createHeadlessContext();
  return *context;
}

// Pixel (x, y), rows top first, to a world-space ray; hit with triangle f (Moeller-Trumbore).
struct Hit {
  bool ok = false;
  float b0 = 0, b1 = 0, b2 = 0;  // barycentrics
  glm::vec3 p{0.0f};
};
Hit hitFace(const Mesh& mesh, uint32_t f, const Camera& camera, uint32_t w, uint32_t h, uint32_t x,
            uint32_t y) {
  const glm::mat4 inv = glm::inverse(camera.projection(float(w) / float(h)) * camera.view());
  const float nx = 2.0f * (float(x) + 0.5f) / float(w) - 1.0f;
  const float ny = 1.0f - 2.0f * (float(y) + 0.5f) / float(h);
  glm::vec4 a = inv * glm::vec4(nx, ny, -1.0f, 1.0f), b = inv * glm::vec4(nx, ny, 1.0f, 1.0f);
  const glm::dvec3 origin = glm::dvec3(a) / double(a.w);
  const glm::dvec3 dir = glm::normalize(glm::dvec3(b) / double(b.w) - origin);
  const glm::dvec3 p0 = mesh.position(mesh.indices[3 * f]),
                   p1 = mesh.position(mesh.indices[3 * f + 1]),
                   p2 = mesh.position(mesh.indices[3 * f + 2]);
  const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(dir, e2);
  const double det = glm::dot(e1, pv);
  Hit hit;
  if (std::abs(det) < 1e-14) return hit;
  const glm::dvec3 tv = origin - p0;
  const double u = glm::dot(tv, pv) / det;
  const glm::dvec3 qv = glm::cross(tv, e1);
  const double v = glm::dot(dir, qv) / det;
  const double t = glm::dot(e2, qv) / det;
  hit.ok = t > 0.0;
  hit.b0 = float(1.0 - u - v);
  hit.b1 = float(u);
  hit.b2 = float(v);
  hit.p = glm::vec3(origin + t * dir);
  return hit;
}

// Screen position (pixels, x right, y down) of a world point; w <= 0 when behind the eye.
glm::dvec3 toPixels(const glm::dmat4& view_projection, glm::vec3 p, uint32_t w, uint32_t h) {
  const glm::dvec4 c = view_projection * glm::dvec4(p, 1.0);
  return {(c.x / c.w + 1.0) * 0.5 * w, (1.0 - c.y / c.w) * 0.5 * h, c.w};
}

// Signed projected area in pixels of face f, positive when counter-clockwise on screen (facing
// the camera); 0 when a vertex is behind the eye.
double projectedFaceArea(const Mesh& mesh, uint32_t f, const glm::dmat4& vp, uint32_t w,
                         uint32_t h) {
  glm::dvec3 s[3];
  for (int k = 0; k < 3; ++k) {
    s[k] = toPixels(vp, mesh.position(mesh.indices[3 * f + k]), w, h);
    if (s[k].z <= 0.0) return 0.0;
  }
  // y grows downward, so counter-clockwise in the view is clockwise here: negate.
  return -0.5 * ((s[1].x - s[0].x) * (s[2].y - s[0].y) - (s[2].x - s[0].x) * (s[1].y - s[0].y));
}

// ------------------------------------------------------------------------------------------------
// Weights (no GL)

TEST(WeightsEq2, ZeroAtTheEndsOneAtTheMiddleZeroOutside) {
  for (double sc : {2.0, 100.0, 65536.0, 1048576.0}) {
    SCOPED_TRACE(sc);
    const double b = 0.5 * (sc + 1.0);
    EXPECT_FLOAT_EQ(areaWeight(1.0, sc), 0.0f);
    EXPECT_NEAR(areaWeight(sc, sc), 0.0f, 1e-6);
    EXPECT_FLOAT_EQ(areaWeight(b, sc), 1.0f);
    EXPECT_EQ(areaWeight(0.999, sc), 0.0f);
    EXPECT_EQ(areaWeight(0.0, sc), 0.0f);
    EXPECT_EQ(areaWeight(-5.0, sc), 0.0f);
    EXPECT_EQ(areaWeight(sc * 1.001, sc), 0.0f);
    EXPECT_EQ(areaWeight(1e30, sc), 0.0f);
    for (double t : {0.1, 0.25, 0.4, 0.49}) {
      const double d = t * (sc - 1.0);
      EXPECT_NEAR(areaWeight(b - d, sc), areaWeight(b + d, sc), 1e-6) << "symmetric about b";
      EXPECT_GT(areaWeight(b - d, sc), 0.0f);
    }
  }
}

TEST(WeightsEq2, IncreasesUpToTheMiddleAndIsAboutFourSOverScWhenSmall) {
  const double sc = 256.0 * 256.0;
  float last = 0.0f;
  for (double s = 1.0; s <= 0.5 * (sc + 1.0); s *= 1.5) {
    const float w = areaWeight(s, sc);
    EXPECT_GE(w, last);
    last = w;
  }
  EXPECT_NEAR(areaWeight(100.0, sc), 4.0 * 100.0 / sc, 1e-4);
}

TEST(WeightsEq2, LogVariantHasTheSameEndsAndPeaksAtTheGeometricMiddle) {
  const double sc = 1024.0 * 1024.0;
  EXPECT_FLOAT_EQ(areaWeightLog(1.0, sc), 0.0f);
  EXPECT_NEAR(areaWeightLog(sc, sc), 0.0f, 1e-6);
  EXPECT_NEAR(areaWeightLog(std::sqrt(sc), sc), 1.0f, 1e-6);
  EXPECT_EQ(areaWeightLog(0.5, sc), 0.0f);
  EXPECT_EQ(areaWeightLog(2 * sc, sc), 0.0f);
  EXPECT_NEAR(areaWeightLog(std::sqrt(sc) / 8, sc), areaWeightLog(std::sqrt(sc) * 8, sc), 1e-6);
}

TEST(WeightsProjectedArea, SmallSquareFacingTheCameraMatchesItsProjection) {
  const BoundingSphere sphere{{0, 0, 0}, 1.0f};
  const Camera camera =
      makeCamera({.eye = {0, -4, 0}, .target = {0, 0, 0}, .up = {0, 0, 1}, .fov_deg = 40}, sphere);
  const double focal = camera.focalPixels(512.0f);
  // A 0.01 x 0.01 square in the plane y = 0 facing -y, at the centre and off-axis.
  for (glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(0.8f, 0, 0.5f)}) {
    const double est = projectedArea(1e-4, {0, -1, 0}, p, camera, focal);
    const glm::dmat4 vp = glm::dmat4(camera.projection(1.0f) * camera.view());
    const glm::dvec3 a = toPixels(vp, p + glm::vec3(-0.005f, 0, -0.005f), 512, 512);
    const glm::dvec3 b = toPixels(vp, p + glm::vec3(0.005f, 0, 0.005f), 512, 512);
    const double exact = std::abs((b.x - a.x) * (b.y - a.y));
    EXPECT_NEAR(est, exact, 0.01 * exact);
  }
  // Facing away: negative; behind the eye: 0.
  EXPECT_LT(projectedArea(1e-4, {0, 1, 0}, {0, 0, 0}, camera, focal), 0.0);
  EXPECT_EQ(projectedArea(1e-4, {0, -1, 0}, {0, -5, 0}, camera, focal), 0.0);
}

TEST(WeightsFrame, BlendIsNormalisedAndAllZeroFallsBackToTheViewLight) {
  const Bake bake = handBake(bumpyGrid(16), 3);
  const Camera camera = makeCamera(orbitPose(bake.sphere, {}), bake.sphere);
  const FrameWeights w = computeFrameWeights(bake, camera, 256, 256);
  ASSERT_EQ(w.level_blend.size(), 3u);
  ASSERT_FALSE(w.all_zero);
  float sum = w.view_blend;
  for (float b : w.level_blend) sum += b;
  EXPECT_NEAR(sum, 1.0f, 1e-5);
  for (size_t l = 0; l < 3; ++l) {
    EXPECT_GT(w.level_visible[l], 0u);
    EXPECT_NEAR(w.level_weight[l], areaWeight(w.level_area[l], 256.0 * 256.0), 1e-6);
  }
  // Coarser levels have larger patches on screen.
  EXPECT_LT(w.level_area[0], w.level_area[1]);
  EXPECT_LT(w.level_area[1], w.level_area[2]);
  // Level 1 patches are single faces here, so s_v equals s_1 exactly.
  EXPECT_NEAR(w.view_area, w.level_area[0], 1e-3 * w.level_area[0]);

  // Far enough that every size is below a pixel: every weight 0, view light alone.
  const Camera far = makeCamera(orbitPose(bake.sphere, {.distance = 1e4f}), bake.sphere);
  const FrameWeights z = computeFrameWeights(bake, far, 256, 256);
  EXPECT_TRUE(z.all_zero);
  EXPECT_EQ(z.view_blend, 1.0f);
  for (float b : z.level_blend) EXPECT_EQ(b, 0.0f);
  const uint8_t values[3] = {255, 255, 255};
  EXPECT_NEAR(blendPixel(z, values, 0.5f, glm::vec3(1)).x, 0.5f, 1e-6);
}

TEST(WeightsFrame, ViewFloorKeepsTheViewShareAndTheSum) {
  const Bake bake = handBake(bumpyGrid(16), 3);
  const Camera camera = makeCamera(orbitPose(bake.sphere, {.distance = 4.0f}), bake.sphere);
  const FrameWeights plain = computeFrameWeights(bake, camera, 256, 256);
  const FrameWeights floored = computeFrameWeights(bake, camera, 256, 256, {.view_floor = 0.3f});
  ASSERT_LT(plain.view_blend, 0.3f);
  EXPECT_FLOAT_EQ(floored.view_blend, 0.3f);
  float sum = floored.view_blend;
  for (size_t l = 0; l < 3; ++l) {
    sum += floored.level_blend[l];
    EXPECT_NEAR(floored.level_blend[l] / floored.level_blend[2],
                plain.level_blend[l] / plain.level_blend[2], 1e-4);
  }
  EXPECT_NEAR(sum, 1.0f, 1e-5);
}

TEST(WeightsFrame, PatchesBehindOrFacingAwayAreNotCounted) {
  // One level, three patches of one part each: one facing the camera, one facing away, one
  // outside the frustum.
  WeightParts parts;
  parts.centroid = {0, 0, 0, 0, 0, 0, 50, 0, 0};
  parts.vector_area = {0, -0.01f, 0, 0, 0.01f, 0, 0, -0.01f, 0};
  parts.face_count = {1, 1, 1};
  parts.level_count = 1;
  parts.level_patch = {0, 1, 2};
  parts.dominant_count = {3};
  parts.validate(3);
  const BoundingSphere sphere{{0, 0, 0}, 1.0f};
  const Camera camera = makeCamera({.eye = {0, -3, 0}}, sphere);
  const FrameWeights w = computeFrameWeights(parts, 0.01f, sphere, camera, 256, 256);
  EXPECT_EQ(w.level_visible[0], 1u);
  EXPECT_NEAR(w.level_area[0],
              projectedArea(0.01, {0, -1, 0}, {0, 0, 0}, camera, camera.focalPixels(256)), 1e-3);
}

// ------------------------------------------------------------------------------------------------
// Camera (no GL)

TEST(CameraOrbit, AzimuthAndElevationFollowTheDocumentedConvention) {
  const BoundingSphere sphere{{1, 2, 3}, 2.0f};
  auto eye = [&](float az, float el) {
    return orbitPose(sphere, {.azimuth_deg = az, .elevation_deg = el, .distance = 2.5f}).eye -
           sphere.center;
  };
  const float d = 5.0f;  // 2.5 radii
  auto near = [](glm::vec3 a, glm::vec3 b) { return glm::length(a - b) < 1e-4f; };
  EXPECT_TRUE(near(eye(0, 0), {0, -d, 0}));
  EXPECT_TRUE(near(eye(90, 0), {d, 0, 0}));
  EXPECT_TRUE(near(eye(180, 0), {0, d, 0}));
  EXPECT_TRUE(near(eye(-90, 0), {-d, 0, 0}));
  EXPECT_GT(eye(0, 89.0f).z, 0.99f * d);
  EXPECT_NEAR(glm::length(eye(33, 27)), d, 1e-4);
  const CameraPose p = orbitPose(sphere, {});
  EXPECT_EQ(p.target, sphere.center);
  EXPECT_EQ(p.fov_deg, 40.0f);
  // y up: front is +z (glTF's), and azimuth 90 is screen right, +x.
  const CameraPose y_up =
      orbitPose(sphere, {.azimuth_deg = 0, .elevation_deg = 0, .up = {0, 1, 0}});
  EXPECT_TRUE(near(y_up.eye - sphere.center, {0, 0, d}));
  const CameraPose y_right =
      orbitPose(sphere, {.azimuth_deg = 90, .elevation_deg = 0, .up = {0, 1, 0}});
  EXPECT_TRUE(near(y_right.eye - sphere.center, {d, 0, 0}));
  // Every axis as up: an orthonormal frame with side = up x front, and the key light of SPEC §3.1
  // up-left-front in it: (-1, -1, 2) for +z, (-1, 2, 1) for +y.
  for (glm::vec3 up :
       {glm::vec3(0, 0, 1), glm::vec3(0, 0, -1), glm::vec3(0, 1, 0), glm::vec3(0, -1, 0),
        glm::vec3(1, 0, 0), glm::vec3(-1, 0, 0), glm::vec3(0.3f, -0.2f, 2.0f)}) {
    const OrbitFrame f = orbitFrame(up);
    EXPECT_TRUE(near(f.up, glm::normalize(up)));
    EXPECT_NEAR(glm::length(f.front), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(f.front, f.up), 0.0f, 1e-5f);
    EXPECT_TRUE(near(f.side, glm::cross(f.up, f.front)));
    const glm::vec3 key = keyLightForUp(up);
    EXPECT_NEAR(glm::dot(key, f.up), 2.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(key, f.front), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(key, f.side), -1.0f, 1e-5f);
  }
  EXPECT_EQ(keyLightForUp({0, 0, 1}), glm::vec3(-1, -1, 2));
  EXPECT_EQ(keyLightForUp({0, 1, 0}), glm::vec3(-1, 2, 1));
  EXPECT_EQ(BakeParams{}.key_light, keyLightForUp({0, 0, 1}));
  EXPECT_THROW(orbitFrame(glm::vec3(0.0f)), Error);
  EXPECT_THROW(orbitPose(sphere, {.distance = 0.0f}), Error);
  EXPECT_THROW(orbitPose(sphere, {.fov_deg = 180.0f}), Error);
  EXPECT_THROW(orbitPose(sphere, {.up = {0, 0, 0}}), Error);
}

TEST(CameraClip, NearAndFarEncloseTheSphereAndProjectionMatchesFocalPixels) {
  const BoundingSphere sphere{{0, 0, 0}, 1.0f};
  for (float distance : {1.5f, 2.5f, 10.0f, 0.5f}) {
    const Camera c = makeCamera(orbitPose(sphere, {.distance = distance}), sphere);
    EXPECT_GT(c.near_plane, 0.0f);
    EXPECT_LT(c.near_plane, c.far_plane);
    EXPECT_GE(c.far_plane, distance + 1.0f);
    if (distance > 1.1f) {
      EXPECT_LE(c.near_plane, distance - 1.0f);
    }
  }
  const Camera c = makeCamera({.eye = {0, -4, 0}}, sphere);
  const glm::vec4 clip = c.projection(1.0f) * c.view() * glm::vec4(0.0f, 0.0f, 1.0f, 1.0f);
  // A point 1 above the target at depth 4 is focal / 4 pixels above the centre.
  const float pixels_up = 0.5f * 512.0f * clip.y / clip.w;
  EXPECT_NEAR(pixels_up, c.focalPixels(512.0f) / 4.0f, 1e-3);
  EXPECT_THROW(makeCamera({.eye = {0, 0, 0}, .target = {0, 0, 0}}, sphere), Error);
  EXPECT_THROW(makeCamera({.eye = {0, 0, -3}, .target = {0, 0, 0}, .up = {0, 0, 1}}, sphere),
               Error);
}

TEST(CameraJson, RoundTripsAndNamesBadKeys) {
  const CameraPose pose{
      .eye = {1.5f, -2.25f, 3}, .target = {0.5f, 0, -1}, .up = {0, 1, 0}, .fov_deg = 35};
  const CameraPose back = cameraPoseFromJson(cameraPoseToJson(pose), "cam.json");
  EXPECT_EQ(back.eye, pose.eye);
  EXPECT_EQ(back.target, pose.target);
  EXPECT_EQ(back.up, pose.up);
  EXPECT_EQ(back.fov_deg, pose.fov_deg);
  auto message = [](const std::string& text) {
    try {
      cameraPoseFromJson(text, "cam.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{").find("cam.json: not valid JSON"), std::string::npos);
  EXPECT_NE(message(R"({"target": [0,0,0]})").find("\"eye\""), std::string::npos);
  EXPECT_NE(message(R"({"eye": [0,0], "target": [0,0,0]})").find("three numbers"),
            std::string::npos);
  EXPECT_NE(message(R"({"eye": [0,0,1], "target": [0,0,0], "fov_deg": 200})").find("fov_deg"),
            std::string::npos);
  EXPECT_EQ(message(R"({"eye": [0,-3,1], "target": [0,0,0]})"), "no error");

  const auto dir =
      std::filesystem::temp_directory_path() / ("aer_camera_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "cam.json").string();
  saveCameraPose(path, pose);
  EXPECT_EQ(loadCameraPose(path).eye, pose.eye);
  EXPECT_THROW(loadCameraPose((dir / "missing.json").string()), Error);
  std::filesystem::remove_all(dir);
}

TEST(CameraJson, AnOrthographicWidthGivesPixelsThatAreNotSquare) {
  // aer map draws a geographic DEM's cells, which are not square in metres: the view is
  // ortho_width x ortho_height whatever the viewport's aspect.
  const CameraPose pose{.eye = {0, 0, 10},
                        .target = {0, 0, 0},
                        .up = {0, 1, 0},
                        .projection = Projection::kOrthographic,
                        .ortho_height = 4.0f,
                        .ortho_width = 12.0f};
  const CameraPose back = cameraPoseFromJson(cameraPoseToJson(pose), "cam.json");
  EXPECT_EQ(back.ortho_width, 12.0f);
  Camera camera;
  camera.pose = back;
  const glm::mat4 m = camera.projection(1.0f) * camera.view();  // a square viewport
  const glm::vec4 corner = m * glm::vec4(6.0f, 2.0f, 0.0f, 1.0f);
  EXPECT_NEAR(corner.x / corner.w, 1.0f, 1e-6f);
  EXPECT_NEAR(corner.y / corner.w, 1.0f, 1e-6f);
  // A pixel is (64 / 12) x (32 / 4) of a unit on a 64 x 32 viewport: a unit square facing the
  // camera covers their product.
  EXPECT_NEAR(camera.projectedArea({0, 0, 1}, {0, 0, 0}, 32.0f, 64.0f), 64.0 / 12 * 32.0 / 4, 1e-4);
  EXPECT_NEAR(camera.projectedArea({0, 0, 1}, {0, 0, 0}, 32.0f), 64.0, 1e-4);  // width unknown
  camera.pose.ortho_width = 0.0f;  // not given: the height times the aspect
  const glm::vec4 wide = camera.projection(2.0f) * camera.view() * glm::vec4(4, 2, 0, 1);
  EXPECT_NEAR(wide.x / wide.w, 1.0f, 1e-6f);
  EXPECT_THROW(cameraPoseFromJson(
                   R"({"eye": [0,0,1], "target": [0,0,0], "projection": "ortho",
                       "ortho_height": 2, "ortho_width": -1})",
                   "cam.json"),
               Error);
  EXPECT_THROW(
      cameraPoseFromJson(R"({"eye": [0,0,1], "target": [0,0,0], "ortho_width": 2})", "cam.json"),
      Error);
}

TEST(WeightsImage, BoxFilterAveragesAndPngEncodes) {
  Image big{4, 2, std::vector<uint8_t>(32, 0)};
  for (int i = 0; i < 8; ++i) big.rgba[4 * i] = static_cast<uint8_t>(i * 10);  // R = 0..70
  const Image small = downsampleBox(big, 2);
  ASSERT_EQ(small.width, 2u);
  ASSERT_EQ(small.height, 1u);
  EXPECT_EQ(small.rgba[0], (0 + 10 + 40 + 50 + 2) / 4);
  EXPECT_EQ(small.rgba[4], (20 + 30 + 60 + 70 + 2) / 4);
  const std::vector<uint8_t> png = encodePng(big);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  EXPECT_EQ(png[2], 'N');
  EXPECT_THROW(encodePng(Image{}), Error);
}

TEST(WeightsImage, TheExtensionNamesTheFormat) {
  EXPECT_EQ(imageFormatFor("a/b.png"), ImageFormat::kPng);
  EXPECT_EQ(imageFormatFor("b.PNG"), ImageFormat::kPng);
  EXPECT_EQ(imageFormatFor("b.jpg"), ImageFormat::kJpeg);
  EXPECT_EQ(imageFormatFor("b.Jpeg"), ImageFormat::kJpeg);
  for (const char* bad : {"b.tga", "b", "b.png.bak", "dir.png/b"})
    EXPECT_THROW(imageFormatFor(bad), Error) << bad;
  // JPEG: the SOI and EOI markers, a 3-component baseline frame of the image's size.
  Image image{16, 8, std::vector<uint8_t>(16 * 8 * 4, 255)};
  for (uint32_t i = 0; i < 16 * 8; ++i) image.rgba[4 * i] = static_cast<uint8_t>(i * 2);
  const std::vector<uint8_t> jpeg = encodeJpeg(image);
  ASSERT_GT(jpeg.size(), 4u);
  EXPECT_EQ(jpeg[0], 0xFF);
  EXPECT_EQ(jpeg[1], 0xD8);
  EXPECT_EQ(jpeg[jpeg.size() - 2], 0xFF);
  EXPECT_EQ(jpeg[jpeg.size() - 1], 0xD9);
  bool frame = false;
  for (size_t i = 0; i + 9 < jpeg.size(); ++i) {
    if (jpeg[i] != 0xFF || jpeg[i + 1] != 0xC0) continue;  // SOF0
    EXPECT_EQ((jpeg[i + 5] << 8) | jpeg[i + 6], 8);        // height
    EXPECT_EQ((jpeg[i + 7] << 8) | jpeg[i + 8], 16);       // width
    EXPECT_EQ(jpeg[i + 9], 3);                             // components
    frame = true;
    break;
  }
  EXPECT_TRUE(frame);
  EXPECT_THROW(encodeJpeg(Image{}), Error);
}

// ------------------------------------------------------------------------------------------------
// Render (headless GL)

TEST(RenderContext, HeadlessContextIsOpenGL45) {
  GlContext& context = sharedContext();
  EXPECT_NE(context.description().find("4."), std::string::npos) << context.description();
  Renderer renderer(context);
  EXPECT_FALSE(renderer.hasMesh());
  EXPECT_FALSE(renderer.description().empty());
}

TEST(RenderMethod, NamesRoundTrip) {
  for (Method m :
       {Method::kAer, Method::kLambert, Method::kExaggerated, Method::kRadianceScaling}) {
    EXPECT_EQ(parseMethod(methodName(m)), m);
  }
  EXPECT_THROW(parseMethod("phong"), Error);
}

// Pixels (x, y) inside face f whose 3x3 neighbourhood in the ID pass is f alone, one per face
// (the pixel of its projected centroid); faces gets the face of each pixel.
std::vector<std::pair<uint32_t, uint32_t>> centrePixels(const Mesh& mesh, const Camera& camera,
                                                        const std::vector<uint32_t>& ids,
                                                        uint32_t w, uint32_t h,
                                                        std::vector<uint32_t>& faces) {
  const glm::dmat4 vp = glm::dmat4(camera.projection(float(w) / float(h)) * camera.view());
  std::vector<std::pair<uint32_t, uint32_t>> pixels;
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
    const glm::vec3 c =
        (mesh.position(mesh.indices[3 * f]) + mesh.position(mesh.indices[3 * f + 1]) +
         mesh.position(mesh.indices[3 * f + 2])) /
        3.0f;
    const glm::dvec3 s = toPixels(vp, c, w, h);
    if (s.z <= 0 || s.x < 1 || s.y < 1 || s.x >= w - 1 || s.y >= h - 1) continue;
    const uint32_t x = uint32_t(s.x), y = uint32_t(s.y);
    bool inside = true;
    for (int dy = -1; dy <= 1 && inside; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (ids[size_t(y + dy) * w + (x + dx)] != f + 1) inside = false;
    if (!inside) continue;
    pixels.emplace_back(x, y);
    faces.push_back(f);
  }
  return pixels;
}

struct PixelCheck {
  int compared = 0;
  int max_diff = 0;
};

// At the pixels of centrePixels, compares the rendered pixel against the CPU formula at that pixel
// centre.
PixelCheck comparePixels(const Bake& bake, const Camera& camera, const RenderParams& params,
                         const Image& image, const std::vector<uint32_t>& ids,
                         const FrameWeights& weights) {
  const Mesh& mesh = bake.mesh;
  const uint32_t w = params.width, h = params.height;
  PixelCheck check;
  std::vector<uint32_t> faces;
  const auto pixels = centrePixels(mesh, camera, ids, w, h, faces);
  for (size_t i = 0; i < pixels.size(); ++i) {
    const uint32_t f = faces[i], x = pixels[i].first, y = pixels[i].second;
    const Hit hit = hitFace(mesh, f, camera, w, h, x, y);
    if (!hit.ok) continue;
    const uint32_t* tri = &mesh.indices[3 * f];
    const glm::vec3 n = glm::normalize(hit.b0 * at3(bake.vertex_normals, tri[0]) +
                                       hit.b1 * at3(bake.vertex_normals, tri[1]) +
                                       hit.b2 * at3(bake.vertex_normals, tri[2]));
    const float n_dot_v = glm::dot(n, glm::normalize(camera.pose.eye - hit.p));
    glm::vec3 expected;
    if (params.method == Method::kLambert) {
      expected = params.albedo * std::max(0.0f, n_dot_v);
    } else {
      std::vector<uint8_t> values;
      for (const LevelShading& level : bake.shading) values.push_back(level.value[f]);
      expected = blendPixel(weights, values, n_dot_v, params.albedo);
    }
    const uint8_t* px = image.pixel(x, y);
    for (int k = 0; k < 3; ++k) {
      const int want = int(std::lround(255.0f * std::clamp(expected[k], 0.0f, 1.0f)));
      check.max_diff = std::max(check.max_diff, std::abs(int(px[k]) - want));
    }
    EXPECT_EQ(px[3], 255);
    ++check.compared;
  }
  return check;
}

TEST(RenderPixels, AerAndLambertMatchTheCpuFormulaAtFaceCentres) {
  Renderer renderer(sharedContext());
  const Mesh mesh = bumpyGrid(12);
  for (uint32_t levels : {3u, 5u}) {  // 5: two words per face in the shading buffer
    SCOPED_TRACE(levels);
    const Bake bake = handBake(mesh, levels, levels);
    renderer.upload(bake);
    ASSERT_TRUE(renderer.hasMesh());
    for (float distance : {1.6f, 3.0f}) {
      const Camera camera = makeCamera(
          orbitPose(bake.sphere, {.azimuth_deg = 20, .elevation_deg = 50, .distance = distance}),
          bake.sphere);
      for (Method method : {Method::kAer, Method::kLambert}) {
        RenderParams params{
            .method = method, .width = 256, .height = 256, .albedo = {1.0f, 0.8f, 0.5f}};
        FrameWeights weights;
        const Image image = renderer.render(camera, params, &weights);
        ASSERT_EQ(image.width, 256u);
        const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, 256, 256);
        if (method == Method::kAer) {
          ASSERT_FALSE(weights.all_zero);
          for (uint32_t l = 0; l < levels; ++l) EXPECT_GT(weights.level_blend[l], 0.0f) << l;
        }
        const PixelCheck check = comparePixels(bake, camera, params, image, ids, weights);
        std::printf(
            "[ pixels   ] levels %u distance %.1f %s: %d face centres, max difference %d/255\n",
            levels, distance, methodName(method), check.compared, check.max_diff);
        EXPECT_GT(check.compared, 40) << methodName(method);
        EXPECT_LE(check.max_diff, 2) << methodName(method) << " distance " << distance;
      }
    }
  }
}

// On llvmpipe a large mesh is drawn in pieces with a flush between them (draw_triangles.hpp):
// every piece's triangles land where the CPU formula puts them, and the face-id pass, whose
// shader reads gl_PrimitiveID, still names every face (pieces would restart it at 0).
TEST(RenderPixels, ALargeMeshDrawnInPiecesMatchesTheCpuFormulaAndItsFaceIds) {
  Renderer renderer(sharedContext());
  const Mesh mesh = bumpyGrid(160);  // 51,200 faces
  const uint32_t faces = mesh.faceCount();
  const Bake bake = handBake(mesh, 3);
  renderer.upload(bake);
  const size_t pieces = gl::drawPieces(faces);
  ASSERT_GE(pieces, 3u) << "the test context is llvmpipe's, which draws in pieces";
  const Camera camera =
      makeCamera(orbitPose(bake.sphere, {.azimuth_deg = 20, .elevation_deg = 60, .distance = 1.6f}),
                 bake.sphere);
  constexpr uint32_t kSize = 768;
  const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, kSize, kSize);
  const glm::dmat4 vp = glm::dmat4(camera.projection(1.0f) * camera.view());
  std::vector<uint32_t> landed(pieces, 0), named(pieces, 0);
  for (uint32_t f = 0; f < faces; ++f) {
    const glm::vec3 c =
        (mesh.position(mesh.indices[3 * f]) + mesh.position(mesh.indices[3 * f + 1]) +
         mesh.position(mesh.indices[3 * f + 2])) /
        3.0f;
    const glm::dvec3 s = toPixels(vp, c, kSize, kSize);
    if (s.z <= 0 || s.x < 0 || s.y < 0 || s.x >= kSize || s.y >= kSize) continue;
    const size_t piece = size_t(f) * pieces / faces;
    ++landed[piece];
    if (ids[size_t(s.y) * kSize + size_t(s.x)] == f + 1) ++named[piece];
  }
  std::printf("[ pieces   ] %zu pieces, face centroids on screen per piece %u ... %u\n", pieces,
              *std::min_element(landed.begin(), landed.end()),
              *std::max_element(landed.begin(), landed.end()));
  for (size_t p = 0; p < pieces; ++p) {
    SCOPED_TRACE(p);
    ASSERT_GT(landed[p], 200u);
    EXPECT_GE(double(named[p]), 0.8 * landed[p]) << named[p] << " of " << landed[p];
  }
  for (Method method : {Method::kAer, Method::kLambert}) {
    const RenderParams params{
        .method = method, .width = kSize, .height = kSize, .albedo = {1.0f, 0.8f, 0.5f}};
    FrameWeights weights;
    const Image image = renderer.render(camera, params, &weights);
    std::vector<uint32_t> centre_faces;
    centrePixels(mesh, camera, ids, kSize, kSize, centre_faces);
    const size_t last_piece =
        size_t(std::count_if(centre_faces.begin(), centre_faces.end(),
                             [&](uint32_t f) { return size_t(f) * pieces / faces == pieces - 1; }));
    const PixelCheck check = comparePixels(bake, camera, params, image, ids, weights);
    EXPECT_GT(last_piece, 40u) << methodName(method);
    EXPECT_GT(check.compared, 1000) << methodName(method);
    EXPECT_LE(check.max_diff, 2) << methodName(method);
  }
}

TEST(RenderPixels, AllZeroWeightsRenderTheViewLight) {
  Renderer renderer(sharedContext());
  Bake bake = handBake(bumpyGrid(8), 2);
  for (float& v : bake.weight_parts.vector_area) v *= 1e-9f;  // every patch below a pixel
  bake.mean_face_area = 1e-9f;
  renderer.upload(bake);
  const Camera camera = makeCamera(orbitPose(bake.sphere, {.elevation_deg = 60}), bake.sphere);
  FrameWeights weights;
  const Image aer_image =
      renderer.render(camera, {.method = Method::kAer, .width = 128, .height = 128}, &weights);
  ASSERT_TRUE(weights.all_zero);
  const Image lambert =
      renderer.render(camera, {.method = Method::kLambert, .width = 128, .height = 128});
  EXPECT_EQ(aer_image.rgba, lambert.rgba);
}

TEST(ExportColours, FaceColoursAreTheRenderersFlatTermWhereTheViewLightIsDark) {
  // With every vertex normal turned away from the camera the view light is 0 at every pixel, so
  // the renderer draws each face flat at albedo * e(f): the exported face colour must be the very
  // pixel, whatever the blend (levels 3 and 5, near and far, a view floor).
  Renderer renderer(sharedContext());
  for (uint32_t levels : {3u, 5u}) {
    Bake bake = handBake(bumpyGrid(12), levels, levels + 7);
    for (float& n : bake.vertex_normals) n = -n;
    renderer.upload(bake);
    for (float distance : {1.6f, 3.0f}) {
      const Camera camera = makeCamera(
          orbitPose(bake.sphere, {.azimuth_deg = 20, .elevation_deg = 50, .distance = distance}),
          bake.sphere);
      for (float floor : {0.0f, 0.3f}) {
        RenderParams params{
            .method = Method::kAer, .width = 256, .height = 256, .albedo = {1.0f, 0.8f, 0.5f}};
        params.weights.view_floor = floor;
        FrameWeights weights;
        const Image image = renderer.render(camera, params, &weights);
        const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, 256, 256);
        const std::vector<uint8_t> rgb =
            frameColours(bake, weights, camera, 256, params.albedo, ColourAt::kFace);
        ASSERT_EQ(rgb.size(), 3 * size_t(bake.mesh.faceCount()));
        std::vector<uint32_t> faces;
        const auto pixels = centrePixels(bake.mesh, camera, ids, 256, 256, faces);
        ASSERT_GT(pixels.size(), 40u);
        int worst = 0;
        for (size_t i = 0; i < pixels.size(); ++i) {
          const uint8_t* px = image.pixel(pixels[i].first, pixels[i].second);
          for (int k = 0; k < 3; ++k)
            worst = std::max(worst, std::abs(int(px[k]) - int(rgb[3 * faces[i] + k])));
        }
        EXPECT_LE(worst, 1) << "levels " << levels << " distance " << distance << " floor "
                            << floor;
      }
    }
  }
}

TEST(ExportColours, TheViewLightIsTheMeanOfItsVertexValues) {
  // With real normals the exported face colour differs from the pixel at the face's centre by the
  // view light's variation over the face only: |export - pixel| <= view_blend * (max - min of
  // V over the face's vertices, widened by 20% for the normalised interpolation) + 2/255.
  Renderer renderer(sharedContext());
  const Bake bake = handBake(bumpyGrid(16), 3, 5);
  renderer.upload(bake);
  const Camera camera =
      makeCamera(orbitPose(bake.sphere, {.azimuth_deg = 35, .elevation_deg = 40, .distance = 2.0f}),
                 bake.sphere);
  RenderParams params{
      .method = Method::kAer, .width = 256, .height = 256, .albedo = glm::vec3(1.0f)};
  params.weights.view_floor = 0.6f;  // make the view light matter
  FrameWeights weights;
  const Image image = renderer.render(camera, params, &weights);
  ASSERT_NEAR(weights.view_blend, 0.6f, 1e-6f);
  const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, 256, 256);
  const std::vector<uint8_t> rgb =
      frameColours(bake, weights, camera, 256, params.albedo, ColourAt::kFace);
  std::vector<uint32_t> faces;
  const auto pixels = centrePixels(bake.mesh, camera, ids, 256, 256, faces);
  ASSERT_GT(pixels.size(), 60u);
  for (size_t i = 0; i < pixels.size(); ++i) {
    const uint32_t f = faces[i];
    float lo = 1.0f, hi = 0.0f;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = bake.mesh.indices[3 * f + k];
      const float vv =
          std::max(0.0f, glm::dot(at3(bake.vertex_normals, v),
                                  glm::normalize(camera.pose.eye - bake.mesh.position(v))));
      lo = std::min(lo, vv);
      hi = std::max(hi, vv);
    }
    const float bound = 255.0f * weights.view_blend * 1.2f * (hi - lo) + 2.0f;
    const int diff =
        std::abs(int(image.pixel(pixels[i].first, pixels[i].second)[0]) - int(rgb[3 * f]));
    EXPECT_LE(diff, bound) << "face " << f;
  }
}

TEST(ExportColours, VertexColoursAreTheAreaWeightedFaceTermsPlusTheirOwnViewLight) {
  // A mesh of two triangles of areas 1 and 3 sharing an edge, shading bytes 0 and 255 at one
  // level and all weight on that level (view blend 0): the shared vertices get (0 * 1 + 1 * 3) /
  // 4 = 0.75 -> 191, the lone vertices 0 and 255. With the weight on the view light instead, a
  // vertex whose normal points at the eye gets exactly 255.
  Bake bake;
  bake.params = defaultBakeParams(Style::kPaper);
  bake.mesh.positions = {0, 0, 0, 1, 0, 0,
                         0, 2, 0, 3, 2, 0};  // faces (0,1,2) area 1, (1,3,2) area 3
  bake.mesh.indices = {0, 1, 2, 1, 3, 2};
  bake.vertex_normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  bake.shading.push_back({.value = {0, 255}});
  FrameWeights weights;
  weights.level_blend = {1.0f};
  weights.view_blend = 0.0f;
  const glm::vec3 eye(0.0f, 0.0f, 5.0f);  // above vertex 0
  const Camera camera =
      makeCamera({.eye = eye, .target = glm::vec3(0.0f), .up = {0.0f, 1.0f, 0.0f}},
                 BoundingSphere{glm::vec3(1.5f, 1.0f, 0.0f), 2.0f});
  EXPECT_EQ(frameColours(bake, weights, camera, 256, glm::vec3(1.0f), ColourAt::kVertex),
            (std::vector<uint8_t>{0, 0, 0, 191, 191, 191, 191, 191, 191, 255, 255, 255}));
  EXPECT_EQ(frameColours(bake, weights, camera, 256, glm::vec3(1.0f, 0.5f, 0.0f), ColourAt::kFace),
            (std::vector<uint8_t>{0, 0, 0, 255, 128, 0}));
  weights.level_blend = {0.0f};
  weights.view_blend = 1.0f;
  const std::vector<uint8_t> view =
      frameColours(bake, weights, camera, 256, glm::vec3(1.0f), ColourAt::kVertex);
  EXPECT_EQ(view[0], 255);  // n . v = 1 straight below the eye
  const float v3 = 5.0f / std::sqrt(9.0f + 4.0f + 25.0f);
  EXPECT_EQ(view[9], uint8_t(std::lround(255.0f * v3)));
}

TEST(UpAxis, AYUpCopyOfAModelBakesAndRendersAsTheModel) {
  // The terrain turned into a y-up model, (x, y, z) -> (x, z, -y), which maps aer's z-up orbit
  // frame (front -y) onto the y-up one (front +z). Baked with the key light for its up and seen
  // from the orbit about it, it must look as the z-up original does: --up is a change of frame,
  // not of the method. (Floats permute exactly; sums over the same faces in the same order, so
  // only the cube-map table of the smooth rule, whose cells follow the axes, may move a value.)
  // Both styles.
  const Mesh zup = generateTerrain({.faces = 12000});
  Mesh yup = zup;
  for (uint32_t v = 0; v < yup.vertexCount(); ++v) {
    const float y = zup.positions[3 * v + 1], z = zup.positions[3 * v + 2];
    yup.positions[3 * v + 1] = z;
    yup.positions[3 * v + 2] = -y;
  }
  for (Style style : {Style::kPaper, Style::kAdaptive}) {
    SCOPED_TRACE(styleName(style));
    BakeParams pz = defaultBakeParams(style), py = pz;
    pz.key_light = keyLightForUp({0, 0, 1});
    py.key_light = keyLightForUp({0, 1, 0});
    const Bake bz = bakeMesh(zup, pz), by = bakeMesh(yup, py);
    ASSERT_EQ(bz.levelCount(), by.levelCount());
    int worst = 0;
    for (uint32_t l = 0; l < bz.levelCount(); ++l) {
      ASSERT_EQ(bz.shading[l].value.size(), by.shading[l].value.size());
      for (size_t i = 0; i < bz.shading[l].value.size(); ++i)
        worst =
            std::max(worst, std::abs(int(bz.shading[l].value[i]) - int(by.shading[l].value[i])));
    }
    EXPECT_LE(worst, 1) << "largest difference of a baked byte";
    const OrbitParams orbit_z{.azimuth_deg = 25, .elevation_deg = 35, .distance = 2.2f};
    OrbitParams orbit_y = orbit_z;
    orbit_y.up = {0, 1, 0};
    const CameraPose cz = orbitPose(bz.sphere, orbit_z), cy = orbitPose(by.sphere, orbit_y);
    const auto turn = [](glm::vec3 p) { return glm::vec3(p.x, p.z, -p.y); };
    EXPECT_LT(glm::length(turn(cz.eye) - cy.eye), 1e-4f);
    EXPECT_LT(glm::length(turn(cz.up) - cy.up), 1e-6f);
    Renderer renderer(sharedContext());
    const RenderParams params{.method = Method::kAer, .width = 160, .height = 120};
    renderer.upload(bz);
    const Image iz = renderer.render(makeCamera(cz, bz.sphere), params);
    renderer.upload(by);
    const Image iy = renderer.render(makeCamera(cy, by.sphere), params);
    size_t differ = 0;
    for (size_t i = 0; i < iz.rgba.size(); ++i)
      differ += std::abs(int(iz.rgba[i]) - int(iy.rgba[i])) > 2;
    std::printf(
        "[ up axis  ] %s: largest baked byte difference %d; image values off by > 2/255: %zu of "
        "%zu\n",
        styleName(style), worst, differ, iz.rgba.size());
    EXPECT_LT(differ, iz.rgba.size() / 200) << "values differing by more than 2/255";
  }
}

TEST(RenderImage, SilhouetteEqualsLambertsAndBackgroundIsTheOption) {
  Renderer renderer(sharedContext());
  const Bake bake = handBake(test::uvSphere(24, 48), 3);
  renderer.upload(bake);
  const Camera camera = makeCamera(orbitPose(bake.sphere, {.distance = 2.0f}), bake.sphere);
  const glm::vec3 background{0.2f, 0.4f, 0.6f};
  RenderParams params{.width = 200, .height = 150, .background = background};
  const Image aer_image = renderer.render(camera, params);
  params.method = Method::kLambert;
  const Image lambert = renderer.render(camera, params);
  const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, 200, 150);
  const uint8_t bg[3] = {51, 102, 153};
  size_t covered = 0;
  for (uint32_t i = 0; i < 200u * 150u; ++i) {
    // The background is exactly the option in both where the ID pass saw nothing; the sphere
    // never shades exactly to it (albedo white, blue channel = red channel on the model).
    const bool bg_aer = std::equal(bg, bg + 3, &aer_image.rgba[4 * i]);
    const bool bg_lambert = std::equal(bg, bg + 3, &lambert.rgba[4 * i]);
    EXPECT_EQ(bg_aer, bg_lambert) << "pixel " << i;
    EXPECT_EQ(bg_aer, ids[i] == 0) << "pixel " << i;
    covered += ids[i] != 0;
    if (ids[i] != 0) {
      EXPECT_LE(ids[i], bake.mesh.faceCount());
    }
  }
  EXPECT_GT(covered, 2000u);
  EXPECT_LT(covered, 200u * 150u);
}

TEST(RenderImage, DeterministicAndSupersamplingKeepsTheSize) {
  Renderer renderer(sharedContext());
  const Bake bake = handBake(bumpyGrid(20), 3);
  renderer.upload(bake);
  const Camera camera = makeCamera(orbitPose(bake.sphere, {}), bake.sphere);
  const RenderParams params{.width = 128, .height = 96};
  const Image a = renderer.render(camera, params);
  const Image b = renderer.render(camera, params);
  EXPECT_EQ(a.rgba, b.rgba);
  Renderer other(sharedContext());
  other.upload(bake);
  EXPECT_EQ(other.render(camera, params).rgba, a.rgba);
  RenderParams ssaa = params;
  ssaa.ssaa = 3;
  const Image c = renderer.render(camera, ssaa);
  ASSERT_EQ(c.width, 128u);
  ASSERT_EQ(c.height, 96u);
  // Same picture, smoother edges: mean absolute difference small.
  double diff = 0.0;
  for (size_t i = 0; i < a.rgba.size(); ++i) diff += std::abs(int(a.rgba[i]) - int(c.rgba[i]));
  EXPECT_LT(diff / a.rgba.size(), 6.0);
  EXPECT_EQ(renderer.render(camera, ssaa).rgba, c.rgba);
}

TEST(RenderErrors, BadBakesAndMethodsAreErrors) {
  Renderer renderer(sharedContext());
  Bake bake = handBake(test::cube(), 2);
  Bake bad = bake;
  bad.vertex_normals.pop_back();
  EXPECT_THROW(renderer.upload(bad), std::invalid_argument);
  bad = bake;
  bad.shading[1].value.pop_back();
  EXPECT_THROW(renderer.upload(bad), std::invalid_argument);
  EXPECT_THROW(renderer.upload(Bake{}), Error);
  // The rest are programmer's errors (error.hpp): arrays that do not fit together.
  bad = bake;
  bad.weight_parts.level_patch[3] = bad.weight_parts.dominant_count[0];  // past the last patch
  EXPECT_THROW(renderer.upload(bad), std::invalid_argument);
  bad = bake;
  bad.weight_parts.dominant_count.pop_back();
  bad.weight_parts.level_count = 1;
  EXPECT_THROW(renderer.upload(bad), std::invalid_argument);  // levels disagree with the shading's
  renderer.upload(bake);
  const Camera camera = makeCamera(orbitPose(bake.sphere, {}), bake.sphere);
  EXPECT_THROW(renderer.render(camera, {.method = Method::kExaggerated, .width = 32, .height = 32}),
               Error);
  EXPECT_THROW(renderer.render(camera, {.width = 0, .height = 32}), Error);
  EXPECT_THROW(renderer.render(camera, {.width = 100000, .height = 32}), Error);
}

// --- On baked generated models -------------------------------------------------------------------

struct BakedModel {
  std::string name;
  Bake bake;
  Hierarchy hierarchy;
};

const std::vector<BakedModel>& bakedModels() {
  static const std::vector<BakedModel> models = [] {
    std::vector<BakedModel> out;
    for (int k = 0; k < 2; ++k) {
      BakedModel m;
      m.name = k == 0 ? "terrain" : "relief-sphere";
      const Mesh mesh =
          k == 0 ? generateTerrain({.faces = 30000}) : generateReliefSphere({.faces = 30000});
      m.bake = bakeMesh(mesh, defaultBakeParams(Style::kPaper), nullptr, &m.hierarchy);
      out.push_back(std::move(m));
    }
    return out;
  }();
  return models;
}

struct ExactSizes {
  std::vector<double> level_area;  // mean over dominant patches with a visible face
  std::vector<uint32_t> level_visible;
  double view_area = 0.0;  // mean over visible faces
};

// SPEC §5's exact measure: visibility from the ID pass, each visible face's (or patch's) full
// projected area from its projected triangles (front-facing parts of a patch).
// ids: an ID render of fine * w x fine * h pixels.
ExactSizes exactSizes(const BakedModel& m, const Camera& camera, const std::vector<uint32_t>& ids,
                      uint32_t fine, uint32_t w, uint32_t h) {
  (void)fine;
  const Mesh& mesh = m.bake.mesh;
  const glm::dmat4 vp = glm::dmat4(camera.projection(float(w) / float(h)) * camera.view());
  std::vector<uint8_t> visible(mesh.faceCount(), 0);
  for (uint32_t id : ids)
    if (id != 0) visible[id - 1] = 1;
  std::vector<double> area(mesh.faceCount());
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) area[f] = projectedFaceArea(mesh, f, vp, w, h);
  ExactSizes out;
  double sum = 0.0;
  uint32_t count = 0;
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
    if (!visible[f]) continue;
    sum += std::abs(area[f]);
    ++count;
  }
  out.view_area = count ? sum / count : 0.0;
  for (const Level& level : m.hierarchy.levels) {
    double level_sum = 0.0;
    uint32_t patches = 0;
    for (uint32_t p = 0; p < level.patchCount(); ++p) {
      if (!level.isDominant(p)) continue;
      bool seen = false;
      double a = 0.0;
      for (uint32_t f : level.faces(p)) {
        seen = seen || visible[f];
        a += std::max(0.0, area[f]);
      }
      if (!seen) continue;
      level_sum += a;
      ++patches;
    }
    out.level_area.push_back(patches ? level_sum / patches : 0.0);
    out.level_visible.push_back(patches);
  }
  return out;
}

// The exact measure's visibility comes from an ID render 4x finer than the view (so that faces
// far below a pixel are still seen), areas are in the view's pixels.
TEST(RenderWeights, EstimateOfOnScreenSizesIsCloseToTheExactPerFaceMeasure) {
  Renderer renderer(sharedContext());
  const uint32_t w = 256, h = 256, fine = 4;
  for (const BakedModel& m : bakedModels()) {
    SCOPED_TRACE(m.name);
    ASSERT_EQ(m.bake.weight_parts.level_count, m.hierarchy.levels.size());
    renderer.upload(m.bake);
    for (float distance : {1.5f, 3.0f, 6.0f}) {
      SCOPED_TRACE(distance);
      const Camera camera =
          makeCamera(orbitPose(m.bake.sphere, {.distance = distance}), m.bake.sphere);
      const ExactSizes exact =
          exactSizes(m, camera, renderer.renderFaceIds(camera, fine * w, fine * h), fine, w, h);
      const FrameWeights parts = computeFrameWeights(m.bake, camera, w, h);
      // What the renderer uses is exactly this estimate.
      const FrameWeights drawn = renderer.draw(camera, {.width = w, .height = h});
      EXPECT_EQ(drawn.level_area, parts.level_area);
      EXPECT_EQ(drawn.level_blend, parts.level_blend);
      EXPECT_EQ(drawn.view_area, parts.view_area);
      auto error = [](double estimate, double truth) { return std::abs(estimate - truth) / truth; };
      EXPECT_LT(error(parts.view_area, exact.view_area), 0.15)
          << "view: estimate " << parts.view_area << " exact " << exact.view_area;
      for (size_t l = 0; l < exact.level_area.size(); ++l) {
        // Base-patch parts: within 25% on every level. (Per-level summaries, area * pn with eq. 1's
        // smoothed pn, erred by up to +70% on the relief sphere's top level; weights.hpp.)
        EXPECT_LT(error(parts.level_area[l], exact.level_area[l]), 0.25)
            << "level " << l + 1 << ": estimate " << parts.level_area[l] << " ("
            << parts.level_visible[l] << " patches) exact " << exact.level_area[l] << " ("
            << exact.level_visible[l] << ")";
        std::printf(
            "[ sizes    ] %-13s d=%.1f level %zu: exact %9.2f (%3u) parts %9.2f (%3u) %+4.0f%%\n",
            m.name.c_str(), distance, l + 1, exact.level_area[l], exact.level_visible[l],
            parts.level_area[l], parts.level_visible[l],
            100 * (parts.level_area[l] / exact.level_area[l] - 1));
      }
      std::printf(
          "[ sizes    ] %-13s d=%.1f view   : exact %9.3f       parts %9.3f       %+4.0f%%\n",
          m.name.c_str(), distance, exact.view_area, parts.view_area,
          100 * (parts.view_area / exact.view_area - 1));
    }
  }
}

TEST(RenderWeights, CloserRaisesFineLevelsAndTheViewLightFarAwayTheTopLevelDominates) {
  for (const BakedModel& m : bakedModels()) {
    SCOPED_TRACE(m.name);
    const Bake& bake = m.bake;
    ASSERT_GE(bake.levelCount(), 2u);
    const size_t top = bake.levelCount() - 1;
    auto weightsAt = [&](float distance) {
      const Camera camera = makeCamera(orbitPose(bake.sphere, {.distance = distance}), bake.sphere);
      return computeFrameWeights(bake, camera, 256, 256);
    };
    const std::vector<FrameWeights> w = {weightsAt(1.5f), weightsAt(3.0f), weightsAt(6.0f),
                                         weightsAt(12.0f)};
    // Closer (earlier in w) means more level 1 and more view light relative to the top level:
    // a / b > c / d written as a d > c b, since the top level's weight is 0 once its patches
    // outgrow the window. Strictly so while the finer weight is not 0 (below a pixel it is).
    for (size_t k = 0; k + 1 < w.size(); ++k) {
      SCOPED_TRACE(k);
      const FrameWeights &closer = w[k], &farther = w[k + 1];
      const float level_closer = closer.level_blend[0] * farther.level_blend[top];
      const float level_farther = farther.level_blend[0] * closer.level_blend[top];
      const float view_closer = closer.view_blend * farther.level_blend[top];
      const float view_farther = farther.view_blend * closer.level_blend[top];
      EXPECT_GE(level_closer, level_farther);
      EXPECT_GE(view_closer, view_farther);
      if (closer.level_blend[0] > 0.0f) {
        EXPECT_GT(level_closer, level_farther);
      }
      if (closer.view_blend > 0.0f) {
        EXPECT_GT(view_closer, view_farther);
      }
    }
    EXPECT_GT(w[0].level_blend[0], 0.0f);
    EXPECT_GT(w[0].view_blend, 0.0f);
    const FrameWeights& far = w.back();
    for (size_t l = 0; l < top; ++l) EXPECT_GT(far.level_blend[top], far.level_blend[l]) << l;
    EXPECT_GT(far.level_blend[top], far.view_blend);
    EXPECT_GT(far.level_blend[top], 0.5f);
  }
}

TEST(RenderModels, EveryGeneratedModelAndALoadedOffFileRenderHeadless) {
  Renderer renderer(sharedContext());
  auto check = [&](const std::string& name, const Bake& bake) {
    SCOPED_TRACE(name);
    renderer.upload(bake);
    const Camera camera = makeCamera(orbitPose(bake.sphere, {}), bake.sphere);
    for (Method method : {Method::kAer, Method::kLambert}) {
      const Image image = renderer.render(camera, {.method = method, .width = 160, .height = 120});
      const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, 160, 120);
      size_t covered = 0, lit = 0;
      std::set<uint8_t> values;
      for (size_t i = 0; i < ids.size(); ++i) {
        if (ids[i] == 0) continue;
        ++covered;
        lit += image.rgba[4 * i] > 30;
        values.insert(image.rgba[4 * i]);
      }
      EXPECT_GT(covered, ids.size() / 10) << methodName(method);
      EXPECT_GT(lit, covered / 10) << methodName(method);
      EXPECT_GT(values.size(), 20u) << methodName(method) << ": the image should not be flat";
    }
  };
  for (const BakedModel& m : bakedModels()) check(m.name, m.bake);

  const auto dir =
      std::filesystem::temp_directory_path() / ("aer_render_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string off = (dir / "octahedron.off").string();
  {
    std::ofstream out(off);
    out << "OFF\n6 8 0\n1 0 0\n-1 0 0\n0 1 0\n0 -1 0\n0 0 1\n0 0 -1\n"
           "3 0 2 4\n3 2 1 4\n3 1 3 4\n3 3 0 4\n3 2 0 5\n3 1 2 5\n3 3 1 5\n3 0 3 5\n";
  }
  const Mesh mesh = loadMesh(off);
  ASSERT_EQ(mesh.faceCount(), 8u);
  const Bake bake = bakeMesh(mesh, BakeParams{});
  renderer.upload(bake);
  const Camera camera = makeCamera(orbitPose(bake.sphere, {}), bake.sphere);
  const Image image = renderer.render(camera, {.width = 64, .height = 64});
  const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, 64, 64);
  EXPECT_GT(std::count_if(ids.begin(), ids.end(), [](uint32_t id) { return id != 0; }), 400);
  const std::string png = (dir / "octahedron.png").string();
  writePng(png, image);
  EXPECT_GT(std::filesystem::file_size(png), 100u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace aer::render_test
