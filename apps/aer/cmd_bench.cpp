// aer bench MESH...: the paper's Table 1 (SPEC §7) measured side by side on this machine.
//
// For each model, on one renderer, camera and size:
//   precompute  aer: bakeMesh (adjacency to shading, after loading), median wall clock of
//               --repeats runs; its bytes are the stored enhancement data (K bytes per face of
//               shading, plus per-level exposures and summaries and the weight parts the
//               per-frame weights read), the whole .aer file reported beside them.
//               exaggerated: adjacency, geometry and computeSmoothedNormals (--es-* options,
//               default 10 scales), median of --repeats; bytes SmoothedNormals::precomputeBytes.
//               lambert, radiance-scaling: none (0 s, 0 bytes).
//   frame rate  offscreen draw + glFinish per frame, the clock stopped after glFinish; --warmup
//               untimed frames per method, then --frames rounds that draw every method once each
//               in turn (so that load from other processes falls on all methods alike);
//               fps = 1000 / median frame ms.
// A method the renderer cannot draw is reported unavailable (JSON: "available": false and the
// reason), not an error; without any OpenGL context only the precompute is measured.
// --markdown prints the table with the paper's figures beside ours, matched by file name
// ("terrain" -> the paper's terrain, "relief" or "sphere" -> its relief sphere), and the ratios.
// Progress goes to stderr, only when it is a terminal.
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "../common/cli_checks.hpp"
#include "../common/load_mesh.hpp"
#include "../common/output_guard.hpp"
#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/baselines.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/io.hpp"
#include "aer/render.hpp"
#include "commands.hpp"
#include "method_options.hpp"
#include "report.hpp"

namespace aer::cli {

// This file's own names: the aer binary is built from unity sources (CMakeLists.txt).
namespace bench_cmd {
namespace {

struct BenchOptions {
  std::vector<std::string> inputs;
  uint32_t frames = 300;
  uint32_t warmup = 10;
  uint32_t repeats = 5;
  std::string size = "1024x1024";
  std::vector<std::string> methods = {"lambert", "aer", "exaggerated", "radiance-scaling"};
  float azimuth = 30.0f, elevation = 30.0f, distance = 2.5f, fov = 40.0f;
  std::string json;
  bool markdown = false;
  MethodOptions method_options;  // --es-*, --rs-*: the baselines' parameters (method_options.hpp)
  BakeCliOptions bake;           // mesh inputs: --style and the shading's options
  std::string up;                // "": the .aer's, else z (report.hpp viewUp)
  bool no_colour = false;        // SPEC §11: time the grey frames of a coloured model
};

// SPEC §7 Table 1 (paper machine: Intel Core i7-2600 3.4 GHz, 4 GB). Space in MiB: the paper's
// 0.46 for 161k faces and 0.40 for 140k are 3 bytes per face in units of 2^20 bytes.
struct PaperRow {
  const char* name;
  uint32_t faces;
  double aer_s, es_s, aer_mib, es_mib, aer_fps, es_fps, rs_fps;
};
constexpr PaperRow kPaperTerrain{"terrain", 161000, 2.5, 6.2, 0.46, 5.85, 163.9, 78.6, 161.2};
constexpr PaperRow kPaperRelief{"relief sphere", 140000, 7.7,  10.4, 0.40, 5.06,
                                181.8,           106.8,  180.2};

const PaperRow* paperRowFor(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (lower.find("terrain") != std::string::npos) return &kPaperTerrain;
  if (lower.find("relief") != std::string::npos || lower.find("sphere") != std::string::npos)
    return &kPaperRelief;
  return nullptr;
}

double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) {
        size_t b = line.find_first_not_of(" \t", colon + 1);
        return b == std::string::npos ? std::string() : line.substr(b);
      }
    }
  }
  return "unknown";
}

struct MethodResult {
  Method method = Method::kLambert;
  bool available = true;
  std::string error;
  double precompute_s = 0.0, precompute_cpu_s = 0.0;
  std::vector<double> precompute_runs_s;
  uint64_t precompute_bytes = 0;
  std::vector<double> frame_ms;  // timed frames
  double medianMs() const { return median(frame_ms); }
  double fps() const {
    const double ms = medianMs();
    return ms > 0.0 ? 1e3 / ms : 0.0;
  }
};

