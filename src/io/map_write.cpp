// Maps on a raster grid (io.hpp writeMap, SPEC §10): a GeoTIFF through GDAL, or a PNG with its
// world file and CRS beside it.
//
// GDAL writes the GeoTIFF into its in-memory file system (/vsimem), and the bytes go to disk
// through writeFileAtomic, so that a failure leaves nothing (GDAL itself would leave a partial
// file), and the same map gives the same bytes.
#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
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

void writeGeoTiff(const std::string& path, const GeoGrid& grid, const std::vector<uint8_t>& grey,
                  const std::vector<uint8_t>& alpha, const MapWriteOptions& options) {
  const io::GdalApi& api = io::gdal();
  const io::QuietGdal quiet(api);
  static std::atomic<uint64_t> counter{0};
  const std::string mem = "/vsimem/aer-map-" + std::to_string(counter++) + ".tif";
  GDALDriverH driver = api.GDALGetDriverByName("GTiff");
  if (driver == nullptr) fail(path, "GDAL has no GTiff driver");
  const char* create[] = {
      "TILED=YES", "BLOCKXSIZE=256", "BLOCKYSIZE=256", "COMPRESS=DEFLATE", "PHOTOMETRIC=MINISBLACK",
      "ALPHA=YES", nullptr};
  GDALDatasetH ds = api.GDALCreate(driver, mem.c_str(), int(grid.width), int(grid.height), 2,
                                   GDT_Byte, const_cast<char**>(create));
  if (ds == nullptr) fail(path, "GDAL cannot create it: " + quiet.lastMessage("unknown error"));
  bool ok = api.GDALSetGeoTransform(ds, const_cast<double*>(grid.geotransform)) == CE_None;
  if (ok && !grid.crs_wkt.empty()) ok = api.GDALSetProjection(ds, grid.crs_wkt.c_str()) == CE_None;
  const std::vector<uint8_t>* planes[2] = {&grey, &alpha};
  for (int b = 0; b < 2 && ok; ++b) {
    GDALRasterBandH band = api.GDALGetRasterBand(ds, b + 1);
    ok = api.GDALRasterIO(band, GF_Write, 0, 0, int(grid.width), int(grid.height),
                          const_cast<uint8_t*>(planes[b]->data()), int(grid.width),
                          int(grid.height), GDT_Byte, 0, 0) == CE_None;
    if (ok && b == 1) api.GDALSetRasterColorInterpretation(band, GCI_AlphaBand);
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
  vsi_l_offset size = 0;
  GByte* bytes = api.VSIGetMemFileBuffer(mem.c_str(), &size, TRUE);
  if (!ok || bytes == nullptr) {
    if (bytes != nullptr) api.VSIFree(bytes);
    fail(path, "GDAL cannot write it: " + quiet.lastMessage("unknown error"));
  }
  try {
    writeFileAtomic(path, bytes, size_t(size));
  } catch (...) {
    api.VSIFree(bytes);
    throw;
  }
  api.VSIFree(bytes);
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

void writeMap(const std::string& path, const GeoGrid& grid, const std::vector<uint8_t>& grey,
              const std::vector<uint8_t>& alpha, const MapWriteOptions& options) {
  const size_t n = size_t(grid.width) * grid.height;
  if (n == 0 || grey.size() != n || alpha.size() != n)
    fail(path, "a map of " + std::to_string(grid.width) + " x " + std::to_string(grid.height) +
                   " pixels needs that many grey and alpha values");
  const std::string ext = lowerExtension(path);
  if (ext == ".tif" || ext == ".tiff") return writeGeoTiff(path, grid, grey, alpha, options);
  if (ext == ".png") return writePngWorld(path, grid, grey, alpha);
  fail(path,
       "maps are written as GeoTIFF (.tif) or PNG with a world file (.png), not '" + ext + "'");
}

}  // namespace aer
