#pragma once
// loadMesh for the apps: progress as progress.hpp says, and the load's warnings
// (LoadStats::warnings) on stderr as "aer: warning: <file>: <text>", one line each, before the
// mesh is returned.
#include <cstdio>
#include <string>
#include <utility>

#include "aer/io.hpp"
#include "progress.hpp"

namespace aer::app {

inline Mesh loadMeshWarning(const std::string& path, LoadStats* stats = nullptr,
                            const LoadOptions& options = {}) {
  LoadStats local;
  Mesh mesh;
  {
    Progress progress;  // "loading <file>: reading (40%)" on a terminal or with --progress
    mesh = loadMesh(path, options, &local, progress.callback("loading " + path));
  }
  for (const std::string& warning : local.warnings)
    std::fprintf(stderr, "aer: warning: %s: %s\n", path.c_str(), warning.c_str());
  if (stats != nullptr) *stats = std::move(local);
  return mesh;
}

}  // namespace aer::app
