// Maps on a raster grid (io.hpp writeMap, SPEC §10): a GeoTIFF through GDAL, or a PNG with its
// world file and CRS beside it.
//
// GDAL writes the GeoTIFF at a temporary path beside the output, which writeFileAtomicAt renames
// over it, so that a failure leaves nothing (GDAL itself would leave a partial file), and the
// same map gives the same bytes.
#include <sys/statvfs.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "aer/error.hpp"
#include "aer/image.hpp"
#include "aer/io.hpp"
#include "gdal_api.hpp"

namespace aer {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw Error(path + ": " + why);
}

// GDAL's message for a write that failed because the disk is full names its own step ("IO error
// writing tag data"), not the cause: where the file system of `temp` (still there) has no block
// left for this process, the cause, first.
std::string gdalWriteFailure(const std::string& temp, const std::string& gdal_message) {
  const std::filesystem::path dir = std::filesystem::path(temp).parent_path();
  struct statvfs fs {};
  if (::statvfs(dir.empty() ? "." : dir.c_str(), &fs) == 0 && fs.f_bavail == 0)
    return std::string(std::strerror(ENOSPC)) + " (GDAL: " + gdal_message + ")";
  return gdal_message;
}

// A GeoTIFF written by GDAL at a path of writeFileAtomicAt's, strip by strip: each strip is
// compressed as it comes (flushed from GDAL's block cache, which would otherwise hold the dirty
// blocks of up to 5% of the machine's memory), so that a map of any size holds one strip.
void writeGeoTiffStrips(const std::string& path, const GeoGrid& grid,
                        const MapWriteOptions& options,
                        const std::function<void(const MapRows&)>& produce) {
  const io::GdalApi& api = io::gdal();
  GDALDriverH driver = api.GDALGetDriverByName("GTiff");
  if (driver == nullptr) fail(path, "GDAL has no GTiff driver");
  writeFileAtomicAt(path, [&](const std::string& temp) {
    const io::QuietGdal quiet(api);
    const char* create[] = {"TILED=YES",
                            "BLOCKXSIZE=256",
                            "BLOCKYSIZE=256",
                            "COMPRESS=DEFLATE",
                            "PHOTOMETRIC=MINISBLACK",
                            "ALPHA=YES",
                            nullptr};
    GDALDatasetH ds = api.GDALCreate(driver, temp.c_str(), int(grid.width), int(grid.height), 2,
                                     GDT_Byte, const_cast<char**>(create));
    if (ds == nullptr) fail(path, "GDAL cannot create it: " + quiet.lastMessage("unknown error"));
    bool ok = api.GDALSetGeoTransform(ds, const_cast<double*>(grid.geotransform)) == CE_None;
    if (ok && !grid.crs_wkt.empty())
      ok = api.GDALSetProjection(ds, grid.crs_wkt.c_str()) == CE_None;
    if (ok) api.GDALSetRasterColorInterpretation(api.GDALGetRasterBand(ds, 2), GCI_AlphaBand);
    uint32_t next_row = 0;
    const MapRows rows = [&](uint32_t n, const uint8_t* grey, const uint8_t* alpha) {
      if (uint64_t(next_row) + n > grid.height)
        throw std::logic_error("writeMapStrips: more rows than the map has");
      const uint8_t* planes[2] = {grey, alpha};
      for (int b = 0; b < 2 && ok; ++b)
        ok = api.GDALRasterIO(api.GDALGetRasterBand(ds, b + 1), GF_Write, 0, int(next_row),
                              int(grid.width), int(n), const_cast<uint8_t*>(planes[b]),
                              int(grid.width), int(n), GDT_Byte, 0, 0) == CE_None;
      if (ok) api.GDALFlushCache(ds);
      next_row += n;
    };
    try {
      produce(rows);
    } catch (...) {
      api.GDALClose(ds);
      throw;
    }
    if (next_row != grid.height) {
      api.GDALClose(ds);
      throw std::logic_error("writeMapStrips: fewer rows than the map has");
    }
    if (ok && options.overviews) {
      std::vector<int> levels;
      for (int f = 2; grid.width / uint32_t(f) >= 256 || grid.height / uint32_t(f) >= 256; f *= 2)
        levels.push_back(f);
      if (!levels.empty())
        ok = api.GDALBuildOverviews(ds, "AVERAGE", int(levels.size()), levels.data(), 0, nullptr,
                                    nullptr, nullptr) == CE_None;
    }
    api.GDALClose(ds);
    if (ok) ok = api.CPLGetLastErrorType() < CE_Failure;
    if (!ok)
      fail(path,
           "GDAL cannot write it: " + gdalWriteFailure(temp, quiet.lastMessage("unknown error")));
  });
}

