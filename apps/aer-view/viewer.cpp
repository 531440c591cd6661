// aer-view: window, input, the background bake, the panel (viewer.hpp).
//
// Contents:
//   [Window]    GLFW window and its GlContext; errors as WindowError
//   [Bake job]  bakeMesh on a std::thread; the main loop polls it
//   [Viewer]    state, the offscreen 3D view (blitted to the window), input, screenshots
//   [Panel]     the Dear ImGui panel: method, weights, frame time, display modes, colours, bake
//               parameters, camera
//   [Run]       startup (files before the window, so bad files fail before it opens), main loop
//
// The 3D view is drawn into the viewer's own framebuffer (colour RGBA8 + depth 24) at the view's
// size and blitted to the window before the panel is drawn over it. Screenshots read that
// framebuffer, so they never hold the panel and are the image `aer render` draws for the same
// camera, size and parameters (the same Renderer::drawTo path as Renderer::draw at ssaa 1).
#include "viewer.hpp"

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "../common/load_mesh.hpp"
#include "aer/adjacency.hpp"
#include "aer/bake.hpp"
#include "aer/baselines.hpp"
#include "aer/camera.hpp"
#include "aer/camera_controller.hpp"
#include "aer/error.hpp"
#include "aer/hierarchy.hpp"
#include "aer/image.hpp"
#include "aer/io.hpp"
#include "aer/render.hpp"
#include "aer/render_target.hpp"
#include "aer/weights.hpp"
#include "display_modes.hpp"

namespace aer::view {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// ------------------------------------------------------------------------------------------------
// [Window]
std::string g_glfw_error;  // the last GLFW error (set by the callback, read after a failed call)

void onGlfwError(int code, const char* description) {
  g_glfw_error = std::string(description ? description : "unknown error") + " (GLFW error " +
                 std::to_string(code) + ")";
}

class GlfwContext final : public GlContext {
 public:
  explicit GlfwContext(GLFWwindow* window) : window_(window) {}
  void makeCurrent() override {
    if (glfwGetCurrentContext() != window_) glfwMakeContextCurrent(window_);
  }
  std::string description() const override {
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    return std::string("GLFW window: ") + (renderer ? renderer : "?") + ", " +
           (version ? version : "?");
  }

 private:
  GLFWwindow* window_;
};

// glfwInit + a window with an OpenGL 4.5 core context, current on this thread.
GLFWwindow* openWindow(uint32_t width, uint32_t height, const std::string& title) {
  glfwSetErrorCallback(onGlfwError);
  if (!glfwInit()) {
    throw WindowError("cannot open a window (no display): " + g_glfw_error +
                      "; use xvfb-run (e.g. xvfb-run -a aer-view ...) or aer render");
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_DEPTH_BITS, 0);  // the 3D view has its own depth buffer
  g_glfw_error.clear();
  GLFWwindow* window = glfwCreateWindow(int(width), int(height), title.c_str(), nullptr, nullptr);
  if (window == nullptr) {
    const std::string why = g_glfw_error;
    glfwTerminate();
    throw WindowError("cannot create a window with an OpenGL 4.5 core context: " + why +
                      " (aer render draws without a window)");
  }
  glfwMakeContextCurrent(window);
  return window;
}

// ------------------------------------------------------------------------------------------------
// [Bake job]
struct BakeJob {
  Mesh mesh;
  BakeParams params;
  Clock::time_point start = Clock::now();
  std::atomic<bool> done{false};
  // Progress (bakeMesh's BakeProgress), written by the worker, read by the main thread any time.
  std::atomic<float> fraction{0.0f};
  std::mutex stage_mutex;
  std::string stage = "starting";
  // Written by the worker before `done`, read by the main thread after it.
  Bake bake;
  Hierarchy hierarchy;
  BakeTimings timings;
  std::string error;
};

void runBakeJob(const std::shared_ptr<BakeJob>& job) {
  try {
    job->bake = bakeMesh(job->mesh, job->params, &job->timings, &job->hierarchy,
                         [&job](const std::string& stage, float done) {
                           {
                             std::lock_guard<std::mutex> lock(job->stage_mutex);
                             job->stage = stage;
                           }
                           job->fraction.store(done, std::memory_order_relaxed);
                           glfwPostEmptyEvent();  // redraw the bar
                         });
  } catch (const std::bad_alloc&) {
    job->error = "out of memory while baking";
  } catch (const std::exception& e) {
    job->error = e.what();
  }
  job->done.store(true, std::memory_order_release);
  glfwPostEmptyEvent();  // wakes the main loop (thread-safe)
}

std::shared_ptr<BakeJob> startBake(Mesh mesh, const BakeParams& params) {
  auto job = std::make_shared<BakeJob>();
  job->mesh = std::move(mesh);
  job->params = params;
  // Detached: bakeMesh cannot be interrupted, so closing the window mid-bake leaves through
  // std::_Exit (see runViewer); the job owns everything the thread touches.
  std::thread(runBakeJob, job).detach();
  return job;
}

// Exaggerated Shading's precompute (SPEC §6), also on a thread: the smoothed normals of the mesh.
// Uploaded by the main thread (Renderer::uploadSmoothedNormals) when done.
struct SmoothJob {
  Mesh mesh;
  ExaggeratedParams params;
  Clock::time_point start = Clock::now();
  std::atomic<bool> done{false};
  SmoothedNormals normals;
  std::string error;
};

void runSmoothJob(const std::shared_ptr<SmoothJob>& job) {
  try {
    const Geometry geometry = computeGeometry(job->mesh, buildFaceAdjacency(job->mesh));
    job->normals = computeSmoothedNormals(job->mesh, geometry, job->params);
  } catch (const std::bad_alloc&) {
    job->error = "out of memory while smoothing normals";
  } catch (const std::exception& e) {
    job->error = e.what();
  }
  job->done.store(true, std::memory_order_release);
  glfwPostEmptyEvent();
}

// ------------------------------------------------------------------------------------------------
// [Viewer]

Image readFramebuffer(GLuint framebuffer, GLenum buffer, uint32_t width, uint32_t height) {
  Image image;
  image.width = width;
  image.height = height;
  std::vector<uint8_t> rows(size_t(4) * width * height);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer);
  glReadBuffer(buffer);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, GLsizei(width), GLsizei(height), GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  image.rgba.resize(rows.size());
  const size_t stride = size_t(4) * width;
  for (uint32_t y = 0; y < height; ++y) {  // GL rows are bottom first
    std::memcpy(image.rgba.data() + size_t(y) * stride,
                rows.data() + size_t(height - 1 - y) * stride, stride);
  }
  for (size_t i = 3; i < image.rgba.size(); i += 4)
    image.rgba[i] = 255;  // the window may lack alpha
  return image;
}

