// Exaggerated Shading (SPEC §6; Rusinkiewicz, Burns, DeCarlo, "Exaggerated Shading for Depicting
// Shape and Detail", SIGGRAPH 2006): multi-scale smoothed normals and the CPU reference of the
// shading. Definitions and parameters: include/aer/baselines.hpp.
//
// The smoothing follows trimesh2's diffuse_normals (Rusinkiewicz's library, which the ES paper's
// implementation used): flood fill from each vertex, quartic kernel with support 2.5 sigma,
// weights vertex area * (n_v . n_j), neighbours facing away skipped and not expanded through.
//
// Cost. Each scale gathers from the original normals, so scale i touches about
// pi (2.5 sigma_i / e)^2 vertices on a regular mesh of edge e; with sigma growing by sqrt(2) the
// total over scales is about twice the coarsest scale's (~3200 at sigma_10 = 12.8 e), ~6400 per
// vertex. The flood fill is done once per vertex for all scales: the region of scale i (the
// component of v among accepted vertices) contains the region of scale i-1, so the regions are
// prefixes of one list in acceptance order. Vertices stopped by the radius wait in a `deferred`
// list and are re-tested at the next, larger radius; vertices facing away are rejected for good.
// Each scale's kernel sum is then a contiguous SIMD loop over the prefix (squared distance and
// weighted normal stored per accepted vertex).
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <stdexcept>
#include <string>

#include "aer/baselines.hpp"
#include "aer/error.hpp"

namespace aer {

namespace {

constexpr float kSupportSigmas = 2.5f;  // K(t) = 0 for t >= 2.5 (the quartic's support)

// Vertex adjacency over mesh edges as CSR (rows ascending, no self loops, no duplicates), and
// the distinct undirected edges' lengths for the median.
struct VertexGraph {
  std::vector<uint32_t> offsets;  // vertices + 1
  std::vector<uint32_t> data;
  std::vector<float> edge_length;  // distinct edges
};

VertexGraph buildVertexGraph(const Mesh& mesh) {
  const uint32_t vertex_count = mesh.vertexCount();
  std::vector<uint64_t> keys;
  keys.reserve(mesh.indices.size());
  for (uint32_t f = 0; f < mesh.faceCount(); ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = mesh.indices[3 * f + k], b = mesh.indices[3 * f + (k + 1) % 3];
      if (a == b) continue;  // collapsed edge
      const uint64_t lo = std::min(a, b), hi = std::max(a, b);
      keys.push_back(lo << 32 | hi);
    }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());

