// Google Benchmark of the renderer (SPEC §5, §7 Table 1's frame rate) on the generated terrain at
// the paper's size (161k faces), 1024x1024, the default orbit (azimuth 30, elevation 30, distance
// 2.5 radii). A frame is draw + glFinish (no read-back), as `aer render --json` reports frame_ms.
// Run: build/bench/aer_bench_render [--benchmark_repetitions=5
// --benchmark_report_aggregates_only=true] BM_AerOverLambert alternates the two methods frame by
// frame, so that load from other processes hits both alike; its counters give each method's mean
// frame time and their ratio. BM_AllMethods does the same for all four methods (SPEC §6 baselines
// included; Exaggerated Shading's smoothed normals are computed once when the scene is built) and
// reports medians.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/generate.hpp"
#include "aer/render.hpp"
#include "aer/weights.hpp"

namespace {

struct Scene {
  std::unique_ptr<aer::GlContext> context;
  std::unique_ptr<aer::Renderer> renderer;
  aer::Bake bake;
  aer::Camera camera;
};

Scene& scene() {
  static Scene s = [] {
    Scene out;
    const aer::Mesh mesh = aer::generateTerrain({});
    out.bake = aer::bakeMesh(mesh, aer::BakeParams{});
    out.context = aer::createHeadlessContext();
    out.renderer = std::make_unique<aer::Renderer>(*out.context);
    out.renderer->upload(out.bake);
    aer::prepareMethod(*out.renderer, out.bake, aer::Method::kExaggerated);  // its smoothed normals
    out.camera = aer::makeCamera(aer::orbitPose(out.bake.sphere, {}), out.bake.sphere);
    return out;
  }();
  return s;
}

aer::RenderParams params(aer::Method method) {
  return {.method = method, .width = 1024, .height = 1024};
}

void frame(Scene& s, const aer::RenderParams& p) {
  s.renderer->draw(s.camera, p);
  s.renderer->finish();
}

void BM_Frame(benchmark::State& state, aer::Method method) {
  Scene& s = scene();
  const aer::RenderParams p = params(method);
  frame(s, p);  // warm-up: shader compilation
  for (auto _ : state) frame(s, p);
  state.counters["faces"] = s.bake.mesh.faceCount();
  state.SetLabel(s.renderer->description());
}
BENCHMARK_CAPTURE(BM_Frame, aer, aer::Method::kAer)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Frame, lambert, aer::Method::kLambert)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Frame, exaggerated, aer::Method::kExaggerated)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Frame, radiance_scaling, aer::Method::kRadianceScaling)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// SPEC §7 Table 1's frame-rate row: the four methods in turn, frame by frame (so that load from
// other processes hits all alike); counters give each method's median frame time in ms.
void BM_AllMethods(benchmark::State& state) {
  Scene& s = scene();
  std::vector<double> ms[aer::kMethodCount];
  for (const aer::MethodInfo& m : aer::kMethods) frame(s, params(m.method));  // warm-up
  using clock = std::chrono::steady_clock;
  for (auto _ : state) {
    for (size_t i = 0; i < aer::kMethodCount; ++i) {
      const auto t0 = clock::now();
      frame(s, params(aer::kMethods[i].method));
      ms[i].push_back(1e3 * std::chrono::duration<double>(clock::now() - t0).count());
    }
  }
  for (size_t i = 0; i < aer::kMethodCount; ++i) {
    std::sort(ms[i].begin(), ms[i].end());
    const double median = ms[i].empty() ? 0.0 : ms[i][ms[i].size() / 2];
    state.counters[std::string(aer::kMethods[i].name) + "_ms"] = median;
  }
  state.SetLabel(s.renderer->description());
}
BENCHMARK(BM_AllMethods)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(5.0);

void BM_AerOverLambert(benchmark::State& state) {
  Scene& s = scene();
  const aer::RenderParams pa = params(aer::Method::kAer), pl = params(aer::Method::kLambert);
  frame(s, pa);
  frame(s, pl);
  double aer_s = 0.0, lambert_s = 0.0;
  using clock = std::chrono::steady_clock;
  for (auto _ : state) {
    const auto t0 = clock::now();
    frame(s, pa);
    const auto t1 = clock::now();
    frame(s, pl);
    const auto t2 = clock::now();
    aer_s += std::chrono::duration<double>(t1 - t0).count();
    lambert_s += std::chrono::duration<double>(t2 - t1).count();
  }
  const double n = double(state.iterations());
  state.counters["aer_ms"] = 1e3 * aer_s / n;
  state.counters["lambert_ms"] = 1e3 * lambert_s / n;
  state.counters["ratio"] = aer_s / lambert_s;
}
BENCHMARK(BM_AerOverLambert)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// The per-frame CPU work of SPEC §5: the weights from the bake's base-patch parts.
void BM_FrameWeights(benchmark::State& state) {
  Scene& s = scene();
  for (auto _ : state)
    benchmark::DoNotOptimize(aer::computeFrameWeights(s.bake, s.camera, 1024, 1024));
  state.counters["parts"] = s.bake.weight_parts.partCount();
}
BENCHMARK(BM_FrameWeights)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
