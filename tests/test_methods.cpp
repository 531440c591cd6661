// The methods the paper compares against (SPEC §6) in the renderer: Exaggerated Shading's GPU pass
// against its CPU reference, Radiance Scaling's reductions and signs, and all four methods side by
// side (headless, same silhouette, different images).
//
// Suites: MethodsSigma (RS scaling function, no GL), MethodsLight (ES light, no GL),
// MethodsHillshadeFormula (no GL), MethodsExaggerated, MethodsRadianceScaling, MethodsHillshade,
// MethodsAll (EGL context).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <glm/trigonometric.hpp>
#include <glm/vec4.hpp>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/baselines.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/render.hpp"
#include "test_meshes.hpp"

namespace aer::methods_test {
namespace {

// ------------------------------------------------------------------------------------------------
// Helpers

GlContext& methodsContext() {
  static std::unique_ptr<GlContext> context = createHeadlessContext();
  return *context;
}

using test::heightGrid;

// Curved at two scales, so that the smoothed normals differ from each other.
Mesh wavyGrid(uint32_t n) {
  return heightGrid(n, [](float x, float y) {
    return 0.25f * std::sin(3.0f * x) * std::cos(2.0f * y) +
           0.03f * std::sin(17.0f * x + 1.0f) * std::sin(13.0f * y);
  });
}

// SPEC §6 test model: a plane with one Gaussian bump up at (-0.5, 0) and one dent down at (0.5, 0).
constexpr float kBumpHeight = 0.15f, kBumpSigma = 0.15f;
const glm::vec2 kBumpAt{-0.5f, 0.0f}, kDentAt{0.5f, 0.0f};
Mesh bumpedPlane(uint32_t n) {
  return heightGrid(n, [](float x, float y) {
    const auto gauss = [](float dx, float dy) {
      return std::exp(-(dx * dx + dy * dy) / (2.0f * kBumpSigma * kBumpSigma));
    };
    return kBumpHeight *
           (gauss(x - kBumpAt.x, y - kBumpAt.y) - gauss(x - kDentAt.x, y - kDentAt.y));
  });
}

Bake bakeOf(const Mesh& mesh) {
  BakeParams params;
  return bakeMesh(mesh, params);
}

struct Hit {
  bool ok = false;
  double b[3] = {0, 0, 0};  // barycentrics of the face's vertices 0, 1, 2
};
// Barycentrics of the point of face f seen through the centre of pixel (x, y), rows top first.
Hit hitFace(const Mesh& mesh, uint32_t f, const Camera& camera, uint32_t w, uint32_t h, uint32_t x,
            uint32_t y) {
  const glm::dmat4 inv =
      glm::inverse(glm::dmat4(camera.projection(float(w) / float(h)) * camera.view()));
  const double nx = 2.0 * (x + 0.5) / w - 1.0, ny = 1.0 - 2.0 * (y + 0.5) / h;
  const glm::dvec4 a = inv * glm::dvec4(nx, ny, -1.0, 1.0), b = inv * glm::dvec4(nx, ny, 1.0, 1.0);
  const glm::dvec3 origin = glm::dvec3(a) / a.w;
  const glm::dvec3 dir = glm::normalize(glm::dvec3(b) / b.w - origin);
  const glm::dvec3 p0 = mesh.position(mesh.indices[3 * f]),
                   p1 = mesh.position(mesh.indices[3 * f + 1]),
                   p2 = mesh.position(mesh.indices[3 * f + 2]);
  const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(dir, e2);
  const double det = glm::dot(e1, pv);
  Hit hit;
  if (std::abs(det) < 1e-14) return hit;
  const glm::dvec3 tv = origin - p0, qv = glm::cross(tv, e1);
  const double u = glm::dot(tv, pv) / det, v = glm::dot(dir, qv) / det;
  hit.ok = glm::dot(e2, qv) / det > 0.0;
  hit.b[0] = 1.0 - u - v;
  hit.b[1] = u;
  hit.b[2] = v;
  return hit;
}

// Mean of the red channel over the pixels whose face (ID pass) is in `faces`.
double meanOver(const Image& image, const std::vector<uint32_t>& ids,
                const std::vector<uint8_t>& in_region, size_t* count = nullptr) {
  double sum = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] == 0 || !in_region[ids[i] - 1]) continue;
    sum += image.rgba[4 * i];
    ++n;
  }
  if (count != nullptr) *count = n;
  return n > 0 ? sum / double(n) : 0.0;
}

