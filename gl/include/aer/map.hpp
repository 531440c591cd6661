#pragma once
// Maps of DEMs (SPEC §10): the top-down orthographic image of a DEM's bake on a raster grid, one
// pixel per output cell, drawn with the camera that puts the cells' centres on the pixels'
// centres, ready for io.hpp writeMap. Library aer_gl (it draws).
// Errors (error.hpp): aer::Error for a grid that is empty or larger than a render can be, and
// what the renderer throws.
#include <cstdint>
#include <vector>

#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/io.hpp"
#include "aer/render.hpp"

namespace aer {

// The grid of a map of the DEM: the DEM's own (same size and geotransform) for resolution 0, else
// cells of `resolution` CRS units (the geotransform's signs kept) over the same extent, rounded
// to whole cells (at least one): a smaller map, whose blend the adaptive weights choose for its
// pixels. The CRS is the DEM's. Throws aer::Error for a negative or non-finite resolution.
GeoGrid mapGrid(const DemInfo& dem, double resolution = 0.0);

// The orthographic camera looking straight down (north, +y, at the top of the image) whose view
// is the grid's extent in the mesh's metres (DemInfo's origin and scale): as aer render
// --camera draws it (ortho_width set, for cells that are not square). sphere: the bake's.
CameraPose mapCameraPose(const DemInfo& dem, const GeoGrid& grid, const BoundingSphere& sphere);

struct MapImage {
  std::vector<uint8_t> grey;   // width * height, in the grid's row order
  std::vector<uint8_t> alpha;  // 255 where a valid cell of the DEM lies in the pixel, else 0
  FrameWeights weights;        // the frame's (method aer)
};

// Draws the map of an uploaded DEM bake. params.width and height are set from the grid;
// params.background is black. Pixels of valid cells that the rasteriser leaves out (their
// centre on the mesh's outer edge: the DEM's last column and row, round nodata) take the mean of
// their drawn 8-neighbours. Rows and columns follow the grid's geotransform (a south-up grid is
// drawn north-up and flipped). The same inputs give the same bytes.
MapImage drawMap(Renderer& renderer, const Bake& bake, const DemInfo& dem, const GeoGrid& grid,
                 RenderParams params);

// Tiles (SPEC §10): a DEM larger than one bake is drawn as tiles, each a window of the raster
// (its core and `overlap` cells round it, clipped to the raster) read, baked and drawn alone, and
// the cores' pixels written into one map. The DEM's own grid only. A tile's vertices are the
// whole DEM's bit for bit (LoadOptions' window), so methods whose pixels depend on a few cells
// round them (lambert, hillshade, hillshade-multi) give the whole map's bytes with an overlap of 2
// cells. Method aer's grid bake (SPEC §10) reads mapOverlap cells round a vertex, and its gains
// and the frame's weights come from the whole DEM: a first pass over the tiles summarises each
// core (summariseMapTile), the merged summary gives the MapPlan, and every tile is then baked and
// drawn with it: the whole map's pixels, to rounding.
struct MapTile {
  uint32_t x0 = 0, y0 = 0, width = 0, height = 0;  // the core, in the DEM's cells
};
// The overlap (cells) with which the tiles of `method` give the whole map: method aer's grid bake
// support (gridOverlapCells of the whole raster), 2 for the others whose pixels depend on the
// cells next to them (lambert, hillshade, hillshade-multi), and for the rest (radiance-scaling,
// exaggerated: their scales follow the mesh) half a tile.
uint32_t mapOverlap(const DemInfo& whole, const BakeParams& bake_params, Method method,
                    uint32_t tile);
// What the tiles of a map of method aer share: the levels' gains, the whole DEM's mean face area
// (the view light's smoothing) and the whole map's frame weights.
struct MapPlan {
  std::vector<float> gains;
  float mean_face_area = 0.0f;
  FrameWeights frame;
};
// The first pass: the tile's window read and summarised (GridCore of its core).
GridCore summariseMapTile(const std::string& dem_path, const MapTile& core, uint32_t overlap,
                          LoadOptions load, const BakeParams& bake_params);
// The plan from the cores of every tile merged (GridCore::merge, in any order): gridGains, and
// computeFrameWeights of the merged parts with the whole map's camera (params.weights,
// the DEM's own grid). Throws aer::Error when the cores hold no faces.
MapPlan mapPlan(const GridCore& merged, const DemInfo& whole, const BakeParams& bake_params,
                const RenderParams& params);
// The cores of `tile` x `tile` cells covering width x height (the last row and column smaller),
// row by row. Throws aer::Error for tile < 2.
std::vector<MapTile> mapTiles(uint32_t width, uint32_t height, uint32_t tile);
// Draws one tile of the raster at dem_path: the core's grey and alpha (core.width x core.height,
// rows first); load.window_* are set here. Throws as loadMesh, bakeMesh and drawMap do.
// With a plan (method aer) the tile bakes with its gains and draws with its frame.
MapImage drawMapTile(Renderer& renderer, const std::string& dem_path, const MapTile& core,
                     uint32_t overlap, LoadOptions load, const BakeParams& bake_params,
                     const RenderParams& params, const MapPlan* plan = nullptr);
// Copies a tile's core into the whole map's grey and alpha (width x height of the DEM).
void placeMapTile(const MapTile& core, const MapImage& tile, uint32_t width,
                  std::vector<uint8_t>& grey, std::vector<uint8_t>& alpha);

}  // namespace aer
