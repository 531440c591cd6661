// Baked per-face shading (SPEC §4; paper §3.2 Fig. 6 and §3.3 Fig. 7).
//
// For level l and face f in patch Q: attached shadow when n_f . L_Q <= 0 (value 0); otherwise the
// mean over f's three vertices of max(0, n_v . L_Q), or, with the smooth rule, of
//   g_R(n) = sum_{P in S} m_P max(0, n . L_P) / sum_{P in S} m_P
// where R is f's smooth region, S the level-l patches with faces in R and m_P their face counts in
// R. g_R depends only on the vertex normal and (R, l), so it is evaluated once per vertex of R.
//
// The exact sum costs |S| per vertex, too much when one region covers most of a large model at
// level 1 (thousands of patches, tens of thousands of vertices). g_R(n) = n . W_R(n) with
//   W_R(n) = sum_P w_P [n . L_P > 0] L_P,  w_P = m_P / sum m,
// a piecewise constant vector field on the sphere that changes only across the great circles
// n . L_P = 0. The tabulation stores W_R at the nodes of a cube map (gnomonic projection, in which
// those great circles are straight lines) and interpolates it bilinearly within a cell. Where no
// great circle crosses a cell the interpolation is exact; where light P's circle crosses it the
// error is at most w_P |n . L_P|, below w_P times the cell's angular size. Lights of weight above
// kHeavyWeight are therefore kept out of the table and summed exactly. Only the nodes around the
// region's vertex normals are evaluated. Per region the cheaper of the two is chosen by operation
// count (SmoothSum::kAuto); tests/test_bake.cpp bounds the error against the exact sum. Measured
// there with 32 cells per cube-face edge: at most 0.19/255 on the 161k-face terrain, 0.14/255 on
// the relief sphere, 0.83/255 on a bumped grid (SPEC allows 2/255), at half the exact sum's cost.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "aer/bake.hpp"
#include "aer/error.hpp"
#include "cast_shadows.hpp"

