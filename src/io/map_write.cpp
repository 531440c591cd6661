// Maps on a raster grid (io.hpp writeMap, SPEC §10): a GeoTIFF through GDAL, or a PNG with its
// world file and CRS beside it.
//
// GDAL writes the GeoTIFF into its in-memory file system (/vsimem), and the bytes go to disk
// through writeFileAtomic, so that a failure leaves nothing (GDAL itself would leave a partial
// file), and the same map gives the same bytes.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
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

// A GeoTIFF being written into GDAL's in-memory file system, strip by strip.
class GeoTiffStrips {
 public:
  GeoTiffStrips(const std::string& path, const GeoGrid& grid)
      : api_(io::gdal()), quiet_(api_), path_(path), grid_(grid) {
    static std::atomic<uint64_t> counter{0};
    mem_ = "/vsimem/aer-map-" + std::to_string(counter++) + ".tif";
    GDALDriverH driver = api_.GDALGetDriverByName("GTiff");
    if (driver == nullptr) fail(path, "GDAL has no GTiff driver");
    const char* create[] = {"TILED=YES",
                            "BLOCKXSIZE=256",
                            "BLOCKYSIZE=256",
                            "COMPRESS=DEFLATE",
                            "PHOTOMETRIC=MINISBLACK",
                            "ALPHA=YES",
                            nullptr};
    ds_ = api_.GDALCreate(driver, mem_.c_str(), int(grid.width), int(grid.height), 2, GDT_Byte,
                          const_cast<char**>(create));
    if (ds_ == nullptr) fail(path, "GDAL cannot create it: " + quiet_.lastMessage("unknown error"));
    ok_ = api_.GDALSetGeoTransform(ds_, const_cast<double*>(grid.geotransform)) == CE_None;
    if (ok_ && !grid.crs_wkt.empty())
      ok_ = api_.GDALSetProjection(ds_, grid.crs_wkt.c_str()) == CE_None;
    if (ok_) api_.GDALSetRasterColorInterpretation(api_.GDALGetRasterBand(ds_, 2), GCI_AlphaBand);
  }
  ~GeoTiffStrips() {
    if (ds_ != nullptr) api_.GDALClose(ds_);
    api_.VSIUnlink(mem_.c_str());
  }
  GeoTiffStrips(const GeoTiffStrips&) = delete;
  GeoTiffStrips& operator=(const GeoTiffStrips&) = delete;

  void write(uint32_t row0, uint32_t rows, const uint8_t* grey, const uint8_t* alpha) {
    const uint8_t* planes[2] = {grey, alpha};
    for (int b = 0; b < 2 && ok_; ++b)
      ok_ = api_.GDALRasterIO(api_.GDALGetRasterBand(ds_, b + 1), GF_Write, 0, int(row0),
                              int(grid_.width), int(rows), const_cast<uint8_t*>(planes[b]),
                              int(grid_.width), int(rows), GDT_Byte, 0, 0) == CE_None;
    // GDAL's block cache would hold the dirty blocks of every strip (up to 5% of the machine's
    // memory) before compressing them: compressed now, the file's blocks are all it keeps.
    if (ok_) api_.GDALFlushCache(ds_);
  }

  void finish(const MapWriteOptions& options) {
    if (ok_ && options.overviews) {
      std::vector<int> levels;
      for (int f = 2; grid_.width / uint32_t(f) >= 256 || grid_.height / uint32_t(f) >= 256; f *= 2)
        levels.push_back(f);
      if (!levels.empty())
        ok_ = api_.GDALBuildOverviews(ds_, "AVERAGE", int(levels.size()), levels.data(), 0, nullptr,
                                      nullptr, nullptr) == CE_None;
    }
    api_.GDALClose(ds_);
    ds_ = nullptr;
    if (ok_) ok_ = api_.CPLGetLastErrorType() < CE_Failure;
    vsi_l_offset size = 0;
    GByte* bytes = api_.VSIGetMemFileBuffer(mem_.c_str(), &size, TRUE);
    if (!ok_ || bytes == nullptr) {
      if (bytes != nullptr) api_.VSIFree(bytes);
      fail(path_, "GDAL cannot write it: " + quiet_.lastMessage("unknown error"));
    }
    try {
      writeFileAtomic(path_, bytes, size_t(size));
    } catch (...) {
      api_.VSIFree(bytes);
      throw;
    }
    api_.VSIFree(bytes);
  }

 private:
  const io::GdalApi& api_;
  const io::QuietGdal quiet_;
  std::string path_;
  GeoGrid grid_;
  std::string mem_;
  GDALDatasetH ds_ = nullptr;
  bool ok_ = false;
};

void writeGeoTiff(const std::string& path, const GeoGrid& grid, const std::vector<uint8_t>& grey,
                  const std::vector<uint8_t>& alpha, const MapWriteOptions& options) {
  GeoTiffStrips tiff(path, grid);
  tiff.write(0, grid.height, grey.data(), alpha.data());
  tiff.finish(options);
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

struct MapStripWriter::Impl {
  std::unique_ptr<GeoTiffStrips> tiff;  // .tif
  std::vector<uint8_t> grey, alpha;     // .png: the whole map, encoded at the end
};

MapStripWriter::MapStripWriter(std::string path, GeoGrid grid, MapWriteOptions options)
    : path_(std::move(path)), grid_(std::move(grid)), options_(options), impl_(new Impl) {
  if (size_t(grid_.width) * grid_.height == 0) fail(path_, "a map needs at least one pixel");
  const std::string ext = lowerExtension(path_);
  if (ext == ".tif" || ext == ".tiff") {
    impl_->tiff = std::make_unique<GeoTiffStrips>(path_, grid_);
  } else if (ext == ".png") {
    impl_->grey.assign(size_t(grid_.width) * grid_.height, 0);
    impl_->alpha.assign(impl_->grey.size(), 0);
  } else {
    fail(path_,
         "maps are written as GeoTIFF (.tif) or PNG with a world file (.png), not '" + ext + "'");
  }
}

MapStripWriter::~MapStripWriter() = default;

void MapStripWriter::writeRows(uint32_t rows, const uint8_t* grey, const uint8_t* alpha) {
  if (done_ || uint64_t(next_row_) + rows > grid_.height)
    throw std::logic_error("MapStripWriter: more rows than the map has");
  if (impl_->tiff) {
    impl_->tiff->write(next_row_, rows, grey, alpha);
  } else {
    const size_t at = size_t(next_row_) * grid_.width, n = size_t(rows) * grid_.width;
    std::copy_n(grey, n, impl_->grey.begin() + std::ptrdiff_t(at));
    std::copy_n(alpha, n, impl_->alpha.begin() + std::ptrdiff_t(at));
  }
  next_row_ += rows;
}

void MapStripWriter::finish() {
  if (done_ || next_row_ != grid_.height)
    throw std::logic_error("MapStripWriter: finished before every row was written");
  done_ = true;
  if (impl_->tiff) {
    impl_->tiff->finish(options_);
    impl_->tiff.reset();
  } else {
    writePngWorld(path_, grid_, impl_->grey, impl_->alpha);
  }
}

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
