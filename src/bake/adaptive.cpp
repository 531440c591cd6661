// The adaptive style's shading (SPEC §8.2, §8.3; docs/adaptive.md): per level, a detail normal
// and a reference normal smoothed at the scales of the levels below and of the level itself,
// the level's light built on the reference normal, and the tilt of the detail normal toward that
// light, exposed per level and toned, baked per vertex.
//
// Contents:
//   [Samples]  patches (or pieces of long ones) as quadrature samples: centroid, vector area,
//              moments, merged level by level (Piece, LevelPieces); the faces as points
//   [Fields]   forEachNormalField / levelNormalFields: kernel sums over the samples, per owner
//              patch, at the vertices or at a grid's corners (Lattice)
//   [Shading]  bakeAdaptiveShading / bakeAdaptive: lights, tilts, exposure, tone
//
// Why kernel sums over patches: the smoothed normal field of scale sigma is the Gaussian-like
// average N(p) = normalise(sum over the surface of K(|x - p| / sigma) n(x) dA). Summed over faces
// it costs pi (2.5 sigma / e)^2 faces per vertex (Exaggerated Shading's smoothing,
// src/baselines/exaggerated.cpp, pays that: about 3200 at 12.8 edges), which at the top levels
// (hundreds of edges) would take minutes. Only the finest field, whose sigma is level 1's, sums
// over the faces (about 300 a vertex). The patches of the level below sigma's level are a
// sampling of the surface at half sigma, so the other fields sum over them: 100-200 samples per
// vertex at every level. A patch is not a point, and the kernel varies across it, so each sample
// carries its first and second moments and contributes the second-order Taylor expansion of the
// kernel over it, which holds only while the patch is small against sigma: the merges leave
// long ones (a ring of slivers round a UV sphere's pole, a strip along a boundary, and at the
// finest levels most patches against twice their own sigma), and those are cut into pieces of
// their children (patchSamples). Against a sum over every face, on 40k-face models, every field
// is within 0.13 degrees at 300 vertices (mean 0.01-0.02); without the pieces the worst was 4.9
// degrees, without pieces or moments 5.6 on a UV sphere, and since a level's gain reaches 20 on
// smooth surfaces, 5 degrees showed as blotches of 45/255 (tests/test_adaptive.cpp).
// The kernel K(t) = (1 - t^2 / 2.5^2)^3 is C2 at the edge of its support, so the corrections
// vanish there too and the field has no step where a sample enters or leaves it. A coarse field
// varies over thousands of vertices; it is summed at the corners of a grid of side 0.15 sigma
// and interpolated (Lattice: mean 0.04 degrees), which makes the coarse half of a 10M-face bake's
// fields nearly free.
#include "adaptive.hpp"

#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <limits>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/error.hpp"
#include "common/bucket_sort.hpp"
#include "common/order_statistic.hpp"
#include "common/ordered_blocks.hpp"
#include "common/release_memory.hpp"
#include "common/rounded_to_float.hpp"

namespace aer {

namespace {

using dvec3 = glm::dvec3;
constexpr double kPi = 3.14159265358979323846;
// The kernel's support in sigmas: K(t) = (1 - (d / support)^2)^3, close to exp(-d^2 / 2 sigma^2).
constexpr double kSupportSigmas = 2.5;
// The widest field, in bounding-sphere radii.
constexpr double kMaxSigmaRadii = 0.25;
// A sample patch whose farthest face lies beyond this many sigmas from its centroid is too long
// for the kernel's expansion over it and is replaced by its parts (measured on a UV sphere: a
// level whose longest patches reach 2.4 sigma erred by 5.6 degrees, its parts by 0.04).
constexpr double kMaxSampleExtentSigmas = 0.75;
// A coarse field is evaluated at the corners of a grid of this side (in sigmas) and interpolated
// (Lattice), once a cell's face holds this many vertices on average.
constexpr double kGridSigmas = 0.15;
constexpr double kGridVerticesPerCell = 12.0;
// A field gathers its samples for groups of vertices of at least about this many (on average).
constexpr double kMinGroupVertices = 16.0;
// The fields' sums, the tilts and the tone run on every thread above this many vertices, the
// per-face and per-patch set-up above this many faces (about the same meshes).
constexpr size_t kParallelVertices = 65536;
constexpr size_t kParallelFaces = 2 * kParallelVertices;
// Below this length of the key direction's tangent part the light turns toward the normal.
constexpr double kMinKeyTangent = 0.25;
// Coring of a level's exposed tilt x = G t (logit units) before the tone: x shrinks toward 0 by
// c_l, c_l = max(kCoreMin, kCoreFinest / 2^l) for level l (0-based), and |x| <= c_l is the
// reference surface itself. At the gain cap (25) the finest levels turn sub-degree leanings of
// the vertex normals (a mesh's tessellation, the halo a feature's smoothed normal leaves on the
// flat round it) into visible shading: 1.4 logit units is 3.2 degrees of tilt at level 1 at the
// cap, 0.7 at level 2 1.6 degrees, 0.3 at the others 0.7 (docs/adaptive.md §3).
constexpr double kCoreFinest = 1.4;
constexpr double kCoreMin = 0.3;

// ------------------------------------------------------------------------------------------------
// A growing array of floats whose growth does not copy: realloc moves a large block's pages
// (mremap) where a std::vector copies them, and a 10M-face field's 170 MB of samples, grown by
// appending, then needed a second copy beside the first at its last growth. Not marked for huge
// pages as the apps' large arrays are (apps/common/large_pages.cpp): that raised the 10M bake's
// peak by 100 MB for no measurable time.
class FloatArray {
 public:
  FloatArray() = default;
  FloatArray(const FloatArray&) = delete;
  FloatArray& operator=(const FloatArray&) = delete;
  FloatArray(FloatArray&& other) noexcept { swap(other); }
  FloatArray& operator=(FloatArray&& other) noexcept {
    FloatArray gone(std::move(*this));
    swap(other);
    return *this;
  }
  ~FloatArray() { std::free(data_); }
  float* data() { return data_; }
  const float* data() const { return data_; }
  size_t size() const { return size_; }
  float& operator[](size_t i) { return data_[i]; }
  void clear() { size_ = 0; }  // the capacity kept
  void append(const float* values, size_t n) {
    reserve(size_ + n);
    std::copy(values, values + n, data_ + size_);
    size_ += n;
  }
  // The first n elements kept, the rest handed back (realloc shrinks in place).
  void shrink(size_t n) {
    if (n >= size_) return;
    size_ = n;
    if (void* smaller = std::realloc(data_, std::max<size_t>(n, 1) * sizeof(float))) {
      data_ = static_cast<float*>(smaller);
      capacity_ = std::max<size_t>(n, 1);
    }
  }
  void resize(size_t n) {  // new elements zero
    reserve(n);
    if (n > size_) std::fill(data_ + size_, data_ + n, 0.0f);
    size_ = n;
  }