namespace aer {

namespace {

constexpr uint32_t kDefaultTableResolution = 32;
// Lights heavier than this share of their region's faces are summed exactly, never tabulated.
constexpr float kHeavyWeight = 0.01f;
// Relative costs of the kAuto decision, in units of one exact (light, vertex) term.
constexpr double kNodeTermCost = 1.5;  // one (light, node) term of the table (3 accumulators)
constexpr double kLookupCost = 24.0;   // finding and interpolating one vertex's cell
constexpr double kMarkCost = 8.0;      // marking one vertex's four nodes
// Regions whose exact cost is below this are summed exactly without considering the table.
constexpr double kSmallRegionCost = 16384.0;

struct CsrList {
  std::vector<uint32_t> offsets, data;
};

// Faces grouped by smooth region (ascending face ids within a region), by counting sort.
CsrList regionFaces(const SmoothRegions& smooth, uint32_t face_count) {
  CsrList out;
  const uint32_t region_count = smooth.count();
  out.offsets.assign(region_count + 1, 0);
  for (uint32_t f = 0; f < face_count; ++f) ++out.offsets[smooth.face_region[f] + 1];
  for (uint32_t r = 0; r < region_count; ++r) out.offsets[r + 1] += out.offsets[r];
  out.data.resize(face_count);
  std::vector<uint32_t> cursor(out.offsets.begin(), out.offsets.end() - 1);
  for (uint32_t f = 0; f < face_count; ++f) out.data[cursor[smooth.face_region[f]]++] = f;
  return out;
}

// Light set of one region at one level, structure of arrays.
struct LightSet {
  std::vector<float> x, y, z, w;  // unit L_P and weight m_P / sum m
  void clear() {
    x.clear();
    y.clear();
    z.clear();
    w.clear();
  }
  size_t size() const { return w.size(); }
  void push(glm::vec3 l, float weight) {
    x.push_back(l.x);
    y.push_back(l.y);
    z.push_back(l.z);
    w.push_back(weight);
  }
};

// sum_P w_P max(0, n . L_P), the exact g_R(n).
float exactSum(const LightSet& s, glm::vec3 n) {
  const size_t count = s.size();
  const float* x = s.x.data();
  const float* y = s.y.data();
  const float* z = s.z.data();
  const float* w = s.w.data();
  float sum = 0.0f;
#pragma omp simd reduction(+ : sum)
  for (size_t i = 0; i < count; ++i) {
    const float d = n.x * x[i] + n.y * y[i] + n.z * z[i];
    sum += w[i] * std::max(0.0f, d);
  }
  return sum;
}

// W(n) = sum_P w_P [n . L_P > 0] L_P over a light set.
glm::vec3 positiveSum(const LightSet& s, glm::vec3 n) {
  const size_t count = s.size();
  const float* x = s.x.data();
  const float* y = s.y.data();
  const float* z = s.z.data();
  const float* w = s.w.data();
  float sx = 0.0f, sy = 0.0f, sz = 0.0f;
#pragma omp simd reduction(+ : sx, sy, sz)
  for (size_t i = 0; i < count; ++i) {
    const float d = n.x * x[i] + n.y * y[i] + n.z * z[i];
    const float m = d > 0.0f ? w[i] : 0.0f;
    sx += m * x[i];
    sy += m * y[i];
    sz += m * z[i];
  }
  return {sx, sy, sz};
}

// Cube map over the sphere of directions. Face k has major axis a = k / 2 and sign + for even k;
// its point (u, v) in [-1, 1]^2 is the direction p with p_a = ±1, p_{(a+1)%3} = u, p_{(a+2)%3} = v
// (gnomonic projection). Each face has N x N cells and (N + 1)^2 nodes.
struct CubeCell {
  uint32_t node[4];  // (i, j), (i+1, j), (i, j+1), (i+1, j+1)
  float fu, fv;      // position inside the cell, [0, 1]
};

class CubeMap {
 public:
  explicit CubeMap(uint32_t n) : n_(n), side_(n + 1) {}
  uint32_t nodeCount() const { return 6 * side_ * side_; }

  CubeCell cell(glm::vec3 d) const {
    const glm::vec3 a = glm::abs(d);
    int axis = 0;
    if (a.y > a[axis]) axis = 1;
    if (a.z > a[axis]) axis = 2;
    const float major = d[axis];
    const uint32_t face = 2 * static_cast<uint32_t>(axis) + (major < 0.0f ? 1 : 0);
    const float inv = 1.0f / std::abs(major);
    const float u = d[(axis + 1) % 3] * inv, v = d[(axis + 2) % 3] * inv;
    const float scale = 0.5f * static_cast<float>(n_);
    const float x = std::clamp((u + 1.0f) * scale, 0.0f, static_cast<float>(n_));
    const float y = std::clamp((v + 1.0f) * scale, 0.0f, static_cast<float>(n_));
    const uint32_t i = std::min(static_cast<uint32_t>(x), n_ - 1);
    const uint32_t j = std::min(static_cast<uint32_t>(y), n_ - 1);
    CubeCell c;
    const uint32_t base = face * side_ * side_;
    c.node[0] = base + j * side_ + i;
    c.node[1] = c.node[0] + 1;
    c.node[2] = c.node[0] + side_;
    c.node[3] = c.node[2] + 1;
    c.fu = x - static_cast<float>(i);
    c.fv = y - static_cast<float>(j);
    return c;
  }

  glm::vec3 nodeDirection(uint32_t node) const {
    const uint32_t face = node / (side_ * side_);
    const uint32_t rest = node % (side_ * side_);
    const uint32_t i = rest % side_, j = rest / side_;
    const int axis = static_cast<int>(face / 2);
    glm::vec3 p;
    p[axis] = (face % 2 == 0) ? 1.0f : -1.0f;
    p[(axis + 1) % 3] = 2.0f * static_cast<float>(i) / static_cast<float>(n_) - 1.0f;
    p[(axis + 2) % 3] = 2.0f * static_cast<float>(j) / static_cast<float>(n_) - 1.0f;
    return glm::normalize(p);
  }

