// The adaptive style's shading (SPEC §8.2, §8.3; docs/adaptive.md): per level, a detail normal
// and a reference normal smoothed at the scales of the levels below and of the level itself,
// the level's light built on the reference normal, and the tilt of the detail normal toward that
// light, exposed per level and toned, baked per vertex.
//
// Contents:
//   [Samples]  patches (or pieces of long ones) as quadrature samples: centroid, vector area,
//              moments
//   [Fields]   levelNormalFields: kernel sums over the samples, per owner patch
//   [Shading]  bakeAdaptiveShading: lights, tilts, exposure, tone
//
// Why kernel sums over patches: the smoothed normal field of scale sigma is the Gaussian-like
// average N(p) = normalise(sum over the surface of K(|x - p| / sigma) n(x) dA). Summed over faces
// it costs pi (2.5 sigma / e)^2 faces per vertex (Exaggerated Shading's smoothing,
// src/baselines/exaggerated.cpp, pays that: about 3200 at 12.8 edges), which at the top levels
// (hundreds of edges) would take minutes. The patches of the level below sigma's level are a
// sampling of the surface at half sigma, so the sum runs over them: 100-200 samples per vertex
// at every level. A patch is not a point, and the kernel varies across it, so each sample
// carries its first and second moments and contributes the second-order Taylor expansion of the
// kernel over it, which holds only while the patch is small against sigma: the merges leave a
// few long ones (a ring of slivers round a UV sphere's pole, a strip along a boundary), and
// those are cut into pieces (patchSamples). Against a sum over every face, on 40k-face models,
// every field is within 0.17 degrees at 300 vertices (mean 0.01-0.04); without the pieces the
// worst was 4.9 degrees, without pieces or moments 5.6 on a UV sphere, and since a level's gain
// reaches 20 on smooth surfaces, 5 degrees showed as blotches of 45/255 (tests/test_adaptive.cpp).
// The kernel K(t) = (1 - t^2 / 2.5^2)^3 is C2 at the edge of its support, so the corrections
// vanish there too and the field has no step where a sample enters or leaves it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/error.hpp"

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
// Below this length of the key direction's tangent part the light turns toward the normal.
constexpr double kMinKeyTangent = 0.25;

// ------------------------------------------------------------------------------------------------
// [Samples]
// A sample stands for a piece of surface: area-weighted centroid c, vector area va = sum of
// a_f n_f, and the moments M = sum a_f n_f (c_f - c)^T and C = sum a_f (c_f - c)(c_f - c)^T over
// its faces. Structure of arrays, float. The samples of a level for one field: each of its
// patches whose faces all lie within max_extent of the patch's centroid is one sample; a longer
// one (merges make a few: a ring of slivers round a pole, a strip along a boundary) is cut by a
// grid of cubes into pieces, one sample each, so that the kernel's expansion holds over every
// sample. Samples of patch p: [patch_offsets[p], patch_offsets[p + 1]).
struct Samples {
  std::vector<float> x, y, z, nx, ny, nz;
  std::vector<float> m;  // 9 per sample: M row-major, M_ij at [9 s + 3 i + j]
  std::vector<float> c;  // 6 per sample: C xx, yy, zz, xy, xz, yz
  std::vector<float> inv_area;
  std::vector<uint32_t> patch_offsets;  // patches + 1
  std::vector<float> patch_extent;      // patches: the farthest face centroid from the patch's
  size_t size() const { return x.size(); }
};

dvec3 faceCentroid(const Mesh& mesh, uint32_t f) {
  const uint32_t* t = mesh.indices.data() + 3 * size_t{f};
  return (dvec3(mesh.position(t[0])) + dvec3(mesh.position(t[1])) + dvec3(mesh.position(t[2]))) /
         3.0;
}

