// aer compare MESH|FILE.aer -o grid.png: the methods side by side at several distances, one
// labelled PNG (the paper's Figs. 8 and 9): rows are methods, columns distances, every cell from
// the same camera path (the orbit of `aer render` at each distance), drawn by the same renderer.
// With --camera A.json,B.json the columns are those saved cameras instead (aer render
// --save-camera, the viewer's F12 camera), labelled by file name. With --styles adaptive,paper
// the aer row comes once per style (SPEC §8: the two styles side by side), each from its own bake
// of the same mesh; the other methods are drawn once.
//
// Layout, in pixels, for R methods, C distances and cells of W x H:
//   width  = G + C (W + G)            G = 4, the gap around and between cells
//   height = T + R (L + H) + G        T = 24, the band of distance labels at the top;
//                                     L = 22, the band above each row with its method's name
// Labels are stb_easy_font's bitmap glyphs (libstb-dev), rasterised on the CPU at twice their
// size, in white or black, whichever stands out on the background colour.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb/stb_easy_font.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include "../common/cli_checks.hpp"
#include "../common/load_mesh.hpp"
#include "../common/output_guard.hpp"
#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/image.hpp"
#include "aer/io.hpp"
#include "aer/render.hpp"
#include "commands.hpp"
#include "method_options.hpp"
#include "report.hpp"

namespace aer::cli {

// This file's own names: the aer binary is built from unity sources (CMakeLists.txt).
namespace compare_cmd {
namespace {

constexpr uint32_t kGap = 4, kHeader = 24, kRowLabel = 22, kTextScale = 2;

struct CompareOptions {
  std::string input;
  std::string output;
  std::string methods = "lambert,aer,exaggerated,radiance-scaling";
  std::string styles;  // empty: the input's (or --style's) only
  std::vector<float> distances{1.5f, 3.0f, 6.0f};
  std::vector<std::string> cameras;  // camera JSON files, instead of the orbit's distances
  std::string size = "384x384";
  float azimuth = 30.0f, elevation = 30.0f, fov = 40.0f;
  ColourOptions colour;  // --albedo, --no-colour (SPEC §11)
  std::string background = "0.08,0.08,0.08";
  uint32_t ssaa = 1;
  BakeCliOptions bake;  // mesh input: --style and the shading's options
  std::string projection = "perspective";
  bool json = false;
  WeightOptions weights;
  std::string up;  // "": the .aer's, else z (report.hpp viewUp)
  MethodOptions method_options;
};

std::string formatNumber(float v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", double(v));
  return buffer;
}

void fillRect(Image& image, int x0, int y0, int x1, int y1, const uint8_t rgb[3]) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, int(image.width));
  y1 = std::min(y1, int(image.height));
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      uint8_t* p = image.rgba.data() + 4 * (size_t(y) * image.width + size_t(x));
      p[0] = rgb[0];
      p[1] = rgb[1];
      p[2] = rgb[2];
      p[3] = 255;
    }
}

// stb_easy_font's glyphs are axis-aligned quads on a 1-pixel grid; each becomes a filled rectangle
// scaled by kTextScale, with (x, y) the text's top left. Clipped to the image.
void drawText(Image& image, int x, int y, const std::string& text, const uint8_t rgb[3]) {
  std::vector<char> chars(text.begin(), text.end());
  chars.push_back('\0');
  std::vector<char> buffer(300 * chars.size() + 1024);
  const int quads =
      stb_easy_font_print(0.0f, 0.0f, chars.data(), nullptr, buffer.data(), int(buffer.size()));
  struct Vertex {
    float x, y, z;
    unsigned char color[4];
  };
  const auto* v = reinterpret_cast<const Vertex*>(buffer.data());
  for (int q = 0; q < quads; ++q) {
    const Vertex* c = v + 4 * q;
    float qx0 = c[0].x, qx1 = c[0].x, qy0 = c[0].y, qy1 = c[0].y;
    for (int k = 1; k < 4; ++k) {
      qx0 = std::min(qx0, c[k].x);
      qx1 = std::max(qx1, c[k].x);
      qy0 = std::min(qy0, c[k].y);
      qy1 = std::max(qy1, c[k].y);
    }
    const int s = int(kTextScale);
    fillRect(image, x + int(std::lround(qx0 * s)), y + int(std::lround(qy0 * s)),
             x + int(std::lround(qx1 * s)), y + int(std::lround(qy1 * s)), rgb);
  }
}