// Faces whose centroid lies within `radius` of `centre` in the xy plane.
std::vector<uint8_t> facesNear(const Mesh& mesh, glm::vec2 centre, float radius) {
  std::vector<uint8_t> in(mesh.faceCount(), 0);
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
    glm::vec3 c(0.0f);
    for (int k = 0; k < 3; ++k) c += mesh.position(mesh.indices[3 * f + k]);
    c /= 3.0f;
    in[f] = glm::length(glm::vec2(c) - centre) < radius;
  }
  return in;
}

// ------------------------------------------------------------------------------------------------
// No GL

TEST(MethodsSigma, HasThePapersThreeValuesIsMonotoneAndOneWithoutCurvature) {
  const float alpha = 0.1f;
  for (float c : {-1.0f, -0.5f, -0.1f, 0.1f, 0.5f, 1.0f}) {
    SCOPED_TRACE(c);
    EXPECT_NEAR(radianceScalingSigma(0.0f, c, alpha), std::exp(-c), 1e-5);
    EXPECT_NEAR(radianceScalingSigma(alpha, c, alpha), 1.0f, 1e-5);
    EXPECT_NEAR(radianceScalingSigma(1.0f, c, alpha), std::exp(c), 1e-5);
    float last = radianceScalingSigma(0.0f, c, alpha);
    for (int i = 1; i <= 100; ++i) {
      const float s = radianceScalingSigma(0.01f * i, c, alpha);
      EXPECT_GT(s, 0.0f);
      if (c > 0.0f)
        EXPECT_GT(s, last);
      else
        EXPECT_LT(s, last);
      last = s;
    }
  }
  for (int i = 0; i <= 10; ++i) EXPECT_FLOAT_EQ(radianceScalingSigma(0.1f * i, 0.0f, alpha), 1.0f);
}

TEST(MethodsSigma, CurvatureMapIsTanhOfMinusDivergenceAndZeroWithoutEnhancement) {
  EXPECT_EQ(radianceScalingCurvature(0.3f, 0.0f), 0.0f);
  EXPECT_GT(radianceScalingCurvature(-0.01f, 0.5f), 0.0f);  // convex (divergence < 0): positive
  EXPECT_LT(radianceScalingCurvature(0.01f, 0.5f), 0.0f);
  EXPECT_NEAR(radianceScalingCurvature(-3.11622f / 15.0f, 1.0f), std::tanh(1.0f), 1e-5);
  EXPECT_NEAR(radianceScalingCurvature(-3.11622f * 3.11622f / 15.0f, 1.0f), 0.996f, 1e-3);
  EXPECT_LE(radianceScalingCurvature(-100.0f, 1.0f), 1.0f);
}

TEST(MethodsLight, FollowsTheCameraFromTheUpperLeft) {
  const CameraPose pose{.eye = {3.0f, -2.0f, 1.0f}, .target = {0.5f, 0.0f, 0.0f}, .up = {0, 0, 1}};
  const Camera camera = makeCamera(pose, BoundingSphere{{0.5f, 0.0f, 0.0f}, 1.0f});
  const glm::mat3 to_view(camera.view());
  const glm::vec3 head = exaggeratedLight(pose, 0.0f);
  EXPECT_NEAR(glm::length(to_view * head - glm::vec3(0, 0, 1)), 0.0f, 1e-5);
  for (float angle : {30.0f, 45.0f, 60.0f}) {
    const glm::vec3 l =
        to_view * exaggeratedLight(pose, angle);  // view space: x right, y up, z back
    const float s = std::sin(glm::radians(angle)) / std::sqrt(2.0f);
    EXPECT_NEAR(glm::length(l), 1.0f, 1e-5);
    EXPECT_NEAR(l.x, -s, 1e-5);
    EXPECT_NEAR(l.y, s, 1e-5);
    EXPECT_NEAR(l.z, std::cos(glm::radians(angle)), 1e-5);
  }
}

