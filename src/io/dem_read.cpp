// DEM rasters as height-field meshes (SPEC §10), through GDAL (gdal_api.hpp).
//
// The raster is read in strips of whole rows (a multiple of the band's block height, at least 64
// rows), and each strip's rows become vertices and the cell squares between a row and the one
// above it become faces at once: besides the mesh (12 bytes a valid cell, 24 a square) the
// loader holds one strip of doubles and two rows of vertex ids. Vertices and faces are reserved
// for every cell being valid, so the arrays never grow by copying: at most 36 bytes a cell in
// all (a 10000 x 10000 DEM: 3.6 GB).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "gdal_api.hpp"
#include "readers.hpp"

namespace aer::io {

namespace {

// SPEC §10's sphere for the tangent plane of a geographic DEM (the IUGG mean radius).
constexpr double kEarthRadius = 6371008.8;
constexpr double kPi = 3.14159265358979323846;
constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

class Dataset {
 public:
  Dataset(const GdalApi& api, GDALDatasetH h) : api_(api), h_(h) {}
  ~Dataset() {
    if (h_ != nullptr) api_.GDALClose(h_);
  }
  Dataset(const Dataset&) = delete;
  Dataset& operator=(const Dataset&) = delete;
  GDALDatasetH get() const { return h_; }

 private:
  const GdalApi& api_;
  GDALDatasetH h_;
};

std::string trimmedMessage(std::string m) {
  while (!m.empty() && (m.back() == '\n' || m.back() == '.' || m.back() == ' ')) m.pop_back();
  return m;
}

}  // namespace

bool claimsRaster(const std::string& path) {
  if (!gdalAvailable()) return false;
  const GdalApi& api = gdal();
  const QuietGdal quiet(api);
  return api.GDALIdentifyDriverEx(path.c_str(), GDAL_OF_RASTER, nullptr, nullptr) != nullptr;
}

Mesh readDem(const std::string& path, const LoadOptions& options, DemInfo& info,
             std::vector<std::string>& warnings, const ProgressCallback& progress,
             bool header_only) {
  const double z_scale = options.z_scale;
  if (!(std::isfinite(z_scale) && z_scale > 0.0))
    fail(path, "--z-scale must be finite and above 0, got " + formatNumber(z_scale));
  const GdalApi& api = gdal();
  const QuietGdal quiet(api);
  const Dataset ds(api, api.GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr,
                                       nullptr, nullptr));
  if (ds.get() == nullptr) {
    fail(path,
         "GDAL cannot read it as a raster: " + trimmedMessage(quiet.lastMessage("unknown error")));
  }
  info = DemInfo{};
  info.z_scale = z_scale;
  info.driver = api.GDALGetDriverShortName(api.GDALGetDatasetDriver(ds.get()));
  const int bands = api.GDALGetRasterCount(ds.get());
  if (bands != 1) {
    fail(path,
         std::to_string(bands) + " bands (" + info.driver +
             "): a DEM has one band of heights (an image or a multi-band raster is not a DEM)");
  }
  const int whole_w = api.GDALGetRasterXSize(ds.get()), whole_h = api.GDALGetRasterYSize(ds.get());
  int w = whole_w, h = whole_h, wx = 0, wy = 0;
  if (options.window_width > 0) {
    if (uint64_t(options.window_x) + options.window_width > uint64_t(whole_w) ||
        uint64_t(options.window_y) + options.window_height > uint64_t(whole_h))
      fail(path, "the window " + std::to_string(options.window_width) + " x " +
                     std::to_string(options.window_height) + " at (" +
                     std::to_string(options.window_x) + ", " + std::to_string(options.window_y) +
                     ") is not inside its " + std::to_string(whole_w) + " x " +
                     std::to_string(whole_h) + " cells");
    wx = int(options.window_x), wy = int(options.window_y);
    w = int(options.window_width), h = int(options.window_height);
  }
  if (w < 2 || h < 2) {
    fail(path, std::to_string(w) + " x " + std::to_string(h) +
                   " cells: a DEM needs at least 2 x 2 (one square of four cells)");
  }
  if (uint64_t(w) * uint64_t(h) > uint64_t(kNone) / 3) {
    fail(path, std::to_string(w) + " x " + std::to_string(h) +
                   " cells: more than one mesh can index (split it into tiles)");
  }
  info.width = uint32_t(w);
  info.height = uint32_t(h);
  GDALRasterBandH band = api.GDALGetRasterBand(ds.get(), 1);
  const GDALDataType type = api.GDALGetRasterDataType(band);
  info.data_type = api.GDALGetDataTypeName(type);
  if (api.GDALDataTypeIsComplex(type))
    fail(path, "complex values (" + info.data_type + "): a DEM holds real heights");
  int has_nodata = 0;
  const double nodata = api.GDALGetRasterNoDataValue(band, &has_nodata);
  info.has_nodata = has_nodata != 0;
  info.nodata = info.has_nodata ? nodata : 0.0;