class Viewer {
 public:
  Viewer(const ViewerOptions& options, GLFWwindow* window);
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  // The input, loaded before the window opened: a .aer file's bake or a mesh to bake now.
  void setAer(Bake bake);
  void setMesh(Mesh mesh);
  // Back to the home orbit, refitted to the view's aspect (R, the Reset button, a new model).
  void goHome();
  void setCamera(const CameraPose& pose) { controller_.setPose(pose); }
  void setMethod(Method method) { params_.method = method; }
  // Display mode and level asked for on the command line: checked when the bake is in.
  void setDisplay(DisplayMode mode, uint32_t level) {
    wanted_mode_ = mode;
    wanted_level_ = level;
  }

  // One iteration of the main loop. Returns false once the viewer is done (scripted mode).
  bool frame();
  bool baking() const { return job_ != nullptr || smooth_job_ != nullptr; }
  bool screenshotWritten() const { return screenshot_written_; }

 private:
  static void onActivity(GLFWwindow* window);
  void pollBakeJob();
  void pollSmoothJob();
  // Selects a method; Exaggerated Shading first needs its smoothed normals (a background job).
  void selectMethod(Method method);
  bool ready() const;  // the bake is in and the current method can draw
  // The hierarchy has SPEC §2.5's smooth regions (the paper style; the adaptive one has none).
  bool hasSmoothRegions() const { return hierarchy_ && !hierarchy_->smooth.face_region.empty(); }
  void takeBake(Bake bake, std::optional<Hierarchy> hierarchy);
  void probeMethods();
  void handleInput();
  void renderView();
  void ensureTarget(uint32_t width, uint32_t height);
  void updateFaceColors();
  void saveScreenshot();
  void fail(const std::string& message);  // interactive: a modal; scripted: throws

  void drawPanel();
  void drawMethodSection();
  void drawWeightsSection();
  void drawDisplaySection();
  void drawBakeSection();
  void drawCameraSection();
  void drawBakeProgress();
  void drawErrorModal();

  const ViewerOptions options_;
  const bool scripted_;
  GLFWwindow* window_;
  GlfwContext context_;
  std::unique_ptr<Renderer> renderer_;

  // The model.
  std::optional<Bake> bake_;
  std::optional<Hierarchy> hierarchy_;  // only when this viewer baked the mesh
  bool from_aer_ = false;
  uint32_t bake_generation_ = 0;
  std::optional<BakeTimings> timings_;
  std::shared_ptr<BakeJob> job_;
  std::shared_ptr<SmoothJob> smooth_job_;
  std::shared_ptr<const SmoothedNormals> smoothed_;  // cached: re-bakes keep the mesh
  BakeParams edit_params_;

  // The view.
  CameraController controller_;
  RenderParams params_;
  // Why each method (by methodIndex) is unavailable; empty: available.
  std::array<std::string, kMethodCount> method_note_;
  DisplayMode mode_ = DisplayMode::kFinal;
  std::optional<DisplayMode> wanted_mode_;
  uint32_t wanted_level_ = 1;
  int mode_level_ = 0;
  std::array<uint32_t, 3> colors_key_{~0u, ~0u, ~0u};  // mode, level, bake generation uploaded
  FrameWeights weights_;
  bool have_weights_ = false;
  uint32_t view_width_ = 0, view_height_ = 0;
  gl::RenderTarget target_;  // the 3D view, drawn offscreen and blitted into the window

  // Timing: GPU time of the 3D draw (two timer queries in flight), CPU time of a frame.
  std::array<GLuint, 2> queries_{};
  std::array<bool, 2> query_issued_{};
  uint64_t frame_index_ = 0;
  double gpu_ms_ = 0.0, cpu_ms_ = 0.0;
  Clock::time_point last_activity_ = Clock::now();
  std::vector<std::pair<int, int>>
      pending_keys_;  // GLFW key and modifiers pressed since the last frame

  // Scripted mode.
  uint32_t frames_ready_ = 0;
  bool screenshot_written_ = false;
  bool show_panel_ = true;

  // Messages.
  std::string error_;
  std::string status_;
  uint32_t screenshot_counter_ = 1;
  bool screenshot_requested_ = false;
  char camera_path_[512] = "aer-view-camera.json";
  glm::vec3 up_{0.0f, 0.0f, 1.0f};  // the model's: --up, else the .aer's, else z
};

Viewer::Viewer(const ViewerOptions& options, GLFWwindow* window)
    : options_(options),
      scripted_(!options.screenshot.empty()),
      window_(window),
      context_(window),
      controller_(BoundingSphere{glm::vec3(0.0f), 1.0f},
                  OrbitParams{.up = options.up, .projection = options.projection}) {
  edit_params_ = defaultBakeParams(parseStyle(options.style));
  edit_params_.key_light = keyLightForUp(options.up);  // as `aer bake --up`
  edit_params_.up = options.up;
  show_panel_ = !scripted_ || options.with_panel;
  renderer_ = std::make_unique<Renderer>(context_);
  glCreateQueries(GL_TIME_ELAPSED, 2, queries_.data());

  glfwSetWindowUserPointer(window_, this);
  // Installed before ImGui's backend, which chains them: any input keeps the loop awake a while.
  glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double, double) { onActivity(w); });
  glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int, int, int) { onActivity(w); });
  glfwSetScrollCallback(window_, [](GLFWwindow* w, double, double) { onActivity(w); });
  // Keys are queued here rather than read from ImGui's key state, which misses a press and
  // release that arrive within one frame (fast taps, or several events after an idle wait).
  glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int mods) {
    onActivity(w);
    auto* viewer = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    if (viewer != nullptr && action == GLFW_PRESS) viewer->pending_keys_.push_back({key, mods});
  });
  glfwSetWindowSizeCallback(window_, [](GLFWwindow* w, int, int) { onActivity(w); });

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the user's directory
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window_, true);
  ImGui_ImplOpenGL3_Init("#version 450 core");
}

Viewer::~Viewer() {
  glfwSetWindowUserPointer(window_, nullptr);  // the callbacks outlive the viewer
  context_.makeCurrent();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glDeleteQueries(2, queries_.data());
  target_.release();
  renderer_.reset();
}