// Appends one sample: the faces [begin, end), moments about their own centroid. centroids:
// every face's (faceCentroid), computed once for all the fields.
void addSample(Samples& s, const std::vector<dvec3>& centroids, const Geometry& geometry,
               const uint32_t* begin, const uint32_t* end) {
  double area = 0.0;
  dvec3 centroid(0.0), va(0.0);
  for (const uint32_t* f = begin; f != end; ++f) {
    const double a = geometry.face_areas[*f];
    if (!(a > 0.0)) continue;
    area += a;
    centroid += a * centroids[*f];
    va += a * dvec3(geometry.faceNormal(*f));
  }
  if (area > 0.0) centroid /= area;
  double moments[15] = {};  // M (9), C (6)
  for (const uint32_t* f = begin; f != end; ++f) {
    const double a = geometry.face_areas[*f];
    if (!(a > 0.0)) continue;
    const dvec3 n(geometry.faceNormal(*f));
    const dvec3 d = centroids[*f] - centroid;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) moments[3 * i + j] += a * n[i] * d[j];
    moments[9] += a * d.x * d.x, moments[10] += a * d.y * d.y, moments[11] += a * d.z * d.z;
    moments[12] += a * d.x * d.y, moments[13] += a * d.x * d.z, moments[14] += a * d.y * d.z;
  }
  s.x.push_back(float(centroid.x)), s.y.push_back(float(centroid.y)),
      s.z.push_back(float(centroid.z));
  s.nx.push_back(float(va.x)), s.ny.push_back(float(va.y)), s.nz.push_back(float(va.z));
  for (int k = 0; k < 9; ++k) s.m.push_back(float(moments[k]));
  for (int k = 0; k < 6; ++k) s.c.push_back(float(moments[9 + k]));
  s.inv_area.push_back(area > 0.0 ? float(1.0 / area) : 0.0f);
}

Samples patchSamples(const std::vector<dvec3>& centroids, const Geometry& geometry,
                     const Level& level, double max_extent) {
  const uint32_t patches = level.patchCount();
  Samples s;
  s.patch_offsets.assign(size_t{patches} + 1, 0);
  s.patch_extent.assign(patches, 0.0f);
  // A cube of side 2 e / sqrt(3) holds no point farther than e from its centre.
  const double cell = 2.0 * max_extent / std::sqrt(3.0);
  std::vector<std::pair<uint64_t, uint32_t>> keyed;  // (cell key, face) of one long patch
  std::vector<uint32_t> run;
  for (uint32_t p = 0; p < patches; ++p) {
    const std::span<const uint32_t> faces = level.faces(p);
    const dvec3 cp(level.centroid(p));
    double extent = 0.0;
    for (const uint32_t f : faces) {
      const dvec3 d = centroids[f] - cp;
      extent = std::max(extent, glm::dot(d, d));
    }
    extent = std::sqrt(extent);
    s.patch_extent[p] = float(extent);
    if (extent <= max_extent || !(cell > 0.0)) {
      addSample(s, centroids, geometry, faces.data(), faces.data() + faces.size());
    } else {
      keyed.clear();
      for (const uint32_t f : faces) {
        const dvec3 q = (centroids[f] - cp) / cell + 1048576.0;  // 2^20 cells each way
        const auto coord = [](double v) { return uint64_t(std::clamp(v, 0.0, 2097151.0)); };
        keyed.push_back({coord(q.x) << 42 | coord(q.y) << 21 | coord(q.z), f});
      }
      std::sort(keyed.begin(), keyed.end());
      for (size_t i = 0; i < keyed.size();) {
        size_t j = i;
        run.clear();
        while (j < keyed.size() && keyed[j].first == keyed[i].first)
          run.push_back(keyed[j++].second);
        addSample(s, centroids, geometry, run.data(), run.data() + run.size());
        i = j;
      }
    }
    s.patch_offsets[p + 1] = static_cast<uint32_t>(s.size());
  }
  return s;
}

// ------------------------------------------------------------------------------------------------
// [Fields]

