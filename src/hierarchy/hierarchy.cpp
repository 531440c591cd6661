// The multi-scale patch hierarchy, SPEC §2.1-2.4 (paper §2).
//
// Index:
//   [SECTION] deterministic order      splitmix64, bounded ints, Fisher-Yates (§2.1 seed order)
//   [SECTION] level tables             face -> patch CSR, patch sums, patch adjacency
//   [SECTION] base patches             §2.1 region growing, degenerate faces
//   [SECTION] eq. 1 and dominant scale §2.2, §2.3 (public)
//   [SECTION] clustering               §2.4 rules 1-4
//   [SECTION] spanning levels          §8.1 (LevelRule::kSpan): levels that span the object
//   [SECTION] buildHierarchy           the levels, early stop
//   [SECTION] validate
//
// Everything is flat arrays (CSR for patch -> faces, patch -> neighbours, cluster -> children);
// the scratch buffers live in one Scratch object reused from level to level, so there is no
// allocation per face or per patch. Cost per level is linear in faces plus patch-graph edges
// (eq. 1 is linear in sum over patches of degree^2).
#include "aer/hierarchy.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <numbers>
#include <stdexcept>
#include <string>

#include "aer/error.hpp"
#include "common/bucket_sort.hpp"
#include "common/ordered_blocks.hpp"
#include "common/random.hpp"