void Viewer::onActivity(GLFWwindow* window) {
  auto* viewer = static_cast<Viewer*>(glfwGetWindowUserPointer(window));
  if (viewer != nullptr) viewer->last_activity_ = Clock::now();
}

void Viewer::setAer(Bake bake) {
  from_aer_ = true;
  edit_params_ = bake.params;
  up_ = options_.up_given ? options_.up : bake.params.up;
  controller_.setSphere(bake.sphere);
  goHome();
  takeBake(std::move(bake), std::nullopt);
}

void Viewer::setMesh(Mesh mesh) {
  from_aer_ = false;
  up_ = options_.up;
  controller_.setSphere(boundingSphere(mesh));  // bakeMesh's sphere (lights.cpp), known now
  goHome();
  job_ = startBake(std::move(mesh), edit_params_);
}

void Viewer::goHome() {
  // The orbit of `aer render` with its defaults: the whole model in view at this view's aspect.
  int fb_w = 0, fb_h = 0;
  glfwGetFramebufferSize(window_, &fb_w, &fb_h);
  const float width = scripted_ ? float(options_.width) : float(std::max(1, fb_w));
  const float height = scripted_ ? float(options_.height) : float(std::max(1, fb_h));
  const OrbitParams defaults;
  controller_.setHome({.distance = framingDistance(defaults.fov_deg, width / height),
                       .up = up_,
                       .projection = options_.projection});
}

void Viewer::fail(const std::string& message) {
  if (scripted_) throw Error(message);
  error_ = message;
}

void Viewer::pollBakeJob() {
  if (!job_ || !job_->done.load(std::memory_order_acquire)) return;
  std::shared_ptr<BakeJob> job = std::move(job_);
  job_.reset();
  if (!job->error.empty()) {
    fail(options_.input + ": " + job->error);
    return;
  }
  timings_ = job->timings;
  takeBake(std::move(job->bake), std::move(job->hierarchy));
}

void Viewer::pollSmoothJob() {
  if (!smooth_job_ || !smooth_job_->done.load(std::memory_order_acquire)) return;
  std::shared_ptr<SmoothJob> job = std::move(smooth_job_);
  smooth_job_.reset();
  if (job->error.empty()) {
    smoothed_ = std::make_shared<const SmoothedNormals>(std::move(job->normals));
    status_ = "exaggerated: " + std::to_string(smoothed_->scales) + " smoothed normal fields in " +
              std::to_string(int(std::lround(1e3 * secondsSince(job->start)))) + " ms";
    try {
      if (bake_) renderer_->uploadSmoothedNormals(*smoothed_);
    } catch (const Error& e) {
      job->error = e.what();
    }
  }
  if (!job->error.empty()) {
    method_note_[methodIndex(Method::kExaggerated)] = job->error;
    if (params_.method == Method::kExaggerated) params_.method = Method::kAer;
    fail("exaggerated: " + job->error);
    return;
  }
  if (bake_) probeMethods();
}

void Viewer::selectMethod(Method method) {
  params_.method = method;
  mode_ = DisplayMode::kFinal;
  if (method != Method::kExaggerated || !bake_ || renderer_->hasSmoothedNormals()) return;
  if (smoothed_) {
    try {
      renderer_->uploadSmoothedNormals(*smoothed_);
      return;
    } catch (const Error& e) {
      params_.method = Method::kAer;
      fail(std::string("exaggerated: ") + e.what());
      return;
    }
  }
  if (smooth_job_) return;
  auto job = std::make_shared<SmoothJob>();
  job->mesh = bake_->mesh;
  job->params = params_.exaggerated;
  std::thread(runSmoothJob, job).detach();
  smooth_job_ = std::move(job);
}

bool Viewer::ready() const {
  if (!bake_ || job_) return false;
  return params_.method != Method::kExaggerated || renderer_->hasSmoothedNormals();
}

void Viewer::takeBake(Bake bake, std::optional<Hierarchy> hierarchy) {
  try {
    renderer_->upload(bake);
  } catch (const Error& e) {
    fail(options_.input + ": " + e.what());
    return;
  }
  if (smoothed_) {  // the same mesh (re-bakes keep it): upload() dropped them
    try {
      renderer_->uploadSmoothedNormals(*smoothed_);
    } catch (const Error&) {
      smoothed_.reset();
    }
  }
  bake_ = std::move(bake);
  hierarchy_ = std::move(hierarchy);
  if (hierarchy_ && hierarchy_->levels.empty()) hierarchy_.reset();  // a DEM's grid bake
  ++bake_generation_;
  const int levels = int(bake_->levelCount());
  mode_level_ = std::clamp(mode_level_, 0, std::max(0, levels - 1));
  if (needsHierarchy(mode_) && !hierarchy_) mode_ = DisplayMode::kFinal;
  if (levels == 0 && mode_ != DisplayMode::kFinal && mode_ != DisplayMode::kSmoothRegions)
    mode_ = DisplayMode::kFinal;
  probeMethods();
  if (params_.method == Method::kExaggerated) selectMethod(Method::kExaggerated);
  if (wanted_mode_) {
    const DisplayMode wanted = *wanted_mode_;
    wanted_mode_.reset();
    const uint32_t max_level = wanted == DisplayMode::kPatches && hierarchy_
                                   ? uint32_t(hierarchy_->levels.size())
                                   : bake_->levelCount();
    if (needsHierarchy(wanted) && !hierarchy_) {
      fail(std::string("--display ") + displayModeOption(wanted) +
           ": needs the hierarchy, which a .aer file does not store (give the mesh instead) and a "
           "DEM's grid bake does not have (SPEC §10)");
    } else if (wanted == DisplayMode::kSmoothRegions && !hasSmoothRegions()) {
      fail(
          "--display smooth: the adaptive style has no smooth regions (SPEC §2.5 is the paper "
          "style's: --style paper)");
    } else if (wanted != DisplayMode::kFinal && wanted != DisplayMode::kSmoothRegions &&
               wanted_level_ > max_level) {
      fail("--level " + std::to_string(wanted_level_) + ": the model has " +
           std::to_string(max_level) + " levels");
    } else {
      mode_ = wanted;
      mode_level_ = int(wanted_level_) - 1;
    }
  }
}