// The samples one owner patch gathers, copied contiguous so that the kernel loop vectorises.
struct Gathered {
  std::vector<float> x, y, z, nx, ny, nz, inv_area, m[9], c[6];
  std::vector<uint32_t> picked;  // the samples' indices, collected first
  size_t size() const { return x.size(); }
  // Copies the picked samples, one component at a time (22 short loops beat 22 push_backs a
  // sample by a factor of several: this copy was most of the fields' time).
  void fill(const Samples& s) {
    const size_t n = picked.size();
    const uint32_t* idx = picked.data();
    const auto copy = [&](std::vector<float>& to, const float* from, size_t stride, size_t offset) {
      to.resize(n);
      float* out = to.data();
      for (size_t k = 0; k < n; ++k) out[k] = from[stride * idx[k] + offset];
    };
    copy(x, s.x.data(), 1, 0), copy(y, s.y.data(), 1, 0), copy(z, s.z.data(), 1, 0);
    copy(nx, s.nx.data(), 1, 0), copy(ny, s.ny.data(), 1, 0), copy(nz, s.nz.data(), 1, 0);
    copy(inv_area, s.inv_area.data(), 1, 0);
    for (size_t k = 0; k < 9; ++k) copy(m[k], s.m.data(), 9, k);
    for (size_t k = 0; k < 6; ++k) copy(c[k], s.c.data(), 6, k);
  }
};

