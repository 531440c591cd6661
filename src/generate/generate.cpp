// Deterministic test models (SPEC §7: the paper's terrain "地图", 161k faces, and relief sphere
// "球浮雕", 140k faces, Fig. 8), with features at three scales separated for the hierarchy of
// SPEC §2 (10° base patches, 15° merging): every feature's flanks slope by 20-35°, so its normals
// vary by well over the thresholds, and the three scales differ by a factor of 5-10 in extent.
//
// Reproducibility: placement comes from splitmix64 (src/common/random.hpp), never from <random>'s
// distributions, whose output differs between standard libraries; heights are polynomials of the
// coordinates (no exp/sin per vertex), evaluated in double and rounded to float once. The only libm
// calls (tan for the cube-sphere grid lines, sin/cos for dent and blob centres) are made O(n)
// times.
//
// Contents:
//   [Rng]      one splitmix64 stream per model (SplitMix64 is src/common/random.hpp's)
//   [Profile]  the compact bell used by every feature
//   [Terrain]  height field: ridges/valleys (large), hills (mid), bumps (small)
//   [Sphere]   equi-angular cube-sphere: groove (mid), dent rows (small), blobs (large)
#include "aer/generate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "aer/error.hpp"
#include "common/random.hpp"

namespace aer {
namespace {

constexpr double kPi = 3.14159265358979323846;

// [Rng]
using Rng = SplitMix64;

// Each model draws from its own stream, so the two never share placements for one seed.
uint64_t streamSeed(uint32_t seed, uint64_t model_salt) {
  return (uint64_t{seed} << 32 | seed) ^ model_salt;
}

// [Profile] Bell of unit height and support radius 1, as a function of s2 = (r / radius)^2:
// (1 - s2)^3, C2 at the rim (curvature is continuous, so shading and curvature-based methods show
// no rim line). Its steepest slope, at r = radius / sqrt(5), is 1.717 * height / radius; every
// slope quoted below is that value.
double bell(double s2) {
  if (s2 >= 1.0) return 0.0;
  const double t = 1.0 - s2;
  return t * t * t;
}

void checkFaces(const char* model, uint32_t faces, uint32_t minimum) {
  if (faces < minimum || faces > kMaxGeneratedFaces) {
    throw Error(std::string(model) + ": faces must be between " + std::to_string(minimum) +
                " and " + std::to_string(kMaxGeneratedFaces) + " (got " + std::to_string(faces) +
                ")");
  }
}

// ------------------------------------------------------------------------------------------------
// [Terrain]
// Footprint [-1,1]^2, z up. Amplitudes and radii below are in those units; at the default 284x284
// cells one cell is 0.0070 wide, so a bump spans 6-9 cells, a hill 40-57 and a ridge 85-130.

struct TerrainBell {  // hill or bump: height * bell(|p - c|^2 / radius^2)
  double x, y, radius, height;
};
struct TerrainRidge {  // height * bell(dist(p, segment ab)^2 / half_width^2), height < 0: valley
  double ax, ay, bx, by, half_width, height;
};

// Large: 3-5 ridges and valleys (alternating sign), height = half width * 0.32-0.45 (0.10-0.20),
// so slopes 0.55-0.77 (29-38°).
constexpr uint32_t kRidgesMin = 3, kRidgesMax = 5;
constexpr double kRidgeHalfLengthMin = 0.5, kRidgeHalfLengthMax = 0.9;
constexpr double kRidgeHalfWidthMin = 0.30, kRidgeHalfWidthMax = 0.45;
constexpr double kRidgeSteepnessMin = 0.32, kRidgeSteepnessMax = 0.45;
// A face is on a large feature's flank where the large component alone slopes by more than this
// (tan 8°); on ridge crests, valley floors and the flat between them it is not.
constexpr double kLargeSlopeMin = 0.14;
// Mid: 12-16 hills, height = radius * 0.25-0.32 (0.035-0.064), so slopes 0.43-0.55 (23-29°).
constexpr uint32_t kHillsMin = 12, kHillsMax = 16;
constexpr double kHillRadiusMin = 0.14, kHillRadiusMax = 0.20;
constexpr double kHillSteepnessMin = 0.25, kHillSteepnessMax = 0.32;
// Small: 180-240 bumps, height = radius * 0.26-0.36 (0.005-0.011), so slopes 0.45-0.62 (24-32°).
constexpr uint32_t kBumpsMin = 180, kBumpsMax = 240;
constexpr double kBumpRadiusMin = 0.020, kBumpRadiusMax = 0.030;
constexpr double kBumpSteepnessMin = 0.26, kBumpSteepnessMax = 0.36;

double segmentDistance2(const TerrainRidge& r, double x, double y) {
  const double dx = r.bx - r.ax, dy = r.by - r.ay;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((x - r.ax) * dx + (y - r.ay) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double ex = x - (r.ax + t * dx), ey = y - (r.ay + t * dy);
  return ex * ex + ey * ey;
}

// Bells placed uniformly in [-extent, extent]^2 by rejection so that no two overlap by more than
// `overlap` of their radii's sum (features stay readable). Stops trying after a fixed budget, so
// the count can fall short of `count` only if the domain is full (it is not with these constants).
std::vector<TerrainBell> placeBells(Rng& rng, uint32_t count, double extent, double radius_min,
                                    double radius_max, double steepness_min, double steepness_max,
                                    double overlap) {
  std::vector<TerrainBell> bells;
  bells.reserve(count);
  for (uint32_t attempt = 0; bells.size() < count && attempt < 200 * count; ++attempt) {
    TerrainBell b;
    b.radius = rng.uniform(radius_min, radius_max);
    b.x = rng.uniform(-extent, extent);
    b.y = rng.uniform(-extent, extent);
    b.height = b.radius * rng.uniform(steepness_min, steepness_max);
    bool free = true;
    for (const TerrainBell& o : bells) {
      const double dx = b.x - o.x, dy = b.y - o.y, min_d = (1.0 - overlap) * (b.radius + o.radius);
      if (dx * dx + dy * dy < min_d * min_d) {
        free = false;
        break;
      }
    }
    if (free) bells.push_back(b);
  }
  return bells;
}

// Cells [i0, i1] x [j0, j1] whose vertices can lie within `radius` of (x, y).
struct CellRange {
  uint32_t i0, i1, j0, j1;
};
CellRange vertexRange(double x, double y, double radius, uint32_t nx, uint32_t ny) {
  auto lo = [](double v, uint32_t n) {
    return static_cast<uint32_t>(std::clamp(std::floor((v + 1.0) * 0.5 * n), 0.0, double(n)));
  };
  auto hi = [](double v, uint32_t n) {
    return static_cast<uint32_t>(std::clamp(std::ceil((v + 1.0) * 0.5 * n), 0.0, double(n)));
  };
  return {lo(x - radius, nx), hi(x + radius, nx), lo(y - radius, ny), hi(y + radius, ny)};
}

}  // namespace

Mesh generateTerrain(const TerrainParams& params) {
  checkFaces("terrain", params.faces, kMinTerrainFaces);
  // Grid: square when that lands within 1%, else nx x ny with ny fitted (|error| <= 1 / (2 nx)).
  uint32_t nx =
      std::max<uint32_t>(1, static_cast<uint32_t>(std::lround(std::sqrt(params.faces / 2.0))));
  uint32_t ny = nx;
  if (std::abs(2.0 * nx * ny - params.faces) > 0.01 * params.faces) {
    ny = std::max<uint32_t>(1, static_cast<uint32_t>(std::lround(params.faces / (2.0 * nx))));
  }

  // Features.
  Rng rng(streamSeed(params.seed, 0x7465727261696e00ull));  // "terrain"
  std::vector<TerrainRidge> ridges(rng.integer(kRidgesMin, kRidgesMax));
  for (size_t k = 0; k < ridges.size(); ++k) {
    TerrainRidge& r = ridges[k];
    const double cx = rng.uniform(-0.55, 0.55), cy = rng.uniform(-0.55, 0.55);
    double dx, dy, d2;
    do {  // direction uniform on the circle, without trigonometry
      dx = rng.uniform(-1.0, 1.0);
      dy = rng.uniform(-1.0, 1.0);
      d2 = dx * dx + dy * dy;
    } while (d2 > 1.0 || d2 < 1e-4);
    const double half_length =
        rng.uniform(kRidgeHalfLengthMin, kRidgeHalfLengthMax) / std::sqrt(d2);
    r.ax = cx - half_length * dx;
    r.ay = cy - half_length * dy;
    r.bx = cx + half_length * dx;
    r.by = cy + half_length * dy;
    r.half_width = rng.uniform(kRidgeHalfWidthMin, kRidgeHalfWidthMax);
    r.height = r.half_width * rng.uniform(kRidgeSteepnessMin, kRidgeSteepnessMax) *
               (k % 2 == 0 ? 1.0 : -1.0);
  }
  const std::vector<TerrainBell> hills =
      placeBells(rng, rng.integer(kHillsMin, kHillsMax), 0.8, kHillRadiusMin, kHillRadiusMax,
                 kHillSteepnessMin, kHillSteepnessMax, 0.35);
  const std::vector<TerrainBell> bumps =
      placeBells(rng, rng.integer(kBumpsMin, kBumpsMax), 0.96, kBumpRadiusMin, kBumpRadiusMax,
                 kBumpSteepnessMin, kBumpSteepnessMax, 0.0);

  // Heights at the (nx+1) x (ny+1) vertices; the large component is kept apart for the tags.
  const uint32_t vx = nx + 1, vy = ny + 1;
  auto gridX = [nx](uint32_t i) { return -1.0 + 2.0 * i / nx; };
  auto gridY = [ny](uint32_t j) { return -1.0 + 2.0 * j / ny; };
  std::vector<double> large(size_t{vx} * vy), height(size_t{vx} * vy);
  for (uint32_t j = 0; j < vy; ++j) {
    for (uint32_t i = 0; i < vx; ++i) {
      double h = 0.0;
      for (const TerrainRidge& r : ridges) {
        h += r.height *
             bell(segmentDistance2(r, gridX(i), gridY(j)) / (r.half_width * r.half_width));
      }
      large[size_t{j} * vx + i] = h;
      height[size_t{j} * vx + i] = h;
    }
  }
  auto addBells = [&](const std::vector<TerrainBell>& bells) {
    for (const TerrainBell& b : bells) {
      const CellRange range = vertexRange(b.x, b.y, b.radius, nx, ny);
      for (uint32_t j = range.j0; j <= range.j1; ++j) {
        for (uint32_t i = range.i0; i <= range.i1; ++i) {
          const double dx = gridX(i) - b.x, dy = gridY(j) - b.y;
          height[size_t{j} * vx + i] +=
              b.height * bell((dx * dx + dy * dy) / (b.radius * b.radius));
        }
      }
    }
  };
  addBells(hills);
  addBells(bumps);

  Mesh mesh;
  mesh.positions.resize(size_t{3} * vx * vy);
  for (uint32_t j = 0; j < vy; ++j) {
    for (uint32_t i = 0; i < vx; ++i) {
      const size_t v = size_t{j} * vx + i;
      mesh.positions[3 * v + 0] = static_cast<float>(gridX(i));
      mesh.positions[3 * v + 1] = static_cast<float>(gridY(j));
      mesh.positions[3 * v + 2] = static_cast<float>(height[v]);
    }
  }

  // Two triangles per cell, counter-clockwise seen from +z; the diagonal alternates like a
  // checkerboard so the triangulation has no preferred direction. Face 2 c + t for cell c = j nx +
  // i.
  const size_t face_count = size_t{2} * nx * ny;
  mesh.indices.resize(3 * face_count);
  mesh.face_feature.assign(face_count, static_cast<uint8_t>(Feature::kNone));
  for (uint32_t j = 0; j < ny; ++j) {
    for (uint32_t i = 0; i < nx; ++i) {
      const uint32_t v00 = j * vx + i, v10 = v00 + 1, v01 = v00 + vx, v11 = v01 + 1;
      uint32_t* t = &mesh.indices[6 * (size_t{j} * nx + i)];
      if ((i + j) % 2 == 0) {  // diagonal v00-v11
        t[0] = v00, t[1] = v10, t[2] = v11, t[3] = v00, t[4] = v11, t[5] = v01;
      } else {  // diagonal v10-v01
        t[0] = v00, t[1] = v10, t[2] = v01, t[3] = v10, t[4] = v11, t[5] = v01;
      }
    }
  }

  // Tags, painted from the coarsest scale up so that finer features win: small > mid > large.
  // Large: slope of the large component alone over the face (exact gradient of the linear
  // interpolant). Mid/small: face centroid inside a hill's/bump's support radius.
  for (size_t f = 0; f < face_count; ++f) {
    const uint32_t* t = &mesh.indices[3 * f];
    const double x0 = mesh.positions[3 * t[0]], y0 = mesh.positions[3 * t[0] + 1];
    const double ax = mesh.positions[3 * t[1]] - x0, ay = mesh.positions[3 * t[1] + 1] - y0;
    const double bx = mesh.positions[3 * t[2]] - x0, by = mesh.positions[3 * t[2] + 1] - y0;
    const double dha = large[t[1]] - large[t[0]], dhb = large[t[2]] - large[t[0]];
    const double det = ax * by - ay * bx;
    const double gx = (dha * by - dhb * ay) / det, gy = (dhb * ax - dha * bx) / det;
    if (gx * gx + gy * gy > kLargeSlopeMin * kLargeSlopeMin) {
      mesh.face_feature[f] = static_cast<uint8_t>(Feature::kLarge);
    }
  }
  auto paint = [&](const std::vector<TerrainBell>& bells, Feature feature) {
    for (const TerrainBell& b : bells) {
      const CellRange range = vertexRange(b.x, b.y, b.radius, nx, ny);
      for (uint32_t j = range.j0; j < std::min(range.j1, ny); ++j) {
        for (uint32_t i = range.i0; i < std::min(range.i1, nx); ++i) {
          for (uint32_t k = 0; k < 2; ++k) {
            const size_t f = 2 * (size_t{j} * nx + i) + k;
            const uint32_t* t = &mesh.indices[3 * f];
            double cx = 0.0, cy = 0.0;
            for (int c = 0; c < 3; ++c) {
              cx += mesh.positions[3 * t[c]];
              cy += mesh.positions[3 * t[c] + 1];
            }
            const double dx = cx / 3.0 - b.x, dy = cy / 3.0 - b.y;
            if (dx * dx + dy * dy < b.radius * b.radius) {
              mesh.face_feature[f] = static_cast<uint8_t>(feature);
            }
          }
        }
      }
    }
  };
  paint(hills, Feature::kMid);
  paint(bumps, Feature::kSmall);
  return mesh;
}

// ------------------------------------------------------------------------------------------------
// [Sphere]
namespace {

// Features of the relief sphere, as directions on the unit sphere. Distances are chord lengths
// |u - c| (= 2 sin(angle / 2), within 1% of the angle for the sizes used here), so every profile is
// a polynomial in u . c. At the default resolution one cell spans about 0.0145 rad.
//
// Mid: a groove around the equator, |z| < 0.28 (±16°, 38 cells across), depth 0.075: slopes 0.46.
constexpr double kGrooveHalfWidthZ = 0.28, kGrooveDepth = 0.075;
// Small: two rows of dents in the northern hemisphere (at 26° and 40°, both clear of the groove
// and of the polar blob), chord radius 0.05 (7 cells across), depth 0.014: slopes 0.48.
constexpr double kDentRadius = 0.05, kDentDepth = 0.014;
constexpr std::array<double, 2> kDentRowLatitudeDeg = {26.0, 40.0};
constexpr std::array<uint32_t, 2> kDentRowCount = {28, 24};
// Large: three embossed blobs in the southern hemisphere (centres at -52° ± 2°, 120° apart in
// longitude, chord radius 0.52 ≈ 0.53 rad, so they neither touch each other nor reach the groove)
// and one on the north pole (0.40 rad, ending at 67°). Heights 0.09 / 0.07: slopes 0.30 (17°) over
// the sphere's own curvature.
constexpr double kSouthBlobLatitudeDeg = -52.0, kSouthBlobJitterDeg = 2.0;
constexpr double kSouthBlobRadius = 0.52, kSouthBlobHeight = 0.09;
constexpr double kNorthBlobRadius = 0.40, kNorthBlobHeight = 0.07;

struct SphereBell {  // sign * height * bell(|u - c|^2 / radius^2)
  double cx, cy, cz, radius, height;
};

struct SphereFeatures {
  std::array<std::vector<SphereBell>, 2> dent_rows;  // all centres of a row share one z
  std::vector<SphereBell> blobs;
};

SphereBell atLatLong(double latitude_rad, double longitude_rad, double radius, double height) {
  const double c = std::cos(latitude_rad);
  return {c * std::cos(longitude_rad), c * std::sin(longitude_rad), std::sin(latitude_rad), radius,
          height};
}

SphereFeatures sphereFeatures(uint32_t seed) {
  Rng rng(streamSeed(seed, 0x7370686572650000ull));  // "sphere"
  SphereFeatures features;
  const double deg = kPi / 180.0;
  for (size_t row = 0; row < kDentRowLatitudeDeg.size(); ++row) {
    const double phase = rng.uniform(0.0, 2.0 * kPi);
    for (uint32_t k = 0; k < kDentRowCount[row]; ++k) {
      features.dent_rows[row].push_back(atLatLong(kDentRowLatitudeDeg[row] * deg,
                                                  phase + 2.0 * kPi * k / kDentRowCount[row],
                                                  kDentRadius, -kDentDepth));
    }
  }
  const double phase = rng.uniform(0.0, 2.0 * kPi);
  for (uint32_t k = 0; k < 3; ++k) {
    const double latitude =
        (kSouthBlobLatitudeDeg + rng.uniform(-kSouthBlobJitterDeg, kSouthBlobJitterDeg)) * deg;
    features.blobs.push_back(
        atLatLong(latitude, phase + 2.0 * kPi * k / 3.0, kSouthBlobRadius, kSouthBlobHeight));
  }
  features.blobs.push_back({0.0, 0.0, 1.0, kNorthBlobRadius, kNorthBlobHeight});
  return features;
}

double chord2(const SphereBell& b, double x, double y, double z) {
  return std::max(0.0, 2.0 - 2.0 * (b.cx * x + b.cy * y + b.cz * z));
}

// Radial displacement at unit direction (x, y, z).
double sphereDisplacement(const SphereFeatures& features, double x, double y, double z) {
  double d = -kGrooveDepth * bell(z * z / (kGrooveHalfWidthZ * kGrooveHalfWidthZ));
  for (const std::vector<SphereBell>& row : features.dent_rows) {
    if (std::abs(z - row[0].cz) >= kDentRadius) continue;
    for (const SphereBell& b : row)
      d += b.height * bell(chord2(b, x, y, z) / (b.radius * b.radius));
  }
  for (const SphereBell& b : features.blobs) {
    d += b.height * bell(chord2(b, x, y, z) / (b.radius * b.radius));
  }
  return d;
}

Feature sphereFeature(const SphereFeatures& features, double x, double y, double z) {
  for (const std::vector<SphereBell>& row : features.dent_rows) {
    if (std::abs(z - row[0].cz) >= kDentRadius) continue;
    for (const SphereBell& b : row) {
      if (chord2(b, x, y, z) < b.radius * b.radius) return Feature::kSmall;
    }
  }
  if (std::abs(z) < kGrooveHalfWidthZ) return Feature::kMid;
  for (const SphereBell& b : features.blobs) {
    if (chord2(b, x, y, z) < b.radius * b.radius) return Feature::kLarge;
  }
  return Feature::kNone;
}

// Cube-sphere resolution: cells along x, y, z of the cube [-1,1]^3; the cube faces are
// n_y x n_z (±x), n_x x n_z (±y), n_x x n_y (±z), two triangles per cell, so
// faces = 4 (n_x n_y + n_y n_z + n_z n_x). The counts differ by at most 1, which puts every
// request of 4000 faces or more within 2% (steps of about 8 n between achievable counts).
std::array<uint32_t, 3> cubeCells(uint32_t faces) {
  const auto a = static_cast<uint32_t>(std::floor(std::sqrt(faces / 12.0)));
  std::array<uint32_t, 3> best = {1, 1, 1};
  uint64_t best_error = ~uint64_t{0};
  for (uint32_t base = std::max<uint32_t>(a, 2) - 1; base <= a + 1; ++base) {
    for (uint32_t extra = 0; extra <= 3; ++extra) {  // how many axes get base + 1 cells
      std::array<uint32_t, 3> n = {base, base, base};
      for (uint32_t k = 0; k < extra && k < 3; ++k) n[2 - k] += 1;
      const uint64_t count =
          4 * (uint64_t{n[0]} * n[1] + uint64_t{n[1]} * n[2] + uint64_t{n[2]} * n[0]);
      const uint64_t error = count > faces ? count - faces : faces - count;
      if (error < best_error) best_error = error, best = n;  // first (most regular) wins ties
    }
  }
  return best;
}

}  // namespace

Mesh generateReliefSphere(const ReliefSphereParams& params) {
  checkFaces("relief sphere", params.faces, kMinReliefSphereFaces);
  const std::array<uint32_t, 3> cells = cubeCells(params.faces);
  const SphereFeatures features = sphereFeatures(params.seed);

  // Equi-angular grid lines: cell k of n spans the angle pi/2 / n, so cells are near uniform.
  std::array<std::vector<double>, 3> lines;
  for (int axis = 0; axis < 3; ++axis) {
    const uint32_t n = cells[axis];
    lines[axis].resize(n + 1);
    for (uint32_t k = 0; k <= n; ++k) {
      lines[axis][k] = k == 0   ? -1.0
                       : k == n ? 1.0
                                : (2 * k == n ? 0.0 : std::tan(kPi / 4.0 * (2.0 * k / n - 1.0)));
    }
  }

  // Cube faces in a fixed order; (u, v) axes chosen so that e_u x e_v points outward, which makes
  // the (u, v)-counter-clockwise cells counter-clockwise seen from outside.
  struct CubeFace {
    int axis, sign, u, v;
  };
  constexpr std::array<CubeFace, 6> kFaces = {
      {{0, +1, 1, 2}, {0, -1, 2, 1}, {1, +1, 2, 0}, {1, -1, 0, 2}, {2, +1, 0, 1}, {2, -1, 1, 0}}};
  auto onFace = [&](const CubeFace& face, const std::array<uint32_t, 3>& k) {
    return k[face.axis] == (face.sign > 0 ? cells[face.axis] : 0u);
  };

  // Vertices: each lattice point on the cube's surface gets one id, owned by the first face (in
  // kFaces order) containing it; later faces look the id up in the owner's table.
  Mesh mesh;
  const uint64_t face_count = 4 * (uint64_t{cells[0]} * cells[1] + uint64_t{cells[1]} * cells[2] +
                                   uint64_t{cells[2]} * cells[0]);
  const uint64_t vertex_count = face_count / 2 + 2;  // closed genus-0 triangle mesh
  mesh.positions.reserve(3 * vertex_count);
  mesh.indices.reserve(3 * face_count);
  std::array<std::vector<uint32_t>, 6> ids;
  std::vector<double> directions;  // unit, 3 per vertex, for the face tags
  directions.reserve(3 * vertex_count);
  for (size_t fi = 0; fi < kFaces.size(); ++fi) {
    const CubeFace& face = kFaces[fi];
    const uint32_t nu = cells[face.u], nv = cells[face.v];
    ids[fi].resize(size_t{nu + 1} * (nv + 1));
    for (uint32_t ku = 0; ku <= nu; ++ku) {
      for (uint32_t kv = 0; kv <= nv; ++kv) {
        std::array<uint32_t, 3> k{};
        k[face.axis] = face.sign > 0 ? cells[face.axis] : 0;
        k[face.u] = ku;
        k[face.v] = kv;
        size_t owner = 0;
        while (!onFace(kFaces[owner], k)) ++owner;
        uint32_t& id = ids[fi][size_t{ku} * (nv + 1) + kv];
        if (owner < fi) {
          const CubeFace& o = kFaces[owner];
          id = ids[owner][size_t{k[o.u]} * (cells[o.v] + 1) + k[o.v]];
          continue;
        }
        id = mesh.vertexCount();
        const double p[3] = {lines[0][k[0]], lines[1][k[1]], lines[2][k[2]]};
        const double inv = 1.0 / std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        const double x = p[0] * inv, y = p[1] * inv, z = p[2] * inv;
        const double r = 1.0 + sphereDisplacement(features, x, y, z);
        mesh.positions.push_back(static_cast<float>(r * x));
        mesh.positions.push_back(static_cast<float>(r * y));
        mesh.positions.push_back(static_cast<float>(r * z));
        directions.insert(directions.end(), {x, y, z});
      }
    }
  }

  // Faces, cube face by cube face; diagonal alternating like a checkerboard (as the terrain).
  for (size_t fi = 0; fi < kFaces.size(); ++fi) {
    const uint32_t nu = cells[kFaces[fi].u], nv = cells[kFaces[fi].v];
    const std::vector<uint32_t>& id = ids[fi];
    for (uint32_t ku = 0; ku < nu; ++ku) {
      for (uint32_t kv = 0; kv < nv; ++kv) {
        const uint32_t v00 = id[size_t{ku} * (nv + 1) + kv],
                       v01 = id[size_t{ku} * (nv + 1) + kv + 1];
        const uint32_t v10 = id[size_t{ku + 1} * (nv + 1) + kv],
                       v11 = id[size_t{ku + 1} * (nv + 1) + kv + 1];
        if ((ku + kv) % 2 == 0) {
          mesh.indices.insert(mesh.indices.end(), {v00, v10, v11, v00, v11, v01});
        } else {
          mesh.indices.insert(mesh.indices.end(), {v00, v10, v01, v10, v11, v01});
        }
      }
    }
  }

  // Tags at the face's centre direction (mean of its corners' undisplaced directions).
  mesh.face_feature.resize(face_count);
  for (uint32_t f = 0; f < face_count; ++f) {
    double c[3] = {0.0, 0.0, 0.0};
    for (int corner = 0; corner < 3; ++corner) {
      for (int a = 0; a < 3; ++a) c[a] += directions[3 * size_t{mesh.indices[3 * f + corner]} + a];
    }
    const double inv = 1.0 / std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    mesh.face_feature[f] =
        static_cast<uint8_t>(sphereFeature(features, c[0] * inv, c[1] * inv, c[2] * inv));
  }
  return mesh;
}

}  // namespace aer