struct ModelResult {
  std::string path, name;
  uint32_t faces = 0, vertices = 0, levels = 0;
  double load_s = 0.0;
  EnhancementBytes aer_bytes;  // bake.hpp enhancementBytes
  uint64_t aer_file_bytes = 0;
  BakeTimings aer_stages;  // of the median run
  std::vector<MethodResult> methods;
  const PaperRow* paper = nullptr;

  const MethodResult* find(Method m) const {
    for (const MethodResult& r : methods)
      if (r.method == m) return &r;
    return nullptr;
  }
};

double frameRate(const ModelResult& m, Method method) {
  const MethodResult* r = m.find(method);
  return r != nullptr && r->available && !r->frame_ms.empty() ? r->fps() : 0.0;
}

// --repeats runs of a precompute: median wall clock and the CPU time of that same run.
template <typename F>
void timeRuns(MethodResult& r, uint32_t repeats, Progress& progress, const std::string& label,
              F&& run) {
  std::vector<std::pair<double, double>> runs;  // wall, cpu
  for (uint32_t i = 0; i < repeats; ++i) {
    progress.show(label + " " + std::to_string(i + 1) + "/" + std::to_string(repeats));
    const double cpu0 = processCpuSeconds();
    Stopwatch clock;
    run(i);
    runs.push_back({clock.seconds(), processCpuSeconds() - cpu0});
    r.precompute_runs_s.push_back(runs.back().first);
  }
  std::vector<std::pair<double, double>> sorted = runs;
  std::sort(sorted.begin(), sorted.end());
  r.precompute_s = median(r.precompute_runs_s);
  r.precompute_cpu_s = sorted[sorted.size() / 2].second;
}