// sum over the gathered samples of the kernel's second-order expansion over each, at p:
// d = c - p, t = 1 - |d|^2 / S^2 (inv_s2 = 1 / S^2); K = t^3, grad_c K = -6 t^2 d / S^2,
// H = 24 t d d^T / S^4 - 6 t^2 I / S^2; a sample contributes K va + M grad K + tr(H C) va / 2a.
// Every term has a factor t, so clamping t at 0 drops the samples out of reach.
glm::vec3 kernelSum(const Gathered& g, glm::vec3 p, float inv_s2) {
  const size_t n = g.size();
  const float *x = g.x.data(), *y = g.y.data(), *z = g.z.data();
  const float *nx = g.nx.data(), *ny = g.ny.data(), *nz = g.nz.data(),
              *inv_area = g.inv_area.data();
  const float *m0 = g.m[0].data(), *m1 = g.m[1].data(), *m2 = g.m[2].data();
  const float *m3 = g.m[3].data(), *m4 = g.m[4].data(), *m5 = g.m[5].data();
  const float *m6 = g.m[6].data(), *m7 = g.m[7].data(), *m8 = g.m[8].data();
  const float *cxx = g.c[0].data(), *cyy = g.c[1].data(), *czz = g.c[2].data();
  const float *cxy = g.c[3].data(), *cxz = g.c[4].data(), *cyz = g.c[5].data();
  float sx = 0.0f, sy = 0.0f, sz = 0.0f;
#pragma omp simd reduction(+ : sx, sy, sz)
  for (size_t i = 0; i < n; ++i) {
    const float dx = x[i] - p.x, dy = y[i] - p.y, dz = z[i] - p.z;
    const float t = std::max(0.0f, 1.0f - (dx * dx + dy * dy + dz * dz) * inv_s2);
    const float t2 = t * t;
    const float g1 = -6.0f * t2 * inv_s2;
    const float md_x = m0[i] * dx + m1[i] * dy + m2[i] * dz;
    const float md_y = m3[i] * dx + m4[i] * dy + m5[i] * dz;
    const float md_z = m6[i] * dx + m7[i] * dy + m8[i] * dz;
    const float dcd = cxx[i] * dx * dx + cyy[i] * dy * dy + czz[i] * dz * dz +
                      2.0f * (cxy[i] * dx * dy + cxz[i] * dx * dz + cyz[i] * dy * dz);
    const float w = t2 * t + (12.0f * t * dcd * inv_s2 - 3.0f * t2 * (cxx[i] + cyy[i] + czz[i])) *
                                 inv_s2 * inv_area[i];
    sx += w * nx[i] + g1 * md_x;
    sy += w * ny[i] + g1 * md_y;
    sz += w * nz[i] + g1 * md_z;
  }
  return {sx, sy, sz};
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

namespace {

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

}  // namespace

NormalFields levelNormalFields(const Mesh& mesh, const Geometry& geometry,
                               const FaceAdjacency& adjacency, const Hierarchy& hierarchy,
                               const ProgressCallback& progress) {
  const uint32_t vertex_count = mesh.vertexCount();
  const uint32_t face_count = mesh.faceCount();
  const uint32_t levels = static_cast<uint32_t>(hierarchy.levels.size());
  if (geometry.vertex_normals.size() != 3 * size_t{vertex_count} ||
      geometry.face_areas.size() != face_count || adjacency.faceCount() != face_count)
    throw std::invalid_argument(
        "levelNormalFields: geometry and adjacency do not belong to the mesh");
  NormalFields out;
  out.vertex_count = vertex_count;
  out.field_count = levels + 1;
  out.normals.resize(size_t{out.field_count} * vertex_count * 3);
  std::copy(geometry.vertex_normals.begin(), geometry.vertex_normals.end(), out.normals.begin());
  out.sigma.assign(out.field_count, 0.0f);
  if (levels == 0 || face_count == 0) return out;

  const VertexFaces vertex_faces = buildVertexFaces(mesh);
  const float bound_radius = boundingSphere(mesh).radius;
  std::vector<double> level_radius(levels);
  std::vector<dvec3> centroids;  // of the faces, when a field first needs them
  for (uint32_t h = 0; h < levels; ++h) {
    double area = 0.0;
    for (float a : hierarchy.levels[h].patch_area) area += a;
    level_radius[h] =
        std::sqrt(area / std::max<uint32_t>(hierarchy.levels[h].patchCount(), 1) / kPi);
  }
  for (uint32_t h = 0; h < levels; ++h) {
    if (progress)
      progress("normal field " + std::to_string(h + 1) + " of " + std::to_string(levels),
               float(h) / float(levels));
    // sigma: the radius of the level's mean patch (SPEC §8.2: the level's own scale). The mean
    // over all patches, not the dominant ones: §2.3's interval starts at the most frequent size,
    // which on these levels is often a leftover of a few faces.
    // At most a quarter of the bounding radius: wider, the kernel reaches round a closed surface
    // onto its far side, where the normals cancel, and the field loses its sense (and accuracy).
    const double sigma = std::min(level_radius[h], kMaxSigmaRadii * double(bound_radius));
    out.sigma[h + 1] = static_cast<float>(sigma);
    const double support = kSupportSigmas * sigma;
    const float inv_s2 = support > 0.0 ? float(1.0 / (support * support)) : 0.0f;
    float* field = out.normals.data() + (size_t{h} + 1) * vertex_count * 3;
    if (h == 0 && levels == 1) {
      // One level: no coarser level to search by; passes of the one-ring mean reach about the
      // same spread (one-sided where the triangles are, e.g. round a UV sphere's pole).
      const std::vector<float> smoothed =
          smoothVertexNormals(mesh, geometry.vertex_normals, smoothingPasses(mesh, sigma));
      std::copy(smoothed.begin(), smoothed.end(), field);
      continue;
    }
    // The samples: the coarsest level whose patches are at most 0.6 as wide as sigma (the one
    // below, unless sigma was capped), its longer patches in pieces (patchSamples), so that the
    // kernel's expansion over each holds. The finest field (sigma: level 1's patches) sums over
    // level 1's patches, which are about as wide as sigma: mostly in pieces of a few faces.
    uint32_t sample_level = h > 0 ? h - 1 : 0;
    while (sample_level > 0 && level_radius[sample_level] > 0.6 * sigma) --sample_level;
    if (centroids.empty()) {
      centroids.resize(face_count);
      for (uint32_t f = 0; f < face_count; ++f) centroids[f] = faceCentroid(mesh, f);
    }
    const Samples finer = patchSamples(centroids, geometry, hierarchy.levels[sample_level],
                                       kMaxSampleExtentSigmas * sigma);

    // The finer samples (the level below's patches) grouped by their level-h parent, CSR: the
    // breadth-first search below walks level h and collects its patches' children.
    const Level& below = hierarchy.levels[sample_level];
    const Level& walk = hierarchy.levels[sample_level + 1];  // searched breadth first
    const uint32_t walked = walk.patchCount();
    const uint32_t groups = below.patchCount();
    std::vector<uint32_t> child_offsets, children;
    childLists(below, walked, child_offsets, children);
    std::vector<float> child_reach(walked, 0.0f);  // each walked patch's farthest child sample
    for (uint32_t r = 0; r < walked; ++r) {
      const glm::vec3 cr = walk.centroid(r);
      for (uint32_t i = child_offsets[r]; i < child_offsets[r + 1]; ++i) {
        const uint32_t c = children[i];
        for (uint32_t k = finer.patch_offsets[c]; k < finer.patch_offsets[c + 1]; ++k)
          child_reach[r] = std::max(
              child_reach[r], glm::length(glm::vec3(finer.x[k], finer.y[k], finer.z[k]) - cr));
      }
    }
    // Vertices in groups by the level-(h-1) patch of their first face, CSR: a group gathers the
    // samples once for all its vertices, and being smaller than a level-h patch, it gathers
    // fewer that lie out of every vertex's reach.
    std::vector<uint32_t> group_offsets(size_t{groups} + 1, 0), grouped(vertex_count),
        group_of(vertex_count, kInvalid);
    for (uint32_t v = 0; v < vertex_count; ++v) {
      if (vertex_faces.offsets[v] == vertex_faces.offsets[v + 1]) continue;  // unreferenced
      group_of[v] = below.face_patch[vertex_faces.data[vertex_faces.offsets[v]]];
      ++group_offsets[group_of[v] + 1];
    }
    for (uint32_t q = 0; q < groups; ++q) group_offsets[q + 1] += group_offsets[q];
    {
      std::vector<uint32_t> cursor(group_offsets.begin(), group_offsets.end() - 1);
      for (uint32_t v = 0; v < vertex_count; ++v)
        if (group_of[v] != kInvalid) grouped[cursor[group_of[v]]++] = v;
    }
    std::vector<float> vertex_reach(groups,
                                    0.0f);  // each group's farthest vertex from its centroid
    for (uint32_t q = 0; q < groups; ++q) {
      const glm::vec3 cq = below.centroid(q);
      for (uint32_t i = group_offsets[q]; i < group_offsets[q + 1]; ++i)
        vertex_reach[q] = std::max(vertex_reach[q], glm::length(mesh.position(grouped[i]) - cq));
    }

    const std::vector<uint32_t> group_order = mortonOrder(below);
#pragma omp parallel if (vertex_count > 65536)
    {
      Gathered gathered;
      std::vector<uint32_t> queue, mark(walked, kInvalid);
#pragma omp for schedule(dynamic, 64)
      for (int64_t gi = 0; gi < int64_t(groups); ++gi) {
        const uint32_t group = group_order[size_t(gi)];
        if (group_offsets[group] == group_offsets[group + 1]) continue;
        // Every finer sample within the support of one of the group's vertices: breadth first
        // over level h's patches whose children can reach that far, from the group's parent.
        const glm::vec3 cg = below.centroid(group);
        const float reach = float(support) + vertex_reach[group];
        const float reach2 = reach * reach;
        const uint32_t start = below.patch_parent[group];
        gathered.picked.clear();
        queue.clear();
        queue.push_back(start);
        mark[start] = group;
        for (size_t head = 0; head < queue.size(); ++head) {
          const uint32_t q = queue[head];
          for (uint32_t i = child_offsets[q]; i < child_offsets[q + 1]; ++i) {
            const uint32_t c = children[i];
            const uint32_t first = finer.patch_offsets[c], last = finer.patch_offsets[c + 1];
            if (last - first > 1) {  // a long patch in pieces: all of them out of reach?
              const glm::vec3 d = below.centroid(c) - cg;
              const float margin = reach + finer.patch_extent[c];
              if (glm::dot(d, d) >= margin * margin) continue;
            }
            for (uint32_t k = first; k < last; ++k) {
              const float dx = finer.x[k] - cg.x, dy = finer.y[k] - cg.y, dz = finer.z[k] - cg.z;
              if (dx * dx + dy * dy + dz * dz < reach2) gathered.picked.push_back(k);
            }
          }
          for (const uint32_t n : walk.neighbours(q)) {
            if (mark[n] == group) continue;
            mark[n] = group;
            const glm::vec3 d = walk.centroid(n) - cg;
            const float limit = reach + child_reach[n];
            if (glm::dot(d, d) < limit * limit) queue.push_back(n);
          }
        }
        gathered.fill(finer);
        for (uint32_t i = group_offsets[group]; i < group_offsets[group + 1]; ++i) {
          const uint32_t v = grouped[i];
          const glm::vec3 sum = kernelSum(gathered, mesh.position(v), inv_s2);
          const float len = glm::length(sum);
          const glm::vec3 n =
              len > 1e-20f && std::isfinite(len) ? sum / len : geometry.vertexNormal(v);
          field[3 * size_t{v}] = n.x, field[3 * size_t{v} + 1] = n.y,
                    field[3 * size_t{v} + 2] = n.z;
        }
      }
    }
    // Unreferenced vertices keep their own normal.
    for (uint32_t v = 0; v < vertex_count; ++v)
      if (group_of[v] == kInvalid)
        for (int k = 0; k < 3; ++k)
          field[3 * size_t{v} + k] = geometry.vertex_normals[3 * size_t{v} + k];
  }
  return out;
}

// ------------------------------------------------------------------------------------------------
// [Shading]

std::vector<LevelShading> bakeAdaptiveShading(const Mesh& mesh, const NormalFields& fields,
                                              const BakeParams& params) {
  const uint32_t vertex_count = mesh.vertexCount();
  if (fields.vertex_count != vertex_count || fields.field_count < 2)
    throw std::invalid_argument("bakeAdaptiveShading: the normal fields do not belong to the mesh");
  const AdaptiveParams& a = params.adaptive;
  const uint32_t levels = fields.field_count - 1;
  const double zenith = double(params.zenith_deg) * (kPi / 180.0);
  const double cos_z = std::cos(zenith), sin_z = std::sin(zenith);
  const double floor = a.floor;
  const double mid_tone = (double(a.mid) - floor) / (1.0 - floor);
  const double logit_mid = std::log(mid_tone / (1.0 - mid_tone));
  const dvec3 key = glm::normalize(dvec3(params.key_light));

  std::vector<LevelShading> out(levels);
  std::vector<float> tilt(vertex_count), magnitude(vertex_count);
  for (uint32_t l = 0; l < levels; ++l) {
    LevelShading& level = out[l];
    level.value.resize(vertex_count);
    const uint32_t detail_field = l + 1 >= a.detail_lag ? l + 1 - a.detail_lag : 0;
    uint64_t shadowed = 0;
#pragma omp parallel for schedule(static) reduction(+ : shadowed) if (vertex_count > 65536)
    for (int64_t vi = 0; vi < int64_t(vertex_count); ++vi) {
      const uint32_t v = static_cast<uint32_t>(vi);
      const dvec3 reference(fields.normal(l + 1, v));
      const dvec3 detail(fields.normal(detail_field, v));
      // The light of SPEC §3.3 on the reference normal, its azimuth from the key direction's
      // tangent part; where the key faces along the normal the tangent part shrinks and the
      // light turns toward the normal instead of swinging round.
      const dvec3 t = key - glm::dot(key, reference) * reference;
      const dvec3 light =
          glm::normalize(cos_z * reference + sin_z * t / std::max(glm::length(t), kMinKeyTangent));
      const double x = glm::dot(detail, light);
      if (x <= 0.0) ++shadowed;
      // Against the reference's own light term: the reference surface is at 0 everywhere.
      tilt[v] = static_cast<float>((x - glm::dot(reference, light)) / sin_z);
    }
    // Exposure: the level's 90th percentile of |tilt| maps to its contrast in logit units.
    for (uint32_t v = 0; v < vertex_count; ++v) magnitude[v] = std::abs(tilt[v]);
    const size_t k90 = (9 * size_t{vertex_count}) / 10;
    std::nth_element(magnitude.begin(), magnitude.begin() + std::ptrdiff_t(k90), magnitude.end());
    const double p90 = magnitude[k90];
    const double contrast =
        levels > 1 ? a.contrast + (a.contrast_top - a.contrast) * double(l) / double(levels - 1)
                   : a.contrast;
    const double gain = std::min(double(a.gain_max), contrast / std::max(p90, 1e-9));
    level.exposure = static_cast<float>(gain);
    for (uint32_t v = 0; v < vertex_count; ++v) {
      const double tone = 1.0 / (1.0 + std::exp(-(gain * tilt[v] + logit_mid)));
      const double value = floor + (1.0 - floor) * tone;
      level.value[v] = static_cast<uint8_t>(std::lround(255.0 * std::clamp(value, 0.0, 1.0)));
    }
    level.shadow_fraction = float(double(shadowed) / vertex_count);
  }
  return out;
}

}  // namespace aer
