// The renderer's debug views for the viewer (Renderer::setFaceColors, drawFaceColorsTo), headless.
//
// Suite: RenderFaceColors. Each face's colour is checked at pixels where the ID pass shows that
// face in a 3x3 neighbourhood; with shade_mix 1 and white faces the image is Lambert's.
#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/image.hpp"
#include "aer/render.hpp"
#include "aer/render_target.hpp"
#include "test_meshes.hpp"

namespace aer::render_face_colors_test {
namespace {

GlContext& context() {
  static std::unique_ptr<GlContext> c = createHeadlessContext();
  return *c;
}

// A colour + depth framebuffer of its own, read back rows top first.
struct Fbo {
  gl::RenderTarget target;  // the renderer's own kind of target
  GLuint fb = 0;
  uint32_t w, h;
  Fbo(uint32_t width, uint32_t height) : w(width), h(height) {
    target.ensure(width, height);
    fb = target.framebuffer;
  }
  ~Fbo() { target.release(); }
  std::vector<uint8_t> read() const {
    std::vector<uint8_t> rows(size_t(4) * w * h), out(rows.size());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fb);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, GLsizei(w), GLsizei(h), GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    for (uint32_t y = 0; y < h; ++y)
      std::memcpy(&out[size_t(y) * w * 4], &rows[size_t(h - 1 - y) * w * 4], size_t(w) * 4);
    return out;
  }
};

Mesh bumpy() {
  Mesh m = test::grid(16, 16);
  for (size_t v = 0; v < m.positions.size() / 3; ++v) {
    const float x = m.positions[3 * v], y = m.positions[3 * v + 1];
    m.positions[3 * v + 2] = 0.08f * std::sin(9.0f * x) * std::cos(7.0f * y);
  }
  return m;
}

TEST(RenderFaceColors, EveryFaceShowsItsColourAndShadeMixOneIsLambert) {
  Renderer renderer(context());
  const Bake bake = bakeMesh(bumpy(), BakeParams{});
  renderer.upload(bake);
  const uint32_t faces = bake.mesh.faceCount();
  const Camera camera =
      makeCamera(orbitPose(bake.sphere, {.azimuth_deg = 20, .elevation_deg = 60, .distance = 2.0f}),
                 bake.sphere);
  RenderParams params;
  params.width = 200;
  params.height = 160;
  params.albedo = {1.0f, 0.5f, 1.0f};

  // Colour per face from its id, drawn as it is (shade_mix 0).
  std::vector<uint32_t> colors(faces);
  for (uint32_t f = 0; f < faces; ++f)
    colors[f] = (f * 37u % 251u) | ((f * 91u % 241u) << 8) | ((f * 13u % 233u) << 16);
  renderer.setFaceColors(colors);
  Fbo fbo(params.width, params.height);
  const FrameWeights weights = renderer.drawFaceColorsTo(fbo.fb, camera, params, 0.0f);
  EXPECT_EQ(weights.level_weight.size(), bake.levelCount());
  const std::vector<uint8_t> image = fbo.read();
  const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, params.width, params.height);
  int compared = 0, max_diff = 0;
  for (uint32_t y = 1; y + 1 < params.height; ++y) {
    for (uint32_t x = 1; x + 1 < params.width; ++x) {
      const uint32_t id = ids[size_t(y) * params.width + x];
      bool inside = id != 0;
      for (int dy = -1; dy <= 1 && inside; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (ids[size_t(y + dy) * params.width + (x + dx)] != id) inside = false;
      if (!inside) continue;
      const uint32_t c = colors[id - 1];
      const uint8_t* px = &image[(size_t(y) * params.width + x) * 4];
      for (int k = 0; k < 3; ++k) {
        const int want = int(std::lround(params.albedo[k] * float((c >> (8 * k)) & 0xff)));
        max_diff = std::max(max_diff, std::abs(int(px[k]) - want));
      }
      ++compared;
    }
  }
  EXPECT_GT(compared, 1000);
  EXPECT_LE(max_diff, 1);
  // Background elsewhere.
  EXPECT_EQ(image[0], uint8_t(std::lround(255 * params.background.r)));

  // White faces at shade_mix 1: Lambert's image.
  renderer.setFaceColors(std::vector<uint32_t>(faces, 0xffffffffu));
  renderer.drawFaceColorsTo(fbo.fb, camera, params, 1.0f);
  const std::vector<uint8_t> shaded = fbo.read();
  params.method = Method::kLambert;
  const Image lambert = renderer.render(camera, params);
  int lambert_diff = 0;
  for (size_t i = 0; i < shaded.size(); ++i)
    lambert_diff = std::max(lambert_diff, std::abs(int(shaded[i]) - int(lambert.rgba[i])));
  EXPECT_LE(lambert_diff, 1);
}

TEST(RenderFaceColors, WrongCountThrowsAndUploadDropsThem) {
  Renderer renderer(context());
  const Bake bake = bakeMesh(bumpy(), BakeParams{});
  // Programmer's errors (error.hpp): a call before upload, colours of another mesh.
  EXPECT_THROW(renderer.setFaceColors(std::vector<uint32_t>(bake.mesh.faceCount())),
               std::logic_error);
  renderer.upload(bake);
  EXPECT_THROW(renderer.setFaceColors(std::vector<uint32_t>(bake.mesh.faceCount() + 1)),
               std::invalid_argument);
  const Camera camera = makeCamera(orbitPose(bake.sphere, {}), bake.sphere);
  RenderParams params;
  params.width = params.height = 32;
  Fbo fbo(32, 32);
  EXPECT_THROW(renderer.drawFaceColorsTo(fbo.fb, camera, params, 0.0f),
               std::logic_error);  // none set
  renderer.setFaceColors(std::vector<uint32_t>(bake.mesh.faceCount(), 0xff0000ffu));
  EXPECT_NO_THROW(renderer.drawFaceColorsTo(fbo.fb, camera, params, 0.0f));
  renderer.upload(bake);
  EXPECT_THROW(renderer.drawFaceColorsTo(fbo.fb, camera, params, 0.0f),
               std::logic_error);  // dropped
}

}  // namespace
}  // namespace aer::render_face_colors_test
