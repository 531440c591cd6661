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

}  // namespace aer