 private:
  void reserve(size_t n) {
    if (n <= capacity_) return;
    const size_t capacity = std::max(n, capacity_ + capacity_ / 2);
    void* grown = std::realloc(data_, capacity * sizeof(float));
    if (grown == nullptr) throw std::bad_alloc();
    data_ = static_cast<float*>(grown);
    capacity_ = capacity;
  }
  void swap(FloatArray& other) noexcept {
    std::swap(data_, other.data_), std::swap(size_, other.size_);
    std::swap(capacity_, other.capacity_);
  }
  float* data_ = nullptr;
  size_t size_ = 0, capacity_ = 0;
};

// [Samples]
// A sample stands for a piece of surface: area-weighted centroid c, vector area va = sum of
// a_f n_f, and the moments M = sum a_f n_f (c_f - c)^T and C = sum a_f (c_f - c)(c_f - c)^T over
// its faces, in float. The samples of a level for one field: each of its
// patches whose faces all lie within max_extent of the patch's centroid is one sample; a longer
// one (merges make a few: a ring of slivers round a pole, a strip along a boundary) is cut by a
// grid of cubes into pieces, one sample each, so that the kernel's expansion holds over every
// sample. The patches are laid out in a SearchOrder: the samples of the patch in slot i are
// [patch_offsets[i], patch_offsets[i + 1]), and patch_extent[i] is its. The finest field's
// samples are the faces themselves, as points (no moments): the field's definition.
//
// A sample's floats lie together (kMomentStride of them; for points their position and their
// vector area), not in one array a component: a field gathers
// each sample for some 7-40 vertex groups and copies it out (Gathered::fill), and 22 arrays cost 22
// cache lines a sample where this costs two. The moments are stored as kernelSum uses them, its
// constants and 1 / a folded in (a sample's are made once, its sums some 100-200 times): -6 M, C' =
// 12 C / a with its off-diagonal entries doubled (d^T C d = sum over the six of C'_ij d_i d_j,
// times a / 12), and 3 tr(C) / a.
enum SampleSlot : size_t { kPosition = 0, kVectorArea = 3, kTrace = 6, kMoment = 7, kCov = 16 };
// kMoment: -6 M row-major, at kMoment + 3 i + j; kCov: C' xx, yy, zz, xy, xz, yz.
constexpr size_t kMomentStride = 22;
// The faces as points while the finest field sums over them: position and vector area together
// (one stream to copy for each of the ~40 gathers of a face, not two).
constexpr size_t kPointStride = 6;
struct Samples {
  FloatArray data;  // stride floats a sample
  size_t stride = kMomentStride;
  std::vector<uint32_t> patch_offsets;  // slots + 1
  std::vector<float> patch_extent;      // slots: at least the farthest face centroid from the
                                        // patch's centroid
  // Points (the finest field's) hold their vector area a_f n_f after their position: each face
  // is gathered by some 40 vertex groups, and its cross product made anew each time was a fifth
  // of the field.
  bool points() const { return stride == kPointStride; }
  const float* sample(size_t k) const { return data.data() + stride * k; }
  glm::vec3 position(size_t k) const {
    const float* p = sample(k) + kPosition;
    return {p[0], p[1], p[2]};
  }
  size_t size() const { return data.size() / stride; }
};

dvec3 faceCentroid(const Mesh& mesh, uint32_t f) {
  const uint32_t* t = mesh.indices.data() + 3 * size_t{f};
  return (dvec3(mesh.position(t[0])) + dvec3(mesh.position(t[1])) + dvec3(mesh.position(t[2]))) /
         3.0;
}

// a_f n_f, half the cross product of two edges: the geometry's face area times its normal (0 for
// a degenerate face) without the geometry's face arrays, which the bake frees before the fields.
dvec3 faceVectorArea(const Mesh& mesh, uint32_t f) {
  const uint32_t* t = mesh.indices.data() + 3 * size_t{f};
  const dvec3 a(mesh.position(t[0]));
  return 0.5 * glm::cross(dvec3(mesh.position(t[1])) - a, dvec3(mesh.position(t[2])) - a);
}

// The moments of a piece of surface about its own centroid, in double, and a bound on the
// distance of its faces' centroids from its centroid. Pieces merge exactly (the parallel-axis
// rule), so a level's patches get theirs from their children's, not from their faces: a field's
// samples cost its sample level's patches, not a pass over every face of the mesh (at 10M faces
// that pass was 0.3-2 s a field).
struct Piece {
  double area = 0.0;
  dvec3 centroid{0.0}, va{0.0};
  double m[9] = {};   // sum a n (c_f - c)^T, row-major
  double cc[6] = {};  // sum a (c_f - c)(c_f - c)^T: xx, yy, zz, xy, xz, yz
  double extent = 0.0;
};

// A face as a part of a piece: no moments of its own, no extent.
struct PointPart {
  dvec3 centroid, va;
  double area;
};

// The piece made of parts(0), ..., parts(n - 1), each a Piece or a PointPart. Points add no
// moments of their own (a long base patch is cut into its faces for the second and third fields:
// at 10M faces, merging them as whole pieces with zero moments cost a second); the sums are the
// same.
template <typename Parts>
Piece mergePieces(size_t n, const Parts& parts) {
  using Part = std::decay_t<decltype(parts(0))>;
  static_assert(std::is_same_v<Part, Piece> || std::is_same_v<Part, PointPart>);
  Piece out;
  dvec3 sum(0.0);
  for (size_t i = 0; i < n; ++i) {
    const Part& q = parts(i);
    out.area += q.area;
    sum += q.area * q.centroid;
    out.va += q.va;
  }
  // A piece of no area (degenerate faces only) sits at its first part and contributes nothing.
  out.centroid = out.area > 0.0 ? sum / out.area : (n > 0 ? parts(0).centroid : dvec3(0.0));
  for (size_t i = 0; i < n; ++i) {
    const Part& q = parts(i);
    const dvec3 d = q.centroid - out.centroid;
    double m[9], cc[6];
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) m[3 * r + k] = q.va[r] * d[k];
    cc[0] = q.area * d.x * d.x, cc[1] = q.area * d.y * d.y, cc[2] = q.area * d.z * d.z;
    cc[3] = q.area * d.x * d.y, cc[4] = q.area * d.x * d.z, cc[5] = q.area * d.y * d.z;
    double extent = glm::length(d);
    if constexpr (std::is_same_v<Part, Piece>) {
      for (int k = 0; k < 9; ++k) m[k] = q.m[k] + m[k];
      for (int k = 0; k < 6; ++k) cc[k] = q.cc[k] + cc[k];
      extent += q.extent;
    }
    for (int k = 0; k < 9; ++k) out.m[k] += m[k];
    for (int k = 0; k < 6; ++k) out.cc[k] += cc[k];
    out.extent = std::max(out.extent, extent);
  }
  return out;
}

void addSample(Samples& s, const Piece& p) {
  float v[kMomentStride];
  for (int k = 0; k < 3; ++k)
    v[kPosition + k] = float(p.centroid[k]), v[kVectorArea + k] = float(p.va[k]);
  // A sample of no area has no second-order term (its moments are zero too).
  const double inv_area = p.area > 0.0 ? 1.0 / p.area : 0.0;
  v[kTrace] = float(3.0 * (p.cc[0] + p.cc[1] + p.cc[2]) * inv_area);
  for (int k = 0; k < 9; ++k) v[kMoment + k] = float(-6.0 * p.m[k]);
  for (int k = 0; k < 6; ++k) v[kCov + k] = float((k < 3 ? 12.0 : 24.0) * p.cc[k] * inv_area);
  s.data.append(v, kMomentStride);
}

// A piece as a level keeps it: float (92 bytes, not 184: at 10M faces the base level's pieces
// took 105 MB), merged in double. extent rounds up, so that it stays a bound.
struct PackedPiece {
  float area, centroid[3], va[3], m[9], cc[6], extent;
};

PackedPiece pack(const Piece& p) {
  PackedPiece out;
  out.area = float(p.area);
  for (int k = 0; k < 3; ++k) out.centroid[k] = float(p.centroid[k]), out.va[k] = float(p.va[k]);
  for (int k = 0; k < 9; ++k) out.m[k] = float(p.m[k]);
  for (int k = 0; k < 6; ++k) out.cc[k] = float(p.cc[k]);
  out.extent = std::nextafter(float(p.extent), std::numeric_limits<float>::infinity());
  return out;
}

Piece unpack(const PackedPiece& p) {
  Piece out;
  out.area = p.area;
  out.centroid = dvec3(p.centroid[0], p.centroid[1], p.centroid[2]);
  out.va = dvec3(p.va[0], p.va[1], p.va[2]);
  for (int k = 0; k < 9; ++k) out.m[k] = p.m[k];
  for (int k = 0; k < 6; ++k) out.cc[k] = p.cc[k];
  out.extent = p.extent;
  return out;
}

// The patches of a level in Morton (Z) order of their centroids. Patch ids follow the region
// growing's seed order, which is spatially scattered; a field visits its vertex groups in this
// order instead, so that neighbouring groups, which gather mostly the same samples, run one after
// the other and find them in cache (at 2M faces the finest level's samples are 70 MB, and in id
// order the kernel sums cost 1.75x as much per vertex as at 161k). The sums themselves do not
// depend on the order.
std::vector<uint32_t> mortonOrder(const Level& level) {
  const uint32_t n = level.patchCount();
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
  for (uint32_t q = 0; q < n; ++q) {
    lo = glm::min(lo, level.centroid(q));
    hi = glm::max(hi, level.centroid(q));
  }
  const glm::vec3 extent = glm::max(hi - lo, glm::vec3(1e-30f));
  // 21 bits per axis, interleaved into 63.
  auto spread = [](uint64_t x) {
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffull;
    x = (x | x << 16) & 0x1f0000ff0000ffull;
    x = (x | x << 8) & 0x100f00f00f00f00full;
    x = (x | x << 4) & 0x10c30c30c30c30c3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    return x;
  };
  std::vector<std::pair<uint64_t, uint32_t>> keyed(n);
  for (uint32_t q = 0; q < n; ++q) {
    const glm::vec3 t = (level.centroid(q) - lo) / extent;
    uint64_t key = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const double u = std::clamp(double(t[axis]), 0.0, 1.0);
      key |= spread(static_cast<uint64_t>(u * 2097151.0)) << axis;
    }
    keyed[q] = {key, q};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<uint32_t> order(n);
  for (uint32_t q = 0; q < n; ++q) order[q] = keyed[q].second;
  return order;
}

// The patches of `finer` grouped by their parent in the next level (parents patches), CSR.
void childLists(const Level& finer, uint32_t parents, std::vector<uint32_t>& offsets,
                std::vector<uint32_t>& ids) {
  const uint32_t count = finer.patchCount();
  offsets.assign(size_t{parents} + 1, 0);
  ids.resize(count);
  for (uint32_t q = 0; q < count; ++q) ++offsets[finer.patch_parent[q] + 1];
  for (uint32_t p = 0; p < parents; ++p) offsets[p + 1] += offsets[p];
  std::vector<uint32_t> cursor(offsets.begin(), offsets.end() - 1);
  for (uint32_t q = 0; q < count; ++q) ids[cursor[finer.patch_parent[q]]++] = q;
}

// The order in which a field lays out its samples and searches them: the walked level's patches
// in Morton order (their ranks), each followed by its children, the sample level's patches (their
// slots). A field's breadth-first search goes from a patch to its neighbours, which in this
// order lie close in memory with their children and their samples: in patch id order (the
// region growing's seed order, spatially scattered) every child and sample it touched was
// another cache line, and the search cost twice the sums of the finest fields.
struct SearchOrder {
  std::vector<uint32_t> walk_order;     // rank -> walked patch
  std::vector<uint32_t> rank;           // walked patch -> rank
  std::vector<uint32_t> child_offsets;  // ranks + 1: rank r's children at slots [r], [r + 1])
  std::vector<uint32_t> children;       // slot -> patch of the sample level
  std::vector<uint32_t> slot;           // patch of the sample level -> slot
};

SearchOrder searchOrder(const Level& below, const Level& walk) {
  SearchOrder out;
  out.walk_order = mortonOrder(walk);
  const uint32_t walked = walk.patchCount(), count = below.patchCount();
  out.rank.resize(walked);
  for (uint32_t r = 0; r < walked; ++r) out.rank[out.walk_order[r]] = r;
  out.child_offsets.assign(size_t{walked} + 1, 0);
  for (uint32_t c = 0; c < count; ++c) ++out.child_offsets[out.rank[below.patch_parent[c]] + 1];
  for (uint32_t r = 0; r < walked; ++r) out.child_offsets[r + 1] += out.child_offsets[r];
  out.children.resize(count);
  out.slot.resize(count);
  std::vector<uint32_t> cursor(out.child_offsets.begin(), out.child_offsets.end() - 1);
  for (uint32_t c = 0; c < count; ++c) {
    const uint32_t at = cursor[out.rank[below.patch_parent[c]]]++;
    out.children[at] = c;
    out.slot[c] = at;
  }
  return out;
}

// Every level's patches as pieces, made once for all the fields, each level from the one below
// (level 0 from its faces), with each level's children lists; and the faces themselves as point
// samples grouped by level 0's patches in the finest field's search order, made in one pass over
// the mesh, for the finest field only. For two levels or more.
class LevelPieces {
 public:
  // from_mesh: whether the points go once the finest field is made and level 0's pieces come
  // from the mesh (dropFacePoints).
  LevelPieces(const Mesh& mesh, const Hierarchy& hierarchy, bool from_mesh)
      : mesh_(mesh),
        hierarchy_(hierarchy),
        from_mesh_(from_mesh),
        face_order_(searchOrder(hierarchy.levels[0], hierarchy.levels[1])) {
    const Level& level0 = hierarchy.levels[0];
    const size_t n = level0.patch_faces.size();
    const uint32_t patches = level0.patchCount();
    faces_.stride = kPointStride;
    faces_.data.resize(kPointStride * n);
    faces_.patch_offsets.assign(size_t{patches} + 1, 0);
    for (uint32_t slot = 0; slot < patches; ++slot)
      faces_.patch_offsets[slot + 1] =
          faces_.patch_offsets[slot] +
          static_cast<uint32_t>(level0.faces(face_order_.children[slot]).size());
    float* data = faces_.data.data();
#pragma omp parallel for schedule(dynamic, 256) if (n > kParallelFaces)
    for (int64_t si = 0; si < int64_t(patches); ++si) {
      const uint32_t slot = static_cast<uint32_t>(si);
      size_t i = faces_.patch_offsets[slot];
      for (const uint32_t f : level0.faces(face_order_.children[slot])) {
        const glm::vec3 c = glm::vec3(faceCentroid(mesh, f));
        const glm::vec3 va = glm::vec3(faceVectorArea(mesh, f));
        for (int k = 0; k < 3; ++k)
          data[kPointStride * i + k] = c[k], data[kPointStride * i + 3 + k] = va[k];
        ++i;
      }
    }
    // From the mesh, only the extents for now: level 0's pieces (52 MB at 10M faces) are made
    // once the finest field is (dropFacePoints), so as not to lie beside its points and its
    // gather's arrays. Otherwise they are kept from this pass (made again later they were 2% of
    // a 161k-face bake).
    faces_.patch_extent.resize(patches);
    const bool keep = !from_mesh_;
    std::vector<PackedPiece> kept(keep ? patches : 0);
#pragma omp parallel for schedule(dynamic, 256) if (n > kParallelFaces)
    for (int64_t si = 0; si < int64_t(patches); ++si) {
      const auto slot = static_cast<uint32_t>(si);
      const uint32_t p = face_order_.children[slot];
      const PackedPiece piece = pack(basePiece(p));
      faces_.patch_extent[slot] = piece.extent;
      if (keep) kept[p] = piece;
    }
    if (keep) pieces_.push_back(std::move(kept));
  }

