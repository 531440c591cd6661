// GPU passes of Exaggerated Shading and Radiance Scaling (SPEC §6; definitions in
// include/aer/baselines.hpp, shaders under src/gl/shaders).
//
// Exaggerated Shading is shaded per vertex (exaggerated.vert.glsl), as its CPU reference
// exaggeratedShade and the ES paper's implementation are, and interpolated: the b + 1 normal fields
// are read from one storage buffer by gl_VertexID, so any number of scales fits (vertex
// attributes would cap b at about 13) and the fragment stage is one multiply, cheaper than
// Lambert's. The light is recomputed from the camera every frame.
//
// Radiance Scaling is two passes: the mesh into an RGBA16F buffer (g_x, g_y, d, δ) with its own
// depth buffer, then one full-viewport triangle into the target that reads it with texelFetch.
// Half floats: 1.9x Lambert's frame time against 2.1x with RGBA32F on llvmpipe (1024x1024, the
// 161k terrain); δ keeps 11 bits (Lambert to within 1/255 at enhancement 0), d is measured from
// the sphere centre so that its steps stay near 1e-4 of the model's diameter at any distance.
#include "baseline_passes.hpp"

#include <algorithm>
#include <array>
#include <glm/gtc/type_ptr.hpp>
#include <glm/vec4.hpp>
#include <stdexcept>
#include <string>

#include "aer/error.hpp"
#include "draw_triangles.hpp"

namespace aer::gl {

namespace {
constexpr uint32_t kMaxFields = kMaxExaggeratedScales + 1;  // u_scale_weight[ES_MAX_FIELDS]
}

BaselinePasses::~BaselinePasses() {
  releaseMesh();
  if (rs_framebuffer_ != 0) glDeleteFramebuffers(1, &rs_framebuffer_);
  if (rs_texture_ != 0) glDeleteTextures(1, &rs_texture_);
  if (rs_depth_ != 0) glDeleteRenderbuffers(1, &rs_depth_);
  if (empty_vao_ != 0) glDeleteVertexArrays(1, &empty_vao_);
}

void BaselinePasses::releaseMesh() {
  if (es_buffer_ != 0) glDeleteBuffers(1, &es_buffer_);
  es_buffer_ = 0;
  es_info_ = SmoothedNormals{};
}

void BaselinePasses::setSmoothedNormals(const SmoothedNormals& normals, uint32_t vertex_count) {
  if (normals.vertex_count != vertex_count) {
    throw std::invalid_argument("smoothed normals are for " + std::to_string(normals.vertex_count) +
                                " vertices, the uploaded mesh has " + std::to_string(vertex_count));
  }
  if (normals.scales > kMaxExaggeratedScales) {
    throw Error("the renderer's Exaggerated Shading takes at most " +
                std::to_string(kMaxExaggeratedScales) + " scales (got " +
                std::to_string(normals.scales) + ")");
  }
  const size_t floats = size_t(normals.fieldCount()) * vertex_count * 3;
  if (normals.normals.size() != floats || normals.sigma.size() != normals.fieldCount()) {
    throw std::invalid_argument(
        "smoothed normals are inconsistent: " + std::to_string(normals.normals.size()) +
        " floats for " + std::to_string(normals.fieldCount()) + " fields");
  }
  releaseMesh();
  while (glGetError() != GL_NO_ERROR) {
  }
  glCreateBuffers(1, &es_buffer_);
  glNamedBufferStorage(es_buffer_, GLsizeiptr(std::max<size_t>(1, floats) * sizeof(float)),
                       floats > 0 ? normals.normals.data() : nullptr, 0);
  if (glGetError() == GL_OUT_OF_MEMORY) {
    releaseMesh();
    throw Error("out of GPU memory for the smoothed normals (" + std::to_string(floats * 4) +
                " bytes)");
  }
  es_info_.vertex_count = normals.vertex_count;
  es_info_.scales = normals.scales;
  es_info_.median_edge = normals.median_edge;
  es_info_.sigma = normals.sigma;
}

void BaselinePasses::buildExaggerated() {
  if (es_.id() != 0) return;
  es_ = Program("exaggerated.vert.glsl", "exaggerated.frag.glsl",
                "#define ES_MAX_FIELDS " + std::to_string(kMaxFields) + "\n");
  es_u_ = {es_.uniform("u_view_projection"), es_.uniform("u_light"),
           es_.uniform("u_contrast"),        es_.uniform("u_scales"),
           es_.uniform("u_vertex_count"),    es_.uniform("u_scale_weight"),
           es_.uniform("u_albedo")};
}

void BaselinePasses::drawExaggerated(const MeshDraw& mesh, const Camera& camera,
                                     const glm::mat4& view_projection, const RenderParams& params) {
  if (es_buffer_ == 0) {
    throw Error(
        "method exaggerated needs its smoothed normals: call prepareMethod (or "
        "Renderer::uploadSmoothedNormals) after upload");
  }
  buildExaggerated();
  const std::vector<float> weights = exaggeratedScaleWeights(es_info_, params.exaggerated);
  std::array<float, kMaxFields> k{};
  std::copy(weights.begin(), weights.end(), k.begin());
  const glm::vec3 light = exaggeratedLight(camera.pose, params.exaggerated.light_angle_deg);
  glUseProgram(es_.id());
  glUniformMatrix4fv(es_u_.view_projection, 1, GL_FALSE, glm::value_ptr(view_projection));
  glUniform3fv(es_u_.light, 1, glm::value_ptr(light));
  glUniform1f(es_u_.contrast, params.exaggerated.contrast);
  glUniform1i(es_u_.scales, GLint(es_info_.scales));
  glUniform1i(es_u_.vertex_count, GLint(mesh.vertex_count));
  glUniform1fv(es_u_.scale_weight, GLsizei(kMaxFields), k.data());
  glUniform3fv(es_u_.albedo, 1, glm::value_ptr(params.albedo));
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, es_buffer_);
  glBindVertexArray(mesh.vao);
  drawTriangles(size_t(mesh.index_count));
  glBindVertexArray(0);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, 0);
  glUseProgram(0);
}

