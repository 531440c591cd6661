// gdal_api.hpp: libgdal opened at first use.
#include "gdal_api.hpp"

#include <dlfcn.h>

#include <mutex>
#include <string>

#include "aer/error.hpp"

namespace aer::io {

namespace {

struct Loaded {
  GdalApi api;
  std::string error;  // empty when every function was found
};

Loaded load() {
  Loaded out;
  void* lib = nullptr;
  // Debian 12's runtime name first (libgdal32), then the development link.
  for (const char* name : {"libgdal.so.32", "libgdal.so"}) {
    lib = ::dlopen(name, RTLD_NOW | RTLD_LOCAL);
    if (lib != nullptr) break;
  }
  if (lib == nullptr) {
    const char* why = ::dlerror();
    out.error = why != nullptr ? why : "libgdal.so.32 not found";
    return out;
  }
#define AER_GDAL_LOOKUP(name)                                              \
  out.api.name = reinterpret_cast<decltype(&::name)>(::dlsym(lib, #name)); \
  if (out.api.name == nullptr && out.error.empty()) out.error = "no function " #name;
  AER_GDAL_FUNCTIONS(AER_GDAL_LOOKUP)
#undef AER_GDAL_LOOKUP
  // Never dlclose'd: GDAL's drivers stay registered for the process.
  if (out.error.empty()) out.api.GDALAllRegister();
  return out;
}

const Loaded& loaded() {
  static std::once_flag once;
  static Loaded value;
  std::call_once(once, [] { value = load(); });
  return value;
}

}  // namespace

const GdalApi& gdal() {
  const Loaded& l = loaded();
  if (!l.error.empty()) {
    throw Error("GDAL (libgdal) cannot be loaded: " + l.error +
                " (scripts/install-deps.sh installs libgdal-dev)");
  }
  return l.api;
}

bool gdalAvailable() {
  return loaded().error.empty();
}

}  // namespace aer::io