  // The faces as points, once the finest field is made (at 10M faces, 240 MB: they were the next
  // field's peak, beside its 123 MB of samples). On a large mesh (from_mesh) the
  // points go first and the pieces (52 MB at 10M faces) come from the mesh, with the floats the
  // points held, into the freed pages: made from the points before they went, the pieces lay
  // beside them and raised the peak by up to 50 MB (more on one thread, which has fewer freed
  // arrays to reuse). From the points they cost less (at 161k faces 3.7 ms against 150 for the
  // shading), where the memory does not matter. The same pieces either way. The pieces the other
  // fields cut from faces come from the mesh too once the points are gone.
  //
  // Below that size the points stay until freeFacePoints: the fields that cut every base patch
  // into its faces (the second and third) take those from them, the same floats in the same
  // order as from the mesh (roundedToFloat), without its gathers and double arithmetic.
  //
  // From the mesh, level 0's pieces are made by the next field's cut (PatchCutter: each face's
  // centroid and vector area once for both: made here, then again by the cut, they took 1.8-1.9
  // s of a one-thread 10M-face bake, together 1.1-1.2 s); until then they are pending
  // (pendingBase), and no other level can be made.
  void dropFacePoints() {
    if (!from_mesh_) return;  // level 0 was made with the extents
    faces_ = Samples();
    releaseFreedMemory();
    pieces_.emplace_back(hierarchy_.levels[0].patchCount());
    pending_base_ = true;
  }
  void freeFacePoints() {
    faces_ = Samples();
  }
  // The faces as point samples in faceOrder() (read by the finest field, valid until it is made).
  const Samples& faces() const {
    return faces_;
  }
  const SearchOrder& faceOrder() const {
    return face_order_;
  }
  // From now on atoms cuts into faces only the base patches wider than `wider` (the fields left
  // need no narrower one in pieces), and takes the others whole.
  void cutOnlyWider(double wider) {
    wider_ = wider;
    released_ = true;
  }

  // Level s's pieces, each level above 0 made from the one below on first use. Level 0's are
  // made with the extents, or from the mesh by the second field's cut (dropFacePoints).
  const std::vector<PackedPiece>& level(uint32_t s) {
    if (pieces_.empty() || pending_base_)
      throw std::logic_error("LevelPieces: level " + std::to_string(s) + " before level 0");
    while (pieces_.size() <= s) {
      const uint32_t l = static_cast<uint32_t>(pieces_.size());
      const Level& level = hierarchy_.levels[l];
      std::vector<PackedPiece> out(level.patchCount());
      const int64_t count = level.patchCount();
      Children& children = children_.emplace_back();
      childLists(hierarchy_.levels[l - 1], level.patchCount(), children.offsets, children.ids);
      const std::vector<PackedPiece>& below = pieces_[l - 1];
      // Each patch's piece on its own (the same values on any number of threads).
#pragma omp parallel for schedule(dynamic, 64) if (mesh_.faceCount() > kParallelFaces)
      for (int64_t pi = 0; pi < count; ++pi) {
        const auto p = static_cast<uint32_t>(pi);
        const uint32_t* child = children.ids.data() + children.offsets[p];
        out[p] = pack(mergePieces(children.offsets[p + 1] - children.offsets[p],
                                  [&](size_t i) { return unpack(below[child[i]]); }));
      }
      pieces_.push_back(std::move(out));
    }
    return pieces_[s];
  }

  // Level s's pieces, once level(s) has made them.
  const std::vector<PackedPiece>& pieces(uint32_t s) const {
    return pieces_[s];
  }
  // Level 0's pieces while they are pending (dropFacePoints), for the cut to fill, each patch's
  // with basePieceParts and mergeBaseParts; nullptr once they are made.
  PackedPiece* pendingBase() {
    return pending_base_ ? pieces_[0].data() : nullptr;
  }
  void basePieceMade() {
    pending_base_ = false;
  }
  // Base patch p's faces as the pieces basePiece merges, from the mesh (in a thread's own array,
  // valid until the thread's next call); count gets their number.
  const Piece* basePieceParts(uint32_t p, size_t& count) const {
    // The parts in a thread's own array, kept from patch to patch: 32 Pieces on the stack were
    // 5.9 KB zeroed a patch, 3.4 GB at 10M faces.
    const auto faces = hierarchy_.levels[0].faces(p);
    thread_local std::vector<Piece> held;
    if (held.size() < faces.size()) held.resize(faces.size());
    Piece* parts = held.data();
    for (size_t i = 0; i < faces.size(); ++i) parts[i] = facePiece(faces[i]);
    count = faces.size();
    return parts;
  }
  static Piece mergeBaseParts(const Piece* parts, size_t count) {
    return mergePieces(count, [&](size_t i) -> const Piece& { return parts[i]; });
  }
  // Whether every base patch is still cut into its faces (cutOnlyWider not yet called).
  bool cutsEveryBasePatch() const {
    return !released_;
  }
  // Appends base patch p's faces as points (while cutsEveryBasePatch()): atoms(0, p, ...) without
  // moments.
  void facePoints(uint32_t p, std::vector<PointPart>& out) const {
    eachFacePiece(p, [&](const Piece& piece) {
      out.push_back({piece.centroid, piece.va, piece.area});
    });
  }
  // Appends the pieces that make patch p of level s (made by level()), none wider than `limit`:
  // its children, or theirs where a child is wider, down to its faces.
  void atoms(uint32_t s, uint32_t p, double limit, std::vector<Piece>& out) const {
    if (s == 0) {
      if (released_ && !(pieces_[0][p].extent > wider_)) {
        out.push_back(unpack(pieces_[0][p]));  // narrow enough whole
      } else {
        eachFacePiece(p, [&](const Piece& piece) { out.push_back(piece); });
      }
      return;
    }
    const Children& children = children_[s - 1];
    for (uint32_t i = children.offsets[p]; i < children.offsets[p + 1]; ++i) {
      const uint32_t c = children.ids[i];
      if (pieces_[s - 1][c].extent <= limit)
        out.push_back(unpack(pieces_[s - 1][c]));
      else
        atoms(s - 1, c, limit, out);
    }
  }

 private:
  struct Children {
    std::vector<uint32_t> offsets, ids;  // CSR
  };
  // Base patch p's piece, from its points while they are held, else from the mesh.
  Piece basePiece(uint32_t p) const {
    if (faces_.data.size() == 0) {  // from the mesh, in the order the points were laid out in
      // Each face made once (the merge reads its parts twice), as the pieces the points made.
      // (Merged as points, or made inside the merge, the same floats gave other last bits.)
      size_t count = 0;
      const Piece* parts = basePieceParts(p, count);
      return mergeBaseParts(parts, count);
    }
    const uint32_t slot = face_order_.slot[p];
    const uint32_t first = faces_.patch_offsets[slot];
    return mergePieces(faces_.patch_offsets[slot + 1] - first,
                       [&](size_t i) { return heldFacePiece(first + uint32_t(i)); });
  }
  // add(piece) for each face of base patch p, in its points' order: from the held points, else
  // from the mesh (the same floats, roundedToFloat).
  template <typename Add>
  void eachFacePiece(uint32_t p, const Add& add) const {
    if (faces_.data.size() != 0) {
      const uint32_t slot = face_order_.slot[p];
      for (uint32_t i = faces_.patch_offsets[slot]; i < faces_.patch_offsets[slot + 1]; ++i)
        add(heldFacePiece(i));
      return;
    }
    for (const uint32_t f : hierarchy_.levels[0].faces(p)) add(facePiece(f));
  }
  // The i-th face point as a piece (while the points are held: the base patches' extents are
  // made from them).
  Piece heldFacePiece(uint32_t i) const {
    Piece p;
    p.centroid = dvec3(faces_.position(i));
    const float* va = faces_.sample(i) + kVectorArea;
    p.va = dvec3(va[0], va[1], va[2]);
    p.area = glm::length(p.va);
    return p;
  }
  // Mesh face `face` as a piece: its centroid and vector area rounded to float, as the points
  // hold them, so that a piece is the same whether it is made while they are held or after.
  Piece facePiece(uint32_t face) const {
    Piece p;
    p.centroid = roundedToFloat(faceCentroid(mesh_, face));
    p.va = roundedToFloat(faceVectorArea(mesh_, face));
    p.area = glm::length(p.va);
    return p;
  }
  const Mesh& mesh_;
  const Hierarchy& hierarchy_;
  bool from_mesh_;
  SearchOrder face_order_;  // level 0's patches by their parents in level 1
  Samples faces_;           // points, in face_order_ (until dropFacePoints, or, not from_mesh_,
                            // freeFacePoints)
  bool released_ = false;
  bool pending_base_ = false;  // level 0's pieces allocated, not made (dropFacePoints)
  double wider_ = std::numeric_limits<double>::infinity();  // once released: cut only wider
  std::vector<std::vector<PackedPiece>> pieces_;            // per level, per patch
  std::vector<Children> children_;  // [s - 1]: level s's patches' children in level s - 1
};

// Level s's patches as samples, laid out in `order` (its slots are level s's patches); on every
// thread where `parallel`.
// A long patch's atoms (at most half of max_extent e wide) whose centroids share a cube of side
// 2 e / sqrt(3) (no point farther than e from its centre) make one piece. Tried on the 40k test
// meshes: atoms of a quarter and cubes of 1.5 e / sqrt(3) erred half as much (mean 0.01-0.02
// degrees) for 1.3-1.5x the samples; e = 1.0 sigma, 3-6x the error.
class PatchCutter {
 public:
  // make_base: level 0's pieces, pending (LevelPieces::pendingBase), which append makes as it
  // cuts (s = 0), or nullptr where they are made.
  PatchCutter(const LevelPieces& pieces, uint32_t s, double max_extent,
              PackedPiece* make_base = nullptr)
      : pieces_(pieces),
        whole_(pieces.pieces(s)),
        make_base_(make_base),
        s_(s),
        max_extent_(max_extent),
        limit_(0.5 * max_extent),
        cell_(2.0 * max_extent / std::sqrt(3.0)) {}