  double* g = info.geotransform;
  const bool georeferenced = api.GDALGetGeoTransform(ds.get(), g) == CE_None;
  if (!georeferenced) {
    g[0] = 0.0, g[1] = 1.0, g[2] = 0.0, g[3] = 0.0, g[4] = 0.0, g[5] = -1.0;
    warnings.push_back("no geotransform: cells taken as 1 x 1, rows running south");
  }
  if (g[2] != 0.0 || g[4] != 0.0) fail(path, "a rotated geotransform (gdalwarp makes it north-up)");
  if (!(std::isfinite(g[1]) && std::isfinite(g[5]) && g[1] != 0.0 && g[5] != 0.0))
    fail(path, "its geotransform has a cell of zero or non-finite size");

  const char* wkt = api.GDALGetProjectionRef(ds.get());
  info.crs_wkt = wkt != nullptr ? wkt : "";
  OGRSpatialReferenceH srs = api.GDALGetSpatialRef(ds.get());
  if (srs == nullptr && wkt != nullptr && *wkt != '\0')
    fail(path, "its CRS cannot be read by GDAL: " + std::string(wkt).substr(0, 80));
  if (srs != nullptr) {
    const char* name = api.OSRGetName(srs);
    info.crs = name != nullptr ? name : "";
    const char* auth = api.OSRGetAuthorityName(srs, nullptr);
    const char* code = api.OSRGetAuthorityCode(srs, nullptr);
    if (auth != nullptr && code != nullptr) info.crs_authority = std::string(auth) + ":" + code;
    info.geographic = api.OSRIsGeographic(srs) != 0;
    if (!info.geographic) {
      info.linear_unit_m = api.OSRGetLinearUnits(srs, nullptr);
      if (!(std::isfinite(info.linear_unit_m) && info.linear_unit_m > 0.0))
        fail(path, "its CRS has no usable linear unit");
    }
  } else {
    // GDAL drops a CRS it cannot parse without a word (a .prj beside an ASCII grid, a VRT's SRS);
    // a .prj that is there but gave nothing is such a one.
    std::filesystem::path prj(path);
    prj.replace_extension(".prj");
    std::error_code ec;
    if (std::filesystem::is_regular_file(prj, ec))
      fail(path, "its CRS cannot be read by GDAL (" + prj.filename().string() + ")");
    if (georeferenced) warnings.push_back("no CRS: x and y taken as metres");
  }

