// Mesh invariants and per-element geometry (SPEC §1).
#include "aer/mesh.hpp"

#include <cmath>
#include <glm/geometric.hpp>
#include <stdexcept>
#include <string>

#include "aer/adjacency.hpp"
#include "aer/error.hpp"

namespace aer {

namespace {
// computeGeometry's per-face and per-vertex passes run on every thread above this many faces.
constexpr uint32_t kParallelGeometryFaces = 131072;
}  // namespace

void Mesh::validate() const {
  if (positions.size() % 3 != 0) throw Error("positions are not a multiple of 3 floats");
  if (indices.size() % 3 != 0) throw Error("indices are not a multiple of 3");
  if (faceCount() == 0) throw Error("mesh has no faces");
  for (size_t i = 0; i < positions.size(); ++i)
    if (!std::isfinite(positions[i]))
      throw Error("vertex " + std::to_string(i / 3) + " has a non-finite coordinate");
  const uint32_t n = vertexCount();
  for (size_t i = 0; i < indices.size(); ++i)
    if (indices[i] >= n)
      throw Error("face " + std::to_string(i / 3) + " has vertex index " +
                  std::to_string(indices[i]) + " out of range (" + std::to_string(n) +
                  " vertices)");
  if (!face_feature.empty() && face_feature.size() != faceCount())
    throw Error("face_feature has " + std::to_string(face_feature.size()) + " entries for " +
                std::to_string(faceCount()) + " faces");
  for (uint8_t f : face_feature)
    if (f > 3) throw Error("face feature value " + std::to_string(f) + " is not in 0..3");
  appearance.validate(faceCount());
  if (grid.present()) {
    const HeightGrid& g = grid;
    const bool fits = g.rows > 0 && std::isfinite(g.x0) && std::isfinite(g.y0) &&
                      std::isfinite(g.step_x) && std::isfinite(g.step_y) && g.step_x != 0.0 &&
                      g.step_y != 0.0 && uint64_t(g.col0) + g.columns <= g.whole_columns &&
                      uint64_t(g.row0) + g.rows <= g.whole_rows &&
                      uint64_t(g.core_x0) + g.core_width <= g.columns &&
                      uint64_t(g.core_y0) + g.core_height <= g.rows &&
                      uint64_t(g.columns) * g.rows <= uint64_t(kInvalid);
    if (!fits) throw Error("the height grid does not fit its raster or its cells");
  }
}

size_t Appearance::bytes() const {
  size_t total = corner_colors.size() + corner_uvs.size() * sizeof(float) +
                 face_texture.size() * sizeof(uint16_t);
  for (const Texture& t : textures) total += t.rgba.size() + t.encoded.size();
  return total;
}

void Appearance::validate(uint32_t face_count) const {
  const size_t corners = size_t(3) * face_count;
  if (!corner_colors.empty() && corner_colors.size() != 4 * corners)
    throw Error("corner colours have " + std::to_string(corner_colors.size()) + " bytes for " +
                std::to_string(face_count) + " faces");
  if (!corner_uvs.empty() && corner_uvs.size() != 2 * corners)
    throw Error("texture coordinates have " + std::to_string(corner_uvs.size()) + " values for " +
                std::to_string(face_count) + " faces");
  for (size_t i = 0; i < corner_uvs.size(); ++i)
    if (!std::isfinite(corner_uvs[i]))
      throw Error("face " + std::to_string(i / 6) + " has a non-finite texture coordinate");
  if (!face_texture.empty()) {
    if (face_texture.size() != face_count)
      throw Error("face textures have " + std::to_string(face_texture.size()) + " entries for " +
                  std::to_string(face_count) + " faces");
    if (corner_uvs.empty()) throw Error("faces have textures but no texture coordinates");
    for (uint16_t t : face_texture)
      if (t != kNoTexture && t >= textures.size())
        throw Error("face texture " + std::to_string(t) + " out of range (" +
                    std::to_string(textures.size()) + " textures)");
  }
  if (textures.size() > kMaxTextures)
    throw Error(std::to_string(textures.size()) + " textures (at most " +
                std::to_string(kMaxTextures) + ")");
  for (const Texture& t : textures)
    if (t.width == 0 || t.height == 0 || t.rgba.size() != size_t(4) * t.width * t.height)
      throw Error("texture " + t.name + " is " + std::to_string(t.width) + "x" +
                  std::to_string(t.height) + " with " + std::to_string(t.rgba.size()) + " bytes");
}

namespace {

// A face's edge cross product, twice its area times its unit normal: the same floats wherever it
// is made (no contraction on the baseline ISA), so the vertex normals may be summed from the mesh
// after the face arrays hold unit normals.
inline glm::vec3 faceCross(const Mesh& mesh, uint32_t f) {
  const uint32_t* t = &mesh.indices[3 * size_t{f}];
  const glm::vec3 p0 = mesh.position(t[0]), p1 = mesh.position(t[1]), p2 = mesh.position(t[2]);
  return glm::cross(p1 - p0, p2 - p0);
}

}  // namespace

Geometry computeFaceGeometry(const Mesh& mesh, const FaceAdjacency& adjacency) {
  const uint32_t face_count = mesh.faceCount();
  const bool parallel = face_count > kParallelGeometryFaces;
  Geometry g;
  g.face_normals.resize(3 * static_cast<size_t>(face_count));
  g.face_areas.resize(face_count);
  g.degenerate.assign(face_count, 0);

  // On every thread: each face's own, so the same floats on any number of threads.
#pragma omp parallel for schedule(static) if (parallel)
  for (uint32_t f = 0; f < face_count; ++f) {
    const glm::vec3 c = faceCross(mesh, f);
    const float len = glm::length(c);
    const bool valid = len > 0.0f && std::isfinite(len);
    g.face_areas[f] = valid ? 0.5f * len : 0.0f;
    g.degenerate[f] = valid ? 0 : 1;
    float* n = &g.face_normals[3 * size_t{f}];
    if (!valid) {
      n[0] = 0.0f, n[1] = 0.0f, n[2] = 1.0f;
      continue;
    }
    const glm::vec3 unit = c / len;
    n[0] = unit.x, n[1] = unit.y, n[2] = unit.z;
  }
  for (uint32_t f = 0; f < face_count; ++f) g.degenerate_count += g.degenerate[f];

  // SPEC §1: a degenerate face takes the normal of an adjacent valid face. Breadth first from
  // the valid faces, so a chain of degenerate faces takes the nearest valid normal.
  if (g.degenerate_count > 0) {
    std::vector<uint32_t> queue;
    std::vector<uint8_t> resolved(face_count);
    for (uint32_t f = 0; f < face_count; ++f)
      if (!g.degenerate[f]) {
        resolved[f] = 1;
        queue.push_back(f);
      }
    for (size_t head = 0; head < queue.size(); ++head) {
      const uint32_t f = queue[head];
      for (uint32_t h : adjacency.neighbours(f)) {
        if (resolved[h]) continue;
        resolved[h] = 1;
        for (int k = 0; k < 3; ++k) g.face_normals[3 * h + k] = g.face_normals[3 * f + k];
        queue.push_back(h);
      }
    }
    // Unreached degenerate faces keep +z, set above.
  }
  return g;
}

void computeVertexNormals(const Mesh& mesh, Geometry& g) {
  const uint32_t face_count = mesh.faceCount();
  const uint32_t vertex_count = mesh.vertexCount();
  if (g.face_normals.size() != 3 * size_t{face_count} || g.degenerate.size() != face_count)
    throw std::invalid_argument(
        "computeVertexNormals: the face geometry does not belong to the mesh");
  const bool parallel = face_count > kParallelGeometryFaces;
  // Area-weighted vertex normals: the unnormalised cross product is twice the area times the
  // unit normal, so summing it weights by area at no cost. In face order on one thread, so that
  // each vertex's sum is the same floats however many threads there are.
  std::vector<glm::vec3> vertex_sum(vertex_count, glm::vec3(0.0f));
  for (uint32_t f = 0; f < face_count; ++f) {
    if (g.degenerate[f]) continue;
    const glm::vec3 c = faceCross(mesh, f);
    const uint32_t* t = &mesh.indices[3 * size_t{f}];
    for (int k = 0; k < 3; ++k) vertex_sum[t[k]] += c;
  }
  g.vertex_normals.resize(3 * static_cast<size_t>(vertex_count));
  std::vector<uint8_t> vertex_set(vertex_count, 0);
  uint32_t unset = 0;
#pragma omp parallel for schedule(static) reduction(+ : unset) if (parallel)
  for (uint32_t v = 0; v < vertex_count; ++v) {
    const float len = glm::length(vertex_sum[v]);
    if (len > 0.0f && std::isfinite(len)) {
      const glm::vec3 n = vertex_sum[v] / len;
      g.vertex_normals[3 * size_t{v}] = n.x;
      g.vertex_normals[3 * size_t{v} + 1] = n.y;
      g.vertex_normals[3 * size_t{v} + 2] = n.z;
      vertex_set[v] = 1;
    } else {
      ++unset;
    }
  }
  if (unset == 0) return;
  // Vertices touched only by degenerate faces (or whose normals cancel) borrow an incident
  // face's normal, else +z.
  for (uint32_t f = 0; f < face_count; ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh.indices[3 * f + k];
      if (vertex_set[v]) continue;
      for (int j = 0; j < 3; ++j) g.vertex_normals[3 * v + j] = g.face_normals[3 * f + j];
      vertex_set[v] = 1;
    }
  for (uint32_t v = 0; v < vertex_count; ++v)
    if (!vertex_set[v]) {
      g.vertex_normals[3 * v] = 0.0f;
      g.vertex_normals[3 * v + 1] = 0.0f;
      g.vertex_normals[3 * v + 2] = 1.0f;
    }
}

Geometry computeGeometry(const Mesh& mesh, const FaceAdjacency& adjacency) {
  Geometry g = computeFaceGeometry(mesh, adjacency);
  computeVertexNormals(mesh, g);
  return g;
}

BoundingBox boundingBox(const Mesh& mesh) {
  BoundingBox box;
  if (mesh.vertexCount() == 0) return box;
  box.min = box.max = mesh.position(0);
  for (uint32_t v = 1; v < mesh.vertexCount(); ++v) {
    const glm::vec3 p = mesh.position(v);
    box.min = glm::min(box.min, p);
    box.max = glm::max(box.max, p);
  }
  return box;
}

BoundingSphere boundingSphere(const Mesh& mesh) {
  // Ritter (1990): start from a far pair, then grow to enclose every outlier.
  BoundingSphere s;
  const uint32_t n = mesh.vertexCount();
  if (n == 0) return s;
  auto farthest = [&](glm::vec3 from) {
    uint32_t best = 0;
    float best_d = -1.0f;
    for (uint32_t v = 0; v < n; ++v) {
      const glm::vec3 d = mesh.position(v) - from;
      const float d2 = glm::dot(d, d);
      if (d2 > best_d) {
        best_d = d2;
        best = v;
      }
    }
    return mesh.position(best);
  };
  const glm::vec3 a = farthest(mesh.position(0));
  const glm::vec3 b = farthest(a);
  glm::dvec3 center = (glm::dvec3(a) + glm::dvec3(b)) * 0.5;
  double radius = glm::length(glm::dvec3(b) - glm::dvec3(a)) * 0.5;
  for (uint32_t v = 0; v < n; ++v) {
    const glm::dvec3 p(mesh.position(v));
    const double d = glm::length(p - center);
    if (d > radius) {
      const double new_radius = 0.5 * (radius + d);
      center += (p - center) * ((new_radius - radius) / d);
      radius = new_radius;
    }
  }
  // Float rounding of the centre may leave a vertex a hair outside: pad by a relative epsilon.
  s.center = glm::vec3(center);
  s.radius = static_cast<float>(radius * (1.0 + 1e-6)) + 1e-12f;
  return s;
}

}  // namespace aer