ModelResult benchModel(const std::string& path, const BenchOptions& o,
                       const std::vector<Method>& methods, GlContext* context,
                       const std::string& context_error, uint32_t width, uint32_t height,
                       Progress& progress) {
  ModelResult m;
  m.path = path;
  m.name = std::filesystem::path(path).stem().string();
  m.paper = paperRowFor(m.name);
  const std::string tag = "[" + m.name + "]";

  // Input: a mesh, or a .aer file whose mesh is re-baked with its own parameters.
  progress.show(tag + " loading");
  Stopwatch load_clock;
  Mesh mesh;
  BakeParams params;
  if (isAerFile(path)) {
    refuseBakeOptions(o.bake, path);
    Bake stored = readAer(path);
    mesh = std::move(stored.mesh);
    params = stored.params;
  } else {
    params = bakeParams(o.bake, bakeUp(o.up));
    mesh = app::loadMeshWarning(path, nullptr, loadOptions(o.bake));
  }
  requireSurface(mesh, path);
  m.load_s = load_clock.seconds();
  m.faces = mesh.faceCount();
  m.vertices = mesh.vertexCount();

  auto want = [&](Method x) {
    return std::find(methods.begin(), methods.end(), x) != methods.end();
  };
  for (const MethodInfo& x : kMethods)
    if (want(x.method)) m.methods.push_back(MethodResult{.method = x.method});
  auto result = [&](Method x) -> MethodResult* {
    for (MethodResult& r : m.methods)
      if (r.method == x) return &r;
    return nullptr;
  };

  // aer's precompute: always run (the renderer draws every method from the bake's mesh).
  Bake bake;
  MethodResult aer_scratch{.method = Method::kAer};
  MethodResult& aer = result(Method::kAer) != nullptr ? *result(Method::kAer) : aer_scratch;
  std::vector<BakeTimings> stage_runs;
  timeRuns(aer, o.repeats, progress, tag + " aer bake", [&](uint32_t) {
    BakeTimings t;
    bake = bakeMesh(mesh, params, &t);
    stage_runs.push_back(t);
  });
  {
    std::vector<std::pair<double, size_t>> order;
    for (size_t i = 0; i < stage_runs.size(); ++i) order.push_back({aer.precompute_runs_s[i], i});
    std::sort(order.begin(), order.end());
    m.aer_stages = stage_runs[order[order.size() / 2].second];
  }
  m.levels = bake.levelCount();
  m.aer_bytes = enhancementBytes(bake);
  aer.precompute_bytes = m.aer_bytes.shading + m.aer_bytes.summaries;
  m.aer_file_bytes = serializeAer(bake).size();

  // Exaggerated Shading's precompute, on the bake's mesh (what the renderer draws).
  SmoothedNormals normals;
  if (MethodResult* es = result(Method::kExaggerated)) {
    timeRuns(*es, o.repeats, progress, tag + " exaggerated precompute", [&](uint32_t) {
      const Geometry geometry = computeGeometry(bake.mesh, buildFaceAdjacency(bake.mesh));
      normals = computeSmoothedNormals(bake.mesh, geometry, o.method_options.exaggerated);
    });
    es->precompute_bytes = normals.precomputeBytes();
  }

  // Frame rates.
  if (context == nullptr) {
    for (MethodResult& r : m.methods) {
      r.available = false;
      r.error = "no OpenGL context: " + context_error;
    }
    return m;
  }
  progress.show(tag + " uploading");
  Renderer renderer(*context);
  renderer.upload(bake);
  OrbitParams orbit{.azimuth_deg = o.azimuth,
                    .elevation_deg = o.elevation,
                    .distance = o.distance,
                    .fov_deg = o.fov,
                    .up = viewUp(o.up, bake)};
  const Camera camera = makeCamera(orbitPose(bake.sphere, orbit), bake.sphere);
  std::vector<RenderParams> render_params;
  std::vector<MethodResult*> drawn;
  for (MethodResult& r : m.methods) {
    RenderParams p;
    applyMethodOptions(o.method_options, p);
    p.colour = !o.no_colour;
    p.method = r.method;
    p.width = width;
    p.height = height;
    try {
      if (r.method == Method::kExaggerated) renderer.uploadSmoothedNormals(normals);
      for (uint32_t i = 0; i < o.warmup; ++i) {  // compilation, residency
        renderer.draw(camera, p);
        renderer.finish();
      }
      render_params.push_back(p);
      drawn.push_back(&r);
    } catch (const Error& e) {
      r.available = false;
      r.error = e.what();
    }
  }
  for (uint32_t f = 0; f < o.frames; ++f) {
    if (f % 10 == 0)
      progress.show(tag + " frames " + std::to_string(f) + "/" + std::to_string(o.frames));
    for (size_t i = 0; i < drawn.size(); ++i) {
      Stopwatch clock;
      renderer.draw(camera, render_params[i]);
      renderer.finish();
      drawn[i]->frame_ms.push_back(1e3 * clock.seconds());
    }
  }
  return m;
}

//--- output ---------------------------------------------------------------------------------------

constexpr double kMiB = 1024.0 * 1024.0;

nlohmann::json methodJson(const MethodResult& r) {
  nlohmann::json j;
  j["available"] = r.available;
  if (!r.available) j["error"] = r.error;
  j["precompute_s"] = r.precompute_s;
  j["precompute_cpu_s"] = r.precompute_cpu_s;
  j["precompute_runs_s"] = r.precompute_runs_s;
  j["precompute_bytes"] = r.precompute_bytes;
  if (r.available && !r.frame_ms.empty()) {
    std::vector<double> ms = r.frame_ms;
    std::sort(ms.begin(), ms.end());
    double sum = 0.0;
    for (double x : ms) sum += x;
    j["fps"] = r.fps();
    j["frame_ms"] = {
        {"median", r.medianMs()}, {"mean", sum / double(ms.size())},
        {"min", ms.front()},      {"p90", ms[std::min(ms.size() - 1, ms.size() * 9 / 10)]},
        {"max", ms.back()},       {"frames", ms.size()}};
  } else {
    j["fps"] = nullptr;
  }
  return j;
}