  // The cells' centres: column c at g0 + (c + 0.5) g1, row r at g3 + (r + 0.5) g5. The origin
  // and the tangent plane are the whole raster's, a window's geotransform its own.
  info.origin_x = g[0] + 0.5 * double(whole_w) * g[1];
  info.origin_y = g[3] + 0.5 * double(whole_h) * g[5];
  g[0] += double(wx) * g[1];
  g[3] += double(wy) * g[5];
  double sx, sy;  // metres per CRS unit along x and y
  if (info.geographic) {
    if (std::fabs(info.origin_y) >= 90.0) fail(path, "its centre is not a latitude");
    sy = kEarthRadius * kPi / 180.0;
    sx = sy * std::cos(info.origin_y * kPi / 180.0);
  } else {
    sx = sy = info.linear_unit_m;
  }
  info.cell_x_m = std::fabs(g[1]) * sx;
  info.cell_y_m = std::fabs(g[5]) * sy;
  if (header_only) return Mesh{};
  // Counter-clockwise seen from +z whatever the raster's orientation: rows run south and columns
  // east in a north-up raster (g1 > 0, g5 < 0); either sign flipped mirrors the grid.
  const bool mirrored = (g[1] > 0.0) == (g[5] > 0.0);

  Mesh mesh;
  const size_t cells = size_t(w) * size_t(h);
  mesh.positions.reserve(3 * cells);
  mesh.indices.reserve(6 * size_t(w - 1) * size_t(h - 1));

  int block_x = 0, block_y = 0;
  api.GDALGetBlockSize(band, &block_x, &block_y);
  const int strip = std::max(64, block_y > 0 ? block_y * std::max(1, 64 / block_y) : 64);
  std::vector<double> values(size_t(w) * size_t(std::min(strip, h)));
  std::vector<uint32_t> above(size_t(w), kNone), row_ids(size_t(w), kNone);
  std::vector<float> above_z(static_cast<size_t>(w)), row_z(static_cast<size_t>(w));
  double min_z = std::numeric_limits<double>::infinity(), max_z = -min_z;
  std::vector<float> x_of(static_cast<size_t>(w));
  auto checkedCoordinate = [&](double m) {
    if (!(std::isfinite(m) && std::fabs(m) <= 1e9))
      fail(path,
           "its geotransform puts cells " + formatNumber(m) + " m from its centre (beyond 1e9)");
    return float(m);
  };
  for (int c = 0; c < w; ++c)
    x_of[size_t(c)] = checkedCoordinate((g[0] + (c + 0.5) * g[1] - info.origin_x) * sx);

