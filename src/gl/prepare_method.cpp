// prepareMethod (render.hpp): the per-method precompute the paper's Table 1 reports beside its
// own bake. Only Exaggerated Shading has one: the smoothed normals, computed from the bake's mesh
// when the method is asked for and never stored in the .aer file.
#include <chrono>

#include "aer/adjacency.hpp"
#include "aer/baselines.hpp"
#include "aer/render.hpp"

namespace aer {

MethodPrecompute prepareMethod(Renderer& renderer, const Bake& bake, Method method,
                               const ExaggeratedParams& params, bool force,
                               const ProgressCallback& progress) {
  MethodPrecompute out;
  if (method != Method::kExaggerated) return out;
  if (renderer.hasSmoothedNormals() && !force) return out;
  const auto start = std::chrono::steady_clock::now();
  const Geometry geometry = computeGeometry(bake.mesh, buildFaceAdjacency(bake.mesh));
  const SmoothedNormals normals = computeSmoothedNormals(bake.mesh, geometry, params, progress);
  renderer.uploadSmoothedNormals(normals);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.bytes = normals.precomputeBytes();
  return out;
}

}  // namespace aer