  // Appends patch p's samples to `out` (one, or its pieces where it is long); returns its extent.
  float append(uint32_t p, Samples& out) {
    // Making level 0's piece: its faces from the mesh once, for the piece and for the cut.
    size_t part_count = 0;
    const Piece* parts = nullptr;
    if (make_base_ != nullptr) {
      parts = pieces_.basePieceParts(p, part_count);
      make_base_[p] = pack(LevelPieces::mergeBaseParts(parts, part_count));
    }
    const PackedPiece& packed = make_base_ != nullptr ? make_base_[p] : whole_[p];
    const Piece piece = unpack(packed);
    keyed_.clear();
    if (piece.extent <= max_extent_ || !(cell_ > 0.0)) {
      addSample(out, piece);
    } else if (s_ == 0 && pieces_.cutsEveryBasePatch()) {  // the atoms are the faces
      points_.clear();
      if (parts != nullptr) {
        for (size_t i = 0; i < part_count; ++i)  // as facePoints takes them
          points_.push_back({parts[i].centroid, parts[i].va, parts[i].area});
      } else {
        pieces_.facePoints(p, points_);
      }
      for (uint32_t i = 0; i < points_.size(); ++i)
        keyed_.push_back({key(points_[i].centroid, piece.centroid), i});
      addCells(out, [&](size_t first, size_t n) {
        return mergePieces(
            n, [&](size_t k) -> const PointPart& { return points_[keyed_[first + k].second]; });
      });
    } else {
      atoms_.clear();
      pieces_.atoms(s_, p, limit_, atoms_);
      for (uint32_t i = 0; i < atoms_.size(); ++i)
        keyed_.push_back({key(atoms_[i].centroid, piece.centroid), i});
      addCells(out, [&](size_t first, size_t n) {
        return mergePieces(
            n, [&](size_t k) -> const Piece& { return atoms_[keyed_[first + k].second]; });
      });
    }
    return packed.extent;
  }

 private:
  uint64_t key(const dvec3& centroid, const dvec3& origin) const {
    const dvec3 q = (centroid - origin) / cell_ + 1048576.0;  // 2^20 each way
    const auto coord = [](double v) { return uint64_t(std::clamp(v, 0.0, 2097151.0)); };
    return coord(q.x) << 42 | coord(q.y) << 21 | coord(q.z);
  }
  // The atoms cell by cell (keyed_ sorted), each cell's merged by `merge`.
  template <typename Merge>
  void addCells(Samples& out, const Merge& merge) {
    std::sort(keyed_.begin(), keyed_.end());
    for (size_t i = 0; i < keyed_.size();) {
      size_t j = i;
      while (j < keyed_.size() && keyed_[j].first == keyed_[i].first) ++j;
      addSample(out, merge(i, j - i));
      i = j;
    }
  }
  const LevelPieces& pieces_;
  const std::vector<PackedPiece>& whole_;
  PackedPiece* make_base_;
  uint32_t s_;
  double max_extent_, limit_, cell_;
  std::vector<Piece> atoms_;
  std::vector<PointPart> points_;                     // atoms that are faces
  std::vector<std::pair<uint64_t, uint32_t>> keyed_;  // (cell key, atom) of one long patch
};

Samples patchSamples(LevelPieces& pieces, const Level& level, uint32_t s, double max_extent,
                     const SearchOrder& order, bool parallel) {
  // Level 0's pieces pending: the cut makes them (PatchCutter), and each slot's extent with them.
  PackedPiece* make_base = s == 0 ? pieces.pendingBase() : nullptr;
  if (make_base == nullptr) pieces.level(s);
  const uint32_t patches = level.patchCount();
  Samples out;
  out.patch_offsets.assign(size_t{patches} + 1, 0);
  out.patch_extent.assign(patches, 0.0f);
  if (!parallel || omp_get_max_threads() == 1) {  // straight into `out`: the same samples
    PatchCutter cutter(pieces, s, max_extent, make_base);
    for (uint32_t slot = 0; slot < patches; ++slot) {
      out.patch_extent[slot] = cutter.append(order.children[slot], out);
      out.patch_offsets[slot + 1] = static_cast<uint32_t>(out.size());
    }
    if (make_base != nullptr) pieces.basePieceMade();
    return out;
  }
  // Blocks of slots cut on every thread, appended in slot order: the same samples in the same
  // places as on one thread, with a wave's blocks (some MB) beside the field's samples, not a
  // second copy of them (at 10M faces the second field's are 123 MB; cutting was a second of one
  // thread's time there).
  struct alignas(64) Block {
    Samples samples;
  };
  inOrderedBlocks<Block>(
      patches, 512, 32, [&] { return PatchCutter(pieces, s, max_extent, make_base); },
      [&](PatchCutter& cutter, Block& block, uint32_t begin, uint32_t end) {
        block.samples.data.clear();
        for (uint32_t slot = begin; slot < end; ++slot) {
          out.patch_extent[slot] = cutter.append(order.children[slot], block.samples);
          out.patch_offsets[slot + 1] = static_cast<uint32_t>(block.samples.size());  // in block
        }
      },
      [&](const Block& block, uint32_t begin, uint32_t end) {
        const auto base = static_cast<uint32_t>(out.size());
        for (uint32_t slot = begin; slot < end; ++slot) out.patch_offsets[slot + 1] += base;
        out.data.append(block.samples.data.data(), block.samples.data.size());
      });
  if (make_base != nullptr) pieces.basePieceMade();
  return out;
}

// ------------------------------------------------------------------------------------------------
// [Fields]

// The samples one owner patch gathers, copied contiguous, one array a component (the
// components of sample slot j from component(j)), so that the kernel loop vectorises. The buffer
// only grows (to the most any owner gathered), and count says how much of it holds this owner's
// samples: resizing to each owner's count zero-filled it over and over.
struct Gathered {
  std::vector<uint32_t> picked;  // the samples' indices, collected first: picked_count of them
  size_t picked_count = 0;
  size_t count = 0;
  bool points = false;  // the samples are points (Samples::points)
  size_t size() const { return count; }
  const float* component(size_t j) const { return buffer_.data() + j * capacity_; }
  // Room for `more` picks past picked_count.
  uint32_t* reserve(size_t more) {
    if (picked.size() < picked_count + more)
      picked.resize(std::max(2 * picked.size(), picked_count + more));
    return picked.data();
  }
  // Copies the picked samples out, each sample's floats read together.
  // The count is padded to a whole number of 8-wide vectors with samples of no area and no
  // moments, which add exactly zero: the kernel loops then have no scalar remainder, which on
  // 100-200 samples a sum was a seventh of their time.
  void fill(const Samples& s) {
    count = picked_count;
    points = s.points();
    const size_t padded = (count + kLanes - 1) / kLanes * kLanes;
    if (capacity_ < padded) {
      capacity_ = std::max(2 * capacity_, padded);
      buffer_.resize(kMomentStride * capacity_);
    }
    if (points) {
      copyPicked<kPointStride>(s.data.data(), kPosition);
    } else {
      copyPicked<kMomentStride>(s.data.data(), 0);
    }
    for (size_t j = 0; j < (points ? kVectorArea + 3 : kMomentStride); ++j)
      std::fill(buffer_.data() + j * capacity_ + count, buffer_.data() + j * capacity_ + padded,
                0.0f);
    count = padded;
  }

 private:
  // Components [first, first + Stride) from samples of Stride floats each.
  template <size_t Stride>
  void copyPicked(const float* from, size_t first) {
    float* out = buffer_.data() + first * capacity_;
    const size_t capacity = capacity_;
    const uint32_t* idx = picked.data();
    // Eight samples at a time, each component's eight written together: one sample at a time
    // wrote one float to each of Stride arrays in turn (the fill was a fifth of the gathers).
    size_t k = 0;
    for (; k + 8 <= count; k += 8) {
      const float* sample[8];
      for (size_t i = 0; i < 8; ++i) sample[i] = from + Stride * size_t{idx[k + i]};
      for (size_t j = 0; j < Stride; ++j)
        for (size_t i = 0; i < 8; ++i) out[j * capacity + k + i] = sample[i][j];
    }
    for (; k < count; ++k) {
      const float* sample = from + Stride * size_t{idx[k]};
      for (size_t j = 0; j < Stride; ++j) out[j * capacity + k] = sample[j];
    }
  }
  static constexpr size_t kLanes = 8;
  std::vector<float> buffer_;  // kMomentStride components of capacity_ floats
  size_t capacity_ = 0;
};

// The kernel loops are most of the bake's time and vectorise 8 wide with AVX2 and FMA; the
// clone is picked once at load time by the CPU, so a machine gives the same bytes every run.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define AER_KERNEL_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define AER_KERNEL_CLONES
#endif

// sum over the gathered point samples of K(|c - p|) va (the field's definition, for faces).
inline __attribute__((always_inline)) glm::vec3 pointKernelSum(const Gathered& g, glm::vec3 p,
                                                               float inv_s2) {
  const size_t n = g.size();
  const float *x = g.component(kPosition), *y = g.component(kPosition + 1),
              *z = g.component(kPosition + 2);
  const float *nx = g.component(kVectorArea), *ny = g.component(kVectorArea + 1),
              *nz = g.component(kVectorArea + 2);
  float sx = 0.0f, sy = 0.0f, sz = 0.0f;
#pragma omp simd reduction(+ : sx, sy, sz)
  for (size_t i = 0; i < n; ++i) {
    const float dx = x[i] - p.x, dy = y[i] - p.y, dz = z[i] - p.z;
    const float t = std::max(0.0f, 1.0f - (dx * dx + dy * dy + dz * dz) * inv_s2);
    const float w = t * t * t;
    sx += w * nx[i];
    sy += w * ny[i];
    sz += w * nz[i];
  }
  return {sx, sy, sz};
}

// sum over the gathered samples of the kernel's second-order expansion over each, at p:
// d = c - p, t = 1 - |d|^2 / S^2 (inv_s2 = 1 / S^2); K = t^3, grad_c K = -6 t^2 d / S^2,
// H = 24 t d d^T / S^4 - 6 t^2 I / S^2; a sample contributes K va + M grad K + tr(H C) va / 2a,
// i.e. (t^3 + (t d^T C' d / S^2 - t^2 3 tr(C) / a) / S^2) va + (t^2 / S^2) (-6 M) d with the
// moments as stored (SampleSlot). Every term has a factor t, so clamping t at 0 drops the samples
// out of reach.
inline __attribute__((always_inline)) glm::vec3 kernelSum(const Gathered& g, glm::vec3 p,
                                                          float inv_s2) {
  const size_t n = g.size();
  const float *x = g.component(kPosition), *y = g.component(kPosition + 1),
              *z = g.component(kPosition + 2);
  const float *nx = g.component(kVectorArea), *ny = g.component(kVectorArea + 1),
              *nz = g.component(kVectorArea + 2), *trace = g.component(kTrace);
  const float *m0 = g.component(kMoment), *m1 = g.component(kMoment + 1),
              *m2 = g.component(kMoment + 2);
  const float *m3 = g.component(kMoment + 3), *m4 = g.component(kMoment + 4),
              *m5 = g.component(kMoment + 5);
  const float *m6 = g.component(kMoment + 6), *m7 = g.component(kMoment + 7),
              *m8 = g.component(kMoment + 8);
  const float *cxx = g.component(kCov), *cyy = g.component(kCov + 1), *czz = g.component(kCov + 2);
  const float *cxy = g.component(kCov + 3), *cxz = g.component(kCov + 4),
              *cyz = g.component(kCov + 5);
  float sx = 0.0f, sy = 0.0f, sz = 0.0f;
#pragma omp simd reduction(+ : sx, sy, sz)
  for (size_t i = 0; i < n; ++i) {
    const float dx = x[i] - p.x, dy = y[i] - p.y, dz = z[i] - p.z;
    const float t = std::max(0.0f, 1.0f - (dx * dx + dy * dy + dz * dz) * inv_s2);
    const float t2 = t * t;
    const float g1 = t2 * inv_s2;
    const float md_x = m0[i] * dx + m1[i] * dy + m2[i] * dz;
    const float md_y = m3[i] * dx + m4[i] * dy + m5[i] * dz;
    const float md_z = m6[i] * dx + m7[i] * dy + m8[i] * dz;
    // d^T C' d, C' symmetric with its off-diagonal entries doubled: row by row.
    const float dcd = dx * (cxx[i] * dx + cxy[i] * dy + cxz[i] * dz) +
                      dy * (cyy[i] * dy + cyz[i] * dz) + dz * (czz[i] * dz);
    const float w = t2 * t + (t * dcd * inv_s2 - t2 * trace[i]) * inv_s2;
    sx += w * nx[i] + g1 * md_x;
    sy += w * ny[i] + g1 * md_y;
    sz += w * nz[i] + g1 * md_z;
  }
  return {sx, sy, sz};
}

// The sums at points[0, n), into out: one call for a vertex group's or a lattice's points, the
// loop over them inside the clone (a call per point cost as much again as the sums at 10M faces).
AER_KERNEL_CLONES void kernelSums(const Gathered& g, const glm::vec3* points, size_t n,
                                  float inv_s2, glm::vec3* out) {
  if (g.points) {
    for (size_t i = 0; i < n; ++i) out[i] = pointKernelSum(g, points[i], inv_s2);
  } else {
    for (size_t i = 0; i < n; ++i) out[i] = kernelSum(g, points[i], inv_s2);
  }
}

// A coarse field's sums at the corners of a grid of side `side` round one group's vertices,
// interpolated trilinearly: the interpolant is continuous across cells, and with a side of a
// quarter sigma it stays within a few hundredths of a degree of the sums at the vertices
// (tests/test_adaptive.cpp) while a group of thousands of vertices needs some tens of sums.
class Lattice {
 public:
  explicit Lattice(double side) : side_(side) {}