namespace aer {
namespace {

// ---------------------------------------------------------------------------------------------
// [SECTION] deterministic order
// The seed order of §2.1 (and of rule 2 in §2.4) must be the same on every standard library, so
// neither std::shuffle nor the std distributions are used.

// One independent stream per step: stream 0 orders the faces of §2.1, stream l (>= 1) the
// patches of level l when they are clustered into level l + 1 (§2.4 rule 2).
SplitMix64 orderStream(uint64_t seed, uint32_t stream) {
  SplitMix64 mix(seed ^ (0xD1B54A32D192ED03ull * (static_cast<uint64_t>(stream) + 1)));
  return SplitMix64(mix.next());
}

// out = a Fisher-Yates permutation of 0..n-1.
void shuffledIds(uint32_t n, SplitMix64& rng, std::vector<uint32_t>& out) {
  out.resize(n);
  for (uint32_t i = 0; i < n; ++i) out[i] = i;
  // Fisher-Yates. The draws do not depend on the swaps, so each is made kAhead steps early and
  // its slot fetched meanwhile (at 10M faces each swap was a cache miss, one at a time).
  constexpr uint32_t kAhead = 16;
  uint32_t ahead[kAhead];
  uint32_t drawn = n;  // draws are made for i = n, n - 1, ... down to 2
  const auto draw = [&] {
    const uint32_t j = static_cast<uint32_t>(rng.below(drawn));
    __builtin_prefetch(out.data() + j);
    ahead[drawn % kAhead] = j;
    --drawn;
  };
  while (drawn > 1 && n - drawn < kAhead) draw();
  for (uint32_t i = n; i > 1; --i) {
    const uint32_t j = ahead[i % kAhead];
    if (drawn > 1) draw();
    std::swap(out[i - 1], out[j]);
  }
}

float cosDeg(float deg) {
  return static_cast<float>(std::cos(static_cast<double>(deg) * std::numbers::pi / 180.0));
}

float dot3(const float* a, const float* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// Eq. 1 runs on every thread above this many patches (a 10M-face mesh's base has 570k, the 161k
// terrain's 11k, so that AdaptiveShading.TheSameBytesWithOneThreadOrTwo reaches it): each
// patch's sum is its own, in the same order as on one thread, so the bytes are the same on any
// number of threads (10M faces, two threads: 0.26 s -> 0.15 s for the base). The base's sums
// by patch instead of in face order (their terms in the same order) were slower on two threads
// than in face order on one (0.28 s against 0.17 at 10M faces, scattered reads), and the patch
// graphs' rows made per thread and then joined raised the 10M bake's peak by 18 MB for 0.1 s.
constexpr uint32_t kParallelPatches = 8192;

// ---------------------------------------------------------------------------------------------
// [SECTION] level tables

struct Scratch {
  std::vector<uint32_t> order;                      // shuffled ids
  std::vector<uint32_t> queue;                      // BFS queue / wave lists
  std::vector<uint32_t> next;                       // next wave
  std::vector<uint32_t> choice;                     // per wave entry
  std::vector<uint32_t> mark;                       // stamps, per face or per patch
  std::vector<uint32_t> cursor;                     // counting sorts
  std::vector<uint32_t> child_offsets, child_data;  // cluster -> level-l patches (CSR)
};

// Per-patch sums (double), from which sn, area and centroid follow; the next level's sums are
// sums of its children's, so faces are summed once.
struct PatchSums {
  std::vector<double> normal;    // 3 per patch: sum of face normals
  std::vector<double> area;      // sum of face areas
  std::vector<double> area_pos;  // 3 per patch: sum of area * face centroid
  std::vector<double> pos;       // 3 per patch: sum of face centroids (zero-area patches)
  void resize(uint32_t patches) {
    normal.assign(3 * size_t{patches}, 0.0);
    area.assign(patches, 0.0);
    area_pos.assign(3 * size_t{patches}, 0.0);
    pos.assign(3 * size_t{patches}, 0.0);
  }
};

// Patch adjacency with the number of mesh edges (face pairs) each pair of patches shares.
struct WeightedGraph {
  std::vector<uint32_t> offsets, nbr, weight;
  uint32_t nodeCount() const { return static_cast<uint32_t>(offsets.size() - 1); }
};

// patch_offsets, patch_faces (ascending per patch) and patch_size from face_patch.
// On every thread above kParallelPatches patches (a stable bucket sort: the same lists).
void buildPatchFaces(Level& level, uint32_t patch_count) {
  const uint32_t face_count = static_cast<uint32_t>(level.face_patch.size());
  stableBucketSort(
      face_count, patch_count, patch_count > kParallelPatches,
      [&](uint32_t f, const auto& put) { put(level.face_patch[f], f); }, level.patch_offsets,
      level.patch_faces);
  level.patch_size.resize(patch_count);
  for (uint32_t p = 0; p < patch_count; ++p)
    level.patch_size[p] = level.patch_offsets[p + 1] - level.patch_offsets[p];
}

// The sums in face order, each patch's terms in ascending face order (the same doubles however
// many threads). Above kParallelPatches patches each thread takes a range of faces and adds those
// whose patch begins in its range (no other thread writes that patch's sums); a face whose patch
// began in an earlier range is added afterwards, the ranges in turn, so that its terms still come
// after the earlier ones. A patch is a compact set of faces, so few straddle a range's start.
void faceSums(const Mesh& mesh, const Geometry& geometry, const Level& level, PatchSums& sums) {
  const uint32_t patch_count = level.patchCount();
  sums.resize(patch_count);
  const uint32_t face_count = mesh.faceCount();
  const auto add = [&](uint32_t f) {
    const uint32_t p = level.face_patch[f];
    const float* n = &geometry.face_normals[3 * size_t{f}];
    const double a = geometry.face_areas[f];
    sums.area[p] += a;
    for (int k = 0; k < 3; ++k) {
      const double c = (double{mesh.positions[3 * size_t{mesh.indices[3 * size_t{f}]} + k]} +
                        mesh.positions[3 * size_t{mesh.indices[3 * size_t{f} + 1]} + k] +
                        mesh.positions[3 * size_t{mesh.indices[3 * size_t{f} + 2]} + k]) /
                       3.0;
      sums.normal[3 * size_t{p} + k] += n[k];
      sums.area_pos[3 * size_t{p} + k] += a * c;
      sums.pos[3 * size_t{p} + k] += c;
    }
  };
  const int threads = patch_count > kParallelPatches ? omp_get_max_threads() : 1;
  if (threads <= 1 || level.patch_faces.size() != face_count) {
    for (uint32_t f = 0; f < face_count; ++f) add(f);
    return;
  }
  std::vector<uint32_t> first(patch_count);  // each patch's lowest face
  for (uint32_t p = 0; p < patch_count; ++p) first[p] = level.patch_faces[level.patch_offsets[p]];
  std::vector<std::vector<uint32_t>> later(static_cast<size_t>(threads));
#pragma omp parallel num_threads(threads)
  {
    const auto t = static_cast<size_t>(omp_get_thread_num());
    const auto n = static_cast<size_t>(omp_get_num_threads());
    const auto begin = static_cast<uint32_t>(face_count * t / n);
    const auto end = static_cast<uint32_t>(face_count * (t + 1) / n);
    for (uint32_t f = begin; f < end; ++f) {
      if (first[level.face_patch[f]] >= begin) {
        add(f);
      } else {
        later[t].push_back(f);
      }
    }
  }
  for (const std::vector<uint32_t>& faces : later)
    for (const uint32_t f : faces) add(f);
}

// patch_sn (eq. 1's sn: the plain mean of the face normals, normalised), patch_area,
// patch_centroid (area weighted; the plain mean of face centroids when the area is 0).
// A mean normal that vanishes (a closed patch) falls back to the normal of the patch's
// lowest-numbered face, so every sn is unit.
// first_face: each patch's lowest-numbered face, or null to read it from patch_faces.
void patchGeometry(Level& level, const PatchSums& sums, const Geometry& geometry,
                   const uint32_t* first_face = nullptr) {
  const uint32_t patch_count = level.patchCount();
  level.patch_sn.resize(3 * size_t{patch_count});
  level.patch_area.resize(patch_count);
  level.patch_centroid.resize(3 * size_t{patch_count});
  for (uint32_t p = 0; p < patch_count; ++p) {
    const double* n = &sums.normal[3 * size_t{p}];
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    float* sn = &level.patch_sn[3 * size_t{p}];
    if (len > 1e-5 * level.patch_size[p]) {
      for (int k = 0; k < 3; ++k) sn[k] = static_cast<float>(n[k] / len);
    } else {
      const uint32_t first =
          first_face != nullptr ? first_face[p] : level.patch_faces[level.patch_offsets[p]];
      for (int k = 0; k < 3; ++k) sn[k] = geometry.face_normals[3 * size_t{first} + k];
    }
    const double area = sums.area[p];
    level.patch_area[p] = static_cast<float>(area);
    for (int k = 0; k < 3; ++k)
      level.patch_centroid[3 * size_t{p} + k] =
          static_cast<float>(area > 0.0 ? sums.area_pos[3 * size_t{p} + k] / area
                                        : sums.pos[3 * size_t{p} + k] / level.patch_size[p]);
  }
}

// Patch adjacency of level l+1 from level l's: cluster c is adjacent to the clusters of its
// children's neighbours (level-l adjacency is a coarsening of face adjacency, so this is exact).
void adjacencyFromChildren(Level& next, const Level& prev, Scratch& s) {
  const uint32_t patch_count = next.patchCount();
  next.adj_offsets.assign(size_t{patch_count} + 1, 0);
  next.adj_data.clear();
  s.mark.assign(patch_count, kInvalid);
  for (uint32_t c = 0; c < patch_count; ++c) {
    const size_t begin = next.adj_data.size();
    for (uint32_t i = s.child_offsets[c]; i < s.child_offsets[c + 1]; ++i)
      for (const uint32_t q : prev.neighbours(s.child_data[i])) {
        const uint32_t r = prev.patch_parent[q];
        if (r != c && s.mark[r] != c) {
          s.mark[r] = c;
          next.adj_data.push_back(r);
        }
      }
    std::sort(next.adj_data.begin() + static_cast<std::ptrdiff_t>(begin), next.adj_data.end());
    next.adj_offsets[c + 1] = static_cast<uint32_t>(next.adj_data.size());
  }
}

// ---------------------------------------------------------------------------------------------
// [SECTION] base patches

// SPEC §2.1. Seeds are taken one at a time, in a Fisher-Yates order of all face ids (stream 0
// of params.seed); a seed is the next face in that order that is unassigned and not degenerate.
// Its patch grows breadth first: an unassigned face adjacent to a face of the patch joins when
// angle(n_f, n_seed) <= theta_base (dot >= cos theta_base). When it cannot grow, the next seed.
//
// Degenerate faces (SPEC §1) are never seeds. They carry a normal borrowed from a neighbour,
// so during growth they join by the same normal rule as any face. One left unassigned after
// every seed is spent joins an adjacent patch, breadth first from the assigned faces (wave by
// wave, so chains of degenerate faces resolve): the adjacent patch whose seed normal is closest
// to its borrowed normal (ties: the lower patch id). A group of degenerate faces with no path to
// any assigned face (a component made only of degenerate faces) becomes a patch of its own
// (its recorded seed is its lowest face id, though it was never drawn as a seed).
// max_faces (LevelRule::kSpan, SPEC §8.1) stops a patch's growth once it has that many faces;
// the paper's rule has no such limit (UINT32_MAX). On several threads the seeds grow side by
// side (growInBatches), to the same patches.
constexpr uint32_t kSeedLookahead = 16;

// What testing face c's neighbours reads: their patches, normals and neighbour lists' places.
inline void prefetchNeighbours(const FaceAdjacency& adjacency, const uint32_t* face_patch,
                               const float* normals, uint32_t c) {
  for (const uint32_t g : adjacency.neighbours(c)) {
    __builtin_prefetch(face_patch + g);
    __builtin_prefetch(normals + 3 * size_t{g});
    __builtin_prefetch(adjacency.offsets.data() + g);
  }
}

// Above this many faces, on more than one thread, growInBatches grows the seeds.
constexpr uint32_t kParallelGrowthFaces = 1u << 17;
// Entries of the seed order per batch. At 10M faces on two threads some 40 of the 577k patches
// grow a second time.
constexpr uint32_t kGrowthBatch = 16384;
// A face claimed by the batch's patch i while the batch grows holds kClaimed | i (never
// kInvalid, whose high bit is set too: i < kGrowthBatch).
constexpr uint32_t kClaimed = 0x80000000u;

inline bool isClaim(uint32_t v) {
  return (v & kClaimed) != 0 && v != kInvalid;
}

// SPEC §2.1's growth on every thread, the patches of growOneAtATime. The seed order is taken
// kGrowthBatch entries at a time. The batch's seeds (its faces still unassigned) all grow at
// once on what the earlier batches left, each claiming the free faces it would take, and noting
// what it met of the others:
//   - lost: a face it would take was claimed by a later patch of the batch, which one at a time
//     would still have been free; or its seed was claimed; or its claim of a face was
//     overwritten (two threads claimed it at once: found after the growth);
//   - leaned on: a face it would take was claimed by an earlier patch, so free after all unless
//     that patch keeps it (each such face is noted).
// Then, in seed order, on one thread, each patch is kept as grown unless one at a time would
// have grown it otherwise: its seed was taken meanwhile (skipped, as the serial loop skips it);
// it lost; an earlier patch grown again took one of its faces (moved); or a face it leaned on is
// free on the true state (a face is taken when it has a patch id or the claim of a kept patch).
// Those grow again there, one at a time. Patch ids follow the seed order, so the levels are
// growOneAtATime's on any number of threads.
void growInBatches(const Geometry& geometry, const FaceAdjacency& adjacency, float cos_base,
                   uint32_t max_faces, Level& level, Scratch& s) {
  const uint32_t face_count = adjacency.faceCount();
  const float* normals = geometry.face_normals.data();
  uint32_t* face_patch = level.face_patch.data();
  const int threads = omp_get_max_threads();
  struct alignas(64) ThreadLists {
    std::vector<uint32_t> faces;  // [0, used): each patch's claims, breadth first, in turn
    size_t used = 0;
    std::vector<uint32_t> leaned;  // the faces each patch found claimed by an earlier one
    std::vector<uint32_t> seeds;   // the batch's seeds from this thread's part of the order
  };
  std::vector<ThreadLists> lists(static_cast<size_t>(threads));
  enum : uint8_t { kLost = 1, kLeans = 2 };
  std::vector<uint32_t> seeds, begin(kGrowthBatch), end(kGrowthBatch), owner(kGrowthBatch),
      patch_id(kGrowthBatch), lean_begin(kGrowthBatch), lean_end(kGrowthBatch);
  // kept: patch i is kept as grown (its claims are its faces); otherwise it was skipped or grown
  // again, and its claims are stale.
  std::vector<uint8_t> flags(kGrowthBatch), moved(kGrowthBatch), kept(kGrowthBatch);
  seeds.reserve(kGrowthBatch);
  const auto claim = [&](uint32_t f) { return std::atomic_ref<uint32_t>(face_patch[f]); };
  const uint32_t* adj_offsets = adjacency.offsets.data();
  const uint32_t* adj_data = adjacency.data.data();
  const auto prefetch = [&](uint32_t c) { prefetchNeighbours(adjacency, face_patch, normals, c); };
  // Taken on the true state of seed i's turn in the commit.
  const auto taken = [&](uint32_t v) {
    return v != kInvalid && (!isClaim(v) || kept[v & ~kClaimed]);
  };

  for (uint32_t first = 0; first < face_count; first += kGrowthBatch) {
    const uint32_t last = std::min(face_count, first + kGrowthBatch);
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num();
      ThreadLists& mine = lists[size_t(t)];
      mine.used = 0;
      mine.leaned.clear();
      mine.seeds.clear();
      // The batch's seeds, each thread a part of the order, joined in order.
      const uint32_t n = last - first;
      const uint32_t a = first + uint32_t(uint64_t{n} * uint32_t(t) / uint32_t(threads));
      const uint32_t b = first + uint32_t(uint64_t{n} * uint32_t(t + 1) / uint32_t(threads));
      for (uint32_t k = a; k < b; ++k) {
        if (k + 2 * kSeedLookahead < b)
          __builtin_prefetch(face_patch + s.order[k + 2 * kSeedLookahead]);
        const uint32_t c = s.order[k];
        if (face_patch[c] == kInvalid && !geometry.degenerate[c]) mine.seeds.push_back(c);
      }
#pragma omp barrier
#pragma omp single
      {
        seeds.clear();
        for (const ThreadLists& l : lists)
          seeds.insert(seeds.end(), l.seeds.begin(), l.seeds.end());
      }
      const int64_t count = int64_t(seeds.size());
#pragma omp for schedule(dynamic, 16)
      for (int64_t si = 0; si < count; ++si) {
        const uint32_t i = uint32_t(si);
        const uint32_t seed = seeds[i];
        // The seed list's next entries, in stages as growOneAtATime asks for them.
        if (si + 12 < count) {
          const uint32_t c = seeds[i + 12];
          __builtin_prefetch(face_patch + c);
          __builtin_prefetch(adj_offsets + c);
          __builtin_prefetch(normals + 3 * size_t{c});
        }
        if (si + 8 < count) __builtin_prefetch(adj_data + adj_offsets[seeds[i + 8]]);
        if (si + 4 < count) prefetch(seeds[i + 4]);
        const uint32_t tag = kClaimed | i;
        owner[i] = uint32_t(t);
        begin[i] = uint32_t(mine.used);
        lean_begin[i] = uint32_t(mine.leaned.size());
        if (claim(seed).load(std::memory_order_relaxed) != kInvalid) {
          flags[i] = kLost;
          end[i] = begin[i];
          continue;
        }
        claim(seed).store(tag, std::memory_order_relaxed);
        // Locals, not the vectors' members: each store to face_patch (uint32_t) would otherwise
        // make the compiler reload them.
        size_t tail = mine.used;
        const size_t first_face = tail, limit = first_face + max_faces;
        if (tail == mine.faces.size()) mine.faces.resize(2 * tail + 4096);
        uint32_t* q = mine.faces.data();
        q[tail++] = seed;
        const float* ns = normals + 3 * size_t{seed};
        uint8_t f = 0;
        for (size_t head = first_face; head < tail && tail < limit && !(f & kLost);) {
          const uint32_t h = q[head++];
          if (head < tail) prefetch(q[head]);
          for (const uint32_t g : adjacency.neighbours(h)) {
            const uint32_t v = claim(g).load(std::memory_order_relaxed);
            if (v == tag || (v != kInvalid && !isClaim(v))) continue;
            if (dot3(normals + 3 * size_t{g}, ns) < cos_base) continue;
            if (v == kInvalid) {
              claim(g).store(tag, std::memory_order_relaxed);
              if (tail == mine.faces.size()) {
                mine.faces.resize(2 * tail);
                q = mine.faces.data();
              }
              q[tail++] = g;
              if (tail == limit) break;
              continue;
            }
            // Claimed by another patch of the batch.
            if ((v & ~kClaimed) > i) {
              f |= kLost;
              break;
            }
            f |= kLeans;
            mine.leaned.push_back(g);
          }
        }
        mine.used = tail;
        flags[i] = f;
        end[i] = uint32_t(tail);
        lean_end[i] = uint32_t(mine.leaned.size());
      }
      // Two patches may have claimed a face at once: the one whose claim was overwritten lost.
#pragma omp for schedule(dynamic, 64)
      for (int64_t si = 0; si < count; ++si) {
        const uint32_t i = uint32_t(si);
        const uint32_t* claimed = lists[owner[i]].faces.data();
        for (uint32_t k = begin[i]; k < end[i]; ++k)
          if (face_patch[claimed[k]] != (kClaimed | i)) {
            flags[i] |= kLost;
            break;
          }
      }
    }

    // The commit, in seed order, on this thread.
    const uint32_t count = uint32_t(seeds.size());
    std::fill_n(kept.begin(), count, uint8_t{0});
    std::fill_n(moved.begin(), count, uint8_t{0});
    for (uint32_t i = 0; i < count; ++i) {
      const uint32_t seed = seeds[i];
      if (taken(face_patch[seed])) continue;  // skipped, as growOneAtATime skips it
      const uint32_t p = static_cast<uint32_t>(level.patch_seed.size());
      level.patch_seed.push_back(seed);
      const float* ns = normals + 3 * size_t{seed};
      bool again = (flags[i] & kLost) || moved[i];
      if (!again && (flags[i] & kLeans)) {
        const uint32_t* leaned = lists[owner[i]].leaned.data();
        for (uint32_t k = lean_begin[i]; k < lean_end[i] && !again; ++k)
          again = !taken(face_patch[leaned[k]]);
      }
      if (!again) {
        kept[i] = 1;
        patch_id[i] = p;
        continue;
      }
      // One at a time, as growOneAtATime grows it; a later patch's claim it takes moves that
      // patch.
      const auto take = [&](uint32_t g) {
        const uint32_t v = face_patch[g];
        if (isClaim(v) && (v & ~kClaimed) > i) moved[v & ~kClaimed] = 1;
        face_patch[g] = p;
      };
      take(seed);
      uint32_t head = 0, tail = 0;
      s.queue[tail++] = seed;
      while (head < tail && tail < max_faces) {
        const uint32_t h = s.queue[head++];
        for (const uint32_t g : adjacency.neighbours(h))
          if (!taken(face_patch[g]) && dot3(normals + 3 * size_t{g}, ns) >= cos_base) {
            take(g);
            s.queue[tail++] = g;
            if (tail == max_faces) break;
          }
      }
    }

    // The kept claims become their patch ids; the others' claims are dropped.
#pragma omp parallel for num_threads(threads) schedule(dynamic, 64)
    for (int64_t si = 0; si < int64_t(count); ++si) {
      const uint32_t i = uint32_t(si);
      const uint32_t* mine = lists[owner[i]].faces.data();
      if (kept[i]) {
        for (uint32_t k = begin[i]; k < end[i]; ++k) face_patch[mine[k]] = patch_id[i];
      } else {
        for (uint32_t k = begin[i]; k < end[i]; ++k)
          if (face_patch[mine[k]] == (kClaimed | i)) face_patch[mine[k]] = kInvalid;
      }
    }
  }
}

// SPEC §2.1's growth, one seed at a time in s.order.
void growOneAtATime(const Geometry& geometry, const FaceAdjacency& adjacency, float cos_base,
                    uint32_t max_faces, Level& level, Scratch& s) {
  const uint32_t face_count = adjacency.faceCount();
  const float* normals = geometry.face_normals.data();
  std::vector<uint32_t>& face_patch = level.face_patch;
  const uint32_t* adj_offsets = adjacency.offsets.data();
  const uint32_t* adj_data = adjacency.data.data();
  const auto prefetch = [&](uint32_t c) {
    prefetchNeighbours(adjacency, face_patch.data(), normals, c);
  };
  for (uint32_t i = 0; i < face_count; ++i) {
    // Seeds come in random order, and most are taken already: the test of each is a cache miss
    // unless it is asked for ahead (at 2M faces, most of this loop's time). A face still free
    // some seeds ahead is likely the next seed: its neighbour list and normal, then its
    // neighbours', are asked for too.
    if (i + 4 * kSeedLookahead < face_count)
      __builtin_prefetch(face_patch.data() + s.order[i + 4 * kSeedLookahead]);
    if (i + 3 * kSeedLookahead < face_count) {
      const uint32_t c = s.order[i + 3 * kSeedLookahead];
      if (face_patch[c] == kInvalid) {
        __builtin_prefetch(adj_offsets + c);
        __builtin_prefetch(normals + 3 * size_t{c});
      }
    }
    if (i + 2 * kSeedLookahead < face_count) {
      const uint32_t c = s.order[i + 2 * kSeedLookahead];
      if (face_patch[c] == kInvalid) __builtin_prefetch(adj_data + adj_offsets[c]);
    }
    if (i + kSeedLookahead < face_count) {
      const uint32_t c = s.order[i + kSeedLookahead];
      if (face_patch[c] == kInvalid) prefetch(c);
    }
    const uint32_t seed = s.order[i];
    if (face_patch[seed] != kInvalid || geometry.degenerate[seed]) continue;
    const uint32_t p = static_cast<uint32_t>(level.patch_seed.size());
    level.patch_seed.push_back(seed);
    const float* ns = normals + 3 * size_t{seed};
    face_patch[seed] = p;
    uint32_t head = 0, tail = 0;
    s.queue[tail++] = seed;
    while (head < tail && tail < max_faces) {
      const uint32_t f = s.queue[head++];
      if (head < tail) prefetch(s.queue[head]);  // the face queued next
      for (const uint32_t g : adjacency.neighbours(f))
        if (face_patch[g] == kInvalid && dot3(normals + 3 * size_t{g}, ns) >= cos_base) {
          face_patch[g] = p;
          s.queue[tail++] = g;
          if (tail == max_faces) break;
        }
    }
  }
}

void growBasePatches(const Geometry& geometry, const FaceAdjacency& adjacency,
                     const HierarchyParams& params, uint32_t max_faces, Level& level, Scratch& s) {
  const uint32_t face_count = adjacency.faceCount();
  const float cos_base = cosDeg(params.base_angle_deg);
  const float* normals = geometry.face_normals.data();
  std::vector<uint32_t>& face_patch = level.face_patch;
  face_patch.assign(face_count, kInvalid);
  level.patch_seed.clear();

  SplitMix64 rng = orderStream(params.seed, 0);
  shuffledIds(face_count, rng, s.order);
  s.queue.resize(face_count);
  // (Patch ids below kClaimed: at most 2^31 faces.)
  if (face_count > kParallelGrowthFaces && face_count < kClaimed && omp_get_max_threads() > 1)
    growInBatches(geometry, adjacency, cos_base, max_faces, level, s);
  else
    growOneAtATime(geometry, adjacency, cos_base, max_faces, level, s);

  // Degenerate leftovers, wave by wave. Choices of a wave see only earlier waves.
  std::vector<uint32_t>& wave = s.next;
  wave.clear();
  for (uint32_t f = 0; f < face_count; ++f) {
    if (face_patch[f] != kInvalid) continue;
    for (const uint32_t g : adjacency.neighbours(f))
      if (face_patch[g] != kInvalid) {
        wave.push_back(f);
        break;
      }
  }
  if (!wave.empty()) s.mark.assign(face_count, kInvalid);
  uint32_t wave_index = 0;
  while (!wave.empty()) {
    s.choice.resize(wave.size());
    for (size_t i = 0; i < wave.size(); ++i) {
      const uint32_t f = wave[i];
      uint32_t best = kInvalid;
      float best_dot = -2.0f;
      for (const uint32_t g : adjacency.neighbours(f)) {
        const uint32_t q = face_patch[g];
        if (q == kInvalid) continue;
        const float d = dot3(normals + 3 * size_t{f}, normals + 3 * size_t{level.patch_seed[q]});
        if (d > best_dot || (d == best_dot && q < best)) best = q, best_dot = d;
      }
      s.choice[i] = best;
    }
    for (size_t i = 0; i < wave.size(); ++i) face_patch[wave[i]] = s.choice[i];
    ++wave_index;
    s.queue.clear();
    for (const uint32_t f : wave)
      for (const uint32_t g : adjacency.neighbours(f))
        if (face_patch[g] == kInvalid && s.mark[g] != wave_index) {
          s.mark[g] = wave_index;
          s.queue.push_back(g);
        }
    std::swap(wave, s.queue);
  }

  // Isolated groups of degenerate faces: one patch per edge-connected group.
  s.queue.resize(face_count);
  for (uint32_t f = 0; f < face_count; ++f) {
    if (face_patch[f] != kInvalid) continue;
    const uint32_t p = static_cast<uint32_t>(level.patch_seed.size());
    level.patch_seed.push_back(f);
    face_patch[f] = p;
    uint32_t head = 0, tail = 0;
    s.queue[tail++] = f;
    while (head < tail) {
      const uint32_t h = s.queue[head++];
      for (const uint32_t g : adjacency.neighbours(h))
        if (face_patch[g] == kInvalid) {
          face_patch[g] = p;
          s.queue[tail++] = g;
        }
    }
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// [SECTION] eq. 1 and dominant scale

// SPEC §2.2 (eq. 1): pn_k = normalise(sum over U_k of f_i sn_i), U_k = k, its neighbours and
// theirs. U_k is collected with a stamp array (stamp[i] == k: already in U_k), not a set.
void computeRepresentativeNormals(Level& level) {
  const uint32_t patch_count = level.patchCount();
  level.patch_pn.resize(3 * size_t{patch_count});
  // Base patches are visited in the order of their seed faces, which lie close where their ids do:
  // neighbouring patches, which share most of their two rings, then come one after the other (in
  // id order, the seed order, each ring was a new set of cache misses). Each patch's sum is the
  // same in any order, and on any thread (each has its own stamps).
  std::vector<uint64_t> visit(patch_count);
  const bool by_seed = level.patch_seed.size() == patch_count;
  for (uint32_t k = 0; k < patch_count; ++k)
    visit[k] = (by_seed ? uint64_t{level.patch_seed[k]} << 32 : 0) | k;
  if (by_seed) std::sort(visit.begin(), visit.end());
#pragma omp parallel if (patch_count > kParallelPatches)
  {
    std::vector<uint32_t> stamp(patch_count, kInvalid);
#pragma omp for schedule(dynamic, 1024)
    for (int64_t vi = 0; vi < int64_t(patch_count); ++vi) {
      const uint32_t k = static_cast<uint32_t>(visit[size_t(vi)]);
      double sum[3] = {0.0, 0.0, 0.0};
      double faces = 0.0;
      auto add = [&](uint32_t i) {
        if (stamp[i] == k) return;
        stamp[i] = k;
        const double f = level.patch_size[i];
        faces += f;
        for (int c = 0; c < 3; ++c) sum[c] += f * level.patch_sn[3 * size_t{i} + c];
      };
      add(k);
      for (const uint32_t j : level.neighbours(k)) {
        add(j);
        for (const uint32_t i : level.neighbours(j)) add(i);
      }
      const double len = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
      float* pn = &level.patch_pn[3 * size_t{k}];
      if (len > 1e-5 * faces) {
        for (int c = 0; c < 3; ++c) pn[c] = static_cast<float>(sum[c] / len);
      } else {  // the sum vanishes: pn_k = sn_k
        for (int c = 0; c < 3; ++c) pn[c] = level.patch_sn[3 * size_t{k} + c];
      }
    }
  }
}

// SPEC §2.3. The interval starts at the most frequent size (ties: the smaller size) and grows one
// non-empty size at a time toward the side whose next non-empty size holds more patches (ties:
// the larger side) until it holds >= dominant_fraction of the patches.
void computeDominantScale(Level& level, float dominant_fraction) {
  const uint32_t patch_count = level.patchCount();
  level.dominant_min = level.dominant_max = 0;
  level.dominant_fraction = 0.0f;
  if (patch_count == 0) return;
  const uint32_t max_size = *std::max_element(level.patch_size.begin(), level.patch_size.end());
  std::vector<uint32_t> histogram(size_t{max_size} + 1, 0);
  for (const uint32_t size : level.patch_size) ++histogram[size];
  uint32_t peak = 0;
  for (uint32_t c = 1; c <= max_size; ++c)
    if (histogram[c] > histogram[peak]) peak = c;  // strict: ties keep the smaller count

  // The share is a float parameter: allow its rounding (one float epsilon, relative), so that
  // 0.9f means 90% and 5.0f / 7 means 5 of 7, whatever the direction the float rounded.
  const double need =
      static_cast<double>(std::clamp(dominant_fraction, 0.0f, 1.0f)) * patch_count * (1.0 - 1.2e-7);
  uint32_t lo = peak, hi = peak;
  uint64_t inside = histogram[peak];
  // Next non-empty sizes below lo and above hi (0 / max_size + 1: none).
  auto below = [&](uint32_t c) {
    while (c > 0 && histogram[--c] == 0) {
    }
    return c;  // histogram[0] is always 0 (no empty patch), so 0 means none
  };
  auto above = [&](uint32_t c) {
    while (++c <= max_size && histogram[c] == 0) {
    }
    return c;
  };
  uint32_t left = below(lo), right = above(hi);
  while (static_cast<double>(inside) < need) {
    const bool has_left = left > 0, has_right = right <= max_size;
    if (!has_left && !has_right) break;
    if (has_right && (!has_left || histogram[right] >= histogram[left])) {
      hi = right;
      inside += histogram[right];
      right = above(hi);
    } else {
      lo = left;
      inside += histogram[left];
      left = below(lo);
    }
  }
  level.dominant_min = lo;
  level.dominant_max = hi;
  level.dominant_fraction = static_cast<float>(static_cast<double>(inside) / patch_count);
}

namespace {

// ---------------------------------------------------------------------------------------------
// [SECTION] clustering

// Clusters under construction: face count and face-count-weighted sum of member pn (SPEC §2.4
// rule 3: "pn of a cluster = mean of its members' pn, weighted by face count").
struct Clusters {
  std::vector<uint32_t> size;
  std::vector<double> pn_sum;  // 3 per cluster
  std::vector<uint8_t> rule;   // the rule that created it: 1, 2 or 3
  uint32_t create(uint8_t by_rule) {
    size.push_back(0);
    pn_sum.insert(pn_sum.end(), {0.0, 0.0, 0.0});
    rule.push_back(by_rule);
    return static_cast<uint32_t>(size.size() - 1);
  }
  void add(uint32_t c, const Level& level, uint32_t p) {
    const double f = level.patch_size[p];
    size[c] += level.patch_size[p];
    for (int k = 0; k < 3; ++k) pn_sum[3 * size_t{c} + k] += f * level.patch_pn[3 * size_t{p} + k];
  }
  // cos of the angle between cluster c's pn and a unit vector (0 when the mean vanishes).
  double cosTo(uint32_t c, const float* n) const {
    const double* m = &pn_sum[3 * size_t{c}];
    const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    if (len <= 0.0) return 0.0;
    return (m[0] * n[0] + m[1] * n[1] + m[2] * n[2]) / len;
  }
};

// SPEC §2.4 rules 3 and 4 (first part): every unlabelled patch joins, breadth first from the
// labelled ones, the adjacent cluster whose pn is closest to its own pn (ties: the lower cluster
// id). Wave by wave: wave 1 is the unlabelled patches adjacent to a labelled one, wave k + 1
// those adjacent to wave k; a wave's choices see the labels and cluster normals of the waves
// before it only, so the result does not depend on the order within a wave. Patches with no
// path to a labelled patch stay unlabelled.
void joinBreadthFirst(const Level& level, std::vector<uint32_t>& label, Clusters& clusters,
                      Scratch& s) {
  const uint32_t patch_count = level.patchCount();
  std::vector<uint32_t>& wave = s.next;
  wave.clear();
  for (uint32_t p = 0; p < patch_count; ++p) {
    if (label[p] != kInvalid) continue;
    for (const uint32_t q : level.neighbours(p))
      if (label[q] != kInvalid) {
        wave.push_back(p);
        break;
      }
  }
  s.mark.assign(patch_count, kInvalid);
  uint32_t wave_index = 0;
  while (!wave.empty()) {
    s.choice.resize(wave.size());
    for (size_t i = 0; i < wave.size(); ++i) {
      const uint32_t p = wave[i];
      const float* pn = &level.patch_pn[3 * size_t{p}];
      uint32_t best = kInvalid;
      double best_cos = -3.0;
      for (const uint32_t q : level.neighbours(p)) {
        const uint32_t c = label[q];
        if (c == kInvalid) continue;
        const double d = clusters.cosTo(c, pn);
        if (d > best_cos || (d == best_cos && c < best)) best = c, best_cos = d;
      }
      s.choice[i] = best;
    }
    for (size_t i = 0; i < wave.size(); ++i) {
      label[wave[i]] = s.choice[i];
      clusters.add(s.choice[i], level, wave[i]);
    }
    ++wave_index;
    s.queue.clear();
    for (const uint32_t p : wave)
      for (const uint32_t q : level.neighbours(p))
        if (label[q] == kInvalid && s.mark[q] != wave_index) {
          s.mark[q] = wave_index;
          s.queue.push_back(q);
        }
    std::swap(wave, s.queue);
  }
}

struct MergeEdge {
  float cos;
  uint32_t p, q;
};

uint32_t findRoot(std::vector<uint32_t>& parent, uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

// SPEC §2.4: clusters level `level` (l) into level l + 1. Writes level.patch_parent (cluster
// ids 0..C-1, numbered in order of their lowest level-l patch id) and returns C.
uint32_t clusterLevel(Level& level, const HierarchyParams& params, uint32_t stream, Scratch& s) {
  const uint32_t patch_count = level.patchCount();
  const uint32_t lo = level.dominant_min, hi = level.dominant_max;
  const float cos_level = cosDeg(params.level_angle_deg);
  std::vector<uint32_t>& label = level.patch_parent;  // cluster id per patch while clustering
  label.assign(patch_count, kInvalid);
  Clusters clusters;

  // SPEC §2.4 rule 1: a patch larger than hi_l is a cluster of its own.
  for (uint32_t p = 0; p < patch_count; ++p)
    if (level.patch_size[p] > hi) {
      label[p] = clusters.create(1);
      clusters.add(label[p], level, p);
    }

  // SPEC §2.4 rule 2: dominant patches grow clusters over patch adjacency, seeds one at a time
  // in a Fisher-Yates order of the patch ids (stream l of params.seed); an adjacent dominant
  // patch q joins seed s's cluster when angle(pn_q, pn_s) <= theta_level.
  SplitMix64 rng = orderStream(params.seed, stream);
  shuffledIds(patch_count, rng, s.order);
  s.queue.resize(patch_count);
  for (const uint32_t seed : s.order) {
    if (label[seed] != kInvalid || !level.isDominant(seed)) continue;
    const uint32_t c = clusters.create(2);
    const float* ns = &level.patch_pn[3 * size_t{seed}];
    label[seed] = c;
    clusters.add(c, level, seed);
    uint32_t head = 0, tail = 0;
    s.queue[tail++] = seed;
    while (head < tail) {
      const uint32_t p = s.queue[head++];
      for (const uint32_t q : level.neighbours(p))
        if (label[q] == kInvalid && level.isDominant(q) &&
            dot3(&level.patch_pn[3 * size_t{q}], ns) >= cos_level) {
          label[q] = c;
          clusters.add(c, level, q);
          s.queue[tail++] = q;
        }
    }
  }

  // SPEC §2.4 rule 3: patches smaller than lo_l (the only ones still unlabelled) join the
  // adjacent cluster of closest pn, breadth first so that chains of small patches reach one.
  // Those with no cluster reachable (only in a component made of small patches alone) stay
  // alone, one cluster each.
  joinBreadthFirst(level, label, clusters, s);
  for (uint32_t p = 0; p < patch_count; ++p)
    if (label[p] == kInvalid) {
      label[p] = clusters.create(3);
      clusters.add(label[p], level, p);
    }

  // SPEC §2.4 rule 4: a cluster of rules 2-3 whose face count is inside [lo_l, hi_l] is
  // dissolved. (Rule-1 clusters exceed hi_l; rule-3 singletons are below lo_l.)
  bool any_dissolved = false;
  for (uint32_t p = 0; p < patch_count; ++p) {
    const uint32_t c = label[p];
    if (clusters.rule[c] == 2 && clusters.size[c] >= lo && clusters.size[c] <= hi) {
      label[p] = kInvalid;
      any_dissolved = true;
    }
  }
  if (any_dissolved) {
    // SPEC §2.4 rule 4: each dissolved patch joins the adjacent surviving cluster with the
    // closest normal, breadth first (chains of dissolved patches resolve).
    joinBreadthFirst(level, label, clusters, s);

    // SPEC §2.4 rule 4, refinement: dissolved patches with no surviving cluster reachable
    // (whole components whose every cluster was dissolved) merge with each other. Kruskal
    // order over their adjacent pairs, closest pn first (cos of the two level-l patches' pn,
    // descending; ties by patch ids); a pair's clusters merge unless both already exceed hi_l.
    // Afterwards two adjacent clusters both exceed hi_l, so a cluster of at most hi_l faces is
    // a whole connected component.
    std::vector<MergeEdge> edges;
    std::vector<uint32_t>& root = s.cursor;
    root.assign(patch_count, kInvalid);
    std::vector<uint32_t> root_size;  // by root, faces
    bool any_left = false;
    for (uint32_t p = 0; p < patch_count; ++p)
      if (label[p] == kInvalid) {
        root[p] = p;
        any_left = true;
      }
    if (any_left) {
      root_size.assign(level.patch_size.begin(), level.patch_size.end());
      for (uint32_t p = 0; p < patch_count; ++p) {
        if (label[p] != kInvalid) continue;
        for (const uint32_t q : level.neighbours(p))
          if (q > p && label[q] == kInvalid)
            edges.push_back(
                {dot3(&level.patch_pn[3 * size_t{p}], &level.patch_pn[3 * size_t{q}]), p, q});
      }
      std::sort(edges.begin(), edges.end(), [](const MergeEdge& a, const MergeEdge& b) {
        if (a.cos != b.cos) return a.cos > b.cos;
        if (a.p != b.p) return a.p < b.p;
        return a.q < b.q;
      });
      for (const MergeEdge& e : edges) {
        uint32_t a = findRoot(root, e.p), b = findRoot(root, e.q);
        if (a == b || (root_size[a] > hi && root_size[b] > hi)) continue;
        if (b < a) std::swap(a, b);
        root[b] = a;
        root_size[a] += root_size[b];
      }
      for (uint32_t p = 0; p < patch_count; ++p) {
        if (label[p] != kInvalid || root[p] == kInvalid) continue;
        const uint32_t r = findRoot(root, p);
        if (label[r] == kInvalid) label[r] = clusters.create(2);
        if (p != r) label[p] = label[r];
      }
    }
  }

  // Number the clusters in order of their lowest level-l patch (rule-2 clusters emptied by
  // dissolution simply get no id).
  s.choice.assign(clusters.size.size(), kInvalid);
  uint32_t count = 0;
  for (uint32_t p = 0; p < patch_count; ++p) {
    uint32_t& id = s.choice[label[p]];
    if (id == kInvalid) id = count++;
    label[p] = id;
  }
  return count;
}

// Level l + 1 from level l and its patch_parent: faces, sums, geometry, adjacency, eq. 1, §2.3.
// Without params.keep_upper_level_faces (kSpan only) the new level gets no face_patch and
// patch_faces: its sizes and offsets come from its children's, its patches' lowest faces from
// the base's, through base_to_prev (each base patch's patch in prev). graph: the new level's
// weighted adjacency where the caller has it (the span rule's coarsened graph, whose rows are
// the level's adjacency), or null to make the adjacency from prev's.
Level buildNextLevel(const Level& prev, const Level& base,
                     const std::vector<uint32_t>& base_to_prev, uint32_t cluster_count,
                     const Geometry& geometry, const HierarchyParams& params, PatchSums& sums,
                     const WeightedGraph* graph, Scratch& s) {
  Level next;
  const bool keep_faces = params.keep_upper_level_faces || params.rule != LevelRule::kSpan;
  std::vector<uint32_t> first_face;  // without faces: each patch's lowest face
  if (keep_faces) {
    const uint32_t face_count = static_cast<uint32_t>(prev.face_patch.size());
    next.face_patch.resize(face_count);
    for (uint32_t f = 0; f < face_count; ++f)
      next.face_patch[f] = prev.patch_parent[prev.face_patch[f]];
    buildPatchFaces(next, cluster_count);
  } else {
    next.patch_size.assign(cluster_count, 0);
    for (uint32_t p = 0; p < prev.patchCount(); ++p)
      next.patch_size[prev.patch_parent[p]] += prev.patch_size[p];
    next.patch_offsets.assign(size_t{cluster_count} + 1, 0);
    for (uint32_t c = 0; c < cluster_count; ++c)
      next.patch_offsets[c + 1] = next.patch_offsets[c] + next.patch_size[c];
    first_face.assign(cluster_count, kInvalid);
    for (uint32_t b = 0; b < base.patchCount(); ++b) {
      uint32_t& first = first_face[prev.patch_parent[base_to_prev[b]]];
      first = std::min(first, base.patch_faces[base.patch_offsets[b]]);
    }
  }

  const uint32_t prev_count = prev.patchCount();
  if (graph == nullptr)  // cluster -> children CSR (ascending), for adjacencyFromChildren
    stableBucketSort(
        prev_count, cluster_count, false,
        [&](uint32_t p, const auto& put) { put(prev.patch_parent[p], p); }, s.child_offsets,
        s.child_data);

  PatchSums next_sums;
  next_sums.resize(cluster_count);
  for (uint32_t p = 0; p < prev_count; ++p) {
    const uint32_t c = prev.patch_parent[p];
    next_sums.area[c] += sums.area[p];
    for (int k = 0; k < 3; ++k) {
      next_sums.normal[3 * size_t{c} + k] += sums.normal[3 * size_t{p} + k];
      next_sums.area_pos[3 * size_t{c} + k] += sums.area_pos[3 * size_t{p} + k];
      next_sums.pos[3 * size_t{c} + k] += sums.pos[3 * size_t{p} + k];
    }
  }
  sums = std::move(next_sums);
  patchGeometry(next, sums, geometry, first_face.empty() ? nullptr : first_face.data());
  if (graph != nullptr) {
    // The same rows as adjacencyFromChildren's: each cluster's distinct neighbours but itself,
    // ascending (coarsenGraph); made on every thread, where those were made on one.
    if (graph->nodeCount() != cluster_count)
      throw std::logic_error("buildNextLevel: the graph is not the new level's");
    next.adj_offsets = graph->offsets;
    next.adj_data = graph->nbr;
  } else {
    adjacencyFromChildren(next, prev, s);
  }
  computeRepresentativeNormals(next);  // SPEC §2.4 step 5
  computeDominantScale(next, params.dominant_fraction);
  next.patch_parent.assign(cluster_count, kInvalid);
  return next;
}

// Edge-connected components of the mesh, counted on the base level's patch graph (patches are
// edge-connected, so its components are the mesh's; a few thousand patches, not millions of
// faces).
uint32_t countComponents(const Level& level, Scratch& s) {
  const uint32_t patch_count = level.patchCount();
  s.mark.assign(patch_count, 0);
  s.queue.resize(patch_count);
  uint32_t count = 0;
  for (uint32_t start = 0; start < patch_count; ++start) {
    if (s.mark[start]) continue;
    ++count;
    s.mark[start] = 1;
    uint32_t head = 0, tail = 0;
    s.queue[tail++] = start;
    while (head < tail)
      for (const uint32_t q : level.neighbours(s.queue[head++]))
        if (!s.mark[q]) {
          s.mark[q] = 1;
          s.queue[tail++] = q;
        }
  }
  return count;
}

// ---------------------------------------------------------------------------------------------
// [SECTION] spanning levels (SPEC §8.1, LevelRule::kSpan)
//
// §2.4's clustering grows patches by a factor that depends on the surface (7-10 in count on the
// generated models) and stops when normals stop agreeing, so on a 10M-face scan its top level
// can be two patches and on a 50k-face one a few hundred. The adaptive style needs levels that
// run from a few faces to the object's parts by a steady factor, one scale per level (SPEC
// §8.2, §8.4). So each next level merges the patches of the one below by heavy-edge matching, as
// multilevel graph partitioners coarsen a graph: in a seeded order, each unpaired patch pairs with
// the unpaired neighbour of best score = shared boundary / (faces of both) * similarity^2 (the
// smallest patches choosing first), with
// similarity = (1 + cos of the angle between their mean normals) / 2. Long shared boundaries
// keep the merged patches compact (round, not strips), dividing by the faces keeps their sizes
// balanced, and the similarity keeps creases between patches where it can. Rounds repeat until
// the count has fallen by the growth factor; each round at most halves it.

// The weighted adjacency of a base level, from face adjacency: its rows are the level's adjacency
// (each patch's neighbours, ascending), with the number of face pairs across each shared border.
// release: the adjacency, where the caller frees it once read (before the rows are made: at 10M
// faces 160 MB beside them), or nullptr.
WeightedGraph weightedFromFaces(const Level& level, const FaceAdjacency& adjacency,
                                FaceAdjacency* release) {
  const uint32_t patch_count = level.patchCount();
  const uint32_t face_count = adjacency.faceCount();
  const uint32_t* face_patch = level.face_patch.data();
  // The face pairs across patch borders, one entry each, bucketed by the first face's patch in
  // two passes over the faces in id order, then each row sorted and counted. In face order a
  // face's neighbours and their patches lie close in memory; by patch (ids in seed order,
  // scattered) every face was a few cache misses, 1.1 s at 10M faces.
  // Above kParallelPatches patches on every thread, the rows as one thread lays them out
  // (stableBucketSort).
  const bool parallel = patch_count > kParallelPatches;
  std::vector<uint32_t> offsets, pairs;
  stableBucketSort(
      face_count, patch_count, parallel,
      [&](uint32_t f, const auto& put) {
        const uint32_t p = face_patch[f];
        for (const uint32_t h : adjacency.neighbours(f))
          if (face_patch[h] != p) put(p, face_patch[h]);
      },
      offsets, pairs);
  if (release != nullptr) *release = FaceAdjacency();  // `adjacency` is not read after this
  // Each row sorted (ascending by neighbour id, as Level::adj_data) and its distinct neighbours
  // counted, then written where the counts say: each row on its own.
  std::vector<uint32_t> distinct(size_t{patch_count} + 1, 0);
#pragma omp parallel for schedule(dynamic, 4096) if (parallel)
  for (int64_t pi = 0; pi < int64_t(patch_count); ++pi) {
    const auto p = static_cast<uint32_t>(pi);
    uint32_t* row = pairs.data() + offsets[p];
    const size_t n = offsets[p + 1] - offsets[p];
    std::sort(row, row + n);
    uint32_t d = 0;
    for (size_t i = 0; i < n; ++i) d += i == 0 || row[i] != row[i - 1] ? 1 : 0;
    distinct[p + 1] = d;
  }
  for (uint32_t p = 0; p < patch_count; ++p) distinct[p + 1] += distinct[p];
  WeightedGraph g;
  g.offsets = std::move(distinct);
  g.nbr.resize(g.offsets[patch_count]);
  g.weight.resize(g.offsets[patch_count]);
#pragma omp parallel for schedule(dynamic, 4096) if (parallel)
  for (int64_t pi = 0; pi < int64_t(patch_count); ++pi) {
    const auto p = static_cast<uint32_t>(pi);
    const uint32_t* row = pairs.data() + offsets[p];
    const size_t n = offsets[p + 1] - offsets[p];
    uint32_t out = g.offsets[p];
    for (size_t i = 0; i < n;) {
      size_t k = i;
      while (k < n && row[k] == row[i]) ++k;
      g.nbr[out] = row[i];
      g.weight[out] = static_cast<uint32_t>(k - i);
      ++out;
      i = k;
    }
  }
  return g;
}

// The graph of the clusters `label` (node -> cluster, clusters 0..cluster_count-1): weights of
// edges between the same two clusters add up; edges inside a cluster vanish. Rows ascending.
WeightedGraph coarsenGraph(const WeightedGraph& g, const std::vector<uint32_t>& label,
                           uint32_t cluster_count, Scratch& s) {
  const uint32_t n = g.nodeCount();
  // cluster -> members, CSR
  std::vector<uint32_t> member_offsets(size_t{cluster_count} + 1, 0), members(n);
  for (uint32_t p = 0; p < n; ++p) ++member_offsets[label[p] + 1];
  for (uint32_t c = 0; c < cluster_count; ++c) member_offsets[c + 1] += member_offsets[c];
  s.cursor.assign(member_offsets.begin(), member_offsets.end() - 1);
  for (uint32_t p = 0; p < n; ++p) members[s.cursor[label[p]]++] = p;

  WeightedGraph out;
  out.offsets.assign(size_t{cluster_count} + 1, 0);
  // Cluster c's row (ascending by neighbour, weights summed) appended to nbr and weight; mark and
  // slot: per cluster, a thread's own.
  const auto appendRow = [&](uint32_t c, std::vector<uint32_t>& mark, std::vector<uint32_t>& slot,
                             std::vector<std::pair<uint32_t, uint32_t>>& row,
                             std::vector<uint32_t>& nbr, std::vector<uint32_t>& weight) {
    row.clear();
    for (uint32_t i = member_offsets[c]; i < member_offsets[c + 1]; ++i) {
      const uint32_t p = members[i];
      for (uint32_t e = g.offsets[p]; e < g.offsets[p + 1]; ++e) {
        const uint32_t d = label[g.nbr[e]];
        if (d == c) continue;
        if (mark[d] != c) {
          mark[d] = c;
          slot[d] = static_cast<uint32_t>(row.size());
          row.push_back({d, 0});
        }
        row[slot[d]].second += g.weight[e];
      }
    }
    std::sort(row.begin(), row.end());
    for (const auto& [d, w] : row) {
      nbr.push_back(d);
      weight.push_back(w);
    }
  };
  if (cluster_count <= kParallelPatches || omp_get_max_threads() == 1) {
    s.mark.assign(cluster_count, kInvalid);
    std::vector<uint32_t> slot(cluster_count, 0);
    std::vector<std::pair<uint32_t, uint32_t>> row;
    for (uint32_t c = 0; c < cluster_count; ++c) {
      appendRow(c, s.mark, slot, row, out.nbr, out.weight);
      out.offsets[c + 1] = static_cast<uint32_t>(out.nbr.size());
    }
    return out;
  }
  // Blocks of clusters' rows on every thread, appended in cluster order: the rows of one thread
  // (at 10M faces the coarsenings were a quarter of a second of one thread).
  struct alignas(64) Block {
    std::vector<uint32_t> nbr, weight;
  };
  struct RowScratch {
    std::vector<uint32_t> mark, slot;
    std::vector<std::pair<uint32_t, uint32_t>> row;
  };
  inOrderedBlocks<Block>(
      cluster_count, 2048, 32,
      [&] {
        return RowScratch{std::vector<uint32_t>(cluster_count, kInvalid),
                          std::vector<uint32_t>(cluster_count, 0),
                          {}};
      },
      [&](RowScratch& t, Block& block, uint32_t begin, uint32_t end) {
        block.nbr.clear(), block.weight.clear();
        for (uint32_t c = begin; c < end; ++c) {
          appendRow(c, t.mark, t.slot, t.row, block.nbr, block.weight);
          out.offsets[c + 1] = static_cast<uint32_t>(block.nbr.size());  // within the block
        }
      },
      [&](const Block& block, uint32_t begin, uint32_t end) {
        const auto base = static_cast<uint32_t>(out.nbr.size());
        for (uint32_t c = begin; c < end; ++c) out.offsets[c + 1] += base;
        out.nbr.insert(out.nbr.end(), block.nbr.begin(), block.nbr.end());
        out.weight.insert(out.weight.end(), block.weight.begin(), block.weight.end());
      });
  return out;
}

// One round of heavy-edge matching over `g` (node sizes in faces, unnormalised mean normals):
// label[node] = its pair's (or its own) new id, numbered in order of the lowest node id.
// Returns the new count.
uint32_t matchRound(const WeightedGraph& g, const std::vector<uint32_t>& size,
                    const std::vector<double>& normal, uint32_t max_pairs, SplitMix64& rng,
                    std::vector<uint32_t>& label, Scratch& s) {
  const uint32_t n = g.nodeCount();
  std::vector<double> unit(3 * size_t{n});
  for (uint32_t p = 0; p < n; ++p) {
    const double* v = &normal[3 * size_t{p}];
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; ++k) unit[3 * size_t{p} + k] = len > 0.0 ? v[k] / len : 0.0;
  }
  std::vector<uint32_t> partner(n, kInvalid);
  shuffledIds(n, rng, s.order);
  // Smallest first (seeded order among equals): in a shuffled order a patch of one face whose
  // neighbours all pair before its turn stays single, round after round, up to the top level
  // (on the 161k-face terrain 7 of the top 12 patches were single faces, 41% of level 1's under
  // 4 faces); visited first, it pairs while its neighbours are free.
  // Sizes are counts of faces, mostly small: a stable bucket sort by size gives the order that
  // std::stable_sort gives, in two passes instead of n log n scattered compares.
  uint32_t largest = 0;
  for (uint32_t p = 0; p < n; ++p) largest = std::max(largest, size[p]);
  if (largest <= 4 * uint64_t{n}) {
    std::vector<uint32_t> size_offsets, sorted;
    stableBucketSort(
        n, largest + 1, false,
        [&](uint32_t i, const auto& put) { put(size[s.order[i]], s.order[i]); }, size_offsets,
        sorted);
    s.order = std::move(sorted);
  } else {
    std::stable_sort(s.order.begin(), s.order.end(),
                     [&](uint32_t a, uint32_t b) { return size[a] < size[b]; });
  }
  uint32_t pairs = 0;
  // The visits are in random order, each a cache miss for its row and its neighbours' partners
  // and normals unless they are asked for ahead: the row's place three lookaheads on, the row
  // two, the neighbours one.
  const uint32_t* order = s.order.data();
  for (uint32_t i = 0; i < n; ++i) {
    if (i + 3 * kSeedLookahead < n) {
      const uint32_t c = order[i + 3 * kSeedLookahead];
      __builtin_prefetch(g.offsets.data() + c);
      __builtin_prefetch(partner.data() + c);
    }
    if (i + 2 * kSeedLookahead < n) {
      const uint32_t c = order[i + 2 * kSeedLookahead];
      __builtin_prefetch(g.nbr.data() + g.offsets[c]);
      __builtin_prefetch(g.weight.data() + g.offsets[c]);
    }
    if (i + kSeedLookahead < n) {
      const uint32_t c = order[i + kSeedLookahead];
      if (partner[c] == kInvalid)
        for (uint32_t e = g.offsets[c]; e < g.offsets[c + 1]; ++e) {
          __builtin_prefetch(partner.data() + g.nbr[e]);
          __builtin_prefetch(unit.data() + 3 * size_t{g.nbr[e]});
        }
    }
    const uint32_t p = order[i];
    if (partner[p] != kInvalid) continue;
    if (pairs == max_pairs) {  // the count has reached the level's target
      partner[p] = p;
      continue;
    }
    uint32_t best = kInvalid;
    double best_score = 0.0;
    for (uint32_t e = g.offsets[p]; e < g.offsets[p + 1]; ++e) {
      const uint32_t q = g.nbr[e];
      if (partner[q] != kInvalid) continue;
      const double* a = &unit[3 * size_t{p}];
      const double* b = &unit[3 * size_t{q}];
      const double similarity = 0.5 * (1.0 + a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
      const double score = g.weight[e] * similarity * similarity / double(size[p] + size[q]);
      if (score > best_score) best = q, best_score = score;  // ties: the lower id (rows ascend)
    }
    if (best != kInvalid) {
      partner[p] = best;
      partner[best] = p;
      ++pairs;
    } else {
      partner[p] = p;
    }
  }
  label.assign(n, kInvalid);
  uint32_t count = 0;
  for (uint32_t p = 0; p < n; ++p) {
    if (label[p] != kInvalid) continue;
    label[p] = count;
    label[partner[p]] = count;
    ++count;
  }
  return count;
}

// The levels above the capped base level (SPEC §8.1). hierarchy holds the base level; sums are
// its patch sums (buildNextLevel keeps them current).
void buildSpanningLevels(Hierarchy& hierarchy, WeightedGraph graph, const Geometry& geometry,
                         const HierarchyParams& params, PatchSums& sums, Scratch& s) {
  const uint32_t max_levels = std::clamp<uint32_t>(params.levels, 1, kMaxLevels);
  const uint32_t top = std::max<uint32_t>(params.span_top_patches, 1);
  const double faces = static_cast<double>(hierarchy.levels[0].face_patch.size());
  const double steps = std::max(1.0, static_cast<double>(max_levels) - 1.0);
  const double span = faces / (double(std::max<uint32_t>(params.span_base_faces, 1)) * top);
  const double growth = std::max(4.0, std::pow(std::max(span, 1.0), 1.0 / steps));
  std::vector<uint32_t> base_to_prev(hierarchy.levels[0].patchCount());  // base patch -> prev's
  for (uint32_t p = 0; p < base_to_prev.size(); ++p) base_to_prev[p] = p;
  std::vector<uint32_t> label, round_label, size;
  std::vector<double> normal;
  while (hierarchy.levels.size() < max_levels) {
    Level& prev = hierarchy.levels.back();
    const uint32_t n = prev.patchCount();
    if (n <= std::max(top, hierarchy.component_count)) break;
    // At least 4 patches (SPEC §8.1: the top level holds between 4 and 64), and one per component.
    const uint32_t target =
        std::max<uint32_t>(std::max(4u, hierarchy.component_count),
                           static_cast<uint32_t>(std::ceil(static_cast<double>(n) / growth)));
    if (target >= n) break;
    // Rounds over the current clusters; label maps prev's patches to them.
    label.resize(n);
    for (uint32_t p = 0; p < n; ++p) label[p] = p;
    size = prev.patch_size;
    normal = sums.normal;
    // The clusters' graph: prev's until the first round has merged some (no copy of it).
    WeightedGraph coarse;
    const WeightedGraph* current = &graph;
    uint32_t count = n;
    SplitMix64 rng = orderStream(params.seed, static_cast<uint32_t>(hierarchy.levels.size()));
    while (count > target) {
      const uint32_t merged =
          matchRound(*current, size, normal, count - target, rng, round_label, s);
      if (merged == count) break;  // nothing pairs any more (no adjacent clusters)
      std::vector<uint32_t> next_size(merged, 0);
      std::vector<double> next_normal(3 * size_t{merged}, 0.0);
      for (uint32_t c = 0; c < count; ++c) {
        const uint32_t d = round_label[c];
        next_size[d] += size[c];
        for (int k = 0; k < 3; ++k) next_normal[3 * size_t{d} + k] += normal[3 * size_t{c} + k];
      }
      coarse = coarsenGraph(*current, round_label, merged, s);
      current = &coarse;
      for (uint32_t& l : label) l = round_label[l];
      size = std::move(next_size);
      normal = std::move(next_normal);
      count = merged;
    }
    if (count == n) break;  // no progress: prev stays the top
    // Cluster ids in order of each cluster's lowest patch id, as §2.4 numbers them.
    s.choice.assign(count, kInvalid);
    uint32_t id = 0;
    for (uint32_t p = 0; p < n; ++p) {
      uint32_t& c = s.choice[label[p]];
      if (c == kInvalid) c = id++;
      prev.patch_parent[p] = c;
    }
    graph = coarsenGraph(graph, prev.patch_parent, count, s);
    Level next = buildNextLevel(prev, hierarchy.levels[0], base_to_prev, count, geometry, params,
                                sums, &graph, s);
    for (uint32_t& a : base_to_prev) a = prev.patch_parent[a];
    hierarchy.levels.push_back(std::move(next));
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// [SECTION] buildHierarchy

namespace {

// owned: where the adjacency is the caller's to free (the rvalue overload), freed after its last
// use; null to leave it.
Hierarchy buildLevels(const Mesh& mesh, const Geometry& geometry, const FaceAdjacency& adjacency,
                      FaceAdjacency* owned, const HierarchyParams& params) {
  const uint32_t face_count = mesh.faceCount();
  if (adjacency.faceCount() != face_count ||
      geometry.face_normals.size() != 3 * size_t{face_count} ||
      geometry.face_areas.size() != face_count || geometry.degenerate.size() != face_count)
    throw std::invalid_argument(
        "buildHierarchy: mesh, geometry and adjacency disagree on the face count");
  Hierarchy hierarchy;
  if (face_count == 0) return hierarchy;
  const uint32_t max_levels = std::max<uint32_t>(params.levels, 1);

  Scratch s;
  PatchSums sums;
  WeightedGraph base_graph;  // the base level's, for the span rule
  {
    Level base;
    const bool span = params.rule == LevelRule::kSpan;
    const uint32_t max_faces = span ? std::max<uint32_t>(params.span_base_faces, 1) : UINT32_MAX;
    growBasePatches(geometry, adjacency, params, max_faces, base, s);  // SPEC §2.1 (§8.1)
    s = Scratch();  // its per-face arrays (160 MB at 10M faces); the rest is per patch
    buildPatchFaces(base, static_cast<uint32_t>(base.patch_seed.size()));
    // One pass over the faces' neighbours for the adjacency and (the span rule's) graph, before
    // the sums: the span rule reads the face adjacency no further, and freed as soon as the pass
    // has read it, it does not lie beside the graph and the sums (at 10M faces it is 160 MB, and
    // was the bake's peak).
    base_graph = weightedFromFaces(base, adjacency, span ? owned : nullptr);
    base.adj_offsets = base_graph.offsets;
    base.adj_data = base_graph.nbr;
    if (!span) base_graph = WeightedGraph();
    faceSums(mesh, geometry, base, sums);
    patchGeometry(base, sums, geometry);
    computeRepresentativeNormals(base);                    // SPEC §2.2
    computeDominantScale(base, params.dominant_fraction);  // SPEC §2.3
    base.patch_parent.assign(base.patchCount(), kInvalid);
    hierarchy.component_count = countComponents(base, s);
    hierarchy.levels.push_back(std::move(base));
  }
  hierarchy.rule = params.rule;
  if (params.rule == LevelRule::kSpan) {
    buildSpanningLevels(hierarchy, std::move(base_graph), geometry, params, sums, s);  // §8.1
    return hierarchy;
  }
  // SPEC §2.4: K levels, or fewer when a level has one patch per connected component.
  while (hierarchy.levels.size() < max_levels &&
         hierarchy.levels.back().patchCount() > hierarchy.component_count) {
    Level& prev = hierarchy.levels.back();
    const uint32_t cluster_count =
        clusterLevel(prev, params, static_cast<uint32_t>(hierarchy.levels.size()), s);
    if (cluster_count == prev.patchCount()) {  // no progress (cannot happen by rule 4); guard
      prev.patch_parent.assign(prev.patchCount(), kInvalid);
      break;
    }
    HierarchyParams paper = params;
    paper.keep_upper_level_faces = true;  // the paper's rule keeps every level's faces
    Level next = buildNextLevel(prev, hierarchy.levels[0], {}, cluster_count, geometry, paper, sums,
                                nullptr, s);
    hierarchy.levels.push_back(std::move(next));
  }
  hierarchy.smooth = buildSmoothRegions(geometry, adjacency, params.smooth_angle_deg);  // §2.5
  return hierarchy;
}

}  // namespace

Hierarchy buildHierarchy(const Mesh& mesh, const Geometry& geometry, const FaceAdjacency& adjacency,
                         const HierarchyParams& params) {
  return buildLevels(mesh, geometry, adjacency, nullptr, params);
}

Hierarchy buildHierarchy(const Mesh& mesh, const Geometry& geometry, FaceAdjacency&& adjacency,
                         const HierarchyParams& params) {
  FaceAdjacency owned = std::move(adjacency);
  return buildLevels(mesh, geometry, owned, &owned, params);
}

// ---------------------------------------------------------------------------------------------
// [SECTION] dropped faces

std::vector<uint32_t> Hierarchy::baseAncestors(uint32_t l) const {
  if (levels.empty()) return {};
  std::vector<uint32_t> ancestor(levels[0].patchCount());
  for (uint32_t p = 0; p < ancestor.size(); ++p) ancestor[p] = p;
  for (uint32_t k = 0; k < l && k + 1 < levels.size(); ++k)
    for (uint32_t& a : ancestor) a = levels[k].patch_parent[a];
  return ancestor;
}

void Hierarchy::dropUpperLevelFaces() {
  for (size_t l = 1; l < levels.size(); ++l) {
    levels[l].face_patch = std::vector<uint32_t>();
    levels[l].patch_faces = std::vector<uint32_t>();
  }
}

void Hierarchy::restoreUpperLevelFaces() {
  if (levels.empty()) return;
  const std::vector<uint32_t>& base = levels[0].face_patch;
  std::vector<uint32_t> ancestor = baseAncestors(0);
  for (size_t l = 1; l < levels.size(); ++l) {
    for (uint32_t& a : ancestor) a = levels[l - 1].patch_parent[a];
    Level& level = levels[l];
    if (level.hasFaces()) continue;
    level.face_patch.resize(base.size());
    for (size_t f = 0; f < base.size(); ++f) level.face_patch[f] = ancestor[base[f]];
    buildPatchFaces(level, level.patchCount());
  }
}

// ---------------------------------------------------------------------------------------------
// [SECTION] validate

namespace {
bool isUnit(const float* v) {
  const double len = std::sqrt(double{v[0]} * v[0] + double{v[1]} * v[1] + double{v[2]} * v[2]);
  return std::isfinite(len) && std::abs(len - 1.0) < 1e-3;
}
}  // namespace

void Hierarchy::validate(const Mesh& mesh, const FaceAdjacency& adjacency) const {
  for (size_t l = 1; l < levels.size(); ++l)
    if (levels[l].face_patch.empty() && levels[l].patch_faces.empty() &&
        !levels[l].patch_size.empty() && levels[0].hasFaces()) {
      Hierarchy restored = *this;
      restored.restoreUpperLevelFaces();
      restored.validate(mesh, adjacency);
      return;
    }
  const uint32_t face_count = mesh.faceCount();
  if (adjacency.faceCount() != face_count)
    throw Error("hierarchy: adjacency has " + std::to_string(adjacency.faceCount()) +
                " faces, mesh " + std::to_string(face_count));
  if (face_count == 0) {
    if (!levels.empty()) throw Error("hierarchy: levels on a mesh without faces");
    return;
  }
  if (levels.empty()) throw Error("hierarchy: no level");

  // Face areas from the positions (validate does not trust Geometry).
  std::vector<double> face_area(face_count);
  double total_area = 0.0;
  for (uint32_t f = 0; f < face_count; ++f) {
    const glm::dvec3 a(mesh.position(mesh.indices[3 * size_t{f}]));
    const glm::dvec3 b(mesh.position(mesh.indices[3 * size_t{f} + 1]));
    const glm::dvec3 c(mesh.position(mesh.indices[3 * size_t{f} + 2]));
    face_area[f] = 0.5 * glm::length(glm::cross(b - a, c - a));
    total_area += face_area[f];
  }

  std::vector<uint32_t> mark(face_count, kInvalid), queue(face_count);
  for (size_t l = 0; l < levels.size(); ++l) {
    const Level& level = levels[l];
    const std::string where = "hierarchy level " + std::to_string(l + 1) + ": ";
    auto fail = [&](const std::string& why) { throw Error(where + why); };
    const uint32_t patch_count = level.patchCount();
    if (patch_count == 0) fail("no patch");
    if (level.face_patch.size() != face_count) fail("face_patch size");
    if (level.patch_offsets.size() != size_t{patch_count} + 1) fail("patch_offsets size");
    if (level.patch_faces.size() != face_count) fail("patch_faces size");
    if (level.patch_parent.size() != patch_count) fail("patch_parent size");
    if (level.patch_sn.size() != 3 * size_t{patch_count} ||
        level.patch_pn.size() != 3 * size_t{patch_count} ||
        level.patch_centroid.size() != 3 * size_t{patch_count} ||
        level.patch_area.size() != patch_count)
      fail("per-patch array sizes");
    if (level.adj_offsets.size() != size_t{patch_count} + 1) fail("adj_offsets size");
    if (l == 0 && level.patch_seed.size() != patch_count) fail("patch_seed size");

    // Every face in exactly one patch: face_patch in range, CSR lists ascending and consistent
    // with face_patch, lengths summing to the face count.
    for (uint32_t f = 0; f < face_count; ++f)
      if (level.face_patch[f] >= patch_count) fail("face " + std::to_string(f) + " has no patch");
    if (level.patch_offsets[0] != 0 || level.patch_offsets[patch_count] != face_count)
      fail("patch_offsets do not cover the faces");
    std::vector<double> area(patch_count, 0.0);
    for (uint32_t p = 0; p < patch_count; ++p) {
      if (level.patch_offsets[p + 1] <= level.patch_offsets[p])
        fail("patch " + std::to_string(p) + " is empty");
      if (level.patch_size[p] != level.patch_offsets[p + 1] - level.patch_offsets[p])
        fail("patch " + std::to_string(p) + " size");
      uint32_t previous = kInvalid;
      for (const uint32_t f : level.faces(p)) {
        if (f >= face_count || level.face_patch[f] != p)
          fail("patch " + std::to_string(p) + " lists face " + std::to_string(f) +
               " of another patch");
        if (previous != kInvalid && f <= previous)
          fail("patch " + std::to_string(p) + " faces not ascending");
        previous = f;
      }
      if (!isUnit(&level.patch_sn[3 * size_t{p}]))
        fail("patch " + std::to_string(p) + " sn not unit");
      if (!isUnit(&level.patch_pn[3 * size_t{p}]))
        fail("patch " + std::to_string(p) + " pn not unit");
      for (int k = 0; k < 3; ++k)
        if (!std::isfinite(level.patch_centroid[3 * size_t{p} + k]))
          fail("patch " + std::to_string(p) + " centroid not finite");
      if (l == 0 &&
          (level.patch_seed[p] >= face_count || level.face_patch[level.patch_seed[p]] != p))
        fail("patch " + std::to_string(p) + " seed outside it");
    }
    for (uint32_t f = 0; f < face_count; ++f) area[level.face_patch[f]] += face_area[f];
    for (uint32_t p = 0; p < patch_count; ++p)
      if (!(std::abs(area[p] - level.patch_area[p]) <= 1e-4 * area[p] + 1e-7 * total_area))
        fail("patch " + std::to_string(p) + " area " + std::to_string(level.patch_area[p]) +
             ", faces give " + std::to_string(area[p]));

    // Every patch edge-connected: breadth first from its first face, within the patch.
    for (uint32_t p = 0; p < patch_count; ++p) {
      const uint32_t start = level.patch_faces[level.patch_offsets[p]];
      uint32_t head = 0, tail = 0;
      queue[tail++] = start;
      mark[start] = static_cast<uint32_t>(l);
      while (head < tail) {
        const uint32_t f = queue[head++];
        for (const uint32_t g : adjacency.neighbours(f))
          if (level.face_patch[g] == p && mark[g] != l) {
            mark[g] = static_cast<uint32_t>(l);
            queue[tail++] = g;
          }
      }
      if (tail != level.patch_size[p])
        fail("patch " + std::to_string(p) + " is not edge-connected");
    }

    // Parents: each level-(l+1) patch is a union of level-l patches.
    if (l + 1 < levels.size()) {
      const Level& up = levels[l + 1];
      for (uint32_t p = 0; p < patch_count; ++p)
        if (level.patch_parent[p] >= up.patchCount())
          fail("patch " + std::to_string(p) + " parent");
      for (uint32_t f = 0; f < face_count; ++f)
        if (up.face_patch.size() != face_count ||
            up.face_patch[f] != level.patch_parent[level.face_patch[f]])
          fail("face " + std::to_string(f) + " is not in its patch's parent");
    } else {
      for (uint32_t p = 0; p < patch_count; ++p)
        if (level.patch_parent[p] != kInvalid) fail("top-level patch has a parent");
    }

    // Patch adjacency: ascending, no self, and exactly the patches of neighbouring faces.
    if (level.adj_offsets[0] != 0 || level.adj_offsets[patch_count] != level.adj_data.size())
      fail("adj_offsets do not cover adj_data");
    std::vector<uint32_t> stamp(patch_count, kInvalid);
    for (uint32_t p = 0; p < patch_count; ++p) {
      if (level.adj_offsets[p + 1] < level.adj_offsets[p]) fail("adj_offsets not ascending");
      uint32_t distinct = 0;
      for (const uint32_t f : level.faces(p)) {
        for (const uint32_t g : adjacency.neighbours(f)) {
          const uint32_t q = level.face_patch[g];
          if (q != p && stamp[q] != p) {
            stamp[q] = p;
            ++distinct;
          }
        }
      }
      const auto nb = level.neighbours(p);
      if (nb.size() != distinct)
        fail("patch " + std::to_string(p) + " adjacency lists " + std::to_string(nb.size()) +
             " neighbours, faces give " + std::to_string(distinct));
      for (size_t i = 0; i < nb.size(); ++i) {
        if (nb[i] >= patch_count || stamp[nb[i]] != p)
          fail("patch " + std::to_string(p) + " adjacency lists a non-neighbour");
        if (i > 0 && nb[i] <= nb[i - 1])
          fail("patch " + std::to_string(p) + " adjacency not ascending");
      }
    }
    if (level.dominant_min > level.dominant_max || level.dominant_fraction < 0.0f ||
        level.dominant_fraction > 1.0f)
      fail("dominant interval");
  }

  // Smooth regions: none (LevelRule::kSpan builds none), or every face in exactly one region,
  // sizes matching.
  if (smooth.face_region.empty() && smooth.region_size.empty()) return;
  if (smooth.face_region.size() != face_count) throw Error("smooth regions: face_region size");
  std::vector<uint32_t> count(smooth.count(), 0);
  for (uint32_t f = 0; f < face_count; ++f) {
    if (smooth.face_region[f] >= smooth.count())
      throw Error("smooth regions: face " + std::to_string(f) + " has no region");
    ++count[smooth.face_region[f]];
  }
  for (uint32_t r = 0; r < smooth.count(); ++r)
    if (count[r] != smooth.region_size[r] || count[r] == 0)
      throw Error("smooth regions: region " + std::to_string(r) + " size");
}

}  // namespace aer