int textWidth(const std::string& text) {
  std::vector<char> chars(text.begin(), text.end());
  chars.push_back('\0');
  return stb_easy_font_width(chars.data()) * int(kTextScale);
}

// Copies `cell` into `grid` with its top left at (x, y).
void blit(Image& grid, const Image& cell, uint32_t x, uint32_t y) {
  for (uint32_t row = 0; row < cell.height; ++row) {
    std::copy_n(cell.rgba.data() + size_t(4) * cell.width * row, size_t(4) * cell.width,
                grid.rgba.data() + 4 * ((size_t(y) + row) * grid.width + x));
  }
}

// The styles of --styles, in order; empty when not given.
std::vector<Style> parseStyleList(const std::string& text) {
  std::vector<Style> styles;
  if (text.empty()) return styles;
  size_t begin = 0;
  while (begin <= text.size()) {
    const size_t end = std::min(text.find(',', begin), text.size());
    const std::string name = text.substr(begin, end - begin);
    const Style style = app::parseOption("--styles", name, parseStyle);
    if (std::find(styles.begin(), styles.end(), style) != styles.end())
      throw Error("--styles: " + name + " is listed twice");
    styles.push_back(style);
    begin = end + 1;
  }
  return styles;
}

// One row of the grid: a method, and for aer under --styles the bake (style) it is drawn from.
struct Row {
  Method method;
  size_t bake = 0;  // index into the run's bakes
  std::string label;
};

