// SPEC §11's albedo pass (albedo_pass.hpp).
#include "albedo_pass.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <glm/gtc/type_ptr.hpp>
#include <string>

#include "aer/error.hpp"

namespace aer::gl {

namespace {

GLint glWrap(TextureWrap wrap) {
  switch (wrap) {
    case TextureWrap::kClampToEdge:
      return GL_CLAMP_TO_EDGE;
    case TextureWrap::kMirroredRepeat:
      return GL_MIRRORED_REPEAT;
    case TextureWrap::kRepeat:
      break;
  }
  return GL_REPEAT;
}

}  // namespace

AlbedoPass::~AlbedoPass() {
  release();
}

void AlbedoPass::release() {
  if (vao_ != 0) glDeleteVertexArrays(1, &vao_);
  for (GLuint* b : {&positions_, &colors_, &uvs_, &indices_})
    if (*b != 0) glDeleteBuffers(1, b);
  if (!textures_.empty()) glDeleteTextures(GLsizei(textures_.size()), textures_.data());
  vao_ = positions_ = colors_ = uvs_ = indices_ = 0;
  textures_.clear();
  counts_.clear();
  firsts_.clear();
  group_texture_.clear();
  draw_vertices_ = 0;
}

void AlbedoPass::build() {
  if (program_.id() != 0) return;
  program_ = Program("albedo.vert.glsl", "albedo.frag.glsl");
  u_view_projection_ = program_.uniform("u_view_projection");
  u_texture_ = program_.uniform("u_texture");
  u_textured_ = program_.uniform("u_textured");
}

void AlbedoPass::upload(const Mesh& mesh) {
  release();
  const Appearance& a = mesh.appearance;
  if (a.empty()) return;
  build();
  const uint32_t faces = mesh.faceCount(), vertices = mesh.vertexCount();
  const size_t corners = size_t(3) * faces;
  const bool coloured = !a.corner_colors.empty(), textured = a.textured();

  // Draw vertices: one per distinct (vertex, colour, uv) among the corners; the variants of a
  // vertex are chained from first[v], so a vertex without seams costs one comparison.
  std::vector<uint32_t> first(vertices, kInvalid), next;
  std::vector<uint32_t> source;            // draw vertex -> mesh vertex
  std::vector<uint32_t> colour_of, uv_of;  // draw vertex -> the corner it was made from
  std::vector<uint32_t> corner_vertex(corners);
  auto same = [&](size_t c, uint32_t d) {
    if (coloured &&
        std::memcmp(&a.corner_colors[4 * c], &a.corner_colors[4 * size_t(colour_of[d])], 4) != 0)
      return false;
    if (textured) {
      const float* p = &a.corner_uvs[2 * c];
      const float* q = &a.corner_uvs[2 * size_t(uv_of[d])];
      if (std::bit_cast<uint32_t>(p[0]) != std::bit_cast<uint32_t>(q[0]) ||
          std::bit_cast<uint32_t>(p[1]) != std::bit_cast<uint32_t>(q[1]))
        return false;
    }
    return true;
  };
  for (size_t c = 0; c < corners; ++c) {
    const uint32_t v = mesh.indices[c];
    uint32_t d = first[v];
    while (d != kInvalid && !same(c, d)) d = next[d];
    if (d == kInvalid) {
      d = static_cast<uint32_t>(source.size());
      if (source.size() >= size_t(kInvalid) - 1)
        throw Error("mesh too large to draw its colours (vertex ids overflow)");
      source.push_back(v);
      colour_of.push_back(uint32_t(c));
      uv_of.push_back(uint32_t(c));
      next.push_back(first[v]);
      first[v] = d;
    }
    corner_vertex[c] = d;
  }
  const size_t n = source.size();
  std::vector<float> positions(3 * n), uvs(textured ? 2 * n : 0);
  std::vector<uint8_t> colours(4 * n, 255);
  for (size_t d = 0; d < n; ++d) {
    std::memcpy(&positions[3 * d], &mesh.positions[3 * size_t(source[d])], 3 * sizeof(float));
    if (coloured) std::memcpy(&colours[4 * d], &a.corner_colors[4 * size_t(colour_of[d])], 4);
    if (textured) std::memcpy(&uvs[2 * d], &a.corner_uvs[2 * size_t(uv_of[d])], 2 * sizeof(float));
  }
  // Faces grouped by texture (counting sort, file order within a group); untextured faces last.
  const size_t groups = a.textures.size() + 1;
  auto groupOf = [&](uint32_t f) {
    const uint16_t t = textured ? a.face_texture[f] : kNoTexture;
    return t == kNoTexture ? groups - 1 : size_t(t);
  };
  std::vector<size_t> count(groups + 1, 0);
  for (uint32_t f = 0; f < faces; ++f) ++count[groupOf(f) + 1];
  for (size_t g = 0; g < groups; ++g) count[g + 1] += count[g];
  std::vector<uint32_t> indices(corners);
  std::vector<size_t> at(count.begin(), count.end() - 1);
  for (uint32_t f = 0; f < faces; ++f) {
    const size_t slot = 3 * at[groupOf(f)]++;
    for (int k = 0; k < 3; ++k) indices[slot + k] = corner_vertex[3 * size_t(f) + k];
  }
  for (size_t g = 0; g < groups; ++g) {
    const size_t faces_in = count[g + 1] - count[g];
    if (faces_in == 0) continue;
    counts_.push_back(GLsizei(3 * faces_in));
    firsts_.push_back(3 * count[g]);
    group_texture_.push_back(g + 1 == groups ? kNoTexture : uint16_t(g));
  }

  while (glGetError() != GL_NO_ERROR) {
  }
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  textures_.assign(a.textures.size(), 0);
  for (size_t t = 0; t < a.textures.size(); ++t) {
    const Texture& texture = a.textures[t];
    if (texture.width > uint32_t(max_size) || texture.height > uint32_t(max_size)) {
      release();
      throw Error("texture " + texture.name + " is " + std::to_string(texture.width) + "x" +
                  std::to_string(texture.height) + ", larger than the GPU takes (" +
                  std::to_string(max_size) + ")");
    }
    // Only textures some face uses go up (a material library may list more).
    bool used = false;
    for (size_t g = 0; g < group_texture_.size() && !used; ++g) used = group_texture_[g] == t;
    if (!used) continue;
    const GLsizei levels =
        1 + GLsizei(std::floor(std::log2(double(std::max(texture.width, texture.height)))));
    glCreateTextures(GL_TEXTURE_2D, 1, &textures_[t]);
    glTextureStorage2D(textures_[t], levels, GL_RGBA8, GLsizei(texture.width),
                       GLsizei(texture.height));
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    // Rows top first: row 0 is t = 0, where Appearance's v = 0 lies.
    glTextureSubImage2D(textures_[t], 0, 0, 0, GLsizei(texture.width), GLsizei(texture.height),
                        GL_RGBA, GL_UNSIGNED_BYTE, texture.rgba.data());
    glGenerateTextureMipmap(textures_[t]);
    glTextureParameteri(textures_[t], GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTextureParameteri(textures_[t], GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(textures_[t], GL_TEXTURE_WRAP_S, glWrap(texture.wrap_s));
    glTextureParameteri(textures_[t], GL_TEXTURE_WRAP_T, glWrap(texture.wrap_t));
  }

  glCreateBuffers(1, &positions_);
  glNamedBufferStorage(positions_, GLsizeiptr(positions.size() * sizeof(float)), positions.data(),
                       0);
  glCreateBuffers(1, &colors_);
  glNamedBufferStorage(colors_, GLsizeiptr(colours.size()), colours.data(), 0);
  glCreateBuffers(1, &indices_);
  glNamedBufferStorage(indices_, GLsizeiptr(indices.size() * sizeof(uint32_t)), indices.data(), 0);
  glCreateVertexArrays(1, &vao_);
  glVertexArrayVertexBuffer(vao_, 0, positions_, 0, 3 * sizeof(float));
  glVertexArrayAttribFormat(vao_, 0, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(vao_, 0, 0);
  glEnableVertexArrayAttrib(vao_, 0);
  glVertexArrayVertexBuffer(vao_, 1, colors_, 0, 4);
  glVertexArrayAttribFormat(vao_, 1, 4, GL_UNSIGNED_BYTE, GL_TRUE, 0);
  glVertexArrayAttribBinding(vao_, 1, 1);
  glEnableVertexArrayAttrib(vao_, 1);
  if (textured) {
    glCreateBuffers(1, &uvs_);
    glNamedBufferStorage(uvs_, GLsizeiptr(uvs.size() * sizeof(float)), uvs.data(), 0);
    glVertexArrayVertexBuffer(vao_, 2, uvs_, 0, 2 * sizeof(float));
    glVertexArrayAttribFormat(vao_, 2, 2, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao_, 2, 2);
    glEnableVertexArrayAttrib(vao_, 2);
  }  // else attribute 2 is disabled: the current value (0, 0), never sampled
  glVertexArrayElementBuffer(vao_, indices_);
  draw_vertices_ = static_cast<uint32_t>(n);
  if (glGetError() == GL_OUT_OF_MEMORY) {
    release();
    throw Error("out of GPU memory uploading the colours of a mesh of " + std::to_string(faces) +
                " faces");
  }
}

void AlbedoPass::draw(const glm::mat4& view_projection, bool depth_prepass) {
  if (vao_ == 0) return;
  glUseProgram(program_.id());
  glUniformMatrix4fv(u_view_projection_, 1, GL_FALSE, glm::value_ptr(view_projection));
  glUniform1i(u_texture_, 0);
  glBindVertexArray(vao_);
  glEnable(GL_DEPTH_TEST);
  if (depth_prepass) {
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LESS);
    glUniform1i(u_textured_, 0);
    glDrawElements(GL_TRIANGLES,
                   GLsizei(firsts_.empty() ? 0 : firsts_.back() + size_t(counts_.back())),
                   GL_UNSIGNED_INT, nullptr);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  }
  glDepthMask(GL_FALSE);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(0.0f, -2.0f);
  glEnable(GL_BLEND);
  glBlendFunc(GL_DST_COLOR, GL_ZERO);
  for (size_t g = 0; g < counts_.size(); ++g) {
    const uint16_t t = group_texture_[g];
    const bool textured = t != kNoTexture && textures_[t] != 0;
    glUniform1i(u_textured_, textured ? 1 : 0);
    if (textured) glBindTextureUnit(0, textures_[t]);
    glDrawElements(GL_TRIANGLES, counts_[g], GL_UNSIGNED_INT,
                   reinterpret_cast<const void*>(firsts_[g] * sizeof(uint32_t)));
  }
  glDisable(GL_BLEND);
  glDisable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(0.0f, 0.0f);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glBindTextureUnit(0, 0);
  glBindVertexArray(0);
  glUseProgram(0);
}

}  // namespace aer::gl