struct Ratios {
  double time = 0, space = 0, fps_lambert = 0, fps_es = 0, fps_rs = 0;  // 0: not measured
  // The frame-rate ratios paired by round: the median over rounds of (other's frame ms / aer's
  // frame ms) in the same round. Frames of one round are drawn back to back, so load from other
  // processes, which drifts over seconds, mostly cancels; steadier than the ratio of medians.
  double paired_lambert = 0, paired_es = 0, paired_rs = 0;
};
// fps(a) / fps(b) from frames drawn in the same rounds; 0 when either is missing.
double pairedFpsRatio(const ModelResult& m, Method a, Method b) {
  const MethodResult* ra = m.find(a);
  const MethodResult* rb = m.find(b);
  if (ra == nullptr || rb == nullptr || !ra->available || !rb->available) return 0.0;
  if (ra->frame_ms.empty() || ra->frame_ms.size() != rb->frame_ms.size()) return 0.0;
  std::vector<double> q;
  for (size_t i = 0; i < ra->frame_ms.size(); ++i)
    if (ra->frame_ms[i] > 0.0) q.push_back(rb->frame_ms[i] / ra->frame_ms[i]);
  return median(q);
}
Ratios oursRatios(const ModelResult& m) {
  Ratios r;
  const MethodResult* aer = m.find(Method::kAer);
  const MethodResult* es = m.find(Method::kExaggerated);
  const auto div = [](double a, double b) { return a > 0.0 && b > 0.0 ? a / b : 0.0; };
  if (aer != nullptr && es != nullptr) {
    r.time = div(aer->precompute_s, es->precompute_s);
    r.space = div(double(aer->precompute_bytes), double(es->precompute_bytes));
  }
  const double fa = frameRate(m, Method::kAer);
  r.fps_lambert = div(fa, frameRate(m, Method::kLambert));
  r.fps_es = div(fa, frameRate(m, Method::kExaggerated));
  r.fps_rs = div(fa, frameRate(m, Method::kRadianceScaling));
  r.paired_lambert = pairedFpsRatio(m, Method::kAer, Method::kLambert);
  r.paired_es = pairedFpsRatio(m, Method::kAer, Method::kExaggerated);
  r.paired_rs = pairedFpsRatio(m, Method::kAer, Method::kRadianceScaling);
  return r;
}
Ratios paperRatios(const PaperRow& p) {
  Ratios r;
  r.time = p.aer_s / p.es_s;
  r.space = p.aer_mib / p.es_mib;
  r.fps_es = p.aer_fps / p.es_fps;
  r.fps_rs = p.aer_fps / p.rs_fps;
  return r;
}

nlohmann::json modelJson(const ModelResult& m) {
  nlohmann::json j;
  j["name"] = m.name;
  j["path"] = m.path;
  j["faces"] = m.faces;
  j["vertices"] = m.vertices;
  j["levels"] = m.levels;
  j["load_s"] = m.load_s;
  nlohmann::json methods = nlohmann::json::object();
  for (const MethodResult& r : m.methods) methods[methodName(r.method)] = methodJson(r);
  if (methods.contains("aer")) {
    methods["aer"]["shading_bytes"] = m.aer_bytes.shading;
    methods["aer"]["summary_bytes"] = m.aer_bytes.summaries;
    methods["aer"]["file_bytes"] = m.aer_file_bytes;
    methods["aer"]["stages_s"] = {
        {"adjacency", m.aer_stages.adjacency}, {"geometry", m.aer_stages.geometry},
        {"hierarchy", m.aer_stages.hierarchy}, {"lights", m.aer_stages.lights},
        {"shading", m.aer_stages.shading},     {"total", m.aer_stages.total}};
  }
  j["methods"] = methods;
  const Ratios r = oursRatios(m);
  const auto val = [](double x) -> nlohmann::json {
    return x > 0.0 ? nlohmann::json(x) : nlohmann::json(nullptr);
  };
  j["ratios"] = {{"precompute_s_aer_over_exaggerated", val(r.time)},
                 {"precompute_bytes_aer_over_exaggerated", val(r.space)},
                 {"fps_aer_over_lambert", val(r.fps_lambert)},
                 {"fps_aer_over_exaggerated", val(r.fps_es)},
                 {"fps_aer_over_radiance_scaling", val(r.fps_rs)},
                 {"paired_fps_aer_over_lambert", val(r.paired_lambert)},
                 {"paired_fps_aer_over_exaggerated", val(r.paired_es)},
                 {"paired_fps_aer_over_radiance_scaling", val(r.paired_rs)}};
  if (m.paper != nullptr) {
    const PaperRow& p = *m.paper;
    j["paper"] = {
        {"model", p.name},
        {"faces", p.faces},
        {"aer", {{"precompute_s", p.aer_s}, {"precompute_mib", p.aer_mib}, {"fps", p.aer_fps}}},
        {"exaggerated",
         {{"precompute_s", p.es_s}, {"precompute_mib", p.es_mib}, {"fps", p.es_fps}}},
        {"radiance-scaling", {{"fps", p.rs_fps}}}};
  }
  return j;
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}
std::string orDash(bool have, const std::string& text) {
  return have ? text : "–";
}

