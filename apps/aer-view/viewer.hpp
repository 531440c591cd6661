#pragma once
// aer-view: the interactive viewer (DESIGN "What a user does"). A GLFW window with an OpenGL 4.5
// core context, the aer Renderer drawing into an offscreen target blitted to the window, and a
// Dear ImGui panel over it. Scripted use (--screenshot) renders a few frames and saves the 3D view.
#include <cstdint>
#include <glm/vec3.hpp>
#include <stdexcept>
#include <string>

#include "aer/camera.hpp"

namespace aer::view {

struct ViewerOptions {
  std::string input;       // mesh file (baked on a background thread) or .aer file
  std::string screenshot;  // non-empty: scripted mode, save the 3D view here after `frames` frames
  uint32_t frames = 5;     // frames drawn (once the bake is ready) before the screenshot
  std::string camera;      // camera JSON (aer render --camera) to start from; empty: the home orbit
  uint32_t width = 1280, height = 800;  // window; in scripted mode also the 3D view's exact size
  bool size_given = false;
  std::string method = "aer";
  std::string display = "final";  // final | level | patches | smooth (display_modes.hpp)
  uint32_t level = 1;             // for display level and patches, 1-based
  bool with_panel = false;        // scripted mode: show the panel and capture the whole window
  // The model's up axis (aer render --up): orbit, bake key light. Not given: a .aer's own, else z.
  glm::vec3 up{0.0f, 0.0f, 1.0f};
  bool up_given = false;
  std::string style = "adaptive";  // the style a mesh is baked in (aer bake --style)
  Projection projection = Projection::kPerspective;  // of the home orbit (aer render --projection)
  double z_scale = 1.0;  // a DEM raster's heights times this (aer render --z-scale)
};

// The window system failed (no display, no OpenGL 4.5 core): main prints "aer-view: <what>".
class WindowError : public std::runtime_error {
 public:
  explicit WindowError(const std::string& what) : std::runtime_error(what) {}
};

// Runs the viewer until its window closes (or, scripted, until the screenshot is written) and
// returns the exit code. Throws aer::Error for a bad input or camera file (before any window
// opens) and, in scripted mode, for anything that stops the screenshot; WindowError as above.
int runViewer(const ViewerOptions& options);

// The first "aer-view-NNNN.png" in directory `dir` (NNNN from *counter, 4 digits or more) that
// does not exist; *counter is left one past it. Never returns an existing file.
std::string nextScreenshotPath(const std::string& dir, uint32_t* counter);

}  // namespace aer::view
