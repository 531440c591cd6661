#pragma once
// Internal to aer_gl: SPEC §11's albedo pass, and the split vertices and textures of a coloured
// mesh. After Exaggerated Shading, Radiance Scaling or the paper style's aer has drawn its grey
// frame, the mesh is drawn again with its own colours (corner colours, base-colour textures) and
// the framebuffer's colour multiplied by them (blend DST_COLOR, ZERO; depth LEQUAL against the
// frame's depth, a polygon offset toward the camera so that the two passes' depths need not
// agree to the bit). Lambert, the hillshades and the adaptive aer multiply in their own pass over
// the same split vertices and textures (renderer.cpp). Vertices are split where the corners of
// one mesh vertex differ in colour or texture coordinate (texture seams, splitForDrawing); the
// bake and the grey passes keep the welded mesh.
#include <epoxy/gl.h>

#include <cstdint>
#include <functional>
#include <glm/mat4x4.hpp>
#include <span>
#include <vector>

#include "aer/mesh.hpp"
#include "gl_program.hpp"

namespace aer::gl {

class AlbedoPass {
 public:
  AlbedoPass() = default;
  ~AlbedoPass();  // the context must be current
  AlbedoPass(const AlbedoPass&) = delete;
  AlbedoPass& operator=(const AlbedoPass&) = delete;

  // Uploads the mesh's appearance (nothing when it is empty), replacing any before. Throws
  // aer::Error when a texture exceeds the GPU's size limit or the GPU is out of memory.
  // With view_floor (the adaptive style's, weights.hpp viewFloorFaces: given the split's faces as
  // mesh vertex ids, 3 a face, 1 for each face drawn with the floor), each group's faces go
  // without the floor first, then the others, for drawGroups' two programs.
  using ViewFloor = std::function<std::vector<uint8_t>(std::span<const uint32_t>)>;
  void upload(const Mesh& mesh, const ViewFloor& view_floor = {});
  void release();
  bool present() const { return vao_ != 0; }
  // Multiplies the bound framebuffer's colour by the albedo where the mesh is seen. With
  // depth_prepass the frame's depth buffer holds nothing of the mesh (Radiance Scaling's last
  // pass is a full-screen one): the mesh's depth is drawn first.
  void draw(const glm::mat4& view_projection, bool depth_prepass);

  // For the methods that multiply by the albedo in their own pass (renderer.cpp): the split's
  // draw vertex -> mesh vertex, its buffers (positions: 3 floats, colours: RGBA8, uvs: 2 floats
  // or 0 without a texture, indices in group order), and the groups' draws.
  const std::vector<uint32_t>& source() const { return source_; }
  GLuint positionBuffer() const { return positions_; }
  GLuint colourBuffer() const { return colors_; }
  GLuint uvBuffer() const { return uvs_; }
  GLuint indexBuffer() const { return indices_; }
  // Draws the bound VAO's triangles group by group, each with its texture on unit 0 and
  // u_textured (a uniform location of the bound program, -1 when unused) set.
  void drawGroups(GLint u_textured) const;
  // The same with two programs (uniforms set): in each group the faces without the view floor
  // with `plain`, then the others with `floor` (all with `floor` unless upload had view_floor).
  struct GroupProgram {
    GLuint program = 0;
    GLint u_textured = -1;
  };
  void drawGroups(GroupProgram plain, GroupProgram floor) const;

 private:
  void build();

  Program program_;
  GLint u_view_projection_ = -1, u_texture_ = -1, u_textured_ = -1;
  GLuint vao_ = 0, positions_ = 0, colors_ = 0, uvs_ = 0, indices_ = 0;
  std::vector<GLuint> textures_;
  // Faces grouped by texture: group g draws counts_[g] indices from firsts_[g] with
  // textures_[group_texture_[g]] (or none when it is kNoTexture).
  std::vector<GLsizei> counts_;
  std::vector<GLsizei> plain_counts_;  // of counts_[g], the indices drawn without the view floor
  std::vector<size_t> firsts_;
  std::vector<uint16_t> group_texture_;
  std::vector<uint32_t> source_;
};

}  // namespace aer::gl
