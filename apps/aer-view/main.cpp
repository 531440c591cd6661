// aer-view MESH|FILE.aer: the interactive viewer (viewer.hpp). Scripted use:
//   aer-view MESH --screenshot out.png [--frames N] [--camera cam.json] [--size WxH]
#include <cmath>
#include <cstdio>
#include <string>

#include "../common/app_main.hpp"
#include "../common/cli_checks.hpp"
#include "../common/option_text.hpp"
#include "../common/output_guard.hpp"
#include "../common/progress.hpp"
#include "../common/size_text.hpp"
#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/image.hpp"
#include "aer/version.hpp"
#include "viewer.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "aer-view: look at a mesh with adaptive enhancement rendering (Wang et al. 2013).\n"
      "A mesh is baked on a background thread; a .aer file is shown as it is.\n"
      "Left drag orbits, middle or shift+left drag pans, the wheel zooms, R resets, O toggles the\n"
      "orthographic projection, 1-4 switch methods, S or F12 save aer-view-NNNN.png, H hides the\n"
      "panel, Ctrl+Q quits."};
  aer::view::ViewerOptions o;
  std::string size;
  app.add_option("input", o.input, "mesh file (PLY, OBJ, OFF, STL, glTF, ...) or .aer file")
      ->required();
  app.add_option(
      "--screenshot", o.screenshot,
      "scripted: draw --frames frames (after the bake), save the 3D view as this PNG, exit 0");
  app.add_option("--frames", o.frames, "frames drawn before --screenshot")
      ->capture_default_str()
      ->check(aer::app::numberIn(1u, 100000u));
  app.add_option("--camera", o.camera,
                 "camera JSON {eye, target, up, fov_deg} to start from (as aer render --camera)");
  app.add_option("--size", size,
                 "WIDTHxHEIGHT of the window; with --screenshot, of the image (default 1280x800)");
  app.add_option("--method", o.method, "lambert | aer | exaggerated | radiance-scaling")
      ->capture_default_str();
  app.add_option("--style", o.style,
                 "adaptive | paper: the style a mesh is baked in (aer bake --style)")
      ->capture_default_str();
  app.add_option("--display", o.display,
                 "final | level (one level's baked shading) | patches | smooth (regions)")
      ->capture_default_str();
  app.add_option("--level", o.level, "level shown by --display level and patches (1 = finest)")
      ->capture_default_str()
      ->check(aer::app::numberIn(1u, aer::kMaxLevels));
  app.add_flag("--with-panel", o.with_panel,
               "with --screenshot: show the panel and capture the whole window");
  std::string up, projection = "perspective";
  app.add_option("--projection", projection,
                 "perspective | ortho: the home view's projection (O toggles it)")
      ->capture_default_str();
  app.add_option(
      "--up", up,
      "the model's up axis: x, y, z, -x, -y or -z (y for glTF and most scans); default: a "
      ".aer's own, else z");
  app.add_option("--z-scale", o.z_scale,
                 "a DEM raster's heights times this (vertical exaggeration), > 0")
      ->capture_default_str();
  app.set_version_flag("--version", aer::versionText("aer-view"));
  app.add_flag("--progress", aer::app::progressForced(),
               "report loading on stderr even when it is not a terminal");
  return aer::app::runMain(app, argc, argv, "aer-view", [&] {
    if (!size.empty()) {
      aer::app::parseSizeText(size, "--size", o.width, o.height);
      o.size_given = true;
    }
    if (o.with_panel && o.screenshot.empty()) throw aer::Error("--with-panel needs --screenshot");
    aer::app::checkOutput(o.screenshot, {o.input, o.camera});
    if (!o.screenshot.empty()) aer::imageFormatFor(o.screenshot);
    if (!up.empty()) {
      o.up = aer::app::parseOption("--up", up, aer::parseUpAxis);
      o.up_given = true;
    }
    o.projection = aer::app::parseOption("--projection", projection, aer::parseProjection);
    if (!(std::isfinite(o.z_scale) && o.z_scale > 0.0))
      throw aer::Error("--z-scale: must be finite and above 0");
    try {
      aer::parseStyle(o.style);
    } catch (const aer::Error&) {
      throw aer::Error("--style: \"" + o.style + "\" is not adaptive or paper");
    }
    try {
      return aer::view::runViewer(o);
    } catch (const aer::view::WindowError& e) {
      std::fprintf(stderr, "aer-view: %s\n", e.what());  // the window system, not the input
      return 1;
    }
  });
}