  for (int r0 = 0; r0 < h; r0 += strip) {
    const int rows = std::min(strip, h - r0);
    if (api.GDALRasterIO(band, GF_Read, wx, wy + r0, w, rows, values.data(), w, rows, GDT_Float64,
                         0, 0) != CE_None) {
      fail(path, "cannot read rows " + std::to_string(r0) + "-" + std::to_string(r0 + rows - 1) +
                     ": " + trimmedMessage(quiet.lastMessage("read error")));
    }
    for (int k = 0; k < rows; ++k) {
      const int r = r0 + k;
      const double* v = values.data() + size_t(k) * size_t(w);
      const float y = checkedCoordinate((g[3] + (r + 0.5) * g[5] - info.origin_y) * sy);
      for (int c = 0; c < w; ++c) {
        const double z = v[c];
        const bool valid = std::isfinite(z) && !(info.has_nodata && z == nodata);
        if (!valid) {
          row_ids[size_t(c)] = kNone;
          continue;
        }
        min_z = std::min(min_z, z);
        max_z = std::max(max_z, z);
        const float zs = float(z * z_scale);
        if (!std::isfinite(zs) || std::fabs(zs) > 1e9f)
          fail(path, "cell (" + std::to_string(c) + ", " + std::to_string(r) + ") has height " +
                         formatNumber(z * z_scale) + ": beyond 1e9 (rescale it)");
        row_ids[size_t(c)] = uint32_t(mesh.positions.size() / 3);
        row_z[size_t(c)] = zs;
        mesh.positions.insert(mesh.positions.end(), {x_of[size_t(c)], y, zs});
      }
      if (r > 0) {
        // Square (r - 1, c) .. (r, c + 1): a north-west, b north-east, c2 south-west, d
        // south-east (for a north-up raster); counter-clockwise from above: a c2 d, a d b or
        // a c2 b, b c2 d.
        for (int c = 0; c + 1 < w; ++c) {
          const uint32_t a = above[size_t(c)], b = above[size_t(c) + 1];
          const uint32_t cc = row_ids[size_t(c)], d = row_ids[size_t(c) + 1];
          if (a == kNone || b == kNone || cc == kNone || d == kNone) continue;
          const float za = above_z[size_t(c)], zb = above_z[size_t(c) + 1];
          const float zc = row_z[size_t(c)], zd = row_z[size_t(c) + 1];
          uint32_t t[6];
          if (std::fabs(za - zd) <= std::fabs(zb - zc)) {
            t[0] = a, t[1] = cc, t[2] = d, t[3] = a, t[4] = d, t[5] = b;
          } else {
            t[0] = a, t[1] = cc, t[2] = b, t[3] = b, t[4] = cc, t[5] = d;
          }
          if (mirrored) std::swap(t[1], t[2]), std::swap(t[4], t[5]);
          mesh.indices.insert(mesh.indices.end(), t, t + 6);
        }
      }
      std::swap(above, row_ids);
      std::swap(above_z, row_z);
    }
    report(progress, "reading", kReadShare * float(r0 + rows) / float(h));
  }
  info.valid_cells = mesh.positions.size() / 3;
  if (info.valid_cells == 0) fail(path, "every cell is nodata");
  // SPEC §10: the grid the vertices lie on, for the bake.
  HeightGrid& grid = mesh.grid;
  grid.columns = grid.core_width = uint32_t(w);
  grid.rows = grid.core_height = uint32_t(h);
  grid.x0 = (g[0] + 0.5 * g[1] - info.origin_x) * sx;
  grid.y0 = (g[3] + 0.5 * g[5] - info.origin_y) * sy;
  grid.step_x = g[1] * sx;
  grid.step_y = g[5] * sy;
  grid.col0 = uint32_t(wx);
  grid.row0 = uint32_t(wy);
  grid.whole_columns = uint32_t(whole_w);
  grid.whole_rows = uint32_t(whole_h);
  info.min_z = min_z;
  info.max_z = max_z;
  if (mesh.indices.empty()) {
    fail(path, "no square of four valid cells (" + std::to_string(info.valid_cells) +
                   " valid cells, none with three valid neighbours to make a square)");
  }
  // Vertices no square uses (isolated valid cells) are dropped as every loader drops them; the
  // remap is made only when there are some.
  std::vector<bool> used(mesh.positions.size() / 3, false);
  for (uint32_t v : mesh.indices) used[v] = true;
  if (std::find(used.begin(), used.end(), false) == used.end()) return mesh;
  std::vector<uint32_t> remap(used.size(), kNone);
  for (size_t v = 0; v < used.size(); ++v)
    if (used[v]) remap[v] = 0;
  used = {};
  uint32_t next = 0;
  for (size_t v = 0; v < remap.size(); ++v) {
    if (remap[v] == kNone) continue;
    remap[v] = next;
    if (next != v) {
      for (int k = 0; k < 3; ++k) mesh.positions[3 * size_t(next) + k] = mesh.positions[3 * v + k];
    }
    ++next;
  }
  if (next != remap.size()) {
    warnings.push_back(std::to_string(remap.size() - next) +
                       " valid cells with no square of four valid cells round them left out");
    mesh.positions.resize(3 * size_t(next));
    for (uint32_t& v : mesh.indices) v = remap[v];
  }
  return mesh;
}

}  // namespace aer::io

namespace aer {

DemInfo readDemHeader(const std::string& path) {
  io::checkReadableFile(path);
  if (!io::claimsRaster(path)) throw Error(path + ": not a raster GDAL reads");
  DemInfo info;
  std::vector<std::string> warnings;
  io::readDem(path, LoadOptions{}, info, warnings, {}, true);
  return info;
}

}  // namespace aer