std::string sidecar(const std::string& path, const char* ext) {
  std::filesystem::path p(path);
  p.replace_extension(ext);
  return p.string();
}

void writePngWorld(const std::string& path, const GeoGrid& grid, const std::vector<uint8_t>& grey,
                   const std::vector<uint8_t>& alpha) {
  Image image{grid.width, grid.height, std::vector<uint8_t>(4 * grey.size())};
  for (size_t i = 0; i < grey.size(); ++i) {
    uint8_t* p = image.rgba.data() + 4 * i;
    p[0] = p[1] = p[2] = grey[i];
    p[3] = alpha[i];
  }
  const std::vector<uint8_t> png = encodePng(image);
  // The world file: the affine transform of the pixel centres (x = C + col A + row B, ...).
  const double* g = grid.geotransform;
  char world[256];
  std::snprintf(world, sizeof world, "%.17g\n%.17g\n%.17g\n%.17g\n%.17g\n%.17g\n", g[1], g[4], g[2],
                g[5], g[0] + 0.5 * g[1] + 0.5 * g[2], g[3] + 0.5 * g[4] + 0.5 * g[5]);
  std::vector<std::string> written;
  try {
    const std::string pgw = sidecar(path, ".pgw");
    writeFileAtomic(pgw, world, std::strlen(world));
    written.push_back(pgw);
    if (!grid.crs_wkt.empty()) {
      const std::string prj = sidecar(path, ".prj");
      writeFileAtomic(prj, grid.crs_wkt.data(), grid.crs_wkt.size());
      written.push_back(prj);
    }
    writeFileAtomic(path, png.data(), png.size());
  } catch (...) {
    std::error_code ec;
    for (const std::string& f : written) std::filesystem::remove(f, ec);
    throw;
  }
}

}  // namespace

void writeMapStrips(const std::string& path, const GeoGrid& grid, const MapWriteOptions& options,
                    const std::function<void(const MapRows&)>& produce) {
  const size_t n = size_t(grid.width) * grid.height;
  if (n == 0) fail(path, "a map needs at least one pixel");
  const std::string ext = lowerExtension(path);
  if (ext == ".tif" || ext == ".tiff") return writeGeoTiffStrips(path, grid, options, produce);
  if (ext != ".png")
    fail(path,
         "maps are written as GeoTIFF (.tif) or PNG with a world file (.png), not '" + ext + "'");
  // A PNG is encoded whole.
  std::vector<uint8_t> grey(n), alpha(n);
  size_t at = 0;
  produce([&](uint32_t rows, const uint8_t* g, const uint8_t* a) {
    const size_t k = size_t(rows) * grid.width;
    if (at + k > n) throw std::logic_error("writeMapStrips: more rows than the map has");
    std::copy_n(g, k, grey.begin() + std::ptrdiff_t(at));
    std::copy_n(a, k, alpha.begin() + std::ptrdiff_t(at));
    at += k;
  });
  if (at != n) throw std::logic_error("writeMapStrips: fewer rows than the map has");
  writePngWorld(path, grid, grey, alpha);
}

void writeMap(const std::string& path, const GeoGrid& grid, const std::vector<uint8_t>& grey,
              const std::vector<uint8_t>& alpha, const MapWriteOptions& options) {
  const size_t n = size_t(grid.width) * grid.height;
  if (n == 0 || grey.size() != n || alpha.size() != n)
    fail(path, "a map of " + std::to_string(grid.width) + " x " + std::to_string(grid.height) +
                   " pixels needs that many grey and alpha values");
  writeMapStrips(path, grid, options,
                 [&](const MapRows& rows) { rows(grid.height, grey.data(), alpha.data()); });
}

}  // namespace aer