  // The sums at the corners of the cells of positions[0, count), a group's vertices.
  void evaluate(const Gathered& g, const glm::vec3* positions, uint32_t count, float inv_s2) {
    for (int k = 0; k < 3; ++k) lo_[k] = INT64_MAX, hi_[k] = INT64_MIN;
    for (uint32_t i = 0; i < count; ++i) {
      const glm::vec3 p = positions[i];
      for (int k = 0; k < 3; ++k) {
        const int64_t c = cell(p[k]);
        lo_[k] = std::min(lo_[k], c), hi_[k] = std::max(hi_[k], c + 1);
      }
    }
    for (int k = 0; k < 3; ++k) dims_[k] = hi_[k] - lo_[k] + 1;
    const size_t corners = size_t(dims_[0] * dims_[1] * dims_[2]);
    needed_.assign(corners, 0);
    sums_.resize(corners);
    for (uint32_t i = 0; i < count; ++i) {
      const glm::vec3 p = positions[i];
      const size_t base = index(cell(p.x), cell(p.y), cell(p.z));
      for (int k = 0; k < 8; ++k) needed_[base + offset(k)] = 1;
    }
    corners_.clear();
    corner_index_.clear();
    for (int64_t z = 0; z < dims_[2]; ++z)
      for (int64_t y = 0; y < dims_[1]; ++y)
        for (int64_t x = 0; x < dims_[0]; ++x) {
          const size_t i = size_t((z * dims_[1] + y) * dims_[0] + x);
          if (!needed_[i]) continue;
          corners_.emplace_back(float(double(lo_[0] + x) * side_),
                                float(double(lo_[1] + y) * side_),
                                float(double(lo_[2] + z) * side_));
          corner_index_.push_back(i);
        }
    corner_sums_.resize(corners_.size());
    kernelSums(g, corners_.data(), corners_.size(), inv_s2, corner_sums_.data());
    for (size_t k = 0; k < corners_.size(); ++k) sums_[corner_index_[k]] = corner_sums_[k];
  }

  // The interpolated sum at p, one of the positions evaluated.
  glm::vec3 at(glm::vec3 p) const {
    const double u[3] = {double(p.x) / side_, double(p.y) / side_, double(p.z) / side_};
    const int64_t c[3] = {int64_t(std::floor(u[0])), int64_t(std::floor(u[1])),
                          int64_t(std::floor(u[2]))};  // cell(p): the same quotients
    double f[3];
    for (int k = 0; k < 3; ++k) f[k] = std::clamp(u[k] - double(c[k]), 0.0, 1.0);
    const size_t base = index(c[0], c[1], c[2]);
    glm::dvec3 sum(0.0);
    for (int k = 0; k < 8; ++k) {
      const double w =
          (k & 1 ? f[0] : 1.0 - f[0]) * (k & 2 ? f[1] : 1.0 - f[1]) * (k & 4 ? f[2] : 1.0 - f[2]);
      sum += w * glm::dvec3(sums_[base + offset(k)]);
    }
    return glm::vec3(sum);
  }

 private:
  int64_t cell(float x) const { return int64_t(std::floor(double(x) / side_)); }
  size_t index(int64_t x, int64_t y, int64_t z) const {
    return size_t(((z - lo_[2]) * dims_[1] + (y - lo_[1])) * dims_[0] + (x - lo_[0]));
  }
  // Corner k (bits x, y, z) of a cell, as an index step.
  size_t offset(int k) const {
    return size_t(((k >> 2 & 1) * dims_[1] + (k >> 1 & 1)) * dims_[0] + (k & 1));
  }
  double side_;
  int64_t lo_[3] = {}, hi_[3] = {}, dims_[3] = {};
  std::vector<uint8_t> needed_;
  std::vector<glm::vec3> sums_;
  std::vector<glm::vec3> corners_, corner_sums_;  // the needed corners, in index order
  std::vector<size_t> corner_index_;
};

// Fields are made at 16 bits a component, snorm (SPEC §8.2's fields need no more: 0.002 degrees):
// at 10M faces a field is 30 MB, not 60, and the bake holds up to four.
constexpr float kFieldScale = kFieldComponentScale;
constexpr auto packComponent = packFieldComponent;

FieldNormals pack(const std::vector<float>& normals) {
  FieldNormals out(normals.size());
  for (size_t i = 0; i < normals.size(); ++i) out[i] = packComponent(normals[i]);
  return out;
}

}  // namespace

uint32_t smoothingPasses(const Mesh& mesh, double sigma) {
  const uint32_t face_count = mesh.faceCount();
  const uint32_t* idx = mesh.indices.data();
  double edge_sum = 0.0;
  for (uint32_t f = 0; f < face_count; ++f)
    for (int k = 0; k < 3; ++k)
      edge_sum +=
          glm::length(mesh.position(idx[3 * f + k]) - mesh.position(idx[3 * f + (k + 1) % 3]));
  const double spread = face_count > 0 ? 0.58 * edge_sum / (3.0 * face_count) : 0.0;
  if (!(spread > 0.0) || !(sigma > 0.0)) return 1;
  return static_cast<uint32_t>(
      std::clamp<long>(std::lround((sigma / spread) * (sigma / spread)), 1, 8));
}

std::vector<float> smoothVertexNormals(const Mesh& mesh, const std::vector<float>& vertex_normals,
                                       uint32_t passes) {
  const uint32_t vertex_count = mesh.vertexCount();
  const uint32_t face_count = mesh.faceCount();
  if (vertex_normals.size() != 3 * size_t{vertex_count})
    throw std::invalid_argument(
        "smoothVertexNormals: " + std::to_string(vertex_normals.size() / 3) + " normals for " +
        std::to_string(vertex_count) + " vertices");
  const uint32_t* idx = mesh.indices.data();
  std::vector<float> area(face_count);
  for (uint32_t f = 0; f < face_count; ++f) {
    const glm::vec3 a = mesh.position(idx[3 * f]);
    area[f] = 0.5f * glm::length(glm::cross(mesh.position(idx[3 * f + 1]) - a,
                                            mesh.position(idx[3 * f + 2]) - a));
    if (!std::isfinite(area[f])) area[f] = 0.0f;
  }
  std::vector<float> current(vertex_normals), sum(current.size());
  for (uint32_t pass = 0; pass < passes; ++pass) {
    std::fill(sum.begin(), sum.end(), 0.0f);
    for (uint32_t f = 0; f < face_count; ++f) {
      const uint32_t* t = idx + 3 * size_t{f};
      for (int c = 0; c < 3; ++c) {
        const float s = area[f] * (current[3 * size_t{t[0]} + c] + current[3 * size_t{t[1]} + c] +
                                   current[3 * size_t{t[2]} + c]);
        sum[3 * size_t{t[0]} + c] += s;
        sum[3 * size_t{t[1]} + c] += s;
        sum[3 * size_t{t[2]} + c] += s;
      }
    }
    for (uint32_t v = 0; v < vertex_count; ++v) {
      const float* n = &sum[3 * size_t{v}];
      const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (len > 1e-20f && std::isfinite(len))
        for (int c = 0; c < 3; ++c) current[3 * size_t{v} + c] = n[c] / len;
    }
  }
  return current;
}

