// map.hpp: a DEM's bake drawn straight down onto a raster grid (SPEC §10).
#include "aer/map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "aer/error.hpp"

namespace aer {

namespace {

// Metres per CRS unit along x and y at the DEM's centre (dem_read.cpp made the mesh so).
double metresX(const DemInfo& dem) {
  return dem.cell_x_m / std::fabs(dem.geotransform[1]);
}
double metresY(const DemInfo& dem) {
  return dem.cell_y_m / std::fabs(dem.geotransform[5]);
}

// Copies a width x height rectangle of rows between two row-first byte planes: from
// (fx, fy) of a plane `from_width` wide to (tx, ty) of one `to_width` wide.
void copyRect(const std::vector<uint8_t>& from, uint32_t from_width, uint32_t fx, uint32_t fy,
              std::vector<uint8_t>& to, uint32_t to_width, uint32_t tx, uint32_t ty, uint32_t width,
              uint32_t height) {
  for (uint32_t r = 0; r < height; ++r)
    std::copy_n(from.begin() + std::ptrdiff_t(size_t(fy + r) * from_width + fx), width,
                to.begin() + std::ptrdiff_t(size_t(ty + r) * to_width + tx));
}

}  // namespace

GeoGrid mapGrid(const DemInfo& dem, double resolution) {
  if (!(std::isfinite(resolution) && resolution >= 0.0))
    throw Error("--resolution: must be a positive number of CRS units, got " +
                std::to_string(resolution));
  GeoGrid grid;
  grid.crs_wkt = dem.crs_wkt;
  std::copy(dem.geotransform, dem.geotransform + 6, grid.geotransform);
  grid.width = dem.width;
  grid.height = dem.height;
  if (resolution > 0.0) {
    const double* g = dem.geotransform;
    const double w = std::fabs(g[1]) * dem.width / resolution;
    const double h = std::fabs(g[5]) * dem.height / resolution;
    if (w > 16384.0 || h > 16384.0)
      throw Error("--resolution " + std::to_string(resolution) + " makes a map of " +
                  std::to_string(w) + " x " + std::to_string(h) + " pixels (at most 16384 a side)");
    grid.width = uint32_t(std::max(1.0, std::round(w)));
    grid.height = uint32_t(std::max(1.0, std::round(h)));
    grid.geotransform[1] = std::copysign(resolution, g[1]);
    grid.geotransform[5] = std::copysign(resolution, g[5]);
  }
  return grid;
}

CameraPose mapCameraPose(const DemInfo& dem, const GeoGrid& grid, const BoundingSphere& sphere) {
  const double* g = grid.geotransform;
  const double sx = metresX(dem), sy = metresY(dem);
  // The grid's extent in the mesh's coordinates.
  const double x0 = (g[0] - dem.origin_x) * sx, x1 = (g[0] + grid.width * g[1] - dem.origin_x) * sx;
  const double y0 = (g[3] - dem.origin_y) * sy,
               y1 = (g[3] + grid.height * g[5] - dem.origin_y) * sy;
  CameraPose pose;
  pose.projection = Projection::kOrthographic;
  pose.ortho_width = float(std::fabs(x1 - x0));
  pose.ortho_height = float(std::fabs(y1 - y0));
  const float cx = float(0.5 * (x0 + x1)), cy = float(0.5 * (y0 + y1));
  pose.target = {cx, cy, sphere.center.z};
  pose.eye = {cx, cy, sphere.center.z + 2.0f * std::max(sphere.radius, 1.0f)};
  pose.up = {0.0f, 1.0f, 0.0f};
  return pose;
}

MapImage drawMap(Renderer& renderer, const Bake& bake, const DemInfo& dem, const GeoGrid& grid,
                 RenderParams params) {
  const uint32_t w = grid.width, h = grid.height;
  if (w == 0 || h == 0) throw Error("a map needs at least one pixel");
  params.width = w;
  params.height = h;
  params.background = glm::vec3(0.0f);
  const Camera camera = makeCamera(mapCameraPose(dem, grid, bake.sphere), bake.sphere);
  MapImage out;
  const Image image = renderer.render(camera, params, &out.weights);
  const std::vector<uint32_t> ids = renderer.renderFaceIds(camera, w, h);
  const size_t n = size_t(w) * h;

  // The image's rows run north to south and its columns west to east; the grid's run as its
  // geotransform says.
  const double* g = grid.geotransform;
  const bool flip_rows = g[5] > 0.0, flip_cols = g[1] < 0.0;
  auto imageIndex = [&](uint32_t col, uint32_t row) {
    const uint32_t x = flip_cols ? w - 1 - col : col, y = flip_rows ? h - 1 - row : row;
    return size_t(y) * w + x;
  };
  out.grey.assign(n, 0);
  out.alpha.assign(n, 0);
  std::vector<uint8_t> drawn(n, 0);
  for (uint32_t row = 0; row < h; ++row) {
    for (uint32_t col = 0; col < w; ++col) {
      const size_t i = size_t(row) * w + col, k = imageIndex(col, row);
      if (ids[k] == 0) continue;
      drawn[i] = 1;
      out.alpha[i] = 255;
      const uint8_t* p = image.rgba.data() + 4 * k;
      out.grey[i] = uint8_t((int(p[0]) + int(p[1]) + int(p[2]) + 1) / 3);
    }
  }
  // Pixels that hold a valid cell: every vertex of the mesh is one cell centre.
  const double sx = metresX(dem), sy = metresY(dem);
  const Mesh& mesh = bake.mesh;
  for (uint32_t v = 0; v < mesh.vertexCount(); ++v) {
    const double X = mesh.positions[3 * size_t(v)] / sx + dem.origin_x;
    const double Y = mesh.positions[3 * size_t(v) + 1] / sy + dem.origin_y;
    const double col = std::floor((X - g[0]) / g[1]), row = std::floor((Y - g[3]) / g[5]);
    if (col < 0.0 || row < 0.0 || col >= double(w) || row >= double(h)) continue;
    const size_t i = size_t(row) * w + size_t(col);
    if (!drawn[i]) out.alpha[i] = 1;  // valid, not drawn: filled below
  }
  // Fill from drawn 8-neighbours; what has none stays transparent.
  for (uint32_t row = 0; row < h; ++row) {
    for (uint32_t col = 0; col < w; ++col) {
      const size_t i = size_t(row) * w + col;
      if (out.alpha[i] != 1) continue;
      int sum = 0, count = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int64_t r = int64_t(row) + dy, c = int64_t(col) + dx;
          if (r < 0 || c < 0 || r >= int64_t(h) || c >= int64_t(w)) continue;
          const size_t j = size_t(r) * w + size_t(c);
          if (!drawn[j]) continue;
          sum += out.grey[j];
          ++count;
        }
      }
      out.grey[i] = count > 0 ? uint8_t((sum + count / 2) / count) : 0;
      out.alpha[i] = count > 0 ? 255 : 0;
    }
  }
  return out;
}