 private:
  uint32_t n_, side_;
};

glm::vec3 load3(const std::vector<float>& a, uint32_t i) {
  return {a[3 * static_cast<size_t>(i)], a[3 * static_cast<size_t>(i) + 1],
          a[3 * static_cast<size_t>(i) + 2]};
}

// Scratch state reused across regions and levels.
struct Scratch {
  std::vector<uint32_t> patch_slot;  // patch -> index into the region's patch list
  std::vector<uint32_t> patch_list, patch_count;
  std::vector<uint32_t> vertex_stamp;  // vertex -> pass id that last listed it
  std::vector<uint32_t> vertex_slot;   // vertex -> index into verts / values
  std::vector<uint32_t> verts;
  std::vector<float> values;
  std::vector<uint32_t> node_stamp;
  std::vector<uint32_t> nodes;
  std::vector<glm::vec3> node_w;
  std::vector<CubeCell> cells;
  LightSet all, heavy, light;
  uint32_t pass = 0;
};

class LevelShader {
 public:
  LevelShader(const Mesh& mesh, const Geometry& geometry, const ShadingOptions& options)
      : mesh_(mesh),
        geometry_(geometry),
        options_(options),
        cube_(options.table_resolution > 0 ? options.table_resolution : kDefaultTableResolution) {
    s_.vertex_stamp.assign(mesh.vertexCount(), 0);
    s_.vertex_slot.assign(mesh.vertexCount(), 0);
    s_.node_stamp.assign(cube_.nodeCount(), 0);
    s_.node_w.assign(cube_.nodeCount(), glm::vec3(0.0f));
  }

