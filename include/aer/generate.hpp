#pragma once
// Deterministic test models with features at three scales, each face tagged with the scale of the
// feature it belongs to (Mesh::face_feature): the paper's terrain and relief sphere (SPEC §7). The
// scales are set for the hierarchy (SPEC §2): at the default sizes a small feature spans 6-9 faces,
// a mid one ~40, a large one ~1/3 of the model, and normals vary by well over 10° across each.
// Errors (error.hpp): aer::Error for a face count outside the range below.
#include <cstdint>

#include "aer/mesh.hpp"

namespace aer {

// Both generators are deterministic: the same params give byte-identical meshes on every platform
// (own PRNG, no <random> distributions). Meshes are indexed (every vertex shared, none
// unreferenced), finite, counter-clockwise, and carry face_feature for every face: the Feature of
// the finest feature the face lies in (small > mid > large > none). Generating a default model
// takes a few milliseconds. Throws aer::Error when faces is outside [kMin*Faces,
// kMaxGeneratedFaces]
// (`aer gen --faces` checks the same range).
inline constexpr uint32_t kMinTerrainFaces = 2;
inline constexpr uint32_t kMinReliefSphereFaces = 12;
inline constexpr uint32_t kMaxGeneratedFaces = 100'000'000;  // more would need several GiB

struct TerrainParams {
  uint32_t faces = 161000;  // within 2% of this for faces >= 1250 (grid nx x ny, 2 nx ny faces)
  uint32_t seed = 0;        // feature placement; different seeds give different terrains
};
// Height field z(x, y) over [-1,1]^2, on a regular grid of nx x ny cells (square when 2 n^2 lands
// within 1% of faces; default 284 x 284 = 161312 faces), two triangles per cell, CCW seen from +z,
// face 2 (j nx + i) + t for cell (i, j). Height = 3-5 ridges and valleys (large: 0.6-0.9 wide,
// ~1/3 of the model), 12-16 hills on them (mid: 0.28-0.40 across, 40-57 cells at the default
// size), 180-240 bumps (small: 0.04-0.06 across, 6-9 cells); every feature's flanks slope by
// 23-38°. Tags: small inside a bump, mid inside a hill, large where the ridges/valleys alone slope
// by more than 8°, else none. z stays within about [-0.4, 0.55].
Mesh generateTerrain(const TerrainParams& params);

struct ReliefSphereParams {
  uint32_t faces = 140000;  // within 2% of this for faces >= 4000 (default: 139968)
  uint32_t seed = 0;        // longitudes of the dent rows and blobs, blob latitudes (±2°)
};
// Sphere of radius about 1 (0.925-1.09) centred at the origin, as the paper's relief sphere (Fig.
// 8): an equi-angular cube-sphere (near-uniform triangles; n_x, n_y, n_z cells along the cube's
// axes, differing by at most 1, faces = 4 (n_x n_y + n_y n_z + n_z n_x); default 108^3), closed,
// outward CCW, displaced along the radius by
//   mid:   a groove around the equator, |z| < 0.28 (±16°), depth 0.075;
//   small: two rows of 28 and 24 dents at latitudes 26° and 40°, angular radius 0.05, depth 0.014;
//   large: three raised blobs centred near latitude -52° (radius 0.53 rad, height 0.09) and one
//          on the north pole (radius 0.40 rad, height 0.07).
// Tags: the feature whose support contains the face's centre direction; the rest is none.
Mesh generateReliefSphere(const ReliefSphereParams& params);

}  // namespace aer
