#pragma once
// aer's own reader of glTF binaries (.glb), for the files assimp 5.2 cannot read: those that
// require KHR_mesh_quantization or EXT_meshopt_compression (what `aer export -o model.glb` and
// gltfpack write). The triangles of every mesh the default scene instances, node transforms
// applied (mirroring ones with the winding kept), as the other readers (readers.hpp) give them to
// load.cpp's checks and weld. Internal to src/io.
// Errors: aer::Error "<name>: <why>" for anything malformed, out of range or not supported
// (sparse accessors, external buffers, other required extensions); nothing else but bad_alloc.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "aer/appearance.hpp"

namespace aer::io {

struct GltfTriangles {
  std::vector<float> positions;   // xyz per vertex, transformed to the scene's frame
  std::vector<uint32_t> indices;  // three per triangle
  uint64_t polygon_count = 0;     // primitives' faces, of any kind
  uint64_t point_line_count = 0;  // of them points and lines (no surface)
  // SPEC §11, as RawMesh holds them: per vertex (COLOR_0 times the material's baseColorFactor,
  // sRGB-encoded; the base colour texture's TEXCOORD set), per triangle the texture; empty when
  // no primitive has any. Textures that cannot be decoded are warnings.
  std::vector<uint8_t> vertex_colors;
  std::vector<float> vertex_uvs;
  std::vector<uint16_t> face_texture;
  std::vector<Texture> textures;
  std::vector<std::string> warnings;
};

// bytes: the whole .glb.
GltfTriangles readGlb(const std::string& name, std::string_view bytes);

}  // namespace aer::io