  LevelEnergy shade(const Level& level, const LevelLights& lights, const CsrList* regions,
                    const ShadowCaster* caster) {
    const uint32_t face_count = mesh_.faceCount();
    LevelEnergy out;
    out.energy.assign(face_count, 0.0f);
    out.shadow.assign(face_count, 0);
    const uint32_t* idx = mesh_.indices.data();

    // Attached shadow and the face's own patch light, for every face.
#pragma omp parallel for schedule(static) if (face_count > 65536)
    for (int64_t fi = 0; fi < static_cast<int64_t>(face_count); ++fi) {
      const uint32_t f = static_cast<uint32_t>(fi);
      const glm::vec3 l = load3(lights.patch_light, level.face_patch[f]);
      if (glm::dot(geometry_.faceNormal(f), l) <= 0.0f) {
        out.shadow[f] = 1;
        continue;
      }
      float sum = 0.0f;
      for (int k = 0; k < 3; ++k)
        sum += std::max(0.0f, glm::dot(geometry_.vertexNormal(idx[3 * f + k]), l));
      out.energy[f] = sum / 3.0f;
    }
    // Cast shadows: lit faces whose ray toward the light is blocked (flag 2) go dark too.
    if (caster != nullptr) {
      caster->castLevel(level, lights, out.shadow);
      for (uint32_t f = 0; f < face_count; ++f)
        if (out.shadow[f]) out.energy[f] = 0.0f;
    }
    if (regions == nullptr) return out;

    // Smooth rule: regions whose faces span two or more patches of this level.
    if (s_.patch_slot.size() < level.patchCount())
      s_.patch_slot.resize(level.patchCount(), kInvalid);
    const uint32_t region_count = static_cast<uint32_t>(regions->offsets.size() - 1);
    for (uint32_t r = 0; r < region_count; ++r) {
      const uint32_t* faces = regions->data.data() + regions->offsets[r];
      const uint32_t region_faces = regions->offsets[r + 1] - regions->offsets[r];
      // S and m_P, patches in order of first appearance (faces ascending: deterministic).
      s_.patch_list.clear();
      s_.patch_count.clear();
      for (uint32_t i = 0; i < region_faces; ++i) {
        const uint32_t p = level.face_patch[faces[i]];
        if (s_.patch_slot[p] == kInvalid) {
          s_.patch_slot[p] = static_cast<uint32_t>(s_.patch_list.size());
          s_.patch_list.push_back(p);
          s_.patch_count.push_back(0);
        }
        ++s_.patch_count[s_.patch_slot[p]];
      }
      if (options_.local_rule && s_.patch_list.size() >= 2)
        shadeLocal(level, lights, faces, region_faces, out);
      for (uint32_t p : s_.patch_list) s_.patch_slot[p] = kInvalid;
      if (s_.patch_list.size() < 2 || options_.local_rule) continue;  // one patch: its own light

      // Unique vertices of the region's lit faces.
      ++s_.pass;
      s_.verts.clear();
      for (uint32_t i = 0; i < region_faces; ++i) {
        const uint32_t f = faces[i];
        if (out.shadow[f]) continue;
        for (int k = 0; k < 3; ++k) {
          const uint32_t v = idx[3 * f + k];
          if (s_.vertex_stamp[v] == s_.pass) continue;
          s_.vertex_stamp[v] = s_.pass;
          s_.vertex_slot[v] = static_cast<uint32_t>(s_.verts.size());
          s_.verts.push_back(v);
        }
      }
      if (s_.verts.empty()) continue;

      s_.all.clear();
      const float inv_total = 1.0f / static_cast<float>(region_faces);
      for (size_t i = 0; i < s_.patch_list.size(); ++i)
        s_.all.push(load3(lights.patch_light, s_.patch_list[i]),
                    static_cast<float>(s_.patch_count[i]) * inv_total);

      s_.values.resize(s_.verts.size());
      if (useTable()) {
        tabulated();
        ++out.tabulated_regions;
      } else {
        exact();
        ++out.exact_regions;
      }
      for (uint32_t i = 0; i < region_faces; ++i) {
        const uint32_t f = faces[i];
        if (out.shadow[f]) continue;
        float sum = 0.0f;
        for (int k = 0; k < 3; ++k) sum += s_.values[s_.vertex_slot[idx[3 * f + k]]];
        out.energy[f] = sum / 3.0f;
      }
    }
    return out;
  }

 private:
  glm::vec3 normalOf(uint32_t v) const {
    return geometry_.vertexNormal(v);
  }

  // SPEC §4's local variant for the lit faces of one region: sum_P m_P e_P(f) / sum m_P over P in
  // {f's patch Q} and Q's neighbours, those with faces in the region (m_P: their faces there, as
  // s_.patch_slot / s_.patch_count hold them). Exact; a few lights per face.
  void shadeLocal(const Level& level, const LevelLights& lights, const uint32_t* faces,
                  uint32_t region_faces, LevelEnergy& out) const {
    const uint32_t* idx = mesh_.indices.data();
    for (uint32_t i = 0; i < region_faces; ++i) {
      const uint32_t f = faces[i];
      if (out.shadow[f]) continue;
      const uint32_t q = level.face_patch[f];
      const glm::vec3 n[3] = {normalOf(idx[3 * f]), normalOf(idx[3 * f + 1]),
                              normalOf(idx[3 * f + 2])};
      float num = 0.0f, den = 0.0f;
      auto add = [&](uint32_t p) {
        const uint32_t slot = s_.patch_slot[p];
        if (slot == kInvalid) return;  // no face of p in this region
        const float m = static_cast<float>(s_.patch_count[slot]);
        const glm::vec3 l = load3(lights.patch_light, p);
        float e = 0.0f;
        for (int k = 0; k < 3; ++k) e += std::max(0.0f, glm::dot(n[k], l));
        num += m * e / 3.0f;
        den += m;
      };
      add(q);
      for (uint32_t p : level.neighbours(q)) add(p);
      out.energy[f] = num / den;  // den >= m_Q >= 1: f itself is in the region
    }
  }