std::string fpsCell(const ModelResult& m, Method method) {
  const MethodResult* r = m.find(method);
  if (r == nullptr) return "–";
  if (!r->available) return "n/a";
  return fmt("%.1f", r->fps());
}
std::string precomputeTimeCell(const ModelResult& m, Method method) {
  const MethodResult* r = m.find(method);
  return r != nullptr && r->precompute_runs_s.size() > 0 ? fmt("%.3f", r->precompute_s) : "–";
}
std::string ratioCell(double x, const char* format = "%.2f") {
  return x > 0.0 ? fmt(format, x) : "–";
}

void printMarkdown(const std::vector<ModelResult>& models, const nlohmann::json& machine,
                   const nlohmann::json& settings) {
  std::printf("Machine: %s, %s logical CPUs, %d OpenMP threads; renderer: %s.\n",
              machine["cpu"].get<std::string>().c_str(),
              std::to_string(machine["logical_cpus"].get<unsigned>()).c_str(),
              machine["omp_threads"].get<int>(), machine["renderer"].get<std::string>().c_str());
  std::printf(
      "Frames: %ux%u, %u timed per method after %u warm-up, median; precompute: median of %u.\n",
      settings["size"][0].get<unsigned>(), settings["size"][1].get<unsigned>(),
      settings["frames"].get<unsigned>(), settings["warmup"].get<unsigned>(),
      settings["repeats"].get<unsigned>());
  std::printf("Paper (SPEC §7): Intel Core i7-2600 3.4 GHz; space in MiB (2^20 bytes).\n\n");
  for (const ModelResult& m : models) {
    const PaperRow* p = m.paper;
    const MethodResult* aer = m.find(Method::kAer);
    const MethodResult* es = m.find(Method::kExaggerated);
    std::printf("### %s (%u faces, %u vertices)%s\n\n", m.name.c_str(), m.faces, m.vertices,
                p != nullptr ? (std::string(" — paper: ") + p->name + ", " +
                                std::to_string(p->faces / 1000) + "k faces")
                                   .c_str()
                             : "");
    std::printf("| | aer | ES | RS | lambert | paper: aer | paper: ES | paper: RS |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    std::printf("| precompute time (s) | %s | %s | – | – | %s | %s | – |\n",
                precomputeTimeCell(m, Method::kAer).c_str(),
                precomputeTimeCell(m, Method::kExaggerated).c_str(),
                orDash(p, p ? fmt("%.1f", p->aer_s) : "").c_str(),
                orDash(p, p ? fmt("%.1f", p->es_s) : "").c_str());
    std::printf("| precompute CPU time (s) | %s | %s | – | – | | | |\n",
                orDash(aer, aer ? fmt("%.3f", aer->precompute_cpu_s) : "").c_str(),
                orDash(es, es ? fmt("%.3f", es->precompute_cpu_s) : "").c_str());
    std::printf("| precompute space (MiB) | %s | %s | – | – | %s | %s | – |\n",
                orDash(aer, aer ? fmt("%.2f", aer->precompute_bytes / kMiB) + " (shading " +
                                      fmt("%.2f", m.aer_bytes.shading / kMiB) + ")"
                                : "")
                    .c_str(),
                orDash(es, es ? fmt("%.2f", es->precompute_bytes / kMiB) : "").c_str(),
                orDash(p, p ? fmt("%.2f", p->aer_mib) : "").c_str(),
                orDash(p, p ? fmt("%.2f", p->es_mib) : "").c_str());
    std::printf("| frame rate (fps) | %s | %s | %s | %s | %s | %s | %s |\n\n",
                fpsCell(m, Method::kAer).c_str(), fpsCell(m, Method::kExaggerated).c_str(),
                fpsCell(m, Method::kRadianceScaling).c_str(), fpsCell(m, Method::kLambert).c_str(),
                orDash(p, p ? fmt("%.1f", p->aer_fps) : "").c_str(),
                orDash(p, p ? fmt("%.1f", p->es_fps) : "").c_str(),
                orDash(p, p ? fmt("%.1f", p->rs_fps) : "").c_str());
    std::printf("aer's .aer file: %.2f MiB (mesh, vertex normals and the data above).\n\n",
                m.aer_file_bytes / kMiB);
  }
  // Ratios: one row per quantity, two columns (ours, paper) per model.
  std::printf(
      "### Ratios\n\nFrame rates: ratio of the median fps, and (paired) the median over rounds of "
      "the\n"
      "frame-time ratio within a round.\n\n| ratio |");
  for (const ModelResult& m : models) std::printf(" %s: ours | paper |", m.name.c_str());
  std::printf("\n|---|");
  for (size_t i = 0; i < models.size(); ++i) std::printf("---|---|");
  std::printf("\n");
  struct Row {
    const char* label;
    double Ratios::*field;
    const char* format;
    double Ratios::*paired = nullptr;  // shown beside it for ours
  };
  const Row rows[] = {
      {"precompute time aer / ES", &Ratios::time, "%.3f"},
      {"precompute space aer / ES", &Ratios::space, "%.3f"},
      {"frame rate aer / lambert", &Ratios::fps_lambert, "%.2f", &Ratios::paired_lambert},
      {"frame rate aer / ES", &Ratios::fps_es, "%.2f", &Ratios::paired_es},
      {"frame rate aer / RS", &Ratios::fps_rs, "%.2f", &Ratios::paired_rs}};
  for (const Row& row : rows) {
    std::printf("| %s |", row.label);
    for (const ModelResult& m : models) {
      const Ratios o = oursRatios(m);
      const Ratios p = m.paper != nullptr ? paperRatios(*m.paper) : Ratios{};
      std::string ours = ratioCell(o.*row.field, row.format);
      if (row.paired != nullptr && o.*row.paired > 0.0)
        ours += " (paired " + ratioCell(o.*row.paired, row.format) + ")";
      std::printf(" %s | %s |", ours.c_str(), ratioCell(p.*row.field, row.format).c_str());
    }
    std::printf("\n");
  }
}