// Which methods the renderer draws: a tiny draw of each (methods of later issues throw "not
// implemented yet" until they land; the note says so in the panel).
void Viewer::probeMethods() {
  const Camera camera = makeCamera(controller_.homePose(), bake_->sphere);
  for (size_t i = 0; i < kMethodCount; ++i) {
    if (kMethods[i].method == Method::kExaggerated && !renderer_->hasSmoothedNormals()) {
      method_note_[i].clear();  // drawable once its normals are smoothed (selectMethod)
      continue;
    }
    RenderParams probe;
    probe.method = kMethods[i].method;
    probe.width = probe.height = 8;
    try {
      renderer_->draw(camera, probe);
      method_note_[i].clear();
    } catch (const Error& e) {
      method_note_[i] = e.what();
    }
  }
  const size_t current = methodIndex(params_.method);
  if (!method_note_[current].empty()) {
    const std::string why = method_note_[current];
    params_.method = Method::kAer;
    fail(std::string("method ") + methodName(kMethods[current].method) + ": " + why);
  }
}

void Viewer::handleInput() {
  ImGuiIO& io = ImGui::GetIO();
  int window_w = 0, window_h = 0;
  glfwGetWindowSize(window_, &window_w, &window_h);
  if (!io.WantCaptureMouse) {
    if (ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
      controller_.pointerDown(PointerButton::kLeft, io.KeyShift, io.MousePos.x, io.MousePos.y);
    }
    if (ImGui::IsMouseClicked(ImGuiMouseButton_Middle)) {
      controller_.pointerDown(PointerButton::kMiddle, io.KeyShift, io.MousePos.x, io.MousePos.y);
    }
    if (io.MouseWheel != 0.0f) controller_.scroll(io.MouseWheel);
  }
  if (ImGui::IsMousePosValid())
    controller_.pointerMove(io.MousePos.x, io.MousePos.y, float(std::max(1, window_h)));
  if (ImGui::IsMouseReleased(ImGuiMouseButton_Left)) controller_.pointerUp(PointerButton::kLeft);
  if (ImGui::IsMouseReleased(ImGuiMouseButton_Middle))
    controller_.pointerUp(PointerButton::kMiddle);

  std::vector<std::pair<int, int>> keys;
  keys.swap(pending_keys_);
  if (io.WantCaptureKeyboard) return;  // typing into the panel
  for (const auto& [key, mods] : keys) {
    if ((mods & (GLFW_MOD_CONTROL | GLFW_MOD_ALT | GLFW_MOD_SUPER)) != 0) {
      if (key == GLFW_KEY_Q && (mods & GLFW_MOD_CONTROL) != 0)
        glfwSetWindowShouldClose(window_, GLFW_TRUE);
      continue;  // other shortcuts are plain keys
    }
    if (key == GLFW_KEY_R) goHome();
    if (key == GLFW_KEY_O)
      controller_.setProjection(controller_.pose().projection == Projection::kOrthographic
                                    ? Projection::kPerspective
                                    : Projection::kOrthographic);
    if (key == GLFW_KEY_S || key == GLFW_KEY_F12) screenshot_requested_ = true;
    if (key == GLFW_KEY_H) show_panel_ = !show_panel_;
    if (key == GLFW_KEY_C) params_.colour = !params_.colour;  // SPEC §11: the model's colours
    int method = -1;
    // Keys 1.. pick the methods in kMethods' order (at most nine).
    const int methods = int(std::min<size_t>(kMethodCount, 9));
    if (key >= GLFW_KEY_1 && key < GLFW_KEY_1 + methods) method = key - GLFW_KEY_1;
    if (key >= GLFW_KEY_KP_1 && key < GLFW_KEY_KP_1 + methods) method = key - GLFW_KEY_KP_1;
    if (method >= 0 && bake_) {
      if (method_note_[size_t(method)].empty())
        selectMethod(kMethods[size_t(method)].method);
      else
        status_ = std::string(methodName(kMethods[size_t(method)].method)) + ": " +
                  method_note_[size_t(method)];
    }
  }
}

void Viewer::ensureTarget(uint32_t width, uint32_t height) {
  target_.ensure(width, height);
}

void Viewer::updateFaceColors() {
  const std::array<uint32_t, 3> key{uint32_t(mode_), uint32_t(mode_level_), bake_generation_};
  if (key == colors_key_) return;
  std::vector<uint32_t> colors;
  if (mode_ == DisplayMode::kPatches)
    colors = patchColors(*hierarchy_, uint32_t(mode_level_));
  else
    colors = smoothRegionColors(*hierarchy_);
  renderer_->setFaceColors(colors);
  colors_key_ = key;
}

void Viewer::renderView() {
  int fb_w = 0, fb_h = 0;
  glfwGetFramebufferSize(window_, &fb_w, &fb_h);
  // Scripted: exactly the requested size (the image aer render draws); else the window's.
  view_width_ = scripted_ ? options_.width : uint32_t(std::max(1, fb_w));
  view_height_ = scripted_ ? options_.height : uint32_t(std::max(1, fb_h));
  ensureTarget(view_width_, view_height_);

  const uint64_t slot = frame_index_ % 2;
  if (query_issued_[1 - slot]) {  // the previous frame's query
    GLuint64 ns = 0;
    glGetQueryObjectui64v(queries_[1 - slot], GL_QUERY_RESULT, &ns);
    gpu_ms_ = 0.8 * gpu_ms_ + 0.2 * (double(ns) * 1e-6);
  }
  glBeginQuery(GL_TIME_ELAPSED, queries_[slot]);
  bool drawn = false;
  if (bake_ && renderer_->hasMesh()) {
    RenderParams p = params_;
    if (p.method == Method::kExaggerated && !renderer_->hasSmoothedNormals())
      p.method = Method::kLambert;
    p.width = view_width_;
    p.height = view_height_;
    p.ssaa = 1;
    try {
      const Camera camera = makeCamera(controller_.pose(), bake_->sphere);
      if (mode_ == DisplayMode::kFinal) {
        weights_ = renderer_->drawTo(target_.framebuffer, camera, p);
      } else if (mode_ == DisplayMode::kLevelShading) {
        // The level alone through the aer shader, as `aer eval --levels-alone` draws it: per
        // face (paper) or per vertex, modulating the view light (adaptive).
        p.method = Method::kAer;
        p.solo_level = mode_level_;
        weights_ = renderer_->drawTo(target_.framebuffer, camera, p);
      } else {
        updateFaceColors();
        weights_ = renderer_->drawFaceColorsTo(target_.framebuffer, camera, p, 0.75f);
      }
      have_weights_ = true;
      drawn = true;
    } catch (const Error& e) {
      mode_ = DisplayMode::kFinal;
      params_.method = Method::kAer;
      fail(e.what());
    }
  }
  if (!drawn) {
    const float clear[4] = {params_.background.r, params_.background.g, params_.background.b, 1.0f};
    glClearNamedFramebufferfv(target_.framebuffer, GL_COLOR, 0, clear);
  }
  glEndQuery(GL_TIME_ELAPSED);
  query_issued_[slot] = true;
  ++frame_index_;

  // To the window, aspect kept (scripted views may differ from the window's framebuffer).
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, fb_w, fb_h);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(params_.background.r, params_.background.g, params_.background.b, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  const double scale = std::min(double(fb_w) / view_width_, double(fb_h) / view_height_);
  const int dst_w = int(std::lround(view_width_ * scale)),
            dst_h = int(std::lround(view_height_ * scale));
  const int x0 = (fb_w - dst_w) / 2, y0 = (fb_h - dst_h) / 2;
  glBlitNamedFramebuffer(
      target_.framebuffer, 0, 0, 0, GLint(view_width_), GLint(view_height_), x0, y0, x0 + dst_w,
      y0 + dst_h, GL_COLOR_BUFFER_BIT,
      (dst_w == int(view_width_) && dst_h == int(view_height_)) ? GL_NEAREST : GL_LINEAR);
}