  void exact() {
    const int64_t count = static_cast<int64_t>(s_.verts.size());
    const bool big = static_cast<double>(count) * static_cast<double>(s_.all.size()) > 1e6;
#pragma omp parallel for schedule(static) if (big)
    for (int64_t i = 0; i < count; ++i) s_.values[i] = exactSum(s_.all, normalOf(s_.verts[i]));
  }

  // Decides kAuto by operation count; splits the light set into heavy (exact) and light
  // (tabulated) when the table is chosen.
  bool useTable() {
    if (options_.sum == SmoothSum::kExact) return false;
    const double verts = static_cast<double>(s_.verts.size());
    const double exact_cost = verts * static_cast<double>(s_.all.size());
    if (options_.sum == SmoothSum::kAuto && exact_cost < kSmallRegionCost) return false;
    s_.heavy.clear();
    s_.light.clear();
    for (size_t i = 0; i < s_.all.size(); ++i) {
      const glm::vec3 l(s_.all.x[i], s_.all.y[i], s_.all.z[i]);
      (s_.all.w[i] > kHeavyWeight ? s_.heavy : s_.light).push(l, s_.all.w[i]);
    }
    if (options_.sum == SmoothSum::kTabulated) {
      markNodes();
      return true;
    }
    if (s_.light.size() == 0) return false;  // every light heavy: the table would save nothing
    markNodes();
    const double table_cost =
        verts * (kMarkCost + kLookupCost + static_cast<double>(s_.heavy.size())) +
        kNodeTermCost * static_cast<double>(s_.nodes.size()) * static_cast<double>(s_.light.size());
    return table_cost < exact_cost;
  }

  // The cells of the region's vertex normals and the nodes at their corners.
  void markNodes() {
    s_.cells.resize(s_.verts.size());
    s_.nodes.clear();
    for (size_t i = 0; i < s_.verts.size(); ++i) {
      const CubeCell c = cube_.cell(normalOf(s_.verts[i]));
      s_.cells[i] = c;
      for (uint32_t node : c.node) {
        if (s_.node_stamp[node] == s_.pass) continue;
        s_.node_stamp[node] = s_.pass;
        s_.nodes.push_back(node);
      }
    }
  }

  void tabulated() {
    const int64_t node_count = static_cast<int64_t>(s_.nodes.size());
    const bool big_nodes =
        static_cast<double>(node_count) * static_cast<double>(s_.light.size()) > 1e6;
#pragma omp parallel for schedule(static) if (big_nodes)
    for (int64_t i = 0; i < node_count; ++i) {
      const uint32_t node = s_.nodes[i];
      s_.node_w[node] = positiveSum(s_.light, cube_.nodeDirection(node));
    }
    const int64_t count = static_cast<int64_t>(s_.verts.size());
    const bool big = static_cast<double>(count) * static_cast<double>(s_.heavy.size() + 8) > 1e6;
#pragma omp parallel for schedule(static) if (big)
    for (int64_t i = 0; i < count; ++i) {
      const glm::vec3 n = normalOf(s_.verts[i]);
      const CubeCell& c = s_.cells[i];
      const glm::vec3 w0 =
          s_.node_w[c.node[0]] + c.fu * (s_.node_w[c.node[1]] - s_.node_w[c.node[0]]);
      const glm::vec3 w1 =
          s_.node_w[c.node[2]] + c.fu * (s_.node_w[c.node[3]] - s_.node_w[c.node[2]]);
      const glm::vec3 w = w0 + c.fv * (w1 - w0);
      float g = glm::dot(n, w);
      if (s_.heavy.size() > 0) g += exactSum(s_.heavy, n);
      s_.values[i] = std::max(0.0f, g);
    }
  }

