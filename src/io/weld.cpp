// The weld every reader's triangles go through (SPEC §1): identical positions merged (adjacency
// depends on it: STL gives every face corner its own vertex), unreferenced vertices dropped.
#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "readers.hpp"

namespace aer::io {

namespace {

// The bit pattern that identifies a coordinate for welding: exact equality, with -0.0 == 0.0.
inline uint32_t weldKey(float coordinate) {
  const uint32_t bits = std::bit_cast<uint32_t>(coordinate);
  return bits == 0x80000000u ? 0u : bits;
}

inline uint64_t hashKey(uint32_t x, uint32_t y, uint32_t z) {
  uint64_t h = x * 0x9E3779B97F4A7C15ull;
  h ^= (y + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full;
  h ^= (z + 0x165667B19E3779F9ull) * 0x27D4EB2F165667C5ull;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 32;
  return h;
}

// The raw appearance as the mesh's per-corner arrays (indices still the raw vertices'), or empty
// when it holds nothing to show: no texture and every colour opaque white.
Appearance cornerAppearance(RawMesh& raw, LoadStats& stats) {
  Appearance a;
  const size_t corners = raw.indices.size();
  if (!raw.corner_colors.empty()) {
    a.corner_colors = std::move(raw.corner_colors);
  } else if (!raw.vertex_colors.empty()) {
    a.corner_colors.resize(4 * corners);
    for (size_t c = 0; c < corners; ++c)
      std::memcpy(&a.corner_colors[4 * c], &raw.vertex_colors[4 * size_t(raw.indices[c])], 4);
  }
  const bool textured =
      !raw.face_texture.empty() && std::any_of(raw.face_texture.begin(), raw.face_texture.end(),
                                               [](uint16_t t) { return t != kNoTexture; });
  if (textured) {
    if (!raw.corner_uvs.empty()) {
      a.corner_uvs = std::move(raw.corner_uvs);
    } else if (!raw.vertex_uvs.empty()) {
      a.corner_uvs.resize(2 * corners);
      for (size_t c = 0; c < corners; ++c) {
        a.corner_uvs[2 * c] = raw.vertex_uvs[2 * size_t(raw.indices[c])];
        a.corner_uvs[2 * c + 1] = raw.vertex_uvs[2 * size_t(raw.indices[c]) + 1];
      }
    }
    if (!a.corner_uvs.empty()) {
      // A face whose coordinates are not finite cannot be textured: it keeps its colour.
      uint64_t broken = 0;
      for (size_t f = 0; f < raw.face_texture.size(); ++f) {
        float* uv = &a.corner_uvs[6 * f];
        if (std::all_of(uv, uv + 6, [](float x) { return std::isfinite(x); })) continue;
        std::fill(uv, uv + 6, 0.0f);
        if (raw.face_texture[f] != kNoTexture) ++broken;
        raw.face_texture[f] = kNoTexture;
      }
      if (broken > 0)
        stats.warnings.push_back(std::to_string(broken) + " face" + (broken == 1 ? "" : "s") +
                                 " with texture coordinates that are not finite: drawn without "
                                 "the texture");
      a.face_texture = std::move(raw.face_texture);
      a.textures = std::move(raw.textures);
    }
  }
  if (std::all_of(a.corner_colors.begin(), a.corner_colors.end(),
                  [](uint8_t b) { return b == 255; }))
    a.corner_colors.clear();
  raw.vertex_colors = {};
  raw.vertex_uvs = {};
  return a;
}

// Welds identical positions (SPEC §1: adjacency needs shared vertices) and drops vertices no face
// uses. Vertices keep the order of their first occurrence, so a file without duplicates comes
// back unchanged, and the result does not depend on hash-table layout.
Mesh weld(RawMesh&& raw, LoadStats& stats) {
  const uint32_t input_count = static_cast<uint32_t>(raw.positions.size() / 3);
  Appearance appearance = cornerAppearance(raw, stats);

  // Open addressing, load factor <= 1/2. A slot holds the welded id and the high half of its
  // hash, so that a probe touches one cache line and the position itself (the key, read where
  // it is at the welded vertex's first occurrence) is fetched only when the hashes agree: a
  // weld of 5M vertices is bound by one cache miss per vertex.
  size_t capacity = 16;
  while (capacity < 2 * static_cast<size_t>(input_count)) capacity *= 2;
  const uint64_t mask = capacity - 1;
  constexpr uint64_t kEmpty = ~uint64_t{0};
  std::vector<uint64_t> table(capacity, kEmpty);
  std::vector<uint32_t> first_of;  // welded id -> first input vertex
  first_of.reserve(input_count);
  std::vector<uint32_t> welded_of(input_count);
  const float* p = raw.positions.data();
  const auto hashOf = [p](uint32_t v) {
    return hashKey(weldKey(p[3 * size_t{v}]), weldKey(p[3 * size_t{v} + 1]),
                   weldKey(p[3 * size_t{v} + 2]));
  };
  // Each vertex's first probe is a cache miss in a table of 2-4 times the vertices' count (128 MB
  // at 5M vertices): the slot of the vertex kAhead places on is fetched while this one probes, so
  // that some kAhead misses are in flight instead of one (the hashes wait in a ring).
  constexpr uint32_t kAhead = 16;
  uint64_t ahead[kAhead];
  for (uint32_t v = 0; v < std::min(kAhead, input_count); ++v) {
    ahead[v] = hashOf(v);
    __builtin_prefetch(&table[ahead[v] & mask]);
  }
  for (uint32_t v = 0; v < input_count; ++v) {
    const uint32_t x = weldKey(p[3 * size_t{v}]);
    const uint32_t y = weldKey(p[3 * size_t{v} + 1]);
    const uint32_t z = weldKey(p[3 * size_t{v} + 2]);
    const uint64_t h = ahead[v % kAhead];
    if (v + kAhead < input_count) {
      const uint64_t next = hashOf(v + kAhead);
      ahead[v % kAhead] = next;
      __builtin_prefetch(&table[next & mask]);
    }
    const uint64_t tag = h & 0xFFFFFFFF00000000ull;
    for (uint64_t slot = h & mask;; slot = (slot + 1) & mask) {
      const uint64_t entry = table[slot];
      if (entry == kEmpty) {
        const uint32_t new_id = static_cast<uint32_t>(first_of.size());
        table[slot] = tag | new_id;
        first_of.push_back(v);
        welded_of[v] = new_id;
        break;
      }
      if ((entry & 0xFFFFFFFF00000000ull) != tag) continue;
      const uint32_t id = static_cast<uint32_t>(entry);
      const float* q = p + 3 * size_t{first_of[id]};
      if (weldKey(q[0]) == x && weldKey(q[1]) == y && weldKey(q[2]) == z) {
        welded_of[v] = id;
        break;
      }
    }
  }
  const uint32_t welded_count = static_cast<uint32_t>(first_of.size());
  table = {};

  // The usual case of PLY and OFF files: no duplicate and no unused vertex, so nothing moves.
  if (welded_count == input_count) {
    std::vector<uint8_t> used(input_count, 0);
    for (const uint32_t index : raw.indices) used[index] = 1;
    if (std::find(used.begin(), used.end(), uint8_t{0}) == used.end()) {
      Mesh mesh;
      mesh.positions = std::move(raw.positions);
      mesh.indices = std::move(raw.indices);
      mesh.face_feature = std::move(raw.face_feature);
      mesh.appearance = std::move(appearance);
      stats.input_vertices = input_count;
      stats.polygons_triangulated = raw.polygons_triangulated;
      return mesh;
    }
  }

  // Referenced welded vertices get final ids in welded order.
  std::vector<uint32_t> final_of(welded_count, kInvalid);
  for (uint32_t& index : raw.indices) {
    index = welded_of[index];
    final_of[index] = 0;
  }
  Mesh mesh;
  uint32_t final_count = 0;
  for (uint32_t w = 0; w < welded_count; ++w) {
    if (final_of[w] == kInvalid) continue;
    final_of[w] = final_count++;
  }
  mesh.positions.resize(3 * static_cast<size_t>(final_count));
  for (uint32_t w = 0; w < welded_count; ++w) {
    if (final_of[w] == kInvalid) continue;
    std::memcpy(&mesh.positions[3 * static_cast<size_t>(final_of[w])],
                &raw.positions[3 * static_cast<size_t>(first_of[w])], 3 * sizeof(float));
  }
  for (uint32_t& index : raw.indices) index = final_of[index];
  mesh.indices = std::move(raw.indices);
  mesh.face_feature = std::move(raw.face_feature);
  mesh.appearance = std::move(appearance);

  stats.input_vertices = input_count;
  stats.welded_vertices = input_count - welded_count;
  stats.unreferenced_vertices = welded_count - final_count;
  stats.polygons_triangulated = raw.polygons_triangulated;
  return mesh;
}

}  // namespace

Mesh weldRaw(RawMesh&& raw, LoadStats& stats) {
  return weld(std::move(raw), stats);
}

}  // namespace aer::io
