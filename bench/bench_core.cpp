// Google Benchmark of the core stages on the generated models. Run: build/bench/aer_bench_core
// (add --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/baselines.hpp"
#include "aer/generate.hpp"
#include "aer/hierarchy.hpp"
#include "aer/io.hpp"
#include "aer/mesh.hpp"

namespace {

// Generated meshes, written once per process to a temporary PLY so loading is measured on a
// real file.
const std::string& terrainPly(uint32_t faces) {
  static std::map<uint32_t, std::string> paths;
  auto it = paths.find(faces);
  if (it != paths.end()) return it->second;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("aer-bench-terrain-" + std::to_string(faces) + ".ply"))
                               .string();
  aer::writePly(path, aer::generateTerrain({.faces = faces}));
  return paths[faces] = path;
}

void BM_LoadAndAdjacency(benchmark::State& state) {
  const std::string& path = terrainPly(static_cast<uint32_t>(state.range(0)));
  for (auto _ : state) {
    aer::Mesh mesh = aer::loadMesh(path);
    aer::FaceAdjacency adj = aer::buildFaceAdjacency(mesh);
    benchmark::DoNotOptimize(adj.data.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_LoadAndAdjacency)->Arg(161000)->Unit(benchmark::kMillisecond);

void BM_Load(benchmark::State& state) {
  const std::string& path = terrainPly(static_cast<uint32_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(aer::loadMesh(path).indices.data());
}
BENCHMARK(BM_Load)->Arg(161000)->Unit(benchmark::kMillisecond);

void BM_Adjacency(benchmark::State& state) {
  const aer::Mesh mesh = aer::generateTerrain({.faces = static_cast<uint32_t>(state.range(0))});
  for (auto _ : state) benchmark::DoNotOptimize(aer::buildFaceAdjacency(mesh).data.data());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Adjacency)->Arg(161000)->Arg(2000000)->Unit(benchmark::kMillisecond);

// SPEC §2: hierarchy + smooth regions (buildHierarchy calls buildSmoothRegions), one core.
void BM_Hierarchy(benchmark::State& state) {
  const aer::Mesh mesh = aer::generateTerrain({.faces = static_cast<uint32_t>(state.range(0))});
  const aer::FaceAdjacency adjacency = aer::buildFaceAdjacency(mesh);
  const aer::Geometry geometry = aer::computeGeometry(mesh, adjacency);
  for (auto _ : state)
    benchmark::DoNotOptimize(aer::buildHierarchy(mesh, geometry, adjacency, {}).levels.data());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Hierarchy)->Arg(161000)->Arg(2000000)->Unit(benchmark::kMillisecond);

void BM_HierarchyReliefSphere(benchmark::State& state) {
  const aer::Mesh mesh =
      aer::generateReliefSphere({.faces = static_cast<uint32_t>(state.range(0))});
  const aer::FaceAdjacency adjacency = aer::buildFaceAdjacency(mesh);
  const aer::Geometry geometry = aer::computeGeometry(mesh, adjacency);
  for (auto _ : state)
    benchmark::DoNotOptimize(aer::buildHierarchy(mesh, geometry, adjacency, {}).levels.data());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_HierarchyReliefSphere)->Arg(140000)->Unit(benchmark::kMillisecond);

void BM_SmoothRegions(benchmark::State& state) {
  const aer::Mesh mesh = aer::generateTerrain({.faces = static_cast<uint32_t>(state.range(0))});
  const aer::FaceAdjacency adjacency = aer::buildFaceAdjacency(mesh);
  const aer::Geometry geometry = aer::computeGeometry(mesh, adjacency);
  for (auto _ : state)
    benchmark::DoNotOptimize(
        aer::buildSmoothRegions(geometry, adjacency, 10.0f).face_region.data());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_SmoothRegions)->Arg(161000)->Arg(2000000)->Unit(benchmark::kMillisecond);

// The whole bake after loading (adjacency, geometry, hierarchy, lights, shading, summaries) on the
// paper's two models: range 0 the terrain (161k faces), 1 the relief sphere (140k). Target: at
// most 0.25 s each on one core (run with OMP_NUM_THREADS=1).
void BM_Bake(benchmark::State& state) {
  const aer::Mesh mesh = state.range(0) == 0 ? aer::generateTerrain({.faces = 161000})
                                             : aer::generateReliefSphere({.faces = 140000});
  state.SetLabel(state.range(0) == 0 ? "terrain" : "relief sphere");
  aer::BakeTimings t;
  for (auto _ : state)
    benchmark::DoNotOptimize(aer::bakeMesh(mesh, aer::BakeParams{}, &t).shading.data());
  state.counters["hierarchy_ms"] = 1e3 * t.hierarchy;
  state.counters["shading_ms"] = 1e3 * t.shading;
  state.SetItemsProcessed(state.iterations() * mesh.faceCount());
}
BENCHMARK(BM_Bake)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// SPEC §4 alone, the smooth-region sum exact (range 1) or as bakeMesh evaluates it (range 0).
void BM_BakeShading(benchmark::State& state) {
  const aer::Mesh mesh = aer::generateTerrain({.faces = 161000});
  const aer::FaceAdjacency adjacency = aer::buildFaceAdjacency(mesh);
  const aer::Geometry geometry = aer::computeGeometry(mesh, adjacency);
  const aer::BakeParams params;
  const aer::Hierarchy hierarchy = aer::buildHierarchy(mesh, geometry, adjacency, params.hierarchy);
  const aer::Lights lights = aer::computeLights(mesh, hierarchy, params);
  aer::ShadingOptions options;
  options.sum = state.range(0) == 1 ? aer::SmoothSum::kExact : aer::SmoothSum::kAuto;
  state.SetLabel(state.range(0) == 1 ? "terrain, exact sum" : "terrain, auto");
  for (auto _ : state)
    benchmark::DoNotOptimize(aer::bakeShading(mesh, geometry, hierarchy, lights, options).data());
}
BENCHMARK(BM_BakeShading)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// SPEC §6 Exaggerated Shading's precompute (10 smoothed normal fields, ExaggeratedParams
// defaults) on the paper's two models; geometry is computed outside the timing. Paper Table 1:
// 6.2 s (terrain) and 10.4 s (relief sphere) on an i7-2600, 5.85 / 5.06 MB.
void BM_ExaggeratedPrecompute(benchmark::State& state) {
  const aer::Mesh mesh = state.range(0) == 0 ? aer::generateTerrain({.faces = 161000})
                                             : aer::generateReliefSphere({.faces = 140000});
  state.SetLabel(state.range(0) == 0 ? "terrain" : "relief sphere");
  const aer::Geometry geometry = aer::computeGeometry(mesh, aer::buildFaceAdjacency(mesh));
  aer::SmoothedNormals normals;
  for (auto _ : state) {
    normals = aer::computeSmoothedNormals(mesh, geometry, aer::ExaggeratedParams{});
    benchmark::DoNotOptimize(normals.normals.data());
  }
  state.counters["MB"] = static_cast<double>(normals.precomputeBytes()) / 1e6;
  state.counters["evals_per_vertex"] =
      static_cast<double>(normals.kernel_evaluations) / mesh.vertexCount();
  state.SetItemsProcessed(state.iterations() * mesh.vertexCount());
}
BENCHMARK(BM_ExaggeratedPrecompute)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
