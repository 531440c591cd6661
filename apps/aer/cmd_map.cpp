// aer map DEM -o relief.tif: a DEM's relief map on its own grid (SPEC §10), any method, as a
// GeoTIFF or a PNG with a world file that GIS software lays over the DEM pixel for pixel.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

#include "../common/cli_checks.hpp"
#include "../common/load_mesh.hpp"
#include "../common/output_guard.hpp"
#include "aer/bake.hpp"
#include "aer/error.hpp"
#include "aer/io.hpp"
#include "aer/map.hpp"
#include "aer/render.hpp"
#include "commands.hpp"
#include "method_options.hpp"
#include "report.hpp"

namespace aer::cli {

// This file's own names: the aer binary is built from unity sources (CMakeLists.txt).
namespace map_cmd {
namespace {

struct MapOptions {
  std::string input;
  std::string output;
  std::string method = "aer";
  double resolution = 0.0;  // 0: the DEM's cell
  bool overviews = false;
  uint32_t tile = 0;     // cells a side of a tile's core; 0: the whole DEM in one bake
  int64_t overlap = -1;  // cells round a core; -1: mapOverlap
  uint32_t ssaa = 1;
  bool json = false;
  WeightOptions weights;
  BakeCliOptions bake;  // --style, --z-scale and the shading's options
  MethodOptions methods;
};

// Above this many cells `aer map` tiles by itself, in tiles of kAutoTile cells a side (a window
// of 768 + 2 x 484 cells at the aer method's widest overlap: about 0.8 GB at its peak).
constexpr uint64_t kAutoTileCells = 6'000'000;
constexpr uint32_t kAutoTile = 768;

// SPEC §10's tiles: each core and its overlap baked and drawn alone, the cores written into one
// map.
void runTiles(const MapOptions& o, const RenderParams& params) {
  if (isAerFile(o.input))
    throw Error("--tile: " + o.input + " is baked already; tiles read and bake the raster");
  if (o.resolution > 0.0) throw Error("--tile draws the DEM's own grid; leave out --resolution");
  const BakeParams bake_params = bakeParams(o.bake, glm::vec3(0.0f, 0.0f, 1.0f));
  const LoadOptions load = loadOptions(o.bake);
  Stopwatch clock;
  const DemInfo dem = readDemHeader(o.input);
  const uint32_t needed = mapOverlap(dem, bake_params, params.method, o.tile);
  const uint32_t overlap = o.overlap >= 0 ? uint32_t(o.overlap) : needed;
  if (overlap < needed)
    std::fprintf(stderr,
                 "aer: warning: --overlap %u: tiles of method %s give the whole map's pixels with "
                 "an overlap of %u cells; with less they meet with seams\n",
                 overlap, methodName(params.method), needed);
  const std::vector<MapTile> tiles = mapTiles(dem.width, dem.height, o.tile);
  GeoGrid grid = mapGrid(dem);
  auto context = createHeadlessContext();
  Renderer renderer(*context);
  Progress progress;
  const ProgressCallback report = progress.callback("map " + o.input);
  // SPEC §10: method aer's gains and frame come from every tile's core, a pass before.
  const bool planned = params.method == Method::kAer && bake_params.style == Style::kAdaptive;
  const float passes = planned ? 2.0f : 1.0f;
  std::optional<MapPlan> plan;
  if (planned) {
    GridCore merged;
    for (size_t k = 0; k < tiles.size(); ++k) {
      if (report)
        report(("summary of tile " + std::to_string(k + 1) + " of " + std::to_string(tiles.size()))
                   .c_str(),
               float(k) / float(tiles.size()) / passes);
      merged.merge(summariseMapTile(o.input, tiles[k], overlap, load, bake_params));
    }
    plan = mapPlan(merged, dem, bake_params, params);
  }
  // One row of tiles at a time (mapTiles runs row by row): the map goes to the file strip by
  // strip, so that memory follows the tile and not the DEM.
  writeMapStrips(
      o.output, grid, MapWriteOptions{.overviews = o.overviews}, [&](const MapRows& rows) {
        std::vector<uint8_t> grey, alpha;
        for (size_t k = 0; k < tiles.size(); ++k) {
          if (report)
            report(
                ("tile " + std::to_string(k + 1) + " of " + std::to_string(tiles.size())).c_str(),
                (passes - 1.0f + float(k) / float(tiles.size())) / passes);
          const MapImage tile = drawMapTile(renderer, o.input, tiles[k], overlap, load, bake_params,
                                            params, plan ? &*plan : nullptr);
          const MapTile& core = tiles[k];
          if (core.x0 == 0) {
            grey.assign(size_t(grid.width) * core.height, 0);
            alpha.assign(grey.size(), 0);
          }
          placeMapTile(MapTile{core.x0, 0, core.width, core.height}, tile, grid.width, grey, alpha);
          if (core.x0 + core.width == grid.width) rows(core.height, grey.data(), alpha.data());
        }
      });
  if (report) report("done", 1.0f);
  if (!o.json) {
    std::printf("%s: %u x %u %s map of %s in %zu tiles of %u cells (overlap %u), %.2f s\n",
                o.output.c_str(), grid.width, grid.height, methodName(params.method),
                o.input.c_str(), tiles.size(), o.tile, overlap, clock.seconds());
  } else {
    nlohmann::json j;
    j["input"] = o.input;
    j["output"] = o.output;
    j["method"] = methodName(params.method);
    j["size"] = {grid.width, grid.height};
    j["tiles"] = tiles.size();
    j["tile"] = o.tile;
    j["overlap"] = overlap;
    j["seconds"] = clock.seconds();
    std::cout << j.dump(2) << "\n";
  }
}

void run(const MapOptions& o) {
  RenderParams params;
  params.method = parseMethod(o.method);
  params.ssaa = o.ssaa;
  params.weights = weightParams(o.weights);
  applyMethodOptions(o.methods, params);
  app::checkOutput(o.output, {o.input});
  {
    const std::string ext = lowerExtension(o.output);
    if (ext != ".tif" && ext != ".tiff" && ext != ".png")
      throw Error(o.output + ": maps are written as GeoTIFF (.tif) or PNG with a world file " +
                  "(.png), not '" + ext + "'");
  }
  if (o.tile > 0) return runTiles(o, params);
  // A DEM that would not bake and draw within about a gigabyte whole (some 165 bytes a cell) is
  // drawn in tiles unasked: the same map, within 1/255, in bounded memory.
  if (!isAerFile(o.input) && o.resolution == 0.0) {
    uint64_t cells = 0;
    try {
      const DemInfo dem = readDemHeader(o.input);
      cells = uint64_t(dem.width) * dem.height;
    } catch (const Error&) {
      // Not a raster: the load below says why.
    }
    if (cells > kAutoTileCells) {
      MapOptions tiled = o;
      tiled.tile = kAutoTile;
      return runTiles(tiled, params);
    }
  }
  // A DEM raster, baked now, or the .aer of one (which keeps the raster's grid and CRS).
  Stopwatch load_clock;
  Bake bake;
  double bake_s = 0.0;
  LoadStats stats;
  if (isAerFile(o.input)) {
    refuseBakeOptions(o.bake, o.input);
    bake = readAer(o.input);
    if (!bake.from_dem)
      throw Error(o.input + ": was not baked from a DEM raster (aer map draws a DEM's grid)");
    stats.dem = bake.dem;
  } else {
    const BakeParams bake_params = bakeParams(o.bake, glm::vec3(0.0f, 0.0f, 1.0f));
    Mesh mesh = app::loadMeshWarning(o.input, &stats, loadOptions(o.bake));
    if (!stats.is_dem)
      throw Error(o.input + ": not a DEM raster (aer map draws rasters GDAL reads; aer render " +
                  "draws meshes)");
    Stopwatch bake_clock;
    bake = bakeWithProgress(std::move(mesh), bake_params);
    bake_s = bake_clock.seconds();
  }
  const double load_s = load_clock.seconds() - bake_s;
  const GeoGrid grid = mapGrid(stats.dem, o.resolution);
  if (uint64_t(grid.width) * o.ssaa > 16384 || uint64_t(grid.height) * o.ssaa > 16384)
    throw Error("a map of " + std::to_string(grid.width) + " x " + std::to_string(grid.height) +
                " pixels at --ssaa " + std::to_string(o.ssaa) +
                " is larger than one render (16384 a side): --resolution makes it smaller");

  Stopwatch draw_clock;
  auto context = createHeadlessContext();
  Renderer renderer(*context);
  renderer.upload(bake);
  {
    Progress progress;
    prepareMethod(renderer, bake, params.method, params.exaggerated, false,
                  progress.callback("exaggerated shading precompute"));
  }
  const MapImage map = drawMap(renderer, bake, stats.dem, grid, params);
  const double draw_s = draw_clock.seconds();
  Stopwatch write_clock;
  writeMap(o.output, grid, map.grey, map.alpha, MapWriteOptions{.overviews = o.overviews});
  const double write_s = write_clock.seconds();

  const double* g = grid.geotransform;
  if (o.json) {
    nlohmann::json j;
    j["input"] = o.input;
    j["output"] = o.output;
    j["method"] = methodName(params.method);
    j["size"] = {grid.width, grid.height};
    j["geotransform"] = {g[0], g[1], g[2], g[3], g[4], g[5]};
    j["crs"] = stats.dem.crs;
    j["crs_authority"] = stats.dem.crs_authority;
    j["faces"] = bake.mesh.faceCount();
    j["levels"] = bake.levelCount();
    addFrameWeightsJson(j, map.weights);
    j["seconds"] = {{"load", load_s}, {"bake", bake_s}, {"draw", draw_s}, {"write", write_s}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf(
      "%s: %u x %u %s map of %s (%s), cell %g x %g, %.2f s (load %.2f, bake %.2f, draw "
      "%.2f, write %.2f)\n",
      o.output.c_str(), grid.width, grid.height, methodName(params.method), o.input.c_str(),
      stats.dem.crs.empty() ? "no CRS" : stats.dem.crs.c_str(), std::fabs(g[1]), std::fabs(g[5]),
      load_s + bake_s + draw_s + write_s, load_s, bake_s, draw_s, write_s);
}

}  // namespace
}  // namespace map_cmd

void registerMap(CLI::App& app) {
  using namespace map_cmd;
  static MapOptions o;
  CLI::App* sub = app.add_subcommand(
      "map", "a DEM raster's relief map on its own grid, as a GeoTIFF or a PNG with a world file");
  sub->add_option("dem", o.input,
                  "DEM raster (any single-band raster GDAL reads), or the .aer of one")
      ->required();
  sub->add_option("-o,--output", o.output, "map: .tif (GeoTIFF) or .png (with .pgw and .prj)")
      ->required();
  sub->add_option("--method", o.method, methodChoices())->capture_default_str();
  sub->add_option("--resolution", o.resolution,
                  "the map's cell in the DEM's CRS units (coarser: a smaller map); default the "
                  "DEM's own")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--overviews", o.overviews, "GeoTIFF: internal overviews (2, 4, 8, ...)");
  sub->add_option("--tile", o.tile,
                  "draw in tiles of this many cells a side, each baked alone (memory by the tile)")
      ->check(CLI::Range(2u, 16384u));
  sub->add_option("--overlap", o.overlap,
                  "with --tile: cells read round each tile; default what the method needs for "
                  "the whole map's pixels (aer: its widest level's support)")
      ->check(CLI::Range(int64_t(0), int64_t(16384)));
  sub->add_option("--ssaa", o.ssaa, "supersampling of the map (1..8)")
      ->check(app::numberIn(1u, 8u))
      ->capture_default_str();
  sub->add_flag("--json", o.json, "print what was written as JSON");
  addWeightOptions(sub, o.weights);
  addBakeOptions(sub, o.bake, BakeOptionSet::kShading);
  addMethodOptions(sub, o.methods);
  sub->callback([] { run(o); });
}

}  // namespace aer::cli
