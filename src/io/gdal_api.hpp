#pragma once
// GDAL's C API (Debian's libgdal, 3.6), opened at first use rather than linked: libgdal brings
// about a hundred shared libraries, which cost every aer process 55 ms at start (three times
// aer's own start) although most never read a raster. The prototypes are GDAL's own headers';
// the functions come from dlopen("libgdal.so.32") (or "libgdal.so"). Internal to src/io.
// Errors: gdal() throws aer::Error "GDAL (libgdal) cannot be loaded: <why>" when the library or
// one of its functions is missing; gdalAvailable() only answers.
#include <cpl_error.h>
#include <cpl_vsi.h>
#include <gdal.h>
#include <ogr_srs_api.h>

#include <string>

namespace aer::io {

struct GdalApi {
#define AER_GDAL_FUNCTIONS(X)         \
  X(GDALAllRegister)                  \
  X(GDALIdentifyDriverEx)             \
  X(GDALOpenEx)                       \
  X(GDALClose)                        \
  X(GDALGetDatasetDriver)             \
  X(GDALGetDriverShortName)           \
  X(GDALGetRasterCount)               \
  X(GDALGetRasterXSize)               \
  X(GDALGetRasterYSize)               \
  X(GDALGetGeoTransform)              \
  X(GDALGetProjectionRef)             \
  X(GDALGetSpatialRef)                \
  X(GDALGetRasterBand)                \
  X(GDALGetRasterDataType)            \
  X(GDALGetDataTypeName)              \
  X(GDALDataTypeIsComplex)            \
  X(GDALGetRasterNoDataValue)         \
  X(GDALGetBlockSize)                 \
  X(GDALRasterIO)                     \
  X(OSRGetName)                       \
  X(OSRIsGeographic)                  \
  X(OSRGetLinearUnits)                \
  X(OSRGetAuthorityName)              \
  X(OSRGetAuthorityCode)              \
  X(CPLPushErrorHandler)              \
  X(CPLPopErrorHandler)               \
  X(CPLQuietErrorHandler)             \
  X(CPLErrorReset)                    \
  X(CPLGetLastErrorMsg)               \
  X(CPLGetLastErrorType)              \
  X(GDALGetDriverByName)              \
  X(GDALCreate)                       \
  X(GDALFlushCache)                   \
  X(GDALSetGeoTransform)              \
  X(GDALSetProjection)                \
  X(GDALSetRasterColorInterpretation) \
  X(GDALBuildOverviews)
#define AER_GDAL_MEMBER(name) decltype(&::name) name = nullptr;
  AER_GDAL_FUNCTIONS(AER_GDAL_MEMBER)
#undef AER_GDAL_MEMBER
};

// The loaded API with every driver registered, loaded once (thread-safe); throws as above.
const GdalApi& gdal();
// Whether libgdal could be loaded (loads it when it was not yet).
bool gdalAvailable();

// GDAL's messages are kept from stderr while one of these lives (the reader reports them in its
// own words, from CPLGetLastErrorMsg).
class QuietGdal {
 public:
  explicit QuietGdal(const GdalApi& api) : api_(api) {
    api_.CPLPushErrorHandler(api_.CPLQuietErrorHandler);
    api_.CPLErrorReset();
  }
  ~QuietGdal() { api_.CPLPopErrorHandler(); }
  QuietGdal(const QuietGdal&) = delete;
  QuietGdal& operator=(const QuietGdal&) = delete;
  // GDAL's last message, or `otherwise` when it left none.
  std::string lastMessage(const std::string& otherwise) const {
    const char* m = api_.CPLGetLastErrorMsg();
    return m != nullptr && *m != '\0' ? std::string(m) : otherwise;
  }

 private:
  const GdalApi& api_;
};

}  // namespace aer::io