void run(const CompareOptions& o) {
  const std::vector<Method> methods = parseMethodList(o.methods);
  const std::vector<Style> styles = parseStyleList(o.styles);
  {
    std::vector<std::string> inputs = o.cameras;
    inputs.push_back(o.input);
    app::checkOutput(o.output, inputs);
  }
  imageFormatFor(o.output);  // before any work: PNG or JPEG
  if (o.distances.empty() && o.cameras.empty()) throw Error("--distances: no distance given");
  RenderParams params;
  params.weights = weightParams(o.weights);
  const glm::vec3 up = bakeUp(o.up);
  parseSizeText(o.size, "--size", params.width, params.height);
  params.ssaa = o.ssaa;
  applyColourOptions(o.colour, params);
  params.background = parseColourList(o.background, "--background");
  applyMethodOptions(o.method_options, params);
  if (uint64_t(params.width) * o.ssaa > 16384 || uint64_t(params.height) * o.ssaa > 16384) {
    throw Error("--ssaa " + std::to_string(o.ssaa) +
                " makes a cell larger than 16384 pixels per side");
  }
  // Columns: the saved cameras, read before any work so that a bad file fails at once, or the
  // orbit.
  struct Column {
    std::string label;
    CameraPose pose;
    bool orbit = true;
    float distance = 0.0f;
    std::string camera_file;
  };
  std::vector<Column> columns;
  for (const std::string& path : o.cameras) {
    columns.push_back(
        {std::filesystem::path(path).stem().string(), loadCameraPose(path), false, 0.0f, path});
  }
  std::vector<Row> row_list;
  for (Method m : methods) {
    if (m == Method::kAer && !styles.empty()) {
      for (size_t i = 0; i < styles.size(); ++i)
        row_list.push_back({m, i, std::string(methodName(m)) + " " + styleName(styles[i])});
    } else {
      row_list.push_back({m, 0, methodName(m)});
    }
  }
  const uint64_t cols = o.cameras.empty() ? o.distances.size() : columns.size(),
                 rows = row_list.size();
  const uint64_t grid_w = kGap + cols * (params.width + kGap);
  const uint64_t grid_h = kHeader + rows * (kRowLabel + params.height) + kGap;
  if (grid_w > 32768 || grid_h > 32768) {
    throw Error(
        "the grid would be " + std::to_string(grid_w) + "x" + std::to_string(grid_h) +
        " pixels (at most 32768 per side): use a smaller --size or fewer methods or distances");
  }

  Stopwatch load_clock;
  const bool from_aer = isAerFile(o.input);
  // bakes[0] is the input's (under --styles: the first style's); the other styles' follow. A
  // .aer input gives its own style, the others are baked from its mesh with their defaults.
  std::vector<Bake> bakes;
  if (styles.empty()) {
    bakes.push_back(loadOrBake(o.input, o.bake, up));
  } else {
    // Every style's parameters first (a bad option fails before any loading), then the input
    // once: a .aer as it is (it refuses bake options), a mesh loaded and checked as loadOrBake
    // does.
    std::vector<BakeParams> style_params;
    for (const Style style : styles) {
      BakeCliOptions options = from_aer ? BakeCliOptions{} : o.bake;
      options.style = styleName(style);
      style_params.push_back(bakeParams(options, up));
    }
    Bake file;
    Mesh mesh;
    if (from_aer) {
      file = loadOrBake(o.input, o.bake, up);
      // The other styles of a bake made about another up: their key light follows the file's.
      if (o.up.empty())
        for (BakeParams& p : style_params) {
          p.up = file.params.up;
          p.key_light = keyLightForUp(file.params.up);
        }
    } else {
      mesh = app::loadMeshWarning(o.input, nullptr, loadOptions(o.bake));
      requireSurface(mesh, o.input);
    }
    for (size_t i = 0; i < styles.size(); ++i) {
      if (from_aer && file.params.style == styles[i])
        bakes.push_back(file);
      else
        bakes.push_back(bakeWithProgress(from_aer ? file.mesh : mesh, style_params[i]));
    }
  }
  const Bake& bake = bakes[0];
  const double load_s = load_clock.seconds();

  auto context = createHeadlessContext();
  Renderer renderer(*context);
  renderer.upload(bake);
  size_t uploaded = 0;

  Image grid;
  grid.width = uint32_t(grid_w);
  grid.height = uint32_t(grid_h);
  grid.rgba.resize(size_t(4) * grid.width * grid.height);
  const uint8_t canvas[3] = {uint8_t(std::lround(255 * params.background.r)),
                             uint8_t(std::lround(255 * params.background.g)),
                             uint8_t(std::lround(255 * params.background.b))};
  fillRect(grid, 0, 0, int(grid.width), int(grid.height), canvas);
  const float luminance =
      0.2126f * params.background.r + 0.7152f * params.background.g + 0.0722f * params.background.b;
  const uint8_t ink_light[3] = {235, 235, 235}, ink_dark[3] = {20, 20, 20};
  const uint8_t* ink = luminance < 0.5f ? ink_light : ink_dark;
  const int text_h = 7 * int(kTextScale);  // stb_easy_font's capitals are 7 units tall

  if (o.cameras.empty()) {
    OrbitParams orbit{
        .azimuth_deg = o.azimuth,
        .elevation_deg = o.elevation,
        .fov_deg = o.fov,
        .up = viewUp(o.up, bake),
        .projection = app::parseOption("--projection", o.projection, parseProjection)};
    for (float d : o.distances) {
      orbit.distance = d;
      columns.push_back(
          {"distance " + formatNumber(d), orbitPose(bake.sphere, orbit), true, d, ""});
    }
  }
  for (uint64_t c = 0; c < cols; ++c) {
    const std::string& label = columns[c].label;
    const int x =
        int(kGap + c * (params.width + kGap)) + (int(params.width) - textWidth(label)) / 2;
    drawText(grid, x, (int(kHeader) - text_h) / 2, label, ink);
  }

  nlohmann::json cells = nlohmann::json::array(), precomputes = nlohmann::json::object();
  for (uint64_t r = 0; r < rows; ++r) {
    params.method = row_list[r].method;
    if (row_list[r].bake != uploaded) {
      uploaded = row_list[r].bake;
      renderer.upload(bakes[uploaded]);
    }
    Progress progress;
    const MethodPrecompute pre =
        prepareMethod(renderer, bakes[uploaded], params.method, params.exaggerated, false,
                      progress.callback("exaggerated shading precompute"));
    if (pre.bytes > 0)
      precomputes[methodName(params.method)] = {{"seconds", pre.seconds}, {"bytes", pre.bytes}};
    const uint32_t row_y = uint32_t(kHeader + r * (kRowLabel + params.height));
    drawText(grid, int(kGap), int(row_y) + (int(kRowLabel) - text_h) / 2, row_list[r].label, ink);
    for (uint64_t c = 0; c < cols; ++c) {
      const Camera camera = makeCamera(columns[c].pose, bake.sphere);
      Stopwatch clock;
      const Image cell = renderer.render(camera, params);
      nlohmann::json view = columns[c].orbit ? nlohmann::json(columns[c].distance)
                                             : nlohmann::json(columns[c].camera_file);
      cells.push_back({{"method", methodName(params.method)},
                       {"style", styleName(bakes[uploaded].params.style)},
                       {columns[c].orbit ? "distance" : "camera", view},
                       {"row", r},
                       {"column", c},
                       {"x", kGap + c * (params.width + kGap)},
                       {"y", row_y + kRowLabel},
                       {"seconds", clock.seconds()}});
      blit(grid, cell, uint32_t(kGap + c * (params.width + kGap)), row_y + kRowLabel);
    }
  }
  writeImage(o.output, grid);

  if (o.json) {
    nlohmann::json j;
    j["output"] = o.output;
    addInputJson(j, o.input, from_aer, bake);
    j["size"] = {grid.width, grid.height};
    j["cell_size"] = {params.width, params.height};
    j["ssaa"] = params.ssaa;
    j["layout"] = {{"gap", kGap}, {"header", kHeader}, {"row_label", kRowLabel}};
    j["methods"] = nlohmann::json::array();
    for (Method m : methods) j["methods"].push_back(methodName(m));
    j["styles"] = nlohmann::json::array();
    for (const Bake& b : bakes) j["styles"].push_back(styleName(b.params.style));
    if (o.cameras.empty()) {
      j["distances"] = o.distances;
      j["camera"] = {
          {"azimuth_deg", o.azimuth}, {"elevation_deg", o.elevation}, {"fov_deg", o.fov}};
    } else {
      j["cameras"] = o.cameras;
    }
    j["weight_scale"] = o.weights.scale;
    j["view_floor"] = o.weights.view_floor;
    j["method_params"] = methodParamsJson(o.method_options);
    j["precompute"] = precomputes;
    j["cells"] = cells;
    j["seconds"] = {{"load", load_s}};
    j["renderer"] = renderer.description();
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s: %ux%u, %zu rows x %zu %s, cells %ux%u\n", o.output.c_str(), grid.width,
                grid.height, size_t(rows), size_t(cols),
                o.cameras.empty() ? "distances" : "cameras", params.width, params.height);
  }
}

}  // namespace
}  // namespace compare_cmd