void Viewer::saveScreenshot() {
  screenshot_requested_ = false;
  try {
    const Image image =
        readFramebuffer(target_.framebuffer, GL_COLOR_ATTACHMENT0, target_.width, target_.height);
    const std::string path = nextScreenshotPath(".", &screenshot_counter_);
    writePng(path, image);
    status_ = "saved " + path + " (" + std::to_string(image.width) + "x" +
              std::to_string(image.height) + ")";
    std::printf("aer-view: %s\n", status_.c_str());
    std::fflush(stdout);
  } catch (const Error& e) {
    fail(e.what());
  }
}

// ------------------------------------------------------------------------------------------------
// [Panel]
void tooltip(const std::string& text) {
  if (!text.empty() && ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    ImGui::BeginTooltip();
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 30.0f);
    ImGui::TextUnformatted(text.c_str());
    ImGui::PopTextWrapPos();
    ImGui::EndTooltip();
  }
}

// A bar with a block sweeping back and forth: progress without a known fraction.
void indeterminateBar(double t, float width) {
  const ImVec2 size(width, ImGui::GetFrameHeight());
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddRectFilled(p, ImVec2(p.x + size.x, p.y + size.y), ImGui::GetColorU32(ImGuiCol_FrameBg),
                      ImGui::GetStyle().FrameRounding);
  const float phase = float(0.5 - 0.5 * std::cos(t * 2.5));
  const float block = 0.3f * size.x;
  const float x = p.x + phase * (size.x - block);
  draw->AddRectFilled(ImVec2(x, p.y), ImVec2(x + block, p.y + size.y),
                      ImGui::GetColorU32(ImGuiCol_PlotHistogram), ImGui::GetStyle().FrameRounding);
  ImGui::Dummy(size);
}

void Viewer::drawPanel() {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(370, 0), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSizeConstraints(ImVec2(260, 0),
                                      ImVec2(800, ImGui::GetIO().DisplaySize.y - 16));
  ImGui::Begin("aer-view", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  const std::string name = std::filesystem::path(options_.input).filename().string();
  ImGui::TextUnformatted(name.c_str());
  if (bake_) {
    ImGui::Text("%u faces, %u levels, %s", bake_->mesh.faceCount(), bake_->levelCount(),
                from_aer_ && !timings_ ? "from a .aer file" : "baked here");
    if (timings_)
      ImGui::Text("bake %.2f s (hierarchy %.2f, shading %.2f)", timings_->total,
                  timings_->hierarchy, timings_->shading);
  } else {
    ImGui::TextDisabled("baking...");
  }
  if (ImGui::CollapsingHeader("Controls")) {
    ImGui::BulletText("left drag: orbit; middle or shift+left drag: pan");
    ImGui::BulletText("wheel: zoom; R: reset the view");
    ImGui::BulletText("1-4: method; S or F12: screenshot; H: hide panel");
    ImGui::BulletText("Ctrl+Q: quit");
  }
  ImGui::SetNextItemOpen(true, ImGuiCond_FirstUseEver);
  if (ImGui::CollapsingHeader("Method")) drawMethodSection();
  ImGui::SetNextItemOpen(true, ImGuiCond_FirstUseEver);
  if (ImGui::CollapsingHeader("Weights (SPEC 5)")) drawWeightsSection();
  ImGui::SetNextItemOpen(true, ImGuiCond_FirstUseEver);
  if (ImGui::CollapsingHeader("Display")) drawDisplaySection();
  if (ImGui::CollapsingHeader("Bake parameters")) drawBakeSection();
  if (ImGui::CollapsingHeader("Camera and screenshots")) drawCameraSection();
  if (!status_.empty()) {
    ImGui::Separator();
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 26.0f);
    ImGui::TextDisabled("%s", status_.c_str());
    ImGui::PopTextWrapPos();
  }
  ImGui::End();
}

void Viewer::drawMethodSection() {
  for (size_t i = 0; i < kMethodCount; ++i) {
    const bool available = bake_ && method_note_[i].empty();
    ImGui::BeginDisabled(!available);
    const std::string label = std::to_string(i + 1) + " " + methodName(kMethods[i].method);
    if (ImGui::RadioButton(label.c_str(),
                           params_.method == kMethods[i].method && mode_ == DisplayMode::kFinal)) {
      selectMethod(kMethods[i].method);
    }
    ImGui::EndDisabled();
    tooltip(method_note_[i]);
    if (i % 2 == 0) ImGui::SameLine(ImGui::GetFontSize() * 10.5f);
  }
  for (size_t i = 0; i < kMethodCount; ++i) {
    if (!method_note_[i].empty())
      ImGui::TextDisabled("%s: not available (%s)", methodName(kMethods[i].method),
                          method_note_[i].c_str());
  }
  const float w = ImGui::GetFontSize() * 9.0f;
  if (params_.method == Method::kExaggerated) {
    ExaggeratedParams& e = params_.exaggerated;
    ImGui::SetNextItemWidth(w);
    ImGui::SliderFloat("contrast a", &e.contrast, 0.0f, 60.0f, "%.1f");
    ImGui::SetNextItemWidth(w);
    ImGui::SliderFloat("detail falloff", &e.detail_falloff, -1.0f, 2.0f, "%.2f");
    ImGui::SetNextItemWidth(w);
    ImGui::SliderFloat("light angle (deg)", &e.light_angle_deg, 0.0f, 90.0f, "%.0f");
    if (smoothed_)
      ImGui::TextDisabled("%u smoothed normal fields (computed here)", smoothed_->scales);
  } else if (params_.method == Method::kRadianceScaling) {
    RadianceScalingParams& r = params_.radiance_scaling;
    ImGui::SetNextItemWidth(w);
    ImGui::SliderFloat("enhancement", &r.enhancement, 0.0f, 1.0f, "%.2f");
    ImGui::Checkbox("invert", &r.invert);
  }
  ImGui::Text("frame: draw %.2f ms (GPU), %.1f ms CPU", gpu_ms_, cpu_ms_);
  ImGui::Text("view %ux%u", view_width_, view_height_);
}