void printText(const std::vector<ModelResult>& models, const nlohmann::json& machine) {
  std::printf("%s, %d OpenMP threads; %s\n", machine["cpu"].get<std::string>().c_str(),
              machine["omp_threads"].get<int>(), machine["renderer"].get<std::string>().c_str());
  for (const ModelResult& m : models) {
    std::printf("%s: %u faces, %u vertices\n", m.path.c_str(), m.faces, m.vertices);
    std::printf("  %-17s %13s %15s %9s %10s\n", "method", "precompute s", "precompute MiB", "fps",
                "frame ms");
    for (const MethodResult& r : m.methods) {
      const bool pre = !r.precompute_runs_s.empty();
      std::printf("  %-17s %13s %15s", methodName(r.method),
                  pre ? fmt("%.3f", r.precompute_s).c_str() : "-",
                  pre ? fmt("%.3f", r.precompute_bytes / kMiB).c_str() : "-");
      if (!r.available)
        std::printf("  unavailable: %s\n", r.error.c_str());
      else if (r.frame_ms.empty())
        std::printf(" %9s %10s\n", "-", "-");
      else
        std::printf(" %9.1f %10.2f\n", r.fps(), r.medianMs());
    }
    std::printf("  aer data: %" PRIu64 " bytes shading + %" PRIu64
                " bytes summaries; .aer file %" PRIu64 " bytes\n",
                m.aer_bytes.shading, m.aer_bytes.summaries, m.aer_file_bytes);
  }
}