// ------------------------------------------------------------------------------------------------
// Exaggerated Shading on the GPU

// Per vertex on the GPU, interpolated: every mesh pixel must equal the barycentric (perspective-
// correct) mix of the CPU reference at the face's three vertices, which at a vertex is the
// reference itself. Checked at every covered pixel, face centres and corners included.
TEST(MethodsExaggerated, GpuEqualsTheCpuReferenceAtEveryPixel) {
  const Mesh mesh = wavyGrid(24);
  const Bake bake = bakeOf(mesh);
  Renderer renderer(methodsContext());
  renderer.upload(bake);
  ExaggeratedParams es;
  es.scales = 6;
  const MethodPrecompute pre = prepareMethod(renderer, bake, Method::kExaggerated, es);
  EXPECT_TRUE(renderer.hasSmoothedNormals());
  EXPECT_EQ(pre.bytes, uint64_t(12) * 6 * mesh.vertexCount());
  const SmoothedNormals normals = computeSmoothedNormals(
      bake.mesh, computeGeometry(bake.mesh, buildFaceAdjacency(bake.mesh)), es);

  for (float contrast : {1.0f, 20.0f}) {
    for (float falloff : {0.0f, 0.5f}) {
      SCOPED_TRACE(testing::Message() << "contrast " << contrast << " falloff " << falloff);
      RenderParams params{.method = Method::kExaggerated,
                          .width = 200,
                          .height = 160,
                          .albedo = {1.0f, 0.8f, 0.5f}};
      params.exaggerated = es;
      params.exaggerated.contrast = contrast;
      params.exaggerated.detail_falloff = falloff;
      const Camera camera =
          makeCamera(orbitPose(bake.sphere, {.azimuth_deg = 20, .elevation_deg = 50}), bake.sphere);
      const Image image = renderer.render(camera, params);
      const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, params.width, params.height);
      const glm::vec3 light = exaggeratedLight(camera.pose, params.exaggerated.light_angle_deg);
      const std::vector<float> k = exaggeratedScaleWeights(normals, params.exaggerated);
      std::vector<float> shade(mesh.vertexCount());
      for (uint32_t v = 0; v < mesh.vertexCount(); ++v)
        shade[v] = exaggeratedShade(normals, v, light, params.exaggerated, k);

      double worst = 0.0;
      size_t checked = 0;
      std::set<uint32_t> faces_seen;
      for (uint32_t y = 0; y < params.height; ++y)
        for (uint32_t x = 0; x < params.width; ++x) {
          const uint32_t id = ids[size_t(y) * params.width + x];
          if (id == 0) continue;
          const uint32_t f = id - 1;
          const Hit hit = hitFace(mesh, f, camera, params.width, params.height, x, y);
          if (!hit.ok || std::min({hit.b[0], hit.b[1], hit.b[2]}) < 0.0)
            continue;  // pixel centre off f (edge)
          double s = 0.0;
          for (int c = 0; c < 3; ++c) s += hit.b[c] * shade[mesh.indices[3 * f + c]];
          const uint8_t* px = image.pixel(x, y);
          for (int c = 0; c < 3; ++c)
            worst = std::max(worst, std::abs(px[c] - 255.0 * params.albedo[c] * s));
          ++checked;
          faces_seen.insert(f);
        }
      EXPECT_GT(checked, 10000u);
      EXPECT_GT(faces_seen.size(), mesh.faceCount() / 2);
      EXPECT_LE(worst, 2.0) << "worst |GPU - CPU| in 1/255";
    }
  }
}

TEST(MethodsExaggerated, NeedsItsNormalsAndTheirVertexCount) {
  const Mesh mesh = wavyGrid(6);
  const Bake bake = bakeOf(mesh);
  Renderer renderer(methodsContext());
  renderer.upload(bake);
  const Camera camera = makeCamera(orbitPose(bake.sphere, {}), bake.sphere);
  const RenderParams params{.method = Method::kExaggerated, .width = 32, .height = 32};
  EXPECT_THROW(renderer.draw(camera, params), Error);
  const Mesh other = wavyGrid(7);
  const SmoothedNormals wrong = computeSmoothedNormals(
      other, computeGeometry(other, buildFaceAdjacency(other)), ExaggeratedParams{});
  EXPECT_THROW(renderer.uploadSmoothedNormals(wrong), std::invalid_argument);
  EXPECT_EQ(prepareMethod(renderer, bake, Method::kLambert).bytes, 0u);
  EXPECT_GT(prepareMethod(renderer, bake, Method::kExaggerated).bytes, 0u);
  EXPECT_NO_THROW(renderer.draw(camera, params));
  renderer.upload(bake);  // a new upload drops them
  EXPECT_FALSE(renderer.hasSmoothedNormals());
}

