// Face adjacency over shared edges (SPEC §1), built without sorting edges: through the
// vertex -> face CSR, each face's edge (a, b) finds the other faces of a that also hold b.
#include "aer/adjacency.hpp"

#include <omp.h>

#include <algorithm>

#include "common/ordered_blocks.hpp"

namespace aer {

VertexFaces buildVertexFaces(const Mesh& mesh) {
  const uint32_t vertex_count = mesh.vertexCount();
  const uint32_t face_count = mesh.faceCount();
  VertexFaces vf;
  vf.offsets.assign(vertex_count + 1, 0);
  for (uint32_t i = 0; i < 3 * face_count; ++i) ++vf.offsets[mesh.indices[i] + 1];
  for (uint32_t v = 0; v < vertex_count; ++v) vf.offsets[v + 1] += vf.offsets[v];
  vf.data.resize(3 * static_cast<size_t>(face_count));
  std::vector<uint32_t> cursor(vf.offsets.begin(), vf.offsets.end() - 1);
  // Faces in ascending order, so every vertex's list is ascending. A face that names a vertex
  // twice (collapsed) appears twice in that vertex's list; the scan below tolerates it.
  for (uint32_t f = 0; f < face_count; ++f)
    for (int k = 0; k < 3; ++k) vf.data[cursor[mesh.indices[3 * f + k]]++] = f;
  return vf;
}

namespace {

bool faceHasVertex(const uint32_t* tri, uint32_t v) {
  return tri[0] == v || tri[1] == v || tri[2] == v;
}

// Above this many faces the faces' lists are found on every thread.
constexpr uint32_t kParallelFaces = 131072;

struct EdgeCounts {
  uint32_t edges = 0, boundary = 0, non_manifold = 0;
  EdgeCounts& operator+=(const EdgeCounts& o) {
    edges += o.edges, boundary += o.boundary, non_manifold += o.non_manifold;
    return *this;
  }
};

// Appends face f's neighbours (ascending, each once) to `out` and counts the edges whose lowest
// face f is.
void faceNeighbours(const uint32_t* idx, const VertexFaces& vf, uint32_t f,
                    std::vector<uint32_t>& out, EdgeCounts& counts) {
  const uint32_t* tri = idx + 3 * size_t{f};
  const size_t begin = out.size();
  for (int k = 0; k < 3; ++k) {
    const uint32_t a = tri[k], b = tri[(k + 1) % 3];
    if (a == b) continue;  // collapsed edge: connects nothing
    // The same undirected edge may appear twice in one face only if the face is collapsed
    // (a, b, a); count it once.
    bool repeated = false;
    for (int j = 0; j < k; ++j) {
      const uint32_t c = tri[j], d = tri[(j + 1) % 3];
      if ((c == a && d == b) || (c == b && d == a)) repeated = true;
    }
    if (repeated) continue;
    uint32_t edge_faces = 1;
    bool f_is_lowest = true;
    uint32_t previous = kInvalid;
    for (uint32_t i = vf.offsets[a]; i < vf.offsets[a + 1]; ++i) {
      const uint32_t g = vf.data[i];
      if (g == f || g == previous) continue;
      previous = g;
      if (!faceHasVertex(idx + 3 * size_t{g}, b)) continue;
      ++edge_faces;
      if (g < f) f_is_lowest = false;
      out.push_back(g);
    }
    // Each undirected edge is counted by its lowest face.
    if (f_is_lowest) {
      ++counts.edges;
      if (edge_faces == 1) ++counts.boundary;
      if (edge_faces > 2) ++counts.non_manifold;
    }
  }
  // Faces sharing two edges with f (duplicates, folds) were pushed once per edge.
  auto first = out.begin() + static_cast<std::ptrdiff_t>(begin);
  std::sort(first, out.end());
  out.erase(std::unique(first, out.end()), out.end());
}

}  // namespace

FaceAdjacency buildFaceAdjacency(const Mesh& mesh) {
  const uint32_t face_count = mesh.faceCount();
  const VertexFaces vf = buildVertexFaces(mesh);
  const uint32_t* idx = mesh.indices.data();

  FaceAdjacency adj;
  adj.offsets.resize(size_t{face_count} + 1);
  adj.offsets[0] = 0;
  adj.data.reserve(3 * static_cast<size_t>(face_count));
  EdgeCounts counts;
  // One thread lists the faces straight into the result (the same lists, without the copy).
  if (face_count <= kParallelFaces || omp_get_max_threads() == 1) {
    for (uint32_t f = 0; f < face_count; ++f) {
      faceNeighbours(idx, vf, f, adj.data, counts);
      adj.offsets[f + 1] = static_cast<uint32_t>(adj.data.size());
    }
  } else {
    // Blocks of faces' lists on every thread, appended in face order: the same lists as on one
    // thread (at 10M faces they are 120 MB, and one thread took 0.6 s).
    struct alignas(64) Block {
      std::vector<uint32_t> data;
      EdgeCounts counts;
    };
    struct NoScratch {};
    inOrderedBlocks<Block>(
        face_count, 16384, 32, [] { return NoScratch{}; },
        [&](NoScratch&, Block& block, uint32_t begin, uint32_t end) {
          block.data.clear();
          block.data.reserve(3 * size_t{end - begin});
          EdgeCounts c;  // in a register, not beside the other blocks' counts
          for (uint32_t f = begin; f < end; ++f) {
            faceNeighbours(idx, vf, f, block.data, c);
            adj.offsets[f + 1] = static_cast<uint32_t>(block.data.size());  // within the block
          }
          block.counts = c;
        },
        [&](const Block& block, uint32_t begin, uint32_t end) {
          const auto base = static_cast<uint32_t>(adj.data.size());
          for (uint32_t f = begin; f < end; ++f) adj.offsets[f + 1] += base;
          adj.data.insert(adj.data.end(), block.data.begin(), block.data.end());
          counts += block.counts;
        });
  }
  adj.edge_count = counts.edges;
  adj.boundary_edges = counts.boundary;
  adj.non_manifold_edges = counts.non_manifold;
  return adj;
}

Components connectedComponents(const FaceAdjacency& adjacency) {
  const uint32_t face_count = adjacency.faceCount();
  Components c;
  c.face_component.assign(face_count, kInvalid);
  std::vector<uint32_t> queue;
  queue.reserve(face_count);
  for (uint32_t start = 0; start < face_count; ++start) {
    if (c.face_component[start] != kInvalid) continue;
    const uint32_t id = c.count++;
    queue.clear();
    queue.push_back(start);
    c.face_component[start] = id;
    for (size_t head = 0; head < queue.size(); ++head) {
      for (uint32_t g : adjacency.neighbours(queue[head])) {
        if (c.face_component[g] != kInvalid) continue;
        c.face_component[g] = id;
        queue.push_back(g);
      }
    }
  }
  return c;
}

}  // namespace aer