std::vector<MapTile> mapTiles(uint32_t width, uint32_t height, uint32_t tile) {
  if (tile < 2) throw Error("--tile: a tile needs at least 2 x 2 cells");
  std::vector<MapTile> out;
  for (uint32_t y = 0; y < height; y += tile)
    for (uint32_t x = 0; x < width; x += tile)
      out.push_back({x, y, std::min(tile, width - x), std::min(tile, height - y)});
  return out;
}

uint32_t mapOverlap(const DemInfo& whole, const BakeParams& bake_params, Method method,
                    uint32_t tile) {
  switch (method) {
    case Method::kAer: {
      if (bake_params.style != Style::kAdaptive) return tile / 2;
      HeightGrid grid;
      grid.step_x = whole.cell_x_m;
      grid.step_y = whole.cell_y_m;
      grid.whole_columns = whole.width;
      grid.whole_rows = whole.height;
      return gridOverlapCells(grid, bake_params.hierarchy);
    }
    case Method::kLambert:
    case Method::kHillshade:
    case Method::kHillshadeMulti:
      return 2;
    default:
      return tile / 2;
  }
}

namespace {

// The tile's window (its core and the overlap round it, inside the raster) as LoadOptions, and
// the core in the window's cells.
Mesh loadTile(const std::string& dem_path, const MapTile& core, uint32_t overlap, LoadOptions load,
              LoadStats& stats, uint32_t& x0, uint32_t& y0) {
  const DemInfo whole = readDemHeader(dem_path);
  x0 = core.x0 > overlap ? core.x0 - overlap : 0;
  y0 = core.y0 > overlap ? core.y0 - overlap : 0;
  const uint32_t x1 = std::min(whole.width, core.x0 + core.width + overlap);
  const uint32_t y1 = std::min(whole.height, core.y0 + core.height + overlap);
  load.window_x = x0;
  load.window_y = y0;
  load.window_width = x1 - x0;
  load.window_height = y1 - y0;
  Mesh mesh = loadMesh(dem_path, load, &stats);
  mesh.grid.core_x0 = core.x0 - x0;
  mesh.grid.core_y0 = core.y0 - y0;
  mesh.grid.core_width = core.width;
  mesh.grid.core_height = core.height;
  return mesh;
}

}  // namespace

GridCore summariseMapTile(const std::string& dem_path, const MapTile& core, uint32_t overlap,
                          LoadOptions load, const BakeParams& bake_params) {
  LoadStats stats;
  uint32_t x0 = 0, y0 = 0;
  const Mesh mesh = loadTile(dem_path, core, overlap, load, stats, x0, y0);
  return summariseGridCore(mesh, bake_params);
}