// ------------------------------------------------------------------------------------------------
// Radiance Scaling

TEST(MethodsRadianceScaling, EnhancementZeroIsLambertPixelForPixel) {
  const Mesh mesh = wavyGrid(32);
  const Bake bake = bakeOf(mesh);
  Renderer renderer(methodsContext());
  renderer.upload(bake);
  for (uint32_t ssaa : {1u, 2u}) {
    SCOPED_TRACE(ssaa);
    RenderParams params{.method = Method::kLambert,
                        .width = 192,
                        .height = 128,
                        .ssaa = ssaa,
                        .albedo = {0.9f, 0.7f, 1.0f}};
    const Camera camera =
        makeCamera(orbitPose(bake.sphere, {.azimuth_deg = -40, .elevation_deg = 35}), bake.sphere);
    const Image lambert = renderer.render(camera, params);
    params.method = Method::kRadianceScaling;
    params.radiance_scaling.enhancement = 0.0f;
    const Image rs = renderer.render(camera, params);
    ASSERT_EQ(rs.rgba.size(), lambert.rgba.size());
    int worst = 0;
    for (size_t i = 0; i < rs.rgba.size(); ++i)
      worst = std::max(worst, std::abs(int(rs.rgba[i]) - int(lambert.rgba[i])));
    EXPECT_LE(worst, 1);
    params.radiance_scaling.enhancement = 0.5f;
    EXPECT_NE(renderer.render(camera, params).rgba, lambert.rgba);
  }
}

// The bump's and the dent's convex and concave cores (within one Gaussian sigma of their
// centres, where the Laplacian keeps its sign), seen from above, found through the ID pass.
TEST(MethodsRadianceScaling, BumpsComeOutBrighterAndDentsDarkerThanLambert) {
  const Mesh mesh = bumpedPlane(160);
  const Bake bake = bakeOf(mesh);
  Renderer renderer(methodsContext());
  renderer.upload(bake);
  const Camera camera =
      makeCamera(orbitPose(bake.sphere, {.azimuth_deg = 0, .elevation_deg = 90, .distance = 2.2f}),
                 bake.sphere);
  RenderParams params{.method = Method::kLambert, .width = 384, .height = 384};
  const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, params.width, params.height);
  const std::vector<uint8_t> bump = facesNear(mesh, kBumpAt, kBumpSigma),
                             dent = facesNear(mesh, kDentAt, kBumpSigma);
  const Image lambert = renderer.render(camera, params);
  params.method = Method::kRadianceScaling;
  const Image rs = renderer.render(camera, params);
  params.radiance_scaling.invert = true;
  const Image inverted = renderer.render(camera, params);

  size_t bump_pixels = 0, dent_pixels = 0;
  const double lambert_bump = meanOver(lambert, ids, bump, &bump_pixels),
               lambert_dent = meanOver(lambert, ids, dent, &dent_pixels);
  const double rs_bump = meanOver(rs, ids, bump), rs_dent = meanOver(rs, ids, dent);
  const double inv_bump = meanOver(inverted, ids, bump), inv_dent = meanOver(inverted, ids, dent);
  EXPECT_GT(bump_pixels, 1000u);
  EXPECT_GT(dent_pixels, 1000u);
  RecordProperty("lambert_bump", std::to_string(lambert_bump));
  RecordProperty("rs_bump", std::to_string(rs_bump));
  RecordProperty("lambert_dent", std::to_string(lambert_dent));
  RecordProperty("rs_dent", std::to_string(rs_dent));
  EXPECT_GT(rs_bump, lambert_bump + 3.0) << "bump: RS " << rs_bump << ", Lambert " << lambert_bump;
  EXPECT_LT(rs_dent, lambert_dent - 3.0) << "dent: RS " << rs_dent << ", Lambert " << lambert_dent;
  EXPECT_LT(inv_bump, lambert_bump - 3.0) << "inverted bump " << inv_bump;
  EXPECT_GT(inv_dent, lambert_dent + 3.0) << "inverted dent " << inv_dent;
  // The flat plane far from both: no curvature, Lambert's values (within rounding).
  const std::vector<uint8_t> flat = facesNear(mesh, {0.0f, 0.6f}, 0.15f);
  EXPECT_NEAR(meanOver(rs, ids, flat), meanOver(lambert, ids, flat), 0.5);
}

