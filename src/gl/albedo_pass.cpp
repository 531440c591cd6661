// SPEC §11's albedo pass (albedo_pass.hpp).
#include "albedo_pass.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <glm/gtc/type_ptr.hpp>
#include <string>

#include "aer/error.hpp"
#include "draw_triangles.hpp"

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
  plain_counts_.clear();
  firsts_.clear();
  group_texture_.clear();
  source_.clear();
}

void AlbedoPass::build() {
  if (program_.id() != 0) return;
  program_ = Program("albedo.vert.glsl", "albedo.frag.glsl");
  u_view_projection_ = program_.uniform("u_view_projection");
  u_texture_ = program_.uniform("u_texture");
  u_textured_ = program_.uniform("u_textured");
}

void AlbedoPass::upload(const Mesh& mesh, const ViewFloor& view_floor) {
  release();
  const Appearance& a = mesh.appearance;
  if (a.empty()) return;
  build();
  const uint32_t faces = mesh.faceCount();
  const bool textured = a.textured();

  const DrawSplit split = splitForDrawing(mesh);
  const std::vector<float> positions = gatherVertices(mesh.positions, 3, split.source);
  for (const DrawSplit::Group& g : split.groups) {
    counts_.push_back(GLsizei(3 * g.faces));
    firsts_.push_back(3 * g.first_face);
    group_texture_.push_back(g.texture);
  }
  const std::vector<uint8_t>& colours = split.colors;
  const std::vector<float>& uvs = split.uvs;
  std::vector<uint32_t> indices = split.indices;
  plain_counts_.assign(counts_.size(), 0);
  if (view_floor) {
    std::vector<uint32_t> triangles(indices.size());
    for (size_t i = 0; i < indices.size(); ++i) triangles[i] = split.source[indices[i]];
    const std::vector<uint8_t> floor = view_floor(triangles);
    for (size_t g = 0; g < counts_.size(); ++g) {
      const size_t first = firsts_[g] / 3, end = first + size_t(counts_[g]) / 3;
      plain_counts_[g] = GLsizei(3 * orderByViewFloor(split.indices.data(), floor.data(), first,
                                                      end, &indices[3 * first]));
    }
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
  glVertexArrayVertexBuffer(vao_, 5, colors_, 0, 4);
  glVertexArrayAttribFormat(vao_, 5, 4, GL_UNSIGNED_BYTE, GL_TRUE, 0);
  glVertexArrayAttribBinding(vao_, 5, 5);
  glEnableVertexArrayAttrib(vao_, 5);
  if (textured) {
    glCreateBuffers(1, &uvs_);
    glNamedBufferStorage(uvs_, GLsizeiptr(uvs.size() * sizeof(float)), uvs.data(), 0);
    glVertexArrayVertexBuffer(vao_, 6, uvs_, 0, 2 * sizeof(float));
    glVertexArrayAttribFormat(vao_, 6, 2, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao_, 6, 6);
    glEnableVertexArrayAttrib(vao_, 6);
  }  // else attribute 6 is disabled: the current value (0, 0), never sampled
  glVertexArrayElementBuffer(vao_, indices_);
  source_ = split.source;
  if (glGetError() == GL_OUT_OF_MEMORY) {
    release();
    throw Error("out of GPU memory uploading the colours of a mesh of " + std::to_string(faces) +
                " faces");
  }
}

void AlbedoPass::drawGroups(GLint u_textured) const {
  for (size_t g = 0; g < counts_.size(); ++g) {
    const uint16_t t = group_texture_[g];
    const bool textured = t != kNoTexture && textures_[t] != 0;
    glUniform1i(u_textured, textured ? 1 : 0);
    glBindTextureUnit(0, textured ? textures_[t] : 0);
    drawTriangles(size_t(counts_[g]), size_t(firsts_[g]));
  }
  glBindTextureUnit(0, 0);
}

void AlbedoPass::drawGroups(GroupProgram plain, GroupProgram floor) const {
  for (size_t g = 0; g < counts_.size(); ++g) {
    const uint16_t t = group_texture_[g];
    const bool textured = t != kNoTexture && textures_[t] != 0;
    glBindTextureUnit(0, textured ? textures_[t] : 0);
    const size_t split = size_t(plain_counts_[g]);
    const size_t ranges[2][2] = {{firsts_[g], split}, {firsts_[g] + split, counts_[g] - split}};
    for (int k = 0; k < 2; ++k) {
      if (ranges[k][1] == 0) continue;
      const GroupProgram& p = k == 0 ? plain : floor;
      glUseProgram(p.program);
      glUniform1i(p.u_textured, textured ? 1 : 0);
      drawTriangles(ranges[k][1], ranges[k][0]);
    }
  }
  glBindTextureUnit(0, 0);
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
    drawTriangles(firsts_.empty() ? 0 : size_t(firsts_.back()) + size_t(counts_.back()));
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  }
  glDepthMask(GL_FALSE);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(0.0f, -2.0f);
  glEnable(GL_BLEND);
  glBlendFunc(GL_DST_COLOR, GL_ZERO);
  drawGroups(u_textured_);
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
