// Google Benchmark of the bake (bakeMesh) stage by stage on generated meshes of 20k, 161k, 1M and
// 2M faces, in both styles (the third argument: 1 adaptive, SPEC §8; 0 paper, SPEC §2-4), so that
// the growth of each stage's cost with the mesh's size shows: every stage reports ms and ns per
// face, and BigO fits the whole bake's growth. docs/benchmarks.md has the figures and the targets
// (161k terrain and 140k relief sphere at most 0.25 s on one core, 161k -> 2M at most 1.2x linear,
// peak memory of the 2M bake at most 1 GB: `aer bake` under /usr/bin/time -v, since one process
// running every size cannot tell the 2M bake's peak).
//
// Run (medians of 5; then again with OMP_NUM_THREADS=2):
//   OMP_NUM_THREADS=1 build/bench/aer_bench_bake --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "aer/bake.hpp"
#include "aer/generate.hpp"
#include "aer/mesh.hpp"

namespace {

enum Model : int { kTerrain = 0, kReliefSphere = 1 };

// Generated once per process and kept: the 2M models take a second to make.
const aer::Mesh& model(int kind, uint32_t faces) {
  static std::map<std::pair<int, uint32_t>, aer::Mesh> cache;
  auto it = cache.find({kind, faces});
  if (it == cache.end()) {
    aer::Mesh mesh = kind == kTerrain ? aer::generateTerrain({.faces = faces})
                                      : aer::generateReliefSphere({.faces = faces});
    it = cache.emplace(std::make_pair(kind, faces), std::move(mesh)).first;
  }
  return it->second;
}

// The whole bakeMesh, with each stage of BakeTimings as a counter (mean over the iterations, in
// ms and in ns per face). "other" is what bakeMesh does beyond the five stages: parameter and
// mesh checks, the source hash, summaries, weight parts and the copies into the Bake.
void BM_BakeStages(benchmark::State& state) {
  const int kind = static_cast<int>(state.range(0));
  const aer::Mesh& mesh = model(kind, static_cast<uint32_t>(state.range(1)));
  const double faces = mesh.faceCount();
  const aer::Style style = state.range(2) != 0 ? aer::Style::kAdaptive : aer::Style::kPaper;
  state.SetLabel(std::string(kind == kTerrain ? "terrain" : "relief sphere") + ", " +
                 aer::styleName(style));
  const aer::BakeParams params = aer::defaultBakeParams(style);
  aer::BakeTimings sum;
  for (auto _ : state) {
    aer::BakeTimings t;
    aer::Bake bake = aer::bakeMesh(mesh, params, &t);
    benchmark::DoNotOptimize(bake.shading.data());
    sum.adjacency += t.adjacency;
    sum.geometry += t.geometry;
    sum.hierarchy += t.hierarchy;
    sum.lights += t.lights;
    sum.shading += t.shading;
    sum.total += t.total;
  }
  const double other =
      sum.total - sum.adjacency - sum.geometry - sum.hierarchy - sum.lights - sum.shading;
  const auto stage = [&](const char* name, double seconds) {
    state.counters[std::string(name) + "_ms"] =
        benchmark::Counter(1e3 * seconds, benchmark::Counter::kAvgIterations);
    state.counters[std::string(name) + "_ns/f"] =
        benchmark::Counter(1e9 * seconds / faces, benchmark::Counter::kAvgIterations);
  };
  stage("adjacency", sum.adjacency);
  stage("geometry", sum.geometry);
  stage("hierarchy", sum.hierarchy);
  stage("lights", sum.lights);
  stage("shading", sum.shading);
  stage("other", other);
  stage("total", sum.total);
  state.counters["faces"] = faces;
  state.SetComplexityN(static_cast<int64_t>(faces));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(faces));
}

// The sizes of the brief: 20k, the paper's (161k terrain, 140k relief sphere), 1M and 2M.
// Each style's sizes apart (a style per Complexity fit: BigO fits one curve per registration).
template <int kStyle>
void terrainSizes(benchmark::internal::Benchmark* b) {
  for (int64_t faces : {20000, 161000, 1000000, 2000000}) b->Args({kTerrain, faces, kStyle});
}
template <int kStyle>
void reliefSizes(benchmark::internal::Benchmark* b) {
  for (int64_t faces : {20000, 140000, 1000000, 2000000}) b->Args({kReliefSphere, faces, kStyle});
}
void registerBakes(const char* name, void (*sizes)(benchmark::internal::Benchmark*)) {
  benchmark::RegisterBenchmark(name, BM_BakeStages)
      ->Apply(sizes)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->Complexity(benchmark::oN);
}
const bool kRegistered = [] {
  registerBakes("BM_BakeTerrain", terrainSizes<1>);
  registerBakes("BM_BakeReliefSphere", reliefSizes<1>);
  registerBakes("BM_BakeTerrainPaper", terrainSizes<0>);
  registerBakes("BM_BakeReliefSpherePaper", reliefSizes<0>);
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
