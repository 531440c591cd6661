#include "test_meshes.hpp"

#include <cmath>

namespace aer::test {

namespace {
void addVertex(Mesh& m, float x, float y, float z) {
  m.positions.push_back(x);
  m.positions.push_back(y);
  m.positions.push_back(z);
}
void addFace(Mesh& m, uint32_t a, uint32_t b, uint32_t c) {
  m.indices.push_back(a);
  m.indices.push_back(b);
  m.indices.push_back(c);
}
}  // namespace

Mesh tetrahedron() {
  Mesh m;
  addVertex(m, 1, 1, 1);
  addVertex(m, 1, -1, -1);
  addVertex(m, -1, 1, -1);
  addVertex(m, -1, -1, 1);
  addFace(m, 0, 1, 2);
  addFace(m, 0, 3, 1);
  addFace(m, 0, 2, 3);
  addFace(m, 1, 3, 2);
  return m;
}

Mesh cube() {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    addVertex(m, (i & 1) ? 1.f : -1.f, (i & 2) ? 1.f : -1.f, (i & 4) ? 1.f : -1.f);
  // Two triangles per side, counter-clockwise seen from outside.
  const uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    addFace(m, q[0], q[1], q[2]);
    addFace(m, q[0], q[2], q[3]);
  }
  return m;
}

Mesh grid(uint32_t nx, uint32_t ny, float size) {
  Mesh m;
  for (uint32_t j = 0; j <= ny; ++j)
    for (uint32_t i = 0; i <= nx; ++i) addVertex(m, size * i / nx, size * j / ny, 0.0f);
  for (uint32_t j = 0; j < ny; ++j)
    for (uint32_t i = 0; i < nx; ++i) {
      const uint32_t a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      addFace(m, a, b, d);
      addFace(m, a, d, c);
    }
  return m;
}

Mesh book() {
  Mesh m;
  addVertex(m, 0, 0, 0);
  addVertex(m, 0, 0, 1);  // the spine: edge (0, 1)
  addVertex(m, 1, 0, 0.5f);
  addVertex(m, -1, 0.2f, 0.5f);
  addVertex(m, 0, 1, 0.5f);
  addFace(m, 0, 2, 1);
  addFace(m, 0, 1, 3);
  addFace(m, 1, 0, 4);
  return m;
}

Mesh withDegenerate() {
  Mesh m;
  addVertex(m, 0, 0, 0);
  addVertex(m, 1, 0, 0);
  addVertex(m, 1, 1, 0);
  addVertex(m, 0, 1, 0);
  addVertex(m, 2, 0, 0);  // collinear with 0 and 1: face (0, 1, 4) has zero area
  addFace(m, 0, 1, 2);
  addFace(m, 0, 2, 3);
  addFace(m, 1, 0, 4);
  return m;
}

Mesh uvSphere(uint32_t rings, uint32_t segments, float radius) {
  Mesh m;
  const float pi = 3.14159265358979f;
  addVertex(m, 0, 0, radius);
  for (uint32_t r = 1; r < rings; ++r) {
    const float theta = pi * r / rings;
    for (uint32_t s = 0; s < segments; ++s) {
      const float phi = 2 * pi * s / segments;
      addVertex(m, radius * std::sin(theta) * std::cos(phi),
                radius * std::sin(theta) * std::sin(phi), radius * std::cos(theta));
    }
  }
  addVertex(m, 0, 0, -radius);
  const uint32_t south = m.vertexCount() - 1;
  auto ring = [&](uint32_t r, uint32_t s) { return 1 + (r - 1) * segments + s % segments; };
  for (uint32_t s = 0; s < segments; ++s) addFace(m, 0, ring(1, s), ring(1, s + 1));
  for (uint32_t r = 1; r + 1 < rings; ++r)
    for (uint32_t s = 0; s < segments; ++s) {
      addFace(m, ring(r, s), ring(r + 1, s), ring(r + 1, s + 1));
      addFace(m, ring(r, s), ring(r + 1, s + 1), ring(r, s + 1));
    }
  for (uint32_t s = 0; s < segments; ++s)
    addFace(m, south, ring(rings - 1, s + 1), ring(rings - 1, s));
  return m;
}

Mesh concat(const Mesh& a, const Mesh& b) {
  Mesh m = a;
  const uint32_t base = a.vertexCount();
  m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
  for (uint32_t i : b.indices) m.indices.push_back(i + base);
  if (!a.face_feature.empty() || !b.face_feature.empty()) {
    m.face_feature = a.face_feature;
    m.face_feature.resize(a.faceCount(), 0);
    m.face_feature.insert(m.face_feature.end(), b.face_feature.begin(), b.face_feature.end());
    m.face_feature.resize(m.faceCount(), 0);
  }
  return m;
}

std::vector<NamedMesh> allKinds() {
  Mesh shifted = cube();
  for (size_t i = 0; i < shifted.positions.size(); i += 3) shifted.positions[i] += 5.0f;
  return {
      {"tetrahedron", tetrahedron()},
      {"cube", cube()},
      {"grid", grid(8, 6)},
      {"book", book()},
      {"degenerate", withDegenerate()},
      {"sphere", uvSphere(16, 24)},
      {"disconnected", concat(uvSphere(8, 12), shifted)},
  };
}

}  // namespace aer::test
