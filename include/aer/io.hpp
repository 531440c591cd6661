#pragma once
// Reading meshes (assimp) and writing PLY. Errors are aer::Error "<path>: <why>".
// Errors (error.hpp): aer::Error "<path>: <why>" for every problem with a file or its contents;
// nothing else but std::bad_alloc.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "aer/mesh.hpp"
#include "aer/progress.hpp"

namespace aer {

// SPEC §10: what a DEM raster read as a mesh was (LoadStats::dem). The mesh's x and y are metres
// from the centre of the cells' centres, (origin_x, origin_y) in the CRS's units (degrees for a
// geographic CRS, whose grid is laid on the tangent plane there); z is the cell's value times
// z_scale (metres for a DEM in metres).
struct DemInfo {
  std::string driver;     // GDAL's short name: "GTiff", "AAIGrid", ...
  std::string data_type;  // GDAL's: "Float32", "Int16", ...
  std::string crs;        // the CRS's name ("ETRS89 / UTM zone 33N"); "" when the raster has none
  std::string crs_authority;                    // "EPSG:25833", or "" when it has no authority code
  std::string crs_wkt;                          // as GDAL gives it; "" when none
  bool geographic = false;                      // degrees, laid on the tangent plane (SPEC §10)
  uint32_t width = 0, height = 0;               // cells
  double geotransform[6] = {0, 1, 0, 0, 0, 1};  // GDAL's: x = g0 + col g1, y = g3 + row g5
  double cell_x_m = 1.0, cell_y_m = 1.0;        // a cell's size in metres (at the centre)
  double origin_x = 0.0, origin_y = 0.0;        // the mesh's (0, 0) in the CRS
  double linear_unit_m = 1.0;                   // metres per CRS unit (projected)
  bool has_nodata = false;
  double nodata = 0.0;
  uint64_t valid_cells = 0;         // cells with a value (not nodata, not NaN)
  double min_z = 0.0, max_z = 0.0;  // of the valid cells, as stored (before z_scale)
  double z_scale = 1.0;
  double nodataShare() const {
    const double cells = double(width) * double(height);
    return cells > 0.0 ? 1.0 - double(valid_cells) / cells : 0.0;
  }
};

// SPEC §11: an image file's bytes (PNG, JPEG, and the other formats stb_image decodes) as a
// Texture: rgba, width and height filled, and for PNG and JPEG encoded and mime too (exports keep
// those bytes as they are). false and why ("cannot decode the image (...)") when it cannot be
// decoded, is empty, or has a side above 16384; texture's name and wrap modes are left alone.
bool decodeTexture(std::string_view bytes, Texture& texture, std::string& why);

struct LoadOptions {
  double z_scale = 1.0;  // DEMs: heights times this (vertical exaggeration), > 0
  // DEMs: read only the cells [window_x, window_x + window_width) x [window_y, ...) (a tile), in
  // the whole raster's frame (its centre's origin and tangent plane, so that a tile's vertices
  // are the whole's, bit for bit); width 0: the whole raster. DemInfo then describes the window
  // (its size and geotransform) with the whole raster's origin and cell metres.
  uint32_t window_x = 0, window_y = 0, window_width = 0, window_height = 0;
};

struct LoadStats {
  uint32_t input_vertices = 0;   // as the file holds them, before welding
  uint32_t welded_vertices = 0;  // removed by welding identical positions
  uint32_t unreferenced_vertices = 0;
  uint32_t polygons_triangulated = 0;
  // What the file holds that was skipped or read another way, one sentence each, without the
  // path (e.g. a PLY header line of no known keyword, which was skipped). The
  // commands print them as "aer: warning: <file>: <text>".
  std::vector<std::string> warnings;
  bool is_dem = false;  // read as a DEM raster (SPEC §10); dem is then set
  DemInfo dem;
};

// Loads PLY (ascii, binary), OBJ, OFF, STL (ascii, binary), glTF/GLB and anything else assimp
// reads; a .glb that requires KHR_mesh_quantization or EXT_meshopt_compression (`aer export`'s,
// gltfpack's), which assimp cannot read, through aer's own glTF reader. All meshes of the scene are
// merged (their node transforms applied), polygons are fan-triangulated, identical positions
// welded, unreferenced vertices dropped. A PLY face property `feature` (uint8) is read into
// Mesh::face_feature. A PLY header line of no known keyword is skipped with a warning; PLY triangle
// strips (element tristrips, -1 ending a strip) are read as their triangles. Throws aer::Error on a
// missing or unreadable file, unknown format, parse error, empty mesh, non-finite coordinates or
// any beyond +-1e9 (single-precision geometry would overflow), out-of-range indices (in every
// format: a glTF triangle that names a vertex out of range, which assimp drops silently, is found
// by counting). progress (progress.hpp): ("reading", share) as the file is parsed (by bytes for PLY
// and OFF; once for the formats assimp reads), ("checking", ...), ("welding", ...), then ("done",
// 1).
// Any single-band raster GDAL opens (GeoTIFF, COG, ASCII grid, SRTM .hgt, VRT, ...; recognised
// by GDAL from its content, whatever its name) is read as a DEM by SPEC §10 (dem_read.cpp): a
// vertex per valid cell centre, two triangles per square of four valid cells split along the
// diagonal of smaller height difference, nodata and NaN cells left out, north toward +y, up +z,
// without welding (the cells are distinct). A raster of several bands, of complex values, of
// fewer than 2 x 2 cells, with every cell nodata, with a rotated geotransform or a CRS that GDAL
// cannot read throws aer::Error naming it. Files whose extension names a mesh format (.stl,
// .gltf, .glb, .fbx, .dae, .3ds, ...) are not shown to GDAL.
Mesh loadMesh(const std::string& path, LoadStats* stats = nullptr,
              const ProgressCallback& progress = {});
// What a DEM raster is (its DemInfo: size, grid, CRS; no cells read, so valid_cells and the
// heights are 0). Throws aer::Error as loadMesh does for a raster that is not a DEM.
DemInfo readDemHeader(const std::string& path);
// The same with options (LoadOptions::z_scale must be finite and > 0, else aer::Error).
Mesh loadMesh(const std::string& path, const LoadOptions& options, LoadStats* stats = nullptr,
              const ProgressCallback& progress = {});

// loadMesh of a file's bytes already in memory (no file is read or written): the format is named
// by `extension` (".ply" or "ply", ".off", ".obj", ".stl", ".glb": aer's own glTF reader for any
// .glb; PLY is also recognised by its first bytes) and `name` stands for the file in messages.
// Throws aer::Error as loadMesh does, and for formats read through assimp other than STL ("cannot
// read '.gltf' from memory ...": a glTF may name files beside it). Nothing beside `name` is read
// either: an OBJ's material library, a PLY's textures are warnings (SPEC §11); a .glb's own
// embedded textures are read.
Mesh loadMeshFromMemory(std::string_view bytes, const std::string& extension,
                        const std::string& name, LoadStats* stats = nullptr);

// SPEC §10: a map, an image on a raster grid. grey and alpha hold width * height bytes, rows
// first (row 0 is the grid's row 0, at geotransform[3]); alpha 0 where there is no data.
struct GeoGrid {
  uint32_t width = 0, height = 0;
  double geotransform[6] = {0, 1, 0, 0, 0, -1};
  std::string crs_wkt;  // "" when the grid has no CRS
};
struct MapWriteOptions {
  bool overviews = false;  // GeoTIFF: internal overviews (2, 4, 8, ... down to 256 pixels), mean
};
// Writes the map by the path's extension: .tif / .tiff a GeoTIFF through GDAL (two Byte bands,
// grey and alpha, deflate-compressed, tiled 256 x 256, the grid's geotransform and CRS), .png a
// PNG (grey and alpha as RGBA) with its world file (.pgw, pixel centres) and the CRS as WKT
// (.prj) beside it. Atomically, every file: nothing is left of it on an error. Throws aer::Error
// "<path>: <why>" (another extension, sizes that do not match, GDAL's failure).
void writeMap(const std::string& path, const GeoGrid& grid, const std::vector<uint8_t>& grey,
              const std::vector<uint8_t>& alpha, const MapWriteOptions& options = {});
// writeMap's file made strip by strip (aer map's tiles, a row of tiles at a time): produce calls
// rows(n, grey, alpha) for the map's rows top to bottom, n * width values each, every row once;
// the file is then written atomically as writeMap writes it: the same pixels, georeference and
// options, and the same bytes for the same strips (a GeoTIFF's blocks lie in the file in the
// order the strips complete them). A GeoTIFF holds one strip at a time (each compressed as it
// comes), a PNG the whole map. Throws aer::Error for another extension or an empty grid and as
// writeMap does; std::logic_error for rows that are not the map's; an exception from produce
// leaves nothing written.
using MapRows = std::function<void(uint32_t rows, const uint8_t* grey, const uint8_t* alpha)>;
void writeMapStrips(const std::string& path, const GeoGrid& grid, const MapWriteOptions& options,
                    const std::function<void(const MapRows&)>& produce);

// Writes a binary little-endian PLY atomically (temporary file, then rename). Writes the face
// property `feature` when mesh.face_feature is set, per-face colours when face_rgb has
// 3 * faces bytes and per-vertex colours when vertex_rgb has 3 * vertices bytes (uchar red,
// green, blue on each element). Any other non-empty size throws aer::Error and writes nothing.
void writePly(const std::string& path, const Mesh& mesh, const std::vector<uint8_t>& face_rgb = {},
              const std::vector<uint8_t>& vertex_rgb = {});

// The path's extension with its dot, in lower case ("" when it has none): "a/B.PLY" -> ".ply".
std::string lowerExtension(const std::string& path);

// The mesh format aer writes is PLY: throws aer::Error "<path>: aer writes meshes as PLY (.ply),
// not '<ext>'" unless the path ends in .ply (case-insensitive). The commands call it before any
// work; writePly itself writes whatever name it is given.
void requirePlyName(const std::string& path);

// Throws aer::Error "<path>: cannot write: <why>" where writeFileAtomic would refuse path before
// writing a byte: an empty path, a directory that does not exist or that this process may not
// create files in, a path that is a directory, or an existing file that is not a regular one (a
// device, FIFO or socket, which the rename would replace). Writes nothing. The commands call it
// for every output before any work, so that a mistyped -o fails at once, not after the bake
// (a 10M-face bake took 15 s to say its directory did not exist).
void checkWritablePath(const std::string& path);

// Writes bytes to path atomically: a temporary file beside it, fsync, rename. On any failure
// nothing is left behind and aer::Error names the path (checkWritablePath's reasons first).
// progress (progress.hpp) gets ("writing", share of the bytes written) per 16 MB, ("syncing", 1)
// before the fsync and ("done", 1).
void writeFileAtomic(const std::string& path, const void* data, size_t size,
                     const ProgressCallback& progress = {});

// writeFileAtomic for bytes made as they are written: produce calls write(data, n) for each piece
// in order (size: their total, for progress). The same guarantees: an exception from produce or
// progress, or a failed write, leaves nothing behind (and propagates, or becomes the aer::Error).
using ChunkWriter = std::function<void(const void* data, size_t size)>;
void writeFileAtomicStreamed(const std::string& path, uint64_t size,
                             const std::function<void(const ChunkWriter&)>& produce,
                             const ProgressCallback& progress = {});
// The same for a writer that needs a path of its own (GDAL): produce writes the whole file at
// `temp`, a new empty file beside path (tracked for the interrupt handler), which then takes the
// umask's mode, is synced and renamed over path; removed when produce throws.
void writeFileAtomicAt(const std::string& path,
                       const std::function<void(const std::string& temp)>& produce);

// A signal that ends the process in the middle of writeFileAtomic would leave its temporary file.
// While a write is in progress its name is kept where removePendingTempFile() finds it (one write
// at a time is tracked: a second, concurrent one is not). removePendingTempFile is async-signal-
// safe (one unlink). installWriteCleanupHandlers() makes SIGINT, SIGTERM and SIGHUP, where their
// action is still the default, remove it and then end the process as they would have (the apps
// call it first thing; a signal that is ignored, e.g. under nohup, stays ignored).
void removePendingTempFile() noexcept;
void installWriteCleanupHandlers();

}  // namespace aer
