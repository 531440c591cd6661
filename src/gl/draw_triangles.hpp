#pragma once
// Internal to aer_gl: every draw of a mesh's triangles goes through drawTriangles.
#include <epoxy/gl.h>

#include <cstddef>
#include <cstdint>

namespace aer::gl {

// Draws index_count indices (a multiple of 3) of the bound VAO's GL_UNSIGNED_INT element buffer,
// from index first_index, as GL_TRIANGLES, with the current program and state.
// On a CPU rasteriser (llvmpipe, softpipe: GL_RENDERER) a large draw goes in up to
// kDrawPieces pieces of at least kMinPieceTriangles triangles, with a glFlush after each but the
// last. llvmpipe shades the vertices and bins the triangles on the calling thread and rasterises
// a scene on its worker threads only once the scene is flushed: drawn whole, the workers wait
// while the caller shades, then the caller while they rasterise; in pieces the two overlap
// (docs/benchmarks.md, "Draws in pieces"). The same triangles in the same order, so the same
// pixels. On other drivers one draw call, as before.
// Not for a program that reads gl_PrimitiveID: each piece starts it at 0 again.
inline constexpr size_t kDrawPieces = 32;
inline constexpr size_t kMinPieceTriangles = 4096;
void drawTriangles(size_t index_count, size_t first_index = 0);
// The pieces drawTriangles draws `triangles` in with the current context: 1 .. kDrawPieces.
size_t drawPieces(size_t triangles);

// For the adaptive style's two programs (weights.hpp viewFloorFaces): copies faces
// [first_face, end_face) of `triangles` (3 vertex ids a face) to `out` (3 * (end_face -
// first_face) ids), those whose view_floor is 0 first, then the others, each kind in its order;
// returns how many faces had 0.
size_t orderByViewFloor(const uint32_t* triangles, const uint8_t* view_floor, size_t first_face,
                        size_t end_face, uint32_t* out);

}  // namespace aer::gl