void Viewer::drawWeightsSection() {
  if (!have_weights_) {
    ImGui::TextDisabled("no frame yet");
    return;
  }
  const FrameWeights& w = weights_;
  if (params_.method != Method::kAer || mode_ != DisplayMode::kFinal) {
    ImGui::TextDisabled("(what method aer would use for this view)");
  }
  // SPEC §9's gains are not shares: the text says which the frame has.
  const char* factor = w.gains ? "factor" : "share";
  ImGui::TextDisabled(w.gains ? "bar: gain by what the pixels resolve (SPEC §9); text: gain x "
                                "level constant, s = projected area"
                              : "bar: w(s); text: blend share, s = projected area");
  char overlay[128];
  for (size_t l = 0; l < w.level_weight.size(); ++l) {
    std::snprintf(overlay, sizeof overlay, "w %.3f  %s %.3f  s %.4g px", w.level_weight[l], factor,
                  l < w.level_blend.size() ? w.level_blend[l] : 0.0f, double(w.level_area[l]));
    ImGui::Text("L%zu", l + 1);
    ImGui::SameLine(ImGui::GetFontSize() * 3.0f);
    ImGui::ProgressBar(w.level_weight[l], ImVec2(-FLT_MIN, 0), overlay);
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("level %zu: %u visible dominant patches, mean projected area %.4g px",
                        l + 1, l < w.level_visible.size() ? w.level_visible[l] : 0u,
                        double(w.level_area[l]));
    }
  }
  std::snprintf(overlay, sizeof overlay, "w %.3f  %s %.3f  s %.4g px", w.view_weight, factor,
                w.view_blend, double(w.view_area));
  ImGui::Text("view");
  ImGui::SameLine(ImGui::GetFontSize() * 3.0f);
  ImGui::ProgressBar(w.view_weight, ImVec2(-FLT_MIN, 0), overlay);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("view light: mean projected area of a visible face %.4g px",
                      double(w.view_area));
  ImGui::Text("S_c = %u x %u = %.4g px", view_width_, view_height_,
              double(view_width_) * view_height_);
  if (w.all_zero)
    ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.3f, 1.0f), "all weights 0: the view light alone");
  bool log_scale = params_.weights.scale == WeightScale::kLog;
  if (ImGui::Checkbox("log scale (--weight log)", &log_scale)) {
    params_.weights.scale = log_scale ? WeightScale::kLog : WeightScale::kLinear;
  }
  ImGui::SetNextItemWidth(ImGui::GetFontSize() * 8.0f);
  ImGui::SliderFloat("view floor", &params_.weights.view_floor, 0.0f, 1.0f, "%.2f");
}

void Viewer::drawDisplaySection() {
  const std::string no_hierarchy =
      "needs the hierarchy, which a .aer file does not store: press Re-bake (Bake parameters) to "
      "build it from the mesh in the file";
  for (DisplayMode m : {DisplayMode::kFinal, DisplayMode::kLevelShading, DisplayMode::kPatches,
                        DisplayMode::kSmoothRegions}) {
    const bool no_regions = m == DisplayMode::kSmoothRegions && hierarchy_ && !hasSmoothRegions();
    const bool disabled =
        !bake_ || (needsHierarchy(m) && !hierarchy_) || no_regions ||
        (m != DisplayMode::kFinal && m != DisplayMode::kSmoothRegions && bake_->levelCount() == 0);
    ImGui::BeginDisabled(disabled);
    if (ImGui::RadioButton(displayModeName(m), mode_ == m)) mode_ = m;
    ImGui::EndDisabled();
    if (disabled && bake_ && needsHierarchy(m) && !hierarchy_) tooltip(no_hierarchy);
    if (no_regions)
      tooltip("the adaptive style has no smooth regions (the paper style's, SPEC §2.5)");
  }
  if (bake_ && (mode_ == DisplayMode::kLevelShading || mode_ == DisplayMode::kPatches)) {
    const int levels = int(mode_ == DisplayMode::kPatches && hierarchy_ ? hierarchy_->levels.size()
                                                                        : bake_->levelCount());
    int level = mode_level_ + 1;
    ImGui::SetNextItemWidth(ImGui::GetFontSize() * 10.0f);
    if (ImGui::SliderInt("level", &level, 1, std::max(1, levels)))
      mode_level_ = std::clamp(level - 1, 0, std::max(0, levels - 1));
    if (mode_ == DisplayMode::kPatches && hierarchy_ &&
        size_t(mode_level_) < hierarchy_->levels.size()) {
      const Level& l = hierarchy_->levels[size_t(mode_level_)];
      ImGui::TextDisabled("%u patches, dominant %u..%u faces (bright)", l.patchCount(),
                          l.dominant_min, l.dominant_max);
    }
    if (mode_ == DisplayMode::kLevelShading && size_t(mode_level_) < bake_->shading.size()) {
      ImGui::TextDisabled("%.1f%% of %s facing away from the level's light",
                          100.0 * bake_->shading[size_t(mode_level_)].shadow_fraction,
                          bake_->perVertex() ? "vertices" : "faces");
    }
  }
  if (mode_ == DisplayMode::kSmoothRegions && hierarchy_) {
    uint32_t regions = 0;
    for (uint32_t s : hierarchy_->smooth.region_size) regions += s >= 2 ? 1 : 0;
    ImGui::TextDisabled("%u regions of 2+ faces (single faces grey)", regions);
  }
  if (bake_ && !bake_->mesh.appearance.empty())
    ImGui::Checkbox("the model's colours (C)", &params_.colour);
  ImGui::ColorEdit3("albedo", &params_.albedo.x, ImGuiColorEditFlags_Float);
  ImGui::ColorEdit3("background", &params_.background.x, ImGuiColorEditFlags_Float);
}