// ------------------------------------------------------------------------------------------------
// All four side by side

TEST(MethodsAll, RenderHeadlessDifferFromEachOtherAndShareTheSilhouette) {
  const Mesh mesh = bumpedPlane(64);
  const Bake bake = bakeOf(mesh);
  Renderer renderer(methodsContext());
  renderer.upload(bake);
  prepareMethod(renderer, bake, Method::kExaggerated);
  const Camera camera =
      makeCamera(orbitPose(bake.sphere, {.azimuth_deg = 30, .elevation_deg = 30}), bake.sphere);
  const glm::vec3 magenta{1.0f, 0.0f, 1.0f};  // no grey shade equals it
  const uint32_t w = 160, h = 120;
  const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, w, h);
  std::vector<Image> images;
  for (const MethodInfo& info : kMethods) {
    const Method method = info.method;
    SCOPED_TRACE(methodName(method));
    const RenderParams params{.method = method, .width = w, .height = h, .background = magenta};
    images.push_back(renderer.render(camera, params));
    const Image& image = images.back();
    ASSERT_EQ(image.width, w);
    ASSERT_EQ(image.height, h);
    size_t mismatched = 0;
    for (size_t i = 0; i < ids.size(); ++i) {
      const uint8_t* p = image.rgba.data() + 4 * i;
      const bool background = p[0] == 255 && p[1] == 0 && p[2] == 255;
      mismatched += background != (ids[i] == 0);
    }
    EXPECT_EQ(mismatched, 0u) << "pixels where the method's coverage differs from the ID pass";
    EXPECT_EQ(renderer.render(camera, params).rgba, image.rgba) << "deterministic";
  }
  for (size_t a = 0; a < images.size(); ++a)
    for (size_t b = a + 1; b < images.size(); ++b) {
      size_t differing = 0;
      for (size_t i = 0; i < ids.size(); ++i)
        differing += images[a].rgba[4 * i] != images[b].rgba[4 * i];
      EXPECT_GT(differing, ids.size() / 20) << kMethods[a].name << " vs " << kMethods[b].name;
    }
}

// ------------------------------------------------------------------------------------------------
// [MethodsHillshadeFormula], [MethodsHillshade]

TEST(MethodsHillshadeFormula, GdaldemsValuesOnPlanesAndFrames) {
  const GroundFrame z = groundFrame({0, 0, 1});
  EXPECT_EQ(z.east, glm::vec3(1, 0, 0));
  EXPECT_EQ(z.north, glm::vec3(0, 1, 0));
  const GroundFrame y = groundFrame({0, 1, 0});
  EXPECT_NEAR(glm::distance(y.east, glm::vec3(1, 0, 0)), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::distance(y.north, glm::vec3(0, 0, -1)), 0.0f, 1e-6f);
  const HillshadeParams p;  // azimuth 315, altitude 45
  // Flat ground: sin(45 degrees) for both forms, as gdaldem gives 1 + 254 sin(alt) = 181.
  EXPECT_NEAR(hillshadeValue({0, 0, 1}, z, p, false), std::sqrt(0.5f), 1e-6f);
  EXPECT_NEAR(hillshadeValue({0, 0, 1}, z, p, true), std::sqrt(0.5f), 1e-6f);
  // A slope facing the light (north-west, tilted 45 degrees): fully lit; facing away: 0.
  const glm::vec3 nw = glm::normalize(glm::vec3(-0.5f, 0.5f, std::sqrt(0.5f)));
  EXPECT_NEAR(hillshadeValue(nw, z, p, false), 1.0f, 1e-5f);
  EXPECT_EQ(hillshadeValue(-nw * glm::vec3(1, 1, -1), z, p, false), 0.0f);
  // The multidirectional form on a west-facing slope weighs the 270-degree light alone
  // (w270 = a^2 / (2 a^2) = 1/2 with the 225 and 315 lights at 1/4 each).
  const glm::vec3 w = glm::normalize(glm::vec3(-1, 0, 1));
  const float l225 = glm::dot(w, hillshadeLight(z, 225, 45)),
              l270 = glm::dot(w, hillshadeLight(z, 270, 45)),
              l315 = glm::dot(w, hillshadeLight(z, 315, 45));
  EXPECT_NEAR(hillshadeValue(w, z, p, true), 0.25f * l225 + 0.5f * l270 + 0.25f * l315, 1e-6f);
}