void forEachNormalField(const Mesh& mesh, const Geometry& geometry, const Hierarchy& hierarchy,
                        const ProgressCallback& progress, const FieldConsumer& consume,
                        size_t pieces_from_mesh_above, std::vector<uint32_t> vertex_base) {
  const uint32_t vertex_count = mesh.vertexCount();
  const uint32_t face_count = mesh.faceCount();
  const uint32_t levels = static_cast<uint32_t>(hierarchy.levels.size());
  if (geometry.vertex_normals.size() != 3 * size_t{vertex_count})
    throw std::invalid_argument("levelNormalFields: the geometry does not belong to the mesh");
  if (levels == 0 || face_count == 0) return;

  if (vertex_base.empty()) vertex_base = vertexBasePatches(mesh, hierarchy.levels[0]);
  if (vertex_base.size() != vertex_count)
    throw std::invalid_argument(
        "levelNormalFields: the vertex base patches do not belong to the mesh");
  std::vector<uint32_t> unreferenced;  // vertices no face uses: they keep their own normal
  for (uint32_t v = 0; v < vertex_count; ++v)
    if (vertex_base[v] == kInvalid) unreferenced.push_back(v);
  const float bound_radius = boundingSphere(mesh).radius;
  double total_area = 0.0;
  for (const float a : hierarchy.levels[0].patch_area) total_area += a;
  const double vertex_area = total_area / std::max<uint32_t>(vertex_count, 1);
  std::vector<double> level_radius(levels), sigmas(levels);
  std::vector<uint32_t> sample_levels(levels);
  for (uint32_t h = 0; h < levels; ++h) {
    double area = 0.0;
    for (float a : hierarchy.levels[h].patch_area) area += a;
    level_radius[h] =
        std::sqrt(area / std::max<uint32_t>(hierarchy.levels[h].patchCount(), 1) / kPi);
  }
  for (uint32_t h = 0; h < levels; ++h) {
    // sigma: the radius of the level's mean patch (SPEC §8.2: the level's own scale). The mean
    // over all patches, not the dominant ones: §2.3's interval starts at the most frequent size,
    // which on these levels is often a leftover of a few faces.
    // At most a quarter of the bounding radius: wider, the kernel reaches round a closed surface
    // onto its far side, where the normals cancel, and the field loses its sense (and accuracy).
    sigmas[h] = std::min(level_radius[h], kMaxSigmaRadii * double(bound_radius));
    // The samples: the coarsest level whose patches are at most 0.6 as wide as sigma (the one
    // below, unless sigma was capped), its longer patches in pieces (patchSamples), so that the
    // kernel's expansion over each holds. The finest field sums over the faces themselves.
    uint32_t sample_level = h > 0 ? h - 1 : 0;
    while (sample_level > 0 && level_radius[sample_level] > 0.6 * sigmas[h]) --sample_level;
    sample_levels[h] = sample_level;
  }
  // Vertices are gathered for in groups (below): by the sample level's patches, or where those
  // hold only a few vertices each, by the walked level's. A group's gather (the search and the
  // copy) is shared by its vertices, a sum is each vertex's own; the larger group gathers more
  // samples out of its vertices' reach (1.3-1.7x), which the point sums of the finest field and
  // the sums of the second, over patches of some 7 vertices, cost less than the gathers saved
  // (161k terrain: those fields 16-18% faster), and the third field's, over patches of 28, more.
  std::vector<uint32_t> grouping_levels(levels);
  bool grouping_rises = true;  // then the base patches are read by the first grouping only
  for (uint32_t h = 0; levels > 1 && h < levels; ++h) {
    const uint32_t s = sample_levels[h];
    const bool walk_groups =
        double(vertex_count) <
        kMinGroupVertices * double(std::max(hierarchy.levels[s].patchCount(), 1u));
    grouping_levels[h] = walk_groups ? s + 1 : s;
    if (h > 0 && grouping_levels[h] < grouping_levels[h - 1]) grouping_rises = false;
  }
  // A field whose sigma was capped as the one before it was (a closed surface's top levels) is
  // that field again: the same sigma, the same samples, the same sums. It is passed on as a copy
  // of it, not made twice (the relief sphere's sixth field: 6% of its bake). Only among the fields
  // after the one that stops cutting every base patch into its faces (cutOnlyWider below), whose
  // samples are cut alike.
  const uint32_t release_field = std::min(2u, levels - 1);
  const auto repeats = [&](uint32_t h) {
    return h > release_field + 1 && sigmas[h] == sigmas[h - 1] &&
           sample_levels[h] == sample_levels[h - 1];
  };
  FieldNormals repeated;  // the field before, while the next one repeats it
  bool repeated_on_grid = false;
  std::optional<LevelPieces> pieces;  // not for one level
  // The vertices by the patches of level grouped_level (CSR) and each group's reach, kept from
  // field to field: the first three fields group by the same level (at 10M faces the sort and
  // the reaches were 50-95 ms a field), and the next grouping reuses the arrays' memory.
  uint32_t grouped_level = kInvalid;
  std::vector<uint32_t> group_offsets, grouped;
  std::vector<float> vertex_reach;  // each group's farthest vertex from its centroid
  for (uint32_t h = 0; h < levels; ++h) {
    if (progress)
      progress("normal field " + std::to_string(h + 1) + " of " + std::to_string(levels),
               float(h) / float(levels));
    if (repeats(h)) {
      FieldNormals field = h + 1 < levels && repeats(h + 1) ? repeated : std::move(repeated);
      consume(h + 1, float(sigmas[h]), repeated_on_grid, std::move(field));
      continue;
    }
    const double sigma = sigmas[h];
    const double support = kSupportSigmas * sigma;
    const float inv_s2 = support > 0.0 ? float(1.0 / (support * support)) : 0.0f;
    if (h == 0 && levels == 1) {
      // One level: no coarser level to search by; passes of the one-ring mean reach about the
      // same spread (one-sided where the triangles are, e.g. round a UV sphere's pole).
      consume(
          1, float(sigma), false,
          pack(smoothVertexNormals(mesh, geometry.vertex_normals, smoothingPasses(mesh, sigma))));
      continue;
    }
    // Each field frees arrays of the one before (its samples, the shading's scratch) and allocates
    // its own: the freed heap pages go back first, or the peak is what the fields once held (at
    // 10M faces 50-90 MB above what they hold).
    releaseFreedMemory();
    const uint32_t sample_level = sample_levels[h];
    if (!pieces) pieces.emplace(mesh, hierarchy, face_count > pieces_from_mesh_above);
    const Level& below = hierarchy.levels[sample_level];
    const Level& walk = hierarchy.levels[sample_level + 1];  // searched breadth first
    // The samples and the levels searched, in search order (the faces are laid out in the
    // finest field's).
    SearchOrder own_order;
    if (h > 0) own_order = searchOrder(below, walk);
    const SearchOrder& order = h == 0 ? pieces->faceOrder() : own_order;
    Samples cut;  // the field's own samples, unless they are the faces
    if (h > 0)
      cut = patchSamples(*pieces, below, sample_level, kMaxSampleExtentSigmas * sigma, order,
                         vertex_count > kParallelVertices);
    if (h == release_field) {
      // A field cuts a base patch into its faces where the patch is wider than its sample extent
      // (sampling level 0) or its atoms' limit: up to field 3 nearly every base patch, after it
      // the few wider than twice as much.
      double wider = std::numeric_limits<double>::infinity();
      for (uint32_t k = h + 1; k < levels; ++k)
        wider = std::min(wider,
                         (sample_levels[k] == 0 ? 1.0 : 0.5) * kMaxSampleExtentSigmas * sigmas[k]);
      pieces->cutOnlyWider(wider);
      pieces->freeFacePoints();  // no field after this one cuts every base patch
    }
    const Samples& finer = h == 0 ? pieces->faces() : cut;
    releaseFreedMemory();  // the cut's blocks

    // What the breadth-first search below reads, by rank and slot (SearchOrder): the walked
    // level's patches with their neighbours, and its children, the sample level's patches, with
    // their samples.
    const uint32_t walked = walk.patchCount();
    const uint32_t children_count = below.patchCount();
    const uint32_t grouping_level = grouping_levels[h];
    const bool walk_groups = grouping_level != sample_level;
    const Level& grouping = hierarchy.levels[grouping_level];
    const uint32_t groups = grouping.patchCount();
    struct Walked {
      glm::vec3 centroid;
      float reach;  // the farthest of its children's samples from its centroid
      uint32_t child_begin, child_end, neighbour_begin, neighbour_end;
      uint32_t first, last;  // its children's samples, which lie together
    };
    struct Child {
      glm::vec3 centroid;
      float extent;
      uint32_t first, last;  // its samples
    };
    std::vector<Walked> walked_nodes(walked);
    std::vector<Child> child_nodes(children_count);
    const bool parallel = vertex_count > kParallelVertices;
#pragma omp parallel for schedule(static, 4096) if (parallel)
    for (int64_t si = 0; si < int64_t(children_count); ++si) {
      const auto slot = static_cast<uint32_t>(si);
      child_nodes[slot] = {below.centroid(order.children[slot]), finer.patch_extent[slot],
                           finer.patch_offsets[slot], finer.patch_offsets[slot + 1]};
    }
    // The nodes' neighbour lists by rank, CSR: their places first (one pass on one thread), then
    // the nodes on every thread, each its own, with their reaches (a pass over every sample).
    uint32_t neighbours_total = 0;
    for (uint32_t r = 0; r < walked; ++r) {
      walked_nodes[r].neighbour_begin = neighbours_total;
      neighbours_total += static_cast<uint32_t>(walk.neighbours(order.walk_order[r]).size());
      walked_nodes[r].neighbour_end = neighbours_total;
    }
    std::vector<uint32_t> neighbour_ranks(neighbours_total);
#pragma omp parallel for schedule(dynamic, 64) if (parallel)
    for (int64_t ri = 0; ri < int64_t(walked); ++ri) {
      const auto r = static_cast<uint32_t>(ri);
      const uint32_t q = order.walk_order[r];
      Walked& node = walked_nodes[r];
      node.centroid = walk.centroid(q);
      node.child_begin = order.child_offsets[r], node.child_end = order.child_offsets[r + 1];
      node.first = finer.patch_offsets[node.child_begin];
      node.last = finer.patch_offsets[node.child_end];
      uint32_t at = node.neighbour_begin;
      for (const uint32_t n : walk.neighbours(q)) neighbour_ranks[at++] = order.rank[n];
      float reach = 0.0f;
      for (uint32_t k = node.first; k < node.last; ++k)
        reach = std::max(reach, glm::length(finer.position(k) - node.centroid));
      node.reach = reach;
    }
    // Vertices in groups by the grouping level's patch of their first face, CSR: a group gathers
    // the samples once for all its vertices, and being no larger than a walked patch, it gathers
    // few that lie out of every vertex's reach. Each group's in ascending order, on every thread
    // (stableBucketSort).
    if (grouping_level != grouped_level) {
      // Each vertex's group: its base patch's ancestor, or once the base patches are freed (below),
      // its group before, mapped up (the grouping level only rises).
      std::vector<uint32_t> ancestor;
      std::vector<uint32_t> group_of;  // vertices: where vertex_base is freed
      if (!vertex_base.empty()) {
        // The level may have dropped its faces (Hierarchy::dropUpperLevelFaces): through the base.
        ancestor = hierarchy.baseAncestors(grouping_level);
      } else {
        if (grouping_level < grouped_level)
          throw std::logic_error("forEachNormalField: the grouping level fell");
        ancestor.resize(hierarchy.levels[grouped_level].patchCount());
        for (uint32_t q = 0; q < ancestor.size(); ++q) {
          uint32_t a = q;
          for (uint32_t k = grouped_level; k < grouping_level; ++k)
            a = hierarchy.levels[k].patch_parent[a];
          ancestor[q] = a;
        }
        group_of.assign(vertex_count, kInvalid);
        for (uint32_t q = 0; q + 1 < group_offsets.size(); ++q)
          for (uint32_t i = group_offsets[q]; i < group_offsets[q + 1]; ++i)
            group_of[grouped[i]] = ancestor[q];
      }
      const bool from_base = !vertex_base.empty();
      stableBucketSort(
          vertex_count, groups, parallel,
          [&](uint32_t v, const auto& put) {
            const uint32_t b = from_base ? vertex_base[v] : group_of[v];
            if (b != kInvalid) put(from_base ? ancestor[b] : b, v);  // else unreferenced
          },
          group_offsets, grouped);
      grouped_level = grouping_level;
      // The base patches are read for no more than this (at 10M faces 20 MB beside the finest
      // field's points, its peak): the next grouping maps these groups up.
      if (from_base && grouping_rises) {
        vertex_base = std::vector<uint32_t>();
        releaseFreedMemory();
      }
      vertex_reach.assign(groups, 0.0f);
      // In chunks of a few groups: the coarse fields group by a few hundred patches of thousands
      // of vertices each, which chunks of 256 left to one thread.
#pragma omp parallel for schedule(dynamic, 8) if (parallel)
      for (int64_t qi = 0; qi < int64_t(groups); ++qi) {
        const auto q = static_cast<uint32_t>(qi);
        const glm::vec3 cq = grouping.centroid(q);
        float reach = 0.0f;
        for (uint32_t i = group_offsets[q]; i < group_offsets[q + 1]; ++i)
          reach = std::max(reach, glm::length(mesh.position(grouped[i]) - cq));
        vertex_reach[q] = reach;
      }
    }

    const std::vector<uint32_t> group_order = walk_groups ? order.walk_order : mortonOrder(below);
    // Coarse fields are smooth over many vertices: their sums are made at the corners of a grid
    // of side kGridSigmas sigma and interpolated trilinearly to the vertices (Lattice), once the
    // grid's cells hold several vertices each.
    const double grid_side = kGridSigmas * sigma;
    // (A grid of over a million cells across the model never has many vertices to a cell; the
    // bound keeps cell indices far from overflow on any finite mesh.)
    const bool on_grid = grid_side > 0.0 && double(bound_radius) < 1e6 * grid_side &&
                         grid_side * grid_side >= kGridVerticesPerCell * vertex_area;
    const float corner_reach = on_grid ? float(std::sqrt(3.0) * grid_side) : 0.0f;
    // Made once the samples are (at 10M faces 30 MB less at the second field's cut). Unwritten
    // (FilledVector): every vertex is written below, in its group or as unreferenced.
    FieldNormals field_normals(3 * size_t{vertex_count});
    int16_t* field = field_normals.data();
    // Chunks of up to 64 groups, and at least 8 chunks a thread: the coarsest fields have a few
    // hundred groups or fewer (at 10M faces the top field's 120 of 40k vertices each, whose two
    // chunks of 64 kept one thread busy 0.2 s and the other 0.11 s).
    const int chunk = int(
        std::clamp<uint32_t>(groups / (8 * uint32_t(std::max(omp_get_max_threads(), 1))), 1u, 64u));
#pragma omp parallel if (parallel)
    {
      Gathered gathered;
      Lattice lattice(grid_side);
      std::vector<uint32_t> queue, mark(walked, kInvalid);
      std::vector<glm::vec3> positions, sums;  // a group's vertices and their sums
#pragma omp for schedule(dynamic, chunk)
      for (int64_t gi = 0; gi < int64_t(groups); ++gi) {
        const uint32_t group = group_order[size_t(gi)];
        if (group_offsets[group] == group_offsets[group + 1]) continue;
        // Every finer sample within the support of one of the group's vertices: breadth first
        // over the walked level's patches whose children can reach that far, from the group
        // itself (walk_groups) or its parent.
        const glm::vec3 cg = grouping.centroid(group);
        const float reach = float(support) + vertex_reach[group] + corner_reach;
        const float reach2 = reach * reach;
        const uint32_t start =
            walk_groups ? order.rank[group] : order.rank[below.patch_parent[group]];
        gathered.picked_count = 0;
        queue.clear();
        queue.push_back(start);
        mark[start] = group;
        for (size_t head = 0; head < queue.size(); ++head) {
          const Walked& node = walked_nodes[queue[head]];
          if (glm::length(node.centroid - cg) + node.reach < reach) {  // all its samples
            uint32_t* picked = gathered.reserve(node.last - node.first);
            size_t& count = gathered.picked_count;
            for (uint32_t k = node.first; k < node.last; ++k) picked[count++] = k;
          } else {
            for (uint32_t i = node.child_begin; i < node.child_end; ++i) {
              const Child& child = child_nodes[i];
              const uint32_t first = child.first, last = child.last;
              uint32_t* picked = gathered.reserve(last - first);
              size_t& count = gathered.picked_count;
              if (last - first > 1) {  // several samples: all out of reach, or all within?
                const float d = glm::length(child.centroid - cg);
                if (d >= reach + child.extent) continue;
                if (d + child.extent < reach) {
                  for (uint32_t k = first; k < last; ++k) picked[count++] = k;
                  continue;
                }
              }
              for (uint32_t k = first; k < last; ++k) {  // without a branch to mispredict
                const float* at = finer.sample(k) + kPosition;
                const float dx = at[0] - cg.x, dy = at[1] - cg.y, dz = at[2] - cg.z;
                picked[count] = k;
                count += dx * dx + dy * dy + dz * dz < reach2 ? 1 : 0;
              }
            }
          }
          for (uint32_t i = node.neighbour_begin; i < node.neighbour_end; ++i) {
            const uint32_t n = neighbour_ranks[i];
            if (mark[n] == group) continue;
            mark[n] = group;
            const glm::vec3 d = walked_nodes[n].centroid - cg;
            const float limit = reach + walked_nodes[n].reach;
            if (glm::dot(d, d) < limit * limit) queue.push_back(n);
          }
        }
        gathered.fill(finer);
        const uint32_t* members = grouped.data() + group_offsets[group];
        const uint32_t member_count = group_offsets[group + 1] - group_offsets[group];
        // The members' positions, read once (scattered over the mesh's vertices) for the sums
        // or the lattice's cells, its corners and its interpolation.
        positions.resize(member_count);
        for (uint32_t i = 0; i < member_count; ++i) positions[i] = mesh.position(members[i]);
        if (on_grid) {
          lattice.evaluate(gathered, positions.data(), member_count, inv_s2);
        } else {
          sums.resize(member_count);
          kernelSums(gathered, positions.data(), member_count, inv_s2, sums.data());
        }
        for (uint32_t i = 0; i < member_count; ++i) {
          const uint32_t v = members[i];
          const glm::vec3 sum = on_grid ? lattice.at(positions[i]) : sums[i];
          const float len = glm::length(sum);
          const glm::vec3 n =
              len > 1e-20f && std::isfinite(len) ? sum / len : geometry.vertexNormal(v);
          for (int k = 0; k < 3; ++k) field[3 * size_t{v} + k] = packComponent(n[k]);
        }
      }
    }
    // Unreferenced vertices keep their own normal.
    for (const uint32_t v : unreferenced)
      for (int k = 0; k < 3; ++k)
        field[3 * size_t{v} + k] = packComponent(geometry.vertex_normals[3 * size_t{v} + k]);
    // The finest field is made: its points go, and level 0's pieces are made in their place, before
    // the field is shaded (whose arrays lay beside the points, at 10M faces the bake's peak). Made
    // before that field, the pieces lay beside its points and arrays.
    if (h == 0) pieces->dropFacePoints();
    if (h + 1 < levels && repeats(h + 1)) {
      repeated = field_normals;
      repeated_on_grid = on_grid;
    }
    consume(h + 1, float(sigma), on_grid, std::move(field_normals));
  }
}