void Viewer::drawBakeSection() {
  BakeParams& p = edit_params_;
  const float w = ImGui::GetFontSize() * 9.0f;
  ImGui::SetNextItemWidth(w);
  if (ImGui::BeginCombo("style", styleName(p.style))) {
    for (const StyleInfo& info : kStyles) {
      if (ImGui::Selectable(info.name, p.style == info.style) && p.style != info.style) {
        const glm::vec3 key = p.key_light, up = p.up;  // the model's up stays
        p = defaultBakeParams(info.style);
        p.key_light = key;
        p.up = up;
      }
      tooltip(info.summary);
    }
    ImGui::EndCombo();
  }
  const bool paper = p.style == Style::kPaper;
  ImGui::SetNextItemWidth(w);
  ImGui::DragFloat("zenith (deg)", &p.zenith_deg, 0.25f, 1.0f, 89.0f, "%.1f");
  ImGui::SetNextItemWidth(w);
  ImGui::DragFloat("base angle (deg)", &p.hierarchy.base_angle_deg, 0.1f, 0.5f, 89.0f, "%.1f");
  int levels = int(p.hierarchy.levels);
  ImGui::SetNextItemWidth(w);
  if (ImGui::SliderInt(paper ? "levels" : "levels (at most)", &levels, 1, int(kMaxLevels)))
    p.hierarchy.levels = uint32_t(levels);
  ImGui::SetNextItemWidth(w * 1.6f);
  ImGui::InputFloat3("key light", &p.key_light.x, "%.2f");
  if (paper) {
    ImGui::SetNextItemWidth(w);
    ImGui::DragFloat("level angle (deg)", &p.hierarchy.level_angle_deg, 0.1f, 0.5f, 89.0f, "%.1f");
    ImGui::SetNextItemWidth(w);
    ImGui::DragFloat("smooth angle (deg)", &p.hierarchy.smooth_angle_deg, 0.1f, 0.5f, 89.0f,
                     "%.1f");
    int rule = int(p.smooth_rule);
    ImGui::SetNextItemWidth(w);
    // SPEC §4: region as written, its local variant, or off (the seams of the paper's Fig. 7b).
    if (ImGui::Combo("smooth rule", &rule, "region\0local\0off\0"))
      p.smooth_rule = SmoothRule(rule);
    ImGui::BeginDisabled(!castShadowsBuiltIn());
    ImGui::Checkbox("cast shadows", &p.cast_shadows);
    ImGui::EndDisabled();
    if (!castShadowsBuiltIn()) tooltip("this build has no Embree 3 (aer bake --cast-shadows)");
  } else {
    // SPEC §8.1 and §8.3; the ranges are validateBakeParams'.
    int base_faces = int(p.hierarchy.span_base_faces), top = int(p.hierarchy.span_top_patches);
    ImGui::SetNextItemWidth(w);
    if (ImGui::SliderInt("base faces", &base_faces, 1, 512))
      p.hierarchy.span_base_faces = uint32_t(base_faces);
    ImGui::SetNextItemWidth(w);
    if (ImGui::SliderInt("top patches", &top, 4, 64)) p.hierarchy.span_top_patches = uint32_t(top);
    AdaptiveParams& a = p.adaptive;
    ImGui::SetNextItemWidth(w);
    ImGui::SliderFloat("tone floor", &a.floor, 0.0f, 0.95f, "%.2f");
    ImGui::SetNextItemWidth(w);
    ImGui::SliderFloat("tone mid", &a.mid, 0.05f, 0.99f, "%.2f");
    ImGui::SetNextItemWidth(w);
    ImGui::SliderFloat("contrast", &a.contrast, 0.25f, 20.0f, "%.2f");
    ImGui::SetNextItemWidth(w);
    ImGui::SliderFloat("contrast (top)", &a.contrast_top, 0.25f, 20.0f, "%.2f");
  }

  ImGui::BeginDisabled(job_ != nullptr || !bake_);
  if (ImGui::Button("Re-bake")) {
    try {
      validateBakeParams(p);
      job_ = startBake(bake_->mesh, p);
      status_.clear();
    } catch (const Error& e) {
      error_ = e.what();
    }
  }
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Defaults")) {
    p = defaultBakeParams(p.style);
    p.key_light = keyLightForUp(up_);
    p.up = up_;
  }
  if (bake_) {
    ImGui::SameLine();
    if (ImGui::Button("Current")) p = bake_->params;
  }
  if (from_aer_ && !hierarchy_)
    ImGui::TextDisabled("re-baking builds the hierarchy the .aer lacks");
}