TEST(MethodsHillshade, TopDownImageOfAHeightFieldIsTheFormulaOnItsGrid) {
  // Issue 26: a height field seen straight down through an orthographic camera, against the
  // hillshade formula evaluated in code with the surface's own normal at each pixel's ground
  // point: mean |difference| at most 2/255, for both forms and two lights.
  const auto height = [](float x, float y) {
    return 0.2f * std::sin(2.5f * x + 0.3f) * std::cos(1.7f * y) + 0.05f * std::sin(6.0f * y);
  };
  const auto normal = [](float x, float y) {
    const float dx = 0.2f * 2.5f * std::cos(2.5f * x + 0.3f) * std::cos(1.7f * y);
    const float dy = -0.2f * 1.7f * std::sin(2.5f * x + 0.3f) * std::sin(1.7f * y) +
                     0.05f * 6.0f * std::cos(6.0f * y);
    return glm::normalize(glm::vec3(-dx, -dy, 1.0f));
  };
  const Mesh mesh = heightGrid(128, height);
  const Bake bake = bakeOf(mesh);
  Renderer renderer(methodsContext());
  renderer.upload(bake);
  const uint32_t side = 200;
  CameraPose pose = orbitPose(
      bake.sphere,
      {.elevation_deg = 90.0f, .distance = 3.0f, .projection = Projection::kOrthographic});
  pose.ortho_height = 2.0f;  // the grid's [-1, 1] square fills the image
  pose.target = glm::vec3(0.0f, 0.0f, bake.sphere.center.z);
  pose.eye = pose.target + glm::vec3(0.0f, 0.0f, 3.0f);
  const Camera camera = makeCamera(pose, bake.sphere);
  EXPECT_NEAR(glm::distance(camera.pose.up, glm::vec3(0, 1, 0)), 0.0f, 1e-6f) << "north up";
  const GroundFrame frame = groundFrame(bake.params.up);
  for (bool multi : {false, true}) {
    for (float azimuth : {315.0f, 100.0f}) {
      SCOPED_TRACE(std::string(multi ? "multi" : "single") + " at " + std::to_string(azimuth));
      RenderParams params{.method = multi ? Method::kHillshadeMulti : Method::kHillshade,
                          .width = side,
                          .height = side};
      params.hillshade.azimuth_deg = azimuth;
      const Image image = renderer.render(camera, params);
      double sum = 0.0;
      uint32_t count = 0;
      for (uint32_t py = 1; py + 1 < side; ++py) {
        for (uint32_t px = 1; px + 1 < side; ++px) {
          // Pixel centres to the ground: x right, y (north) up.
          const float x = -1.0f + 2.0f * (float(px) + 0.5f) / float(side);
          const float y = 1.0f - 2.0f * (float(py) + 0.5f) / float(side);
          const float want = hillshadeValue(normal(x, y), frame, params.hillshade, multi);
          sum += std::abs(double(image.pixel(px, py)[1]) / 255.0 - double(want));
          ++count;
        }
      }
      const double mean = sum / count;
      std::printf("[ hillshade ] %s azimuth %.0f: mean |image - formula| %.2f/255\n",
                  multi ? "multi" : "single", double(azimuth), 255.0 * mean);
      EXPECT_LE(mean, 2.0 / 255.0);
    }
  }
}

}  // namespace
}  // namespace aer::methods_test