std::vector<uint32_t> vertexBasePatches(const Mesh& mesh, const Level& base) {
  const uint32_t face_count = mesh.faceCount();
  if (base.face_patch.size() != face_count)
    throw std::invalid_argument("vertexBasePatches: the base level has no faces of the mesh");
  std::vector<uint32_t> vertex_base(mesh.vertexCount(), kInvalid);
  for (uint32_t f = face_count; f-- > 0;)
    for (int k = 0; k < 3; ++k) vertex_base[mesh.indices[3 * size_t{f} + k]] = base.face_patch[f];
  return vertex_base;
}

std::vector<uint32_t> releaseBaseForFields(const Mesh& mesh, Level& base) {
  std::vector<uint32_t> vertex_base = vertexBasePatches(mesh, base);
  // Of the base level the fields read patch_offsets, patch_faces, patch_size, patch_centroid,
  // patch_area and patch_parent; the walked levels (1 and up) alone are searched by adjacency.
  base.face_patch = std::vector<uint32_t>();
  base.patch_sn = std::vector<float>();
  base.patch_pn = std::vector<float>();
  base.patch_seed = std::vector<uint32_t>();
  base.adj_offsets = std::vector<uint32_t>();
  base.adj_data = std::vector<uint32_t>();
  return vertex_base;
}

NormalFields levelNormalFields(const Mesh& mesh, const Geometry& geometry,
                               const FaceAdjacency& adjacency, const Hierarchy& hierarchy,
                               const ProgressCallback& progress) {
  const uint32_t vertex_count = mesh.vertexCount();
  const uint32_t levels = static_cast<uint32_t>(hierarchy.levels.size());
  if (adjacency.faceCount() != mesh.faceCount())
    throw std::invalid_argument("levelNormalFields: the adjacency does not belong to the mesh");
  NormalFields out;
  out.vertex_count = vertex_count;
  out.field_count = levels + 1;
  out.normals.resize(size_t{out.field_count} * vertex_count * 3);
  out.sigma.assign(out.field_count, 0.0f);
  out.interpolated.assign(out.field_count, 0);
  std::copy(geometry.vertex_normals.begin(), geometry.vertex_normals.end(), out.normals.begin());
  forEachNormalField(mesh, geometry, hierarchy, progress,
                     [&](uint32_t j, float sigma, bool interpolated, FieldNormals field) {
                       out.sigma[j] = sigma;
                       out.interpolated[j] = interpolated ? 1 : 0;
                       float* to = out.normals.data() + size_t{j} * field.size();
                       for (size_t i = 0; i < field.size(); ++i)
                         to[i] = float(field[i]) / kFieldScale;
                     });
  return out;
}

// ------------------------------------------------------------------------------------------------
// [Shading]

namespace {

// Component i of a field held as floats (the vertex normals) or as snorm16 (the fields).
inline double component(const float* normals, size_t i) {
  return normals[i];
}
inline double component(const int16_t* normals, size_t i) {
  return double(float(normals[i]) / kFieldScale);
}

// A non-decreasing map from float to byte, f, as the 255 least floats where it steps up: an
// exponential a vertex (at 10M vertices and 8 levels, about a second) becomes a binary search of
// 8 steps, with f's own values (each step is found by bisection over the floats' order, with f
// itself). Non-finite arguments go to f.
class ToneSteps {
 public:
  template <typename F>
  explicit ToneSteps(const F& f) : f_(f) {
    // Floats as unsigned keys in their numeric order, finite ones only.
    const auto key = [](float x) {
      const uint32_t u = std::bit_cast<uint32_t>(x);
      return u & 0x80000000u ? ~u : u | 0x80000000u;
    };
    const auto value = [](uint32_t k) {
      return std::bit_cast<float>(k & 0x80000000u ? k & 0x7fffffffu : ~k);
    };
    const uint32_t lo = key(-std::numeric_limits<float>::max());
    const uint32_t hi = key(std::numeric_limits<float>::max());
    step_[0] = -std::numeric_limits<float>::infinity();
    for (uint32_t b = 1; b < 256; ++b) {
      // The least finite x with f(x) >= b, or +infinity where there is none.
      if (f(value(hi)) < b) {
        step_[b] = std::numeric_limits<float>::infinity();
        continue;
      }
      uint32_t l = lo, h = hi;  // f(value(h)) >= b
      while (l < h) {
        const uint32_t m = l + (h - l) / 2;
        if (f(value(m)) >= b)
          h = m;
        else
          l = m + 1;
      }
      step_[b] = value(l);
    }
  }
  uint8_t operator()(float x) const {
    if (!std::isfinite(x)) return f_(x);
    uint32_t at = 0;  // the last step at or below x
    for (uint32_t half = 128; half > 0; half /= 2) at += step_[at + half] <= x ? half : 0;
    return static_cast<uint8_t>(at);
  }