void registerCompare(CLI::App& app) {
  using namespace compare_cmd;
  static CompareOptions o;
  CLI::App* sub = app.add_subcommand(
      "compare",
      "render methods x distances into one labelled PNG grid (paper Figs. 8, 9; headless OpenGL)");
  sub->add_option("input", o.input, "mesh file (baked on the fly) or .aer file")->required();
  sub->add_option("-o,--output", o.output, "output PNG")->required();
  sub->add_option("--methods", o.methods,
                  "rows, comma separated: lambert, aer, exaggerated, radiance-scaling")
      ->capture_default_str();
  auto* distances = sub->add_option("--distances", o.distances,
                                    "columns: eye to sphere centre, in bounding-sphere radii")
                        ->delimiter(',')
                        ->check(app::positiveNumber())
                        ->capture_default_str();
  sub->add_option("--camera", o.cameras,
                  "columns: camera JSON files {eye, target, up, fov_deg}, comma separated, instead "
                  "of the orbit")
      ->delimiter(',')
      ->excludes(distances);
  sub->add_option("--size", o.size, "WIDTHxHEIGHT of each cell in pixels")->capture_default_str();
  addOrbitOptions(sub, o.azimuth, o.elevation, o.fov);
  addColourOptions(sub, o.colour);
  sub->add_option("--background", o.background, "r,g,b (or one grey) in [0, 1]; also the grid's")
      ->capture_default_str();
  sub->add_option("--ssaa", o.ssaa, "supersampling factor of each cell")
      ->capture_default_str()
      ->check(app::numberIn(1u, 8u));
  addWeightOptions(sub, o.weights);
  addBakeOptions(sub, o.bake, BakeOptionSet::kShading);
  sub->add_option("--styles", o.styles,
                  "the aer row once per style, comma separated: adaptive,paper (each baked from "
                  "the same mesh)")
      ->excludes(o.bake.find("style"));
  addUpOption(sub, o.up);
  addProjectionOption(sub, o.projection);
  addMethodOptions(sub, o.method_options);
  sub->add_flag("--json", o.json, "print the layout, cells, precompute and timings as JSON");
  sub->callback([] { run(o); });
}

}  // namespace aer::cli