  const Mesh& mesh_;
  const Geometry& geometry_;
  ShadingOptions options_;
  CubeMap cube_;
  Scratch s_;
};

}  // namespace

std::vector<LevelEnergy> shadingEnergy(const Mesh& mesh, const Geometry& geometry,
                                       const Hierarchy& hierarchy, const Lights& lights,
                                       const ShadingOptions& options) {
  const uint32_t face_count = mesh.faceCount();
  if (lights.levels.size() != hierarchy.levels.size())
    throw std::invalid_argument("lights have " + std::to_string(lights.levels.size()) +
                                " levels, the hierarchy " +
                                std::to_string(hierarchy.levels.size()));
  CsrList regions;
  if (options.smooth_rule) {
    if (hierarchy.smooth.face_region.size() != face_count)
      throw std::invalid_argument("the hierarchy has no smooth regions for the smooth rule");
    regions = regionFaces(hierarchy.smooth, face_count);
  }
  if (options.table_resolution > 1024)
    throw Error("table resolution " + std::to_string(options.table_resolution) + " is above 1024");
  LevelShader shader(mesh, geometry, options);
  std::unique_ptr<ShadowCaster> caster;
  if (options.cast_shadows) caster = std::make_unique<ShadowCaster>(mesh, geometry);
  std::vector<LevelEnergy> out;
  out.reserve(hierarchy.levels.size());
  for (size_t l = 0; l < hierarchy.levels.size(); ++l) {
    if (options.on_level) options.on_level(static_cast<uint32_t>(l));
    out.push_back(shader.shade(hierarchy.levels[l], lights.levels[l],
                               options.smooth_rule ? &regions : nullptr, caster.get()));
  }
  return out;
}

LevelShading exposeLevel(const LevelEnergy& energy) {
  LevelShading out;
  const size_t face_count = energy.energy.size();
  std::vector<float> lit;
  lit.reserve(face_count);
  for (size_t f = 0; f < face_count; ++f)
    if (!energy.shadow[f]) lit.push_back(energy.energy[f]);
  out.shadow_fraction = face_count == 0
                            ? 0.0f
                            : static_cast<float>(static_cast<double>(face_count - lit.size()) /
                                                 static_cast<double>(face_count));
  // 99.5th percentile by nearest rank: of n lit values sorted ascending v[0..n-1], v[k] with
  // k = ceil(0.995 n) - 1, the smallest value with at least 99.5% of the values <= it.
  // Computed in integers: ceil(995 n / 1000) = (995 n + 999) / 1000.
  float exposure = 1.0f;
  if (!lit.empty()) {
    const uint64_t n = lit.size();
    const uint64_t k = (995 * n + 999) / 1000 - 1;
    std::nth_element(lit.begin(), lit.begin() + static_cast<std::ptrdiff_t>(k), lit.end());
    if (lit[k] > 0.0f && std::isfinite(lit[k])) exposure = lit[k];
  }
  out.exposure = exposure;
  out.value.resize(face_count);
  const float scale = 255.0f / exposure;
  for (size_t f = 0; f < face_count; ++f) {
    if (energy.shadow[f]) {
      out.value[f] = 0;
      continue;
    }
    const float v = std::min(255.0f, energy.energy[f] * scale);
    out.value[f] = static_cast<uint8_t>(std::lround(std::max(0.0f, v)));
  }
  return out;
}

std::vector<LevelShading> bakeShading(const Mesh& mesh, const Geometry& geometry,
                                      const Hierarchy& hierarchy, const Lights& lights,
                                      const ShadingOptions& options) {
  std::vector<LevelEnergy> energy = shadingEnergy(mesh, geometry, hierarchy, lights, options);
  std::vector<LevelShading> out;
  out.reserve(energy.size());
  for (const LevelEnergy& e : energy) out.push_back(exposeLevel(e));
  return out;
}

std::vector<LevelShading> bakeShading(const Mesh& mesh, const Geometry& geometry,
                                      const Hierarchy& hierarchy, const Lights& lights,
                                      bool smooth_rule) {
  ShadingOptions options;
  options.smooth_rule = smooth_rule;
  return bakeShading(mesh, geometry, hierarchy, lights, options);
}

}  // namespace aer
