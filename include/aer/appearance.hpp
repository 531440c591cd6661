#pragma once
// A mesh's own colours (SPEC §11): per-corner colours, texture coordinates and base-colour
// textures, as the readers found them. Everything is 8-bit sRGB-encoded, as the files store it;
// nothing here is shading. Per corner (3 per face, in the order of Mesh::indices) rather than per
// vertex, so that the weld by position (SPEC §1), which the hierarchy and the bake need, keeps
// what the file split: a texture seam's two UVs, a PLY vertex's colour where two vertices of the
// file share a position, a face colour. Drawing splits vertices where corners differ (the
// renderer's albedo pass); the bake never sees any of it.
// Errors (error.hpp): validate() throws aer::Error naming the first broken invariant.
#include <cstdint>
#include <string>
#include <vector>

namespace aer {

// glTF's sampler wrap modes (OBJ and PLY textures repeat).
enum class TextureWrap : uint8_t { kRepeat = 0, kClampToEdge = 1, kMirroredRepeat = 2 };

struct Texture {
  std::string name;  // where it came from: the file's path as the model names it, or "embedded #k"
  uint32_t width = 0, height = 0;  // > 0
  std::vector<uint8_t> rgba;       // 4 * width * height, rows top first, sRGB-encoded
  // The image as the model stored it (PNG or JPEG bytes), kept so that an export carries it
  // unchanged (issue 28: compressed images kept as they are); empty when it had to be decoded
  // from another format, and then exports encode rgba as PNG.
  std::vector<uint8_t> encoded;
  std::string mime;  // "image/png" or "image/jpeg" with encoded; "" without
  TextureWrap wrap_s = TextureWrap::kRepeat, wrap_t = TextureWrap::kRepeat;
};

inline constexpr uint16_t kNoTexture = 0xFFFF;
// The most textures one mesh may use (face_texture is 16-bit; kNoTexture is reserved).
inline constexpr size_t kMaxTextures = 4096;

// Invariants, checked by validate(face_count):
//   corner_colors is empty or has 12 * faces bytes (RGBA per corner);
//   corner_uvs is empty or has 6 * faces floats, all finite; (u, v) with v = 0 at the image's top
//     row (glTF's convention; readers of OBJ flip theirs);
//   face_texture is empty or has one entry per face, each kNoTexture or < textures.size();
//     it is non-empty only with corner_uvs;
//   every texture has width, height > 0 and 4 * width * height bytes.
// A face with a texture shows texture(uv) times its corners' colour (white without colours): the
// colour carries the material's constant factor (glTF baseColorFactor, MTL Kd) and any vertex
// colours, multiplied on load.
struct Appearance {
  std::vector<uint8_t> corner_colors;
  std::vector<float> corner_uvs;
  std::vector<uint16_t> face_texture;
  std::vector<Texture> textures;

  bool empty() const { return corner_colors.empty() && face_texture.empty(); }
  bool textured() const { return !face_texture.empty(); }
  // Bytes held: colours, UVs, face texture ids, and each texture's pixels and encoded bytes.
  size_t bytes() const;
  void validate(uint32_t face_count) const;
};

// The mesh's vertices split where the corners of one vertex differ in colour or texture
// coordinate (texture seams), for drawing (the renderer's albedo pass, aer export's glTF): one
// draw vertex per distinct (vertex, colour, uv) among the corners, in order of first use, and the
// faces grouped by texture (file order within a group; faces without a texture last).
struct DrawSplit {
  std::vector<uint32_t> source;   // draw vertex -> mesh vertex
  std::vector<uint8_t> colors;    // RGBA per draw vertex (white where the mesh has no colours)
  std::vector<float> uvs;         // 2 per draw vertex, or empty when the mesh has no texture
  std::vector<uint32_t> indices;  // 3 per face, draw vertices, faces in group order
  struct Group {
    size_t first_face = 0, faces = 0;  // a run of the indices' faces
    uint16_t texture = kNoTexture;
  };
  std::vector<Group> groups;  // non-empty groups only
};
struct Mesh;
// Throws aer::Error when the draw vertices would overflow 32-bit ids. mesh: valid.
DrawSplit splitForDrawing(const Mesh& mesh);

// A per-vertex array (components values a vertex) taken over other vertices, each the vertex
// source[d] names: DrawSplit::source's draw vertices, a renderer's duplicated ones.
template <typename T>
std::vector<T> gatherVertices(const std::vector<T>& values, size_t components,
                              const std::vector<uint32_t>& source) {
  std::vector<T> out(components * source.size());
  for (size_t d = 0; d < source.size(); ++d)
    for (size_t k = 0; k < components; ++k)
      out[components * d + k] = values[components * size_t(source[d]) + k];
  return out;
}

// The surface colour a texture shows at (u, v) (Appearance's convention), bilinear between texel
// centres with the texture's wrap modes, RGB in [0, 255] as floats. texture: valid.
void sampleTexture(const Texture& texture, float u, float v, float rgb[3]);

// One sRGB-encoded RGB colour per face (the mean over its corners of colour times texture) or,
// per_vertex, per vertex (the mean over the vertex's corners): what a viewer that shows one colour
// per face or per vertex (a PLY's colours, aer export -o shaded.ply) can carry of the appearance.
// White where the mesh has no appearance; a vertex no face uses is white.
std::vector<uint8_t> appearanceColours(const Mesh& mesh, bool per_vertex);

}  // namespace aer