void Viewer::drawCameraSection() {
  const CameraPose& pose = controller_.pose();
  ImGui::Text("eye    %.3f %.3f %.3f", pose.eye.x, pose.eye.y, pose.eye.z);
  ImGui::Text("target %.3f %.3f %.3f", pose.target.x, pose.target.y, pose.target.z);
  if (pose.projection == Projection::kOrthographic)
    ImGui::Text("orthographic, %.3f high, distance %.3f", pose.ortho_height,
                controller_.distance());
  else
    ImGui::Text("fov %.1f deg, distance %.3f", pose.fov_deg, controller_.distance());
  // SPEC §8.4: the weights follow the projection (an orthographic view's sizes do not depend on
  // depth); switching keeps the framing at the target.
  bool ortho = pose.projection == Projection::kOrthographic;
  if (ImGui::Checkbox("orthographic (O)", &ortho))
    controller_.setProjection(ortho ? Projection::kOrthographic : Projection::kPerspective);
  ImGui::SetNextItemWidth(ImGui::GetFontSize() * 16.0f);
  ImGui::InputText("file", camera_path_, sizeof camera_path_);
  if (ImGui::Button("Save camera")) {
    try {
      saveCameraPose(camera_path_, pose);
      status_ =
          std::string("saved ") + camera_path_ + " (aer render --camera " + camera_path_ + ")";
    } catch (const Error& e) {
      error_ = e.what();
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("Load camera")) {
    try {
      controller_.setPose(loadCameraPose(camera_path_));
      status_ = std::string("loaded ") + camera_path_;
    } catch (const Error& e) {
      error_ = e.what();
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("Reset (R)")) goHome();
  if (ImGui::Button("Screenshot (S)")) screenshot_requested_ = true;
  ImGui::SameLine();
  ImGui::TextDisabled("aer-view-NNNN.png, the 3D view only");
}

void Viewer::drawBakeProgress() {
  if (!job_ && !smooth_job_) return;
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.5f), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  ImGui::Begin("Baking", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                   ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing);
  const double t = secondsSince(job_ ? job_->start : smooth_job_->start);
  if (job_) {
    ImGui::Text("Baking %s: %u faces, %u levels ... %.1f s",
                std::filesystem::path(options_.input).filename().string().c_str(),
                job_->mesh.faceCount(), job_->params.hierarchy.levels, t);
    std::string stage;
    {
      std::lock_guard<std::mutex> lock(job_->stage_mutex);
      stage = job_->stage;
    }
    ImGui::TextDisabled("%s (SPEC 2-4); the window stays usable", stage.c_str());
    ImGui::ProgressBar(job_->fraction.load(std::memory_order_relaxed),
                       ImVec2(ImGui::GetFontSize() * 28.0f, 0));
  } else {
    // The smoothing has no progress to report: a bar that says "busy".
    ImGui::Text("Exaggerated Shading: smoothing normals at %u scales ... %.1f s",
                smooth_job_->params.scales, t);
    ImGui::TextDisabled("its precompute (SPEC 6); Lambert until it is done");
    indeterminateBar(t, ImGui::GetFontSize() * 28.0f);
  }
  ImGui::End();
}

void Viewer::drawErrorModal() {
  if (!error_.empty() && !ImGui::IsPopupOpen("aer-view: error"))
    ImGui::OpenPopup("aer-view: error");
  if (ImGui::BeginPopupModal("aer-view: error", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 32.0f);
    ImGui::TextUnformatted(error_.c_str());
    ImGui::PopTextWrapPos();
    if (ImGui::Button("OK", ImVec2(120, 0)) || ImGui::IsKeyPressed(GLFW_KEY_ENTER, false) ||
        ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false)) {
      error_.clear();
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
}

// ------------------------------------------------------------------------------------------------
// [Run]
bool Viewer::frame() {
  // Sleep while nothing moves (input wakes the loop; the bake thread posts an empty event).
  const bool busy = scripted_ || baking() || controller_.dragMode() != DragMode::kNone ||
                    secondsSince(last_activity_) < 0.5;
  if (busy)
    glfwPollEvents();
  else
    glfwWaitEventsTimeout(0.25);
  const Clock::time_point start = Clock::now();
  pollBakeJob();
  pollSmoothJob();

  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  if (!scripted_) handleInput();
  if (show_panel_) drawPanel();
  drawBakeProgress();
  drawErrorModal();
  ImGui::Render();

  renderView();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  if (screenshot_requested_) saveScreenshot();

  bool keep_going = true;
  if (scripted_ && ready()) {
    ++frames_ready_;
    if (frames_ready_ >= options_.frames) {
      int fb_w = 0, fb_h = 0;
      glfwGetFramebufferSize(window_, &fb_w, &fb_h);
      const Image image = options_.with_panel
                              ? readFramebuffer(0, GL_BACK, uint32_t(std::max(1, fb_w)),
                                                uint32_t(std::max(1, fb_h)))
                              : readFramebuffer(target_.framebuffer, GL_COLOR_ATTACHMENT0,
                                                target_.width, target_.height);
      writeImage(options_.screenshot, image);
      screenshot_written_ = true;
      std::printf("%s: %ux%u %s\n", options_.screenshot.c_str(), image.width, image.height,
                  methodName(params_.method));
      keep_going = false;
    }
  }
  glfwSwapBuffers(window_);
  cpu_ms_ = 0.8 * cpu_ms_ + 0.2 * 1e3 * secondsSince(start);
  return keep_going && !glfwWindowShouldClose(window_);
}

}  // namespace

std::string nextScreenshotPath(const std::string& dir, uint32_t* counter) {
  for (uint32_t n = std::max<uint32_t>(1, *counter);; ++n) {
    char name[32];
    std::snprintf(name, sizeof name, "aer-view-%04u.png", n);
    const std::filesystem::path path = std::filesystem::path(dir) / name;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec) && !ec) {
      *counter = n + 1;
      return dir == "." ? std::string(name) : path.string();
    }
    if (n == UINT32_MAX) throw Error(dir + ": no free aer-view-NNNN.png name left");
  }
}

int runViewer(const ViewerOptions& options) {
  // Everything that can fail on the user's files fails here, before a window opens.
  std::optional<Bake> aer_bake;
  Mesh mesh;
  if (isAerFile(options.input))
    aer_bake = readAer(options.input);
  else
    mesh = app::loadMeshWarning(options.input, nullptr, LoadOptions{.z_scale = options.z_scale});
  const BoundingSphere sphere = aer_bake ? aer_bake->sphere : boundingSphere(mesh);
  std::optional<CameraPose> pose;
  if (!options.camera.empty()) {
    pose = loadCameraPose(options.camera);
    try {
      (void)makeCamera(*pose, sphere);
    } catch (const Error& e) {
      throw Error(options.camera + ": " + e.what());
    }
  }
  const Method method = parseMethod(options.method);
  const DisplayMode display = parseDisplayMode(options.display);

  const std::string title =
      "aer-view - " + std::filesystem::path(options.input).filename().string();
  GLFWwindow* window = openWindow(options.width, options.height, title);
  glfwSwapInterval(options.screenshot.empty() ? 1 : 0);
  bool baking_at_exit = false;
  int code = 0;
  try {
    Viewer viewer(options, window);
    viewer.setMethod(method);
    viewer.setDisplay(display, options.level);
    if (aer_bake)
      viewer.setAer(std::move(*aer_bake));
    else
      viewer.setMesh(std::move(mesh));
    if (pose) viewer.setCamera(*pose);
    while (viewer.frame()) {
    }
    baking_at_exit = viewer.baking();
    if (!options.screenshot.empty() && !viewer.screenshotWritten()) {
      code = 1;
      std::fprintf(stderr, "aer: %s: the window was closed before the screenshot was taken\n",
                   options.screenshot.c_str());
    }
  } catch (...) {
    glfwDestroyWindow(window);
    glfwTerminate();
    throw;
  }
  glfwDestroyWindow(window);
  glfwTerminate();
  if (baking_at_exit) {
    // A bake thread is still running and cannot be stopped: leave without running static
    // destructors under it (the OpenMP runtime among them).
    std::fflush(stdout);
    std::fflush(stderr);
    std::_Exit(code);
  }
  return code;
}

}  // namespace aer::view