void run(const BenchOptions& o) {
  uint32_t width = 0, height = 0;
  parseSizeText(o.size, "--size", width, height);
  if (o.frames == 0) throw Error("--frames must be at least 1");
  if (o.repeats == 0) throw Error("--repeats must be at least 1");
  std::vector<Method> methods;
  for (const std::string& name : o.methods) {
    const Method m = parseMethod(name);
    if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
  }
  for (const std::string& path : o.inputs)
    if (!std::filesystem::exists(path)) throw Error(path + ": no such file");
  app::checkOutput(o.json, o.inputs);  // fail before minutes of measuring, not after

  Progress progress;
  std::unique_ptr<GlContext> context;
  std::string context_error;
  try {
    context = createHeadlessContext();
  } catch (const Error& e) {
    context_error = e.what();
    std::fprintf(stderr, "aer: warning: no OpenGL context, frame rates not measured: %s\n",
                 e.what());
  }
  std::string renderer_description = "none";
  if (context) renderer_description = Renderer(*context).description();

  std::vector<ModelResult> models;
  for (const std::string& path : o.inputs)
    models.push_back(
        benchModel(path, o, methods, context.get(), context_error, width, height, progress));
  progress.clear();

  nlohmann::json machine = {{"cpu", cpuModel()},
                            {"logical_cpus", std::thread::hardware_concurrency()},
                            {"omp_threads", omp_get_max_threads()},
                            {"renderer", renderer_description},
                            {"context", context ? context->description() : context_error}};
  nlohmann::json settings = {{"frames", o.frames},
                             {"warmup", o.warmup},
                             {"repeats", o.repeats},
                             {"size", {width, height}},
                             {"camera",
                              {{"azimuth_deg", o.azimuth},
                               {"elevation_deg", o.elevation},
                               {"distance", o.distance},
                               {"fov_deg", o.fov}}},
                             {"methods", o.methods},
                             {"method_params", methodParamsJson(o.method_options)}};
  if (!o.json.empty()) {
    nlohmann::json j;
    j["machine"] = machine;
    j["settings"] = settings;
    j["models"] = nlohmann::json::array();
    for (const ModelResult& m : models) j["models"].push_back(modelJson(m));
    const std::string text = j.dump(2) + "\n";
    writeFileAtomic(o.json, text.data(), text.size());
  }
  if (o.markdown)
    printMarkdown(models, machine, settings);
  else
    printText(models, machine);
}

}  // namespace
}  // namespace bench_cmd

void registerBench(CLI::App& app) {
  using namespace bench_cmd;
  static BenchOptions o;
  CLI::App* sub = app.add_subcommand(
      "bench", "the paper's Table 1: precompute time and space, frame rate of every method");
  sub->add_option("inputs", o.inputs, "mesh files (or .aer files, re-baked from their mesh)")
      ->required();
  sub->add_option("--frames", o.frames, "timed frames per method (median)")->capture_default_str();
  sub->add_option("--warmup", o.warmup,
                  "untimed frames per method first, at least 1 (the first compiles the shaders)")
      ->capture_default_str()
      ->check(app::numberIn(1u, 1000000u));
  sub->add_option("--repeats", o.repeats, "precompute runs per method (median)")
      ->capture_default_str();
  sub->add_option("--size", o.size, "WIDTHxHEIGHT in pixels")->capture_default_str();
  sub->add_option("--methods", o.methods, "methods to measure")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_option("--azimuth", o.azimuth, "camera orbit, degrees (as aer render)")
      ->capture_default_str();
  sub->add_option("--elevation", o.elevation, "camera orbit, degrees")->capture_default_str();
  sub->add_option("--distance", o.distance, "eye to sphere centre, radii")
      ->capture_default_str()
      ->check(app::positiveNumber());
  sub->add_option("--fov", o.fov, "vertical field of view, degrees")
      ->capture_default_str()
      ->check(app::numberIn(1.0f, 179.0f));
  addBakeOptions(sub, o.bake, BakeOptionSet::kShading);
  addUpOption(sub, o.up);
  sub->add_flag("--no-colour", o.no_colour,
                "time every method without the model's colours and textures (grey)");
  sub->add_option("--json", o.json, "write the results as JSON to this file");
  sub->add_flag("--markdown", o.markdown,
                "print the table with the paper's figures and the ratios (Markdown)");
  addMethodOptions(sub, o.method_options);
  sub->callback([] { run(o); });
}

}  // namespace aer::cli