  VertexGraph g;
  g.offsets.assign(static_cast<size_t>(vertex_count) + 1, 0);
  g.edge_length.resize(keys.size());
  for (size_t e = 0; e < keys.size(); ++e) {
    const uint32_t a = static_cast<uint32_t>(keys[e] >> 32), b = static_cast<uint32_t>(keys[e]);
    ++g.offsets[a + 1];
    ++g.offsets[b + 1];
    g.edge_length[e] = glm::length(mesh.position(a) - mesh.position(b));
  }
  for (uint32_t v = 0; v < vertex_count; ++v) g.offsets[v + 1] += g.offsets[v];
  g.data.resize(g.offsets[vertex_count]);
  // Keys are sorted by (lo, hi): row `hi` receives its smaller neighbours in ascending order
  // before any key with lo == hi comes, then row `lo` its larger ones, ascending. Rows end sorted.
  std::vector<uint32_t> fill(g.offsets.begin(), g.offsets.end() - 1);
  for (uint64_t key : keys) {
    const uint32_t a = static_cast<uint32_t>(key >> 32), b = static_cast<uint32_t>(key);
    g.data[fill[a]++] = b;
    g.data[fill[b]++] = a;
  }
  return g;
}

float medianOf(std::vector<float> values) {
  if (values.empty()) return 0.0f;
  auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

// Per-thread scratch of the flood fill, sized once (no allocation per vertex once warm).
struct Gather {
  std::vector<uint32_t> stamp;  // vertices: id of the gather that last reached the vertex
  uint32_t current = 0;
  std::vector<uint32_t> queue;        // accepted vertices in acceptance order (expanded in turn)
  std::vector<float> d2, wx, wy, wz;  // per accepted vertex: |p_j - p_v|^2, (n_v.n_j) A_j n_j
  std::vector<uint32_t> deferred;     // reached, facing, but beyond the current radius
  std::vector<float> deferred_d2;

  explicit Gather(uint32_t vertex_count) : stamp(vertex_count, 0) {}
  void begin() {
    if (++current == 0) {  // wrapped: clear the stamps once every 2^32 gathers
      std::fill(stamp.begin(), stamp.end(), 0);
      current = 1;
    }
    queue.clear();
    d2.clear();
    wx.clear();
    wy.clear();
    wz.clear();
    deferred.clear();
    deferred_d2.clear();
  }
};

}  // namespace

void SmoothedNormals::validate() const {
  const size_t expected = static_cast<size_t>(fieldCount()) * vertex_count * 3;
  if (sigma.size() != fieldCount())
    throw Error("smoothed normals: " + std::to_string(sigma.size()) + " sigmas for " +
                std::to_string(fieldCount()) + " fields");
  if (normals.size() != expected)
    throw Error("smoothed normals: " + std::to_string(normals.size()) + " floats, expected " +
                std::to_string(expected));
  for (uint32_t i = 0; i < fieldCount(); ++i) {
    if (!(sigma[i] >= 0.0f) || !std::isfinite(sigma[i]) || (i > 0 && sigma[i] < sigma[i - 1]))
      throw Error("smoothed normals: sigma " + std::to_string(i) + " = " +
                  std::to_string(sigma[i]) + " is not finite, non-negative and increasing");
    for (uint32_t v = 0; v < vertex_count; ++v) {
      const glm::vec3 n = normal(i, v);
      const float len = glm::length(n);
      if (!std::isfinite(len) || std::abs(len - 1.0f) > 1e-4f)
        throw Error("smoothed normals: field " + std::to_string(i) + " vertex " +
                    std::to_string(v) + " has length " + std::to_string(len));
    }
  }
}

SmoothedNormals computeSmoothedNormals(const Mesh& mesh, const Geometry& geometry,
                                       const ExaggeratedParams& params,
                                       const ProgressCallback& progress) {
  const uint32_t vertex_count = mesh.vertexCount();
  const uint32_t face_count = mesh.faceCount();
  if (geometry.vertex_normals.size() != 3 * static_cast<size_t>(vertex_count) ||
      geometry.face_areas.size() != face_count)
    throw std::invalid_argument("exaggerated shading: geometry does not belong to the mesh (" +
                                std::to_string(geometry.vertex_normals.size() / 3) +
                                " vertex normals, " + std::to_string(geometry.face_areas.size()) +
                                " face areas for " + std::to_string(vertex_count) + " vertices, " +
                                std::to_string(face_count) + " faces)");
  if (!(params.scale_ratio > 1.0f) || !(params.sigma0_edges > 0.0f))
    throw Error("exaggerated shading: the scale ratio must be > 1 and sigma_0 > 0");

  const uint32_t b = params.scales;
  const size_t field_floats = 3 * static_cast<size_t>(vertex_count);
  SmoothedNormals out;
  out.vertex_count = vertex_count;
  out.scales = b;
  out.normals.resize((static_cast<size_t>(b) + 1) * field_floats);
  std::copy(geometry.vertex_normals.begin(), geometry.vertex_normals.end(), out.normals.begin());

  const VertexGraph graph = buildVertexGraph(mesh);
  out.median_edge = medianOf(graph.edge_length);
  out.sigma.resize(b + 1);
  out.sigma[0] = params.sigma0_edges * out.median_edge;
  for (uint32_t i = 1; i <= b; ++i) out.sigma[i] = out.sigma[i - 1] * params.scale_ratio;
  if (b == 0 || vertex_count == 0) return out;

  // A_v = 1/3 of the incident faces' areas.
  std::vector<float> area(vertex_count, 0.0f);
  for (uint32_t f = 0; f < face_count; ++f)
    for (int k = 0; k < 3; ++k) area[mesh.indices[3 * f + k]] += geometry.face_areas[f] / 3.0f;

  std::vector<float> radius2(b), inv_radius2(b);
  for (uint32_t i = 0; i < b; ++i) {
    const float r = kSupportSigmas * out.sigma[i + 1];
    radius2[i] = r * r;
    inv_radius2[i] = radius2[i] > 0.0f ? 1.0f / radius2[i] : 0.0f;
  }

  // Position, normal and area of each vertex side by side: the flood fill reads all three of
  // every vertex it reaches, one cache line instead of three.
  struct VertexRecord {
    glm::vec3 p, n;
    float area, pad;
  };
  std::vector<VertexRecord> record(vertex_count);
  for (uint32_t v = 0; v < vertex_count; ++v)
    record[v] = {mesh.position(v), geometry.vertexNormal(v), area[v], 0.0f};
  const VertexRecord* rec = record.data();
  float* result = out.normals.data();
  uint64_t evaluations = 0;

  // Progress: every thread counts the vertices it finished; the master thread reports (the
  // callback runs on the calling thread). A throwing callback stops every thread's remaining
  // vertices, and its exception is rethrown after the parallel region.
  std::atomic<uint64_t> finished{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  const uint64_t report_every = std::max<uint64_t>(1024, vertex_count / 100);
  if (progress) progress("smoothing normals", 0.0f);

#pragma omp parallel reduction(+ : evaluations)
  {
    Gather g(vertex_count);
    uint64_t mine = 0;
#pragma omp for schedule(dynamic, 256)
    for (int64_t vi = 0; vi < static_cast<int64_t>(vertex_count); ++vi) {
      if (stop.load(std::memory_order_relaxed)) continue;
      if (progress && ++mine == report_every) {
        const uint64_t total = finished.fetch_add(mine, std::memory_order_relaxed) + mine;
        mine = 0;
        if (omp_get_thread_num() == 0) {
          try {
            progress("smoothing normals", float(double(total) / double(vertex_count)));
          } catch (...) {
            failure = std::current_exception();
            stop.store(true);
          }
        }
      }
      const uint32_t v = static_cast<uint32_t>(vi);
      const glm::vec3 pv = rec[v].p, nv = rec[v].n;
      g.begin();
      g.stamp[v] = g.current;
      // v itself: distance 0, kernel 1, agreement 1.
      g.queue.push_back(v);
      g.d2.push_back(0.0f);
      g.wx.push_back(rec[v].area * nv.x);
      g.wy.push_back(rec[v].area * nv.y);
      g.wz.push_back(rec[v].area * nv.z);
      auto accept = [&](uint32_t u, float du2) {
        const glm::vec3 nu = rec[u].n;
        const float w = glm::dot(nv, nu) * rec[u].area;
        g.queue.push_back(u);
        g.d2.push_back(du2);
        g.wx.push_back(w * nu.x);
        g.wy.push_back(w * nu.y);
        g.wz.push_back(w * nu.z);
      };
      size_t head = 0;
      for (uint32_t i = 0; i < b; ++i) {
        const float r2 = radius2[i];
        // Vertices stopped by the previous radius: accept those now inside, keep the rest.
        size_t keep = 0;
        for (size_t k = 0; k < g.deferred.size(); ++k) {
          if (g.deferred_d2[k] < r2) {
            accept(g.deferred[k], g.deferred_d2[k]);
          } else {
            g.deferred[keep] = g.deferred[k];
            g.deferred_d2[keep] = g.deferred_d2[k];
            ++keep;
          }
        }
        g.deferred.resize(keep);
        g.deferred_d2.resize(keep);
        // Breadth first from every accepted vertex not yet expanded.
        while (head < g.queue.size()) {
          const uint32_t x = g.queue[head++];
          for (uint32_t e = graph.offsets[x]; e < graph.offsets[x + 1]; ++e) {
            const uint32_t u = graph.data[e];
            if (g.stamp[u] == g.current) continue;
            g.stamp[u] = g.current;
            if (glm::dot(nv, rec[u].n) <= 0.0f) continue;  // facing away: never gathered or crossed
            const glm::vec3 d = rec[u].p - pv;
            const float du2 = glm::dot(d, d);
            if (du2 < r2) {
              accept(u, du2);
            } else {
              g.deferred.push_back(u);
              g.deferred_d2.push_back(du2);
            }
          }
        }
        // Kernel sum over this scale's region, the first `count` accepted vertices.
        const size_t count = g.queue.size();
        const float inv_r2 = inv_radius2[i];
        const float* d2 = g.d2.data();
        const float *wx = g.wx.data(), *wy = g.wy.data(), *wz = g.wz.data();
        float sx = 0.0f, sy = 0.0f, sz = 0.0f;
#pragma omp simd reduction(+ : sx, sy, sz)
        for (size_t j = 0; j < count; ++j) {
          const float t = 1.0f - d2[j] * inv_r2;
          const float k = t * t;
          sx += k * wx[j];
          sy += k * wy[j];
          sz += k * wz[j];
        }
        evaluations += count;
        glm::vec3 s(sx, sy, sz);
        const float len = glm::length(s);
        s = (len > 0.0f && std::isfinite(len)) ? s / len : nv;  // nothing gathered: keep n_v
        float* o =
            result + (static_cast<size_t>(i) + 1) * field_floats + 3 * static_cast<size_t>(v);
        o[0] = s.x;
        o[1] = s.y;
        o[2] = s.z;
      }
    }
  }
  if (failure) std::rethrow_exception(failure);
  out.kernel_evaluations = evaluations;
  if (progress) progress("done", 1.0f);
  return out;
}

std::vector<float> exaggeratedScaleWeights(const SmoothedNormals& normals,
                                           const ExaggeratedParams& params) {
  const uint32_t fields = normals.fieldCount();
  std::vector<double> k(fields);
  double total = 0.0;
  for (uint32_t i = 0; i < fields; ++i) {
    // sigma may be 0 on a mesh without edges of positive length: weight the fields equally.
    const double s = normals.sigma[i] > 0.0f ? normals.sigma[i] : 1.0;
    k[i] = std::pow(s, -static_cast<double>(params.detail_falloff));
    total += k[i];
  }
  std::vector<float> weights(fields);
  for (uint32_t i = 0; i < fields; ++i) weights[i] = static_cast<float>(k[i] / total);
  return weights;
}

float exaggeratedShade(const SmoothedNormals& normals, uint32_t v, glm::vec3 light,
                       const ExaggeratedParams& params, const std::vector<float>& weights) {
  const uint32_t b = normals.scales;
  float sum = 0.0f;
  for (uint32_t i = 0; i < b; ++i) {
    const glm::vec3 coarser = normals.normal(i + 1, v);
    const glm::vec3 tangent = light - glm::dot(light, coarser) * coarser;
    const float len2 = glm::dot(tangent, tangent);
    if (len2 < 1e-12f) continue;  // light parallel to ñ_{i+1}: c_i = 0
    const float c = glm::dot(normals.normal(i, v), tangent) / std::sqrt(len2);
    sum += weights[i] * std::clamp(params.contrast * c, -1.0f, 1.0f);
  }
  sum += weights[b] * glm::dot(normals.normal(b, v), light);
  return std::clamp(0.5f + 0.5f * sum, 0.0f, 1.0f);
}

float exaggeratedShade(const SmoothedNormals& normals, uint32_t v, glm::vec3 light,
                       const ExaggeratedParams& params) {
  return exaggeratedShade(normals, v, light, params, exaggeratedScaleWeights(normals, params));
}

}  // namespace aer

namespace aer {

glm::vec3 exaggeratedLight(const CameraPose& pose, float light_angle_deg) {
  const glm::vec3 back = glm::normalize(pose.eye - pose.target);
  const glm::vec3 right = glm::normalize(glm::cross(-back, pose.up));
  const glm::vec3 up = glm::cross(right, -back);
  const float theta = glm::radians(light_angle_deg);
  return glm::normalize(std::cos(theta) * back + std::sin(theta) * (up - right) / std::sqrt(2.0f));
}

}  // namespace aer
