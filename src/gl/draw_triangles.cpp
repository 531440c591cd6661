#include "draw_triangles.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace aer::gl {
namespace {

// Asked of the current context at each draw (a pointer and a short string): a process may hold
// contexts of different drivers, and one glGetString costs nothing beside a draw.
bool cpuRasteriser() {
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return renderer != nullptr && (std::strstr(renderer, "llvmpipe") != nullptr ||
                                 std::strstr(renderer, "softpipe") != nullptr);
}

void drawRange(size_t first_index, size_t count) {
  glDrawElements(GL_TRIANGLES, GLsizei(count), GL_UNSIGNED_INT,
                 reinterpret_cast<const void*>(uintptr_t(first_index) * sizeof(uint32_t)));
}

}  // namespace

size_t drawPieces(size_t triangles) {
  if (triangles < 2 * kMinPieceTriangles || !cpuRasteriser()) return 1;
  return std::min(kDrawPieces, triangles / kMinPieceTriangles);
}

void drawTriangles(size_t index_count, size_t first_index) {
  const size_t triangles = index_count / 3;
  const size_t pieces = drawPieces(triangles);
  if (pieces <= 1) {
    drawRange(first_index, index_count);
    return;
  }
  size_t done = 0;  // triangles drawn
  for (size_t p = 1; p <= pieces; ++p) {
    const size_t next = triangles * p / pieces;
    drawRange(first_index + 3 * done, 3 * (next - done));
    done = next;
    if (p < pieces) glFlush();
  }
}

size_t orderByViewFloor(const uint32_t* triangles, const uint8_t* view_floor, size_t first_face,
                        size_t end_face, uint32_t* out) {
  size_t plain = 0;
  for (uint8_t pass = 0; pass < 2; ++pass)
    for (size_t f = first_face; f < end_face; ++f) {
      if (view_floor[f] != pass) continue;
      std::memcpy(out, triangles + 3 * f, 3 * sizeof(uint32_t));
      out += 3;
      plain += pass == 0;
    }
  return plain;
}

}  // namespace aer::gl
