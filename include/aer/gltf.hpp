#pragma once
// aer for the web: a bake as a glTF 2.0 binary (.glb) that any glTF viewer shows as the plain mesh
// and aer's web viewer (web/) draws with aer's shading, and that viewer as one self-contained
// HTML page. No OpenGL here.
//
// What the .glb holds (docs/web.md has the whole layout):
//  - one mesh, one primitive: POSITION, NORMAL (the bake's vertex normals, SPEC §1), indices, a
//    plain material of the albedo;
//  - aer's bake as application-specific vertex attributes: _AER_LEVELS_0 (levels 1-4, one byte
//    each, as UNSIGNED_BYTE normalised VEC4; zero past the last level), _AER_LEVELS_1 (levels 5-8,
//    only with more than four levels), _AER_SMOOTH_NORMAL (smoothVertexNormals, the view light's
//    far-away normal, SPEC §8.4);
//  - in meshes[0].extras.aer: what a frame's weights need (SPEC §8.4's weight parts as accessors,
//    the level areas, mean face area, bounding sphere, modulation mid, weight parameters) and the
//    page's defaults (home orbit or camera, albedo, background).
// Compressed (the default): positions as UNSIGNED_SHORT with the node's translation and uniform
// scale (KHR_mesh_quantization), normals octahedral in 16-bit components of 12 bits, every vertex
// stream and the indices through meshoptimizer's codecs (EXT_meshopt_compression, both required
// extensions). Uncompressed: float positions and normals, 32-bit indices, no extension.
// Only the adaptive style (per-vertex values) travels: the paper style's per-face values would
// need every face's own vertices.
// Errors (error.hpp): aer::Error for a bake of the paper style or of more levels than kMaxLevels,
// and writeWebExport's for its path; std::logic_error when the build lacks the embedded page;
// nothing else but std::bad_alloc.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/weights.hpp"

namespace aer {

struct WebExportParams {
  bool compress = true;  // KHR_mesh_quantization + EXT_meshopt_compression
  WeightParams weights;  // the page's blend (weight curve, view floor, band targets)
  // The page's home view: camera when set, else the orbit (distance 0: framingDistance at the
  // window's aspect, as `aer render` and the viewer do).
  OrbitParams home{.distance = 0.0f};
  std::optional<CameraPose> camera;
  glm::vec3 albedo{1.0f};         // linear RGB in [0, 1]
  glm::vec3 background{0.08f};    // RenderParams' default
  std::string name = "aer mesh";  // the mesh's and the page's name
  // SPEC §11: carry the mesh's own colours and textures (COLOR_0, TEXCOORD_0, one primitive and
  // material per texture, the images as the model stored them); false: grey, as without.
  bool colour = true;
};

// The order a .glb stores the mesh in: indices (3 * faces, in the file's vertex numbering, faces
// in the file's order) and new_vertex (one per vertex of the mesh: its number in the file, a
// permutation).
struct GlbOrder {
  std::vector<uint32_t> indices;
  std::vector<uint32_t> new_vertex;
};

// The whole .glb file. Deterministic: the same bake and params give the same bytes. Uncompressed,
// the mesh keeps its order; compressed, it is stored in its own order or in meshoptimizer's vertex
// cache order (faces; then vertices as the faces first use them), whichever encodes smaller.
// order_out, when given, receives the order used.
std::vector<uint8_t> encodeGlb(const Bake& bake, const WebExportParams& params,
                               GlbOrder* order_out = nullptr);

// Writes the bake for the web atomically (writeFileAtomic), by the path's extension: the .glb of
// encodeGlb, or (.html, .htm) the page of viewerHtml titled "<params.name> - aer". Returns the
// .glb's size in bytes. Throws aer::Error "<path>: <why>" for another extension and for what
// encodeGlb refuses, and as writeFileAtomic does.
size_t writeWebExport(const std::string& path, const Bake& bake, const WebExportParams& params);

// One HTML page holding aer's web viewer (web/src, embedded at build time), meshoptimizer's
// decoder and the .glb (base64). title: the page's title while it loads.
std::string viewerHtml(std::span<const uint8_t> glb, std::string_view title);

// The viewer's JavaScript as the page embeds it (the modules of web/src in dependency order,
// their import lines and export keywords removed), for tests and tools.
std::string viewerScript();

// base64 (RFC 4648, with padding) of bytes.
std::string base64Encode(std::span<const uint8_t> bytes);

}  // namespace aer