MapPlan mapPlan(const GridCore& merged, const DemInfo& whole, const BakeParams& bake_params,
                const RenderParams& params) {
  if (merged.face_count == 0 || merged.parts.partCount() == 0)
    throw Error("the DEM's tiles hold no squares of four valid cells");
  MapPlan plan;
  plan.gains = gridGains(merged.tilt_counts, merged.level_count, bake_params);
  plan.mean_face_area = float(merged.face_area / double(merged.face_count));
  // A sphere round every part, for the whole map's camera: its pose and depth range.
  const WeightParts& parts = merged.parts;
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  float reach = 0.0f;
  for (uint32_t p = 0; p < parts.partCount(); ++p) {
    const glm::vec3 c(parts.centroid[3 * size_t(p)], parts.centroid[3 * size_t(p) + 1],
                      parts.centroid[3 * size_t(p) + 2]);
    lo = glm::min(lo, c);
    hi = glm::max(hi, c);
    reach = std::max(reach, std::sqrt(parts.area[p]));
  }
  BoundingSphere sphere;
  sphere.center = 0.5f * (lo + hi);
  sphere.radius = 0.5f * glm::length(hi - lo) + reach;
  const GeoGrid grid = mapGrid(whole);
  const Camera camera = makeCamera(mapCameraPose(whole, grid, sphere), sphere);
  plan.frame = computeFrameWeights(parts, plan.mean_face_area, sphere, camera, grid.width,
                                   grid.height, params.weights);
  return plan;
}

MapImage drawMapTile(Renderer& renderer, const std::string& dem_path, const MapTile& core,
                     uint32_t overlap, LoadOptions load, const BakeParams& bake_params,
                     const RenderParams& params, const MapPlan* plan) {
  LoadStats stats;
  uint32_t x0 = 0, y0 = 0;
  Mesh mesh = loadTile(dem_path, core, overlap, load, stats, x0, y0);
  BakeParams tile_params = bake_params;
  RenderParams tile_render = params;
  if (plan != nullptr) {
    tile_params.grid_gains = plan->gains;
    tile_render.frame = plan->frame;
  }
  Bake bake = bakeMesh(std::move(mesh), tile_params);
  if (plan != nullptr) bake.mean_face_area = plan->mean_face_area;
  renderer.upload(bake);
  prepareMethod(renderer, bake, params.method, params.exaggerated);
  // The renderer holds its own copies now; drawMap reads the positions alone (a tile's memory).
  bake.shading = std::vector<LevelShading>();
  bake.vertex_normals = std::vector<float>();
  bake.mesh.indices = std::vector<uint32_t>();
  // Only the core is drawn, with one pixel round it (the edge pixels' fill takes the mean of
  // their drawn neighbours, which may lie outside the core): the window round it is there for
  // what the core's pixels see, and drawing it all cost four times the pixels at method aer's
  // overlap.
  const GeoGrid window_grid = mapGrid(stats.dem);
  const uint32_t gx0 = core.x0 - x0 > 0 ? core.x0 - x0 - 1 : 0;
  const uint32_t gy0 = core.y0 - y0 > 0 ? core.y0 - y0 - 1 : 0;
  const uint32_t gx1 = std::min(window_grid.width, core.x0 - x0 + core.width + 1);
  const uint32_t gy1 = std::min(window_grid.height, core.y0 - y0 + core.height + 1);
  GeoGrid grid = window_grid;
  grid.geotransform[0] += double(gx0) * grid.geotransform[1];
  grid.geotransform[3] += double(gy0) * grid.geotransform[5];
  grid.width = gx1 - gx0;
  grid.height = gy1 - gy0;
  const MapImage drawn = drawMap(renderer, bake, stats.dem, grid, tile_render);
  MapImage out;
  out.weights = drawn.weights;
  out.grey.resize(size_t(core.width) * core.height);
  out.alpha.resize(out.grey.size());
  const uint32_t cx = core.x0 - x0 - gx0, cy = core.y0 - y0 - gy0;
  copyRect(drawn.grey, grid.width, cx, cy, out.grey, core.width, 0, 0, core.width, core.height);
  copyRect(drawn.alpha, grid.width, cx, cy, out.alpha, core.width, 0, 0, core.width, core.height);
  return out;
}

void placeMapTile(const MapTile& core, const MapImage& tile, uint32_t width,
                  std::vector<uint8_t>& grey, std::vector<uint8_t>& alpha) {
  copyRect(tile.grey, core.width, 0, 0, grey, width, core.x0, core.y0, core.width, core.height);
  copyRect(tile.alpha, core.width, 0, 0, alpha, width, core.x0, core.y0, core.width, core.height);
}

}  // namespace aer