 private:
  std::function<uint8_t(float)> f_;
  float step_[256];
};

// The light and tilt of one vertex (SPEC §8.3), written out component by component in the
// order glm's dot, length and normalize (v * (1 / sqrt(v . v))) take, so that the loops below
// vectorise: the same doubles as glm's form gave.
struct TiltFrame {
  double kx, ky, kz, cos_z, sin_z;
};
template <typename Reference, typename Detail>
inline __attribute__((always_inline)) uint64_t tiltRange(const Reference* reference_normals,
                                                         const Detail* detail_normals,
                                                         const TiltFrame& f, size_t begin,
                                                         size_t end, float* out) {
  uint64_t shadowed = 0;
  for (size_t v = begin; v < end; ++v) {
    const double rx = component(reference_normals, 3 * v),
                 ry = component(reference_normals, 3 * v + 1),
                 rz = component(reference_normals, 3 * v + 2);
    const double dx = component(detail_normals, 3 * v), dy = component(detail_normals, 3 * v + 1),
                 dz = component(detail_normals, 3 * v + 2);
    // The light of SPEC §3.3 on the reference normal, its azimuth from the key direction's
    // tangent part; where the key faces along the normal the tangent part shrinks and the
    // light turns toward the normal instead of swinging round.
    const double kr = (f.kx * rx + f.ky * ry) + f.kz * rz;
    const double tx = f.kx - kr * rx, ty = f.ky - kr * ry, tz = f.kz - kr * rz;
    const double tl = std::max(std::sqrt((tx * tx + ty * ty) + tz * tz), kMinKeyTangent);
    const double ux = f.cos_z * rx + f.sin_z * (tx / tl), uy = f.cos_z * ry + f.sin_z * (ty / tl),
                 uz = f.cos_z * rz + f.sin_z * (tz / tl);
    const double inv = 1.0 / std::sqrt((ux * ux + uy * uy) + uz * uz);
    const double lx = ux * inv, ly = uy * inv, lz = uz * inv;
    const double x = (dx * lx + dy * ly) + dz * lz;
    shadowed += x <= 0.0 ? 1 : 0;
    // Against the reference's own light term: the reference surface is at 0 everywhere.
    out[v] = static_cast<float>((x - ((rx * lx + ry * ly) + rz * lz)) / f.sin_z);
  }
  return shadowed;
}
// The tilts of vertices [begin, end), 4 doubles wide where the CPU has AVX2 (a third of the time
// of the scalar loop). No contraction into fused multiply-adds: the clones give the same doubles,
// as the scalar loop did.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define AER_TILT_CLONES \
  __attribute__((target_clones("arch=x86-64-v3", "default"), optimize("fp-contract=off")))
#else
#define AER_TILT_CLONES
#endif
AER_TILT_CLONES uint64_t tiltRange(const int16_t* reference, const int16_t* detail,
                                   const TiltFrame& f, size_t begin, size_t end, float* out) {
  return tiltRange<int16_t, int16_t>(reference, detail, f, begin, end, out);
}
AER_TILT_CLONES uint64_t tiltRange(const int16_t* reference, const float* detail,
                                   const TiltFrame& f, size_t begin, size_t end, float* out) {
  return tiltRange<int16_t, float>(reference, detail, f, begin, end, out);
}

// SPEC §8.3's tilts for level l: reference and detail are its fields' normals (3 per vertex);
// tilt gets vertex_count floats. Returns how many vertices face away from the light.
template <typename Reference, typename Detail>
uint64_t tiltsOf(const Reference* reference_normals, const Detail* detail_normals,
                 uint32_t vertex_count, const BakeParams& params, Tilts& tilt) {
  const double zenith = double(params.zenith_deg) * (kPi / 180.0);
  const dvec3 key = glm::normalize(dvec3(params.key_light));
  const TiltFrame frame{key.x, key.y, key.z, std::cos(zenith), std::sin(zenith)};
  tilt.resize(vertex_count);
  constexpr size_t kChunk = 4096;
  const size_t chunks = (size_t{vertex_count} + kChunk - 1) / kChunk;
  uint64_t shadowed = 0;
#pragma omp parallel for schedule(static) reduction(+ : shadowed) if (vertex_count > kParallelVertices)
  for (int64_t ci = 0; ci < int64_t(chunks); ++ci) {
    const size_t begin = size_t(ci) * kChunk;
    shadowed += tiltRange(reference_normals, detail_normals, frame, begin,
                          std::min(begin + kChunk, size_t{vertex_count}), tilt.data());
  }
  return shadowed;
}

// SPEC §8.3 for level l (0-based) of `levels`: reference and detail are its fields' normals
// (3 per vertex). tilt and magnitude: scratch of vertex_count floats.
template <typename Reference, typename Detail>
LevelShading shadeLevel(uint32_t l, uint32_t levels, const Reference* reference_normals,
                        const Detail* detail_normals, uint32_t vertex_count,
                        const BakeParams& params, Tilts& tilt, std::vector<float>& magnitude) {
  const uint64_t shadowed = tiltsOf(reference_normals, detail_normals, vertex_count, params, tilt);
  // Exposure: the level's 90th percentile of |tilt| maps to its contrast in logit units.
  const size_t k90 = (9 * size_t{vertex_count}) / 10;
  const double p90 = orderStatisticOfAbs(tilt, k90, magnitude);
  LevelShading level = toneLevel(l, levelGain(l, levels, p90, params.adaptive), tilt, params);
  level.shadow_fraction = float(double(shadowed) / vertex_count);
  return level;
}

}  // namespace

uint32_t detailField(uint32_t l, const AdaptiveParams& a) {
  return l + 1 >= a.detail_lag ? l + 1 - a.detail_lag : 0;
}

std::vector<uint32_t> fieldLastUse(uint32_t levels, const AdaptiveParams& a) {
  std::vector<uint32_t> last_use(levels + 1, 0);
  for (uint32_t l = 0; l < levels; ++l) {
    last_use[l + 1] = std::max(last_use[l + 1], l);
    last_use[detailField(l, a)] = std::max(last_use[detailField(l, a)], l);
  }
  return last_use;
}

uint64_t levelTilts(const int16_t* reference, const int16_t* detail, uint32_t vertex_count,
                    const BakeParams& params, Tilts& tilt) {
  return tiltsOf(reference, detail, vertex_count, params, tilt);
}

uint64_t levelTilts(const int16_t* reference, const float* detail, uint32_t vertex_count,
                    const BakeParams& params, Tilts& tilt) {
  return tiltsOf(reference, detail, vertex_count, params, tilt);
}

double levelGain(uint32_t l, uint32_t levels, double p90, const AdaptiveParams& a) {
  const double contrast =
      levels > 1 ? a.contrast + (a.contrast_top - a.contrast) * double(l) / double(levels - 1)
                 : a.contrast;
  return std::min(double(a.gain_max), contrast / std::max(p90, 1e-9));
}

LevelShading toneLevel(uint32_t l, double gain, const Tilts& tilt, const BakeParams& params) {
  const AdaptiveParams& a = params.adaptive;
  const double floor = a.floor;
  const double mid_tone = (double(a.mid) - floor) / (1.0 - floor);
  const double logit_mid = std::log(mid_tone / (1.0 - mid_tone));
  LevelShading level;
  level.value.resize(tilt.size());
  level.exposure = static_cast<float>(gain);
  const double core = std::max(kCoreMin, kCoreFinest / std::ldexp(1.0, int(std::min(l, 60u))));
  const auto value_of = [&](float t) {
    const double x = gain * t;
    const double cored = std::copysign(std::max(std::abs(x) - core, 0.0), x);
    const double tone = 1.0 / (1.0 + std::exp(-(cored + logit_mid)));
    const double value = floor + (1.0 - floor) * tone;
    return static_cast<uint8_t>(std::lround(255.0 * std::clamp(value, 0.0, 1.0)));
  };
  const ToneSteps steps(value_of);
#pragma omp parallel for schedule(static) if (tilt.size() > kParallelVertices)
  for (int64_t v = 0; v < int64_t(tilt.size()); ++v)
    level.value[size_t(v)] = steps(tilt[size_t(v)]);
  return level;
}

std::vector<LevelShading> bakeAdaptiveShading(const Mesh& mesh, const NormalFields& fields,
                                              const BakeParams& params) {
  const uint32_t vertex_count = mesh.vertexCount();
  if (fields.vertex_count != vertex_count || fields.field_count < 2)
    throw std::invalid_argument("bakeAdaptiveShading: the normal fields do not belong to the mesh");
  const uint32_t levels = fields.field_count - 1;
  std::vector<LevelShading> out(levels);
  Tilts tilt;
  std::vector<float> magnitude;
  const size_t stride = 3 * size_t{vertex_count};
  for (uint32_t l = 0; l < levels; ++l)
    out[l] = shadeLevel(l, levels, fields.normals.data() + (l + 1) * stride,
                        fields.normals.data() + detailField(l, params.adaptive) * stride,
                        vertex_count, params, tilt, magnitude);
  return out;
}

// Above this many vertices each level's tilts are an array of its own (bakeAdaptive).
constexpr uint32_t kOwnTiltsVertices = uint32_t{1} << 21;

std::vector<LevelShading> bakeAdaptive(const Mesh& mesh, const Geometry& geometry,
                                       const Hierarchy& hierarchy, const BakeParams& params,
                                       const ProgressCallback& progress,
                                       std::vector<uint32_t> vertex_base) {
  const uint32_t vertex_count = mesh.vertexCount();
  const uint32_t levels = static_cast<uint32_t>(hierarchy.levels.size());
  std::vector<LevelShading> out(levels);
  if (levels == 0 || mesh.faceCount() == 0) return out;
  // Level l needs fields l + 1 and detailField(l) <= l + 1: each field is kept only until the last
  // level that uses it is shaded (detail_lag fields at a time, not all K + 1).
  const std::vector<uint32_t> last_use = fieldLastUse(levels, params.adaptive);
  std::vector<FieldNormals> kept(levels + 1);  // the fields still to be used as detail
  Tilts tilt;
  std::vector<float> magnitude;
  const auto consume = [&](uint32_t j, float, bool, FieldNormals normals) {
    const uint32_t l = j - 1;  // the level this field completes
    const uint32_t d = detailField(l, params.adaptive);
    out[l] = d == 0 ? shadeLevel(l, levels, normals.data(), geometry.vertex_normals.data(),
                                 vertex_count, params, tilt, magnitude)
                    : shadeLevel(l, levels, normals.data(), kept[d].data(), vertex_count, params,
                                 tilt, magnitude);
    for (uint32_t k = 1; k < j; ++k)
      if (last_use[k] <= l) kept[k] = FieldNormals();
    if (last_use[j] > l) kept[j] = std::move(normals);
    // A large mesh's tilts (20 MB at 10M faces) would lie beside the next field's samples, its
    // peak: made again for each level instead (a page fault a 2 MB page).
    if (vertex_count > kOwnTiltsVertices) tilt = Tilts();
  };
  forEachNormalField(mesh, geometry, hierarchy, progress, consume, kPiecesFromMeshFaces,
                     std::move(vertex_base));
  return out;
}

}  // namespace aer