void BaselinePasses::buildRadianceScaling() {
  if (rs_.id() != 0) return;
  rs_buffers_ = Program("mesh.vert.glsl", "rs_buffers.frag.glsl");
  rsb_u_ = {rs_buffers_.uniform("u_view_projection"),
            rs_buffers_.uniform("u_eye"),
            rs_buffers_.uniform("u_view"),
            rs_buffers_.uniform("u_inv_diameter"),
            rs_buffers_.uniform("u_centre_depth"),
            rs_buffers_.uniform("u_foreshortening")};
  rs_ = Program("fullscreen.vert.glsl", "radiance_scaling.frag.glsl");
  rs_u_ = {rs_.uniform("u_buffer"),    rs_.uniform("u_step"),  rs_.uniform("u_enhancement"),
           rs_.uniform("u_sign"),      rs_.uniform("u_alpha"), rs_.uniform("u_albedo"),
           rs_.uniform("u_background")};
  glCreateVertexArrays(1, &empty_vao_);
}

void BaselinePasses::ensureBuffer(uint32_t width, uint32_t height) {
  if (rs_framebuffer_ != 0 && width == rs_width_ && height == rs_height_) return;
  if (rs_framebuffer_ != 0) glDeleteFramebuffers(1, &rs_framebuffer_);
  if (rs_texture_ != 0) glDeleteTextures(1, &rs_texture_);
  if (rs_depth_ != 0) glDeleteRenderbuffers(1, &rs_depth_);
  rs_framebuffer_ = rs_texture_ = rs_depth_ = 0;
  rs_width_ = rs_height_ = 0;
  while (glGetError() != GL_NO_ERROR) {
  }
  glCreateTextures(GL_TEXTURE_2D, 1, &rs_texture_);
  glTextureStorage2D(rs_texture_, 1, GL_RGBA16F, GLsizei(width), GLsizei(height));
  glTextureParameteri(rs_texture_, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(rs_texture_, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glCreateRenderbuffers(1, &rs_depth_);
  glNamedRenderbufferStorage(rs_depth_, GL_DEPTH_COMPONENT24, GLsizei(width), GLsizei(height));
  glCreateFramebuffers(1, &rs_framebuffer_);
  glNamedFramebufferTexture(rs_framebuffer_, GL_COLOR_ATTACHMENT0, rs_texture_, 0);
  glNamedFramebufferRenderbuffer(rs_framebuffer_, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rs_depth_);
  const GLenum status = glCheckNamedFramebufferStatus(rs_framebuffer_, GL_FRAMEBUFFER);
  const bool oom = glGetError() == GL_OUT_OF_MEMORY;
  if (oom || status != GL_FRAMEBUFFER_COMPLETE) {
    glDeleteFramebuffers(1, &rs_framebuffer_);
    glDeleteTextures(1, &rs_texture_);
    glDeleteRenderbuffers(1, &rs_depth_);
    rs_framebuffer_ = rs_texture_ = rs_depth_ = 0;
    throw Error(std::string(oom ? "out of GPU memory for" : "the OpenGL driver cannot render to") +
                " Radiance Scaling's " + std::to_string(width) + "x" + std::to_string(height) +
                " RGBA16F buffer");
  }
  rs_width_ = width;
  rs_height_ = height;
}

void BaselinePasses::drawRadianceScaling(GLuint framebuffer, uint32_t width, uint32_t height,
                                         const MeshDraw& mesh, const Camera& camera,
                                         const glm::mat4& view_projection,
                                         const RenderParams& params, uint32_t step) {
  buildRadianceScaling();
  ensureBuffer(width, height);
  const RadianceScalingParams& rs = params.radiance_scaling;

  // Pass 1: (g_x, g_y, d, δ) of the mesh.
  glBindFramebuffer(GL_FRAMEBUFFER, rs_framebuffer_);
  glViewport(0, 0, GLsizei(width), GLsizei(height));
  const float clear[4] = {0.0f, 0.0f, 1000.0f, -1.0f};
  glClearNamedFramebufferfv(rs_framebuffer_, GL_COLOR, 0, clear);
  const float depth_one = 1.0f;
  glClearNamedFramebufferfv(rs_framebuffer_, GL_DEPTH, 0, &depth_one);
  const glm::mat4 view = camera.view();
  const float diameter = 2.0f * mesh.sphere.radius;
  glUseProgram(rs_buffers_.id());
  glUniformMatrix4fv(rsb_u_.view_projection, 1, GL_FALSE, glm::value_ptr(view_projection));
  glUniform4fv(rsb_u_.eye, 1, glm::value_ptr(camera.eyeHomogeneous()));
  glUniformMatrix4fv(rsb_u_.view, 1, GL_FALSE, glm::value_ptr(view));
  glUniform1f(rsb_u_.inv_diameter, diameter > 0.0f ? 1.0f / diameter : 1.0f);
  glUniform1f(rsb_u_.centre_depth, -(view * glm::vec4(mesh.sphere.center, 1.0f)).z);
  glUniform1f(rsb_u_.foreshortening, rs.foreshortening);
  glBindVertexArray(mesh.vao);
  drawTriangles(size_t(mesh.index_count));

  // Pass 2: curvature, scaling, into the target (every pixel written).
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  glViewport(0, 0, GLsizei(width), GLsizei(height));
  glDisable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  glUseProgram(rs_.id());
  glBindTextureUnit(0, rs_texture_);
  glUniform1i(rs_u_.buffer, 0);
  glUniform1i(rs_u_.step, GLint(std::max<uint32_t>(1, step)));
  glUniform1f(rs_u_.enhancement, rs.enhancement);
  glUniform1f(rs_u_.sign, rs.invert ? -1.0f : 1.0f);
  glUniform1f(rs_u_.alpha, rs.alpha);
  glUniform3fv(rs_u_.albedo, 1, glm::value_ptr(params.albedo));
  glUniform3fv(rs_u_.background, 1, glm::value_ptr(params.background));
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glBindTextureUnit(0, 0);
  glUseProgram(0);
  glDepthMask(GL_TRUE);
  glEnable(GL_DEPTH_TEST);
}

}  // namespace aer::gl
