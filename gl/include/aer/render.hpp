#pragma once
// The real-time renderer (SPEC §5, §6 baselines), OpenGL 4.5 core. Context creation is separate
// from drawing: createHeadlessContext() gives an EGL context for the CLI and the tests, the viewer
// supplies its own (GLFW) through GlContext. Library aer_gl; everything else in aer is GL-free.
//
//   auto context = aer::createHeadlessContext();
//   aer::Renderer renderer(*context);
//   renderer.upload(bake);
//   aer::Image image = renderer.render(camera, params, &weights);
// Errors (error.hpp): aer::Error for what the user or the machine can change — no OpenGL 4.5
// driver (createHeadlessContext lists what each try gave), out of GPU memory, render sizes or
// method names out of range; std::logic_error for calls out of order (a draw before upload);
// std::invalid_argument for a Bake, colours or smoothed normals that do not fit together (a
// bakeMesh or readAer Bake always does).
#include <cstdint>
#include <glm/vec3.hpp>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "aer/bake.hpp"
#include "aer/baselines.hpp"
#include "aer/camera.hpp"
#include "aer/image.hpp"
#include "aer/weights.hpp"

namespace aer {

// An OpenGL 4.5 core context. The renderer calls makeCurrent() before its GL calls; every GL object
// it creates belongs to this context, which must outlive the renderer.
class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual void makeCurrent() = 0;
  // e.g. "EGL surfaceless (Mesa): llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa 22.3.6"
  virtual std::string description() const = 0;
};

// Headless OpenGL 4.5 core through EGL, no window system needed. Tries, in order: the EGL device
// platform (EGL_EXT_platform_device) with hardware devices (GPU machines), Mesa's surfaceless
// platform (llvmpipe on CPU machines), any remaining device (Mesa's software device), the
// default display. The environment variable AER_EGL_PLATFORM=device|surfaceless|default forces
// one. Throws aer::Error listing what each try gave, with the packages to install, when none
// gives a 4.5 core context. The context is current on the calling thread when this returns.
std::unique_ptr<GlContext> createHeadlessContext();

enum class Method {
  kLambert,          // SPEC §6: I = albedo * max(0, n . v), headlight
  kAer,              // SPEC §5 / §8: the weighted blend of the baked levels and the view light
  kExaggerated,      // SPEC §6 Exaggerated Shading (baselines.hpp); needs prepareMethod
  kRadianceScaling,  // SPEC §6 Radiance Scaling, screen space (baselines.hpp)
  kHillshade,        // gdaldem hillshade: a fixed light in the model's frame (baselines.hpp)
  kHillshadeMulti,   // gdaldem hillshade -multidirectional (baselines.hpp)
};
// The registry of methods: every list of them (parsing, --help, aer compare's default rows, the
// viewer's keys and notes, the benches) iterates kMethods, in the order of the paper's figures;
// adding a method touches this table and its draw code in the renderer.
struct MethodInfo {
  Method method;
  const char* name;     // as --method takes it
  const char* summary;  // one line for --help and the viewer
};
inline constexpr MethodInfo kMethods[] = {
    {Method::kLambert, "lambert", "headlight: max(0, n . v)"},
    {Method::kAer, "aer", "the baked levels blended by on-screen size (SPEC §5, §8)"},
    {Method::kExaggerated, "exaggerated", "Exaggerated Shading (Rusinkiewicz et al. 2006)"},
    {Method::kRadianceScaling, "radiance-scaling", "Radiance Scaling (Vergne et al. 2010)"},
    {Method::kHillshade, "hillshade", "gdaldem hillshade: one light, azimuth 315, altitude 45"},
    {Method::kHillshadeMulti, "hillshade-multi", "gdaldem hillshade -multidirectional"},
};
inline constexpr size_t kMethodCount = std::size(kMethods);
// The most smoothed normal fields the renderer's Exaggerated Shading takes
// (ExaggeratedParams::scales).
inline constexpr uint32_t kMaxExaggeratedScales = 32;
const char* methodName(Method method);  // "lambert", "aer", "exaggerated", "radiance-scaling", ...
size_t methodIndex(Method method);      // its place in kMethods
// Throws aer::Error "unknown method \"x\" (choose lambert, aer, ...)".
Method parseMethod(std::string_view name);
// "lambert, aer, exaggerated or radiance-scaling", for messages and --help.
std::string methodChoices(const char* last_separator = " or ");

// Per-render parameters, with the defaults of `aer render`.
struct RenderParams {
  Method method = Method::kAer;
  uint32_t width = 1024, height = 1024;  // output pixels
  uint32_t ssaa = 1;                     // supersampling: draw ssaa*width x ssaa*height, box-filter
  glm::vec3 albedo{1.0f};                // linear RGB in [0, 1]; white
  // SPEC §11: multiply by the mesh's own colours and textures (Mesh::appearance) where it has
  // them; false draws the grey of albedo alone (--no-colour, --albedo, aer eval).
  bool colour = true;
  glm::vec3 background{0.08f};  // dark grey: the unlit (black) side stays distinguishable
  WeightParams weights;         // SPEC §5 / §8.4 options (method aer)
  // Method aer: >= 0 draws that level's baked shading alone (blend 1, no view light), as
  // `aer eval --levels-alone` and the viewer's level view show it; -1 the frame's blend.
  int solo_level = -1;
  // Method exaggerated: contrast, detail_falloff and light_angle_deg are read per frame; the
  // scales are those of the uploaded normals (prepareMethod / uploadSmoothedNormals).
  ExaggeratedParams exaggerated;
  RadianceScalingParams radiance_scaling;  // method radiance-scaling
  HillshadeParams hillshade;               // methods hillshade, hillshade-multi (in the bake's
                                           // ground frame: groundFrame(bake.params.up))
  // Method aer: the frame's weights as given instead of computed from the bake and the camera
  // (a map's tiles take the whole map's, MapPlan). Unset: computeFrameWeights.
  std::optional<FrameWeights> frame;
};

// Draws Bakes. Colours are written as they are computed (no sRGB encoding), as the paper does.
// The same renderer and inputs give byte-identical images (no timing- or order-dependent work).
class Renderer {
 public:
  explicit Renderer(GlContext& context);  // throws aer::Error if the context is not 4.5 core
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads positions, vertex normals, indices and the per-level face shading; replaces any
  // previous mesh. Throws aer::Error if the bake is inconsistent or exceeds the GPU's limits.
  // The per-frame weights are then estimated from the bake's weight_parts (weights.hpp).
  void upload(const Bake& bake);
  bool hasMesh() const;
  // Exaggerated Shading's precompute for the uploaded mesh (the smoothed normals of
  // computeSmoothedNormals on bake.mesh, all b + 1 fields), into a GPU buffer; upload() drops it.
  // Throws aer::Error when the vertex count is not the mesh's or scales > kMaxExaggeratedScales.
  void uploadSmoothedNormals(const SmoothedNormals& normals);
  bool hasSmoothedNormals() const;

  // Draws one frame into the offscreen target (params.ssaa times the output size), no readback.
  // Returns the weights used (computed for method aer; for other methods they are still reported).
  FrameWeights draw(const Camera& camera, const RenderParams& params);
  // Draws into the framebuffer `framebuffer` (0: a window's) with viewport width x height of
  // params; no supersampling. For the viewer.
  FrameWeights drawTo(uint32_t framebuffer, const Camera& camera, const RenderParams& params);
  // Blocks until the GPU has finished every command (glFinish), for timings.
  void finish();
  // Reads back the last draw() and box-filters it to the output size.
  Image readImage();
  // draw() + readImage().
  Image render(const Camera& camera, const RenderParams& params, FrameWeights* weights = nullptr);

  // ID pass: width * height values, rows top first, face id + 1 of the face seen at each pixel
  // centre, 0 for background. No supersampling; the same rasterisation as draw() at ssaa 1.
  std::vector<uint32_t> renderFaceIds(const Camera& camera, uint32_t width, uint32_t height);

  // Debug views (the viewer's display modes: one level's shading alone, patches or smooth regions
  // in colours). setFaceColors takes one RGBA8 colour per face of the uploaded bake (R in the low
  // byte, alpha unused; throws aer::Error on another count); upload() drops them.
  // drawFaceColorsTo draws them like drawTo (framebuffer, viewport params.width x height, no
  // supersampling, params.method ignored): albedo * colour * mix(1, max(0, n . v), shade_mix), the
  // headlight of lambert blended in by shade_mix in [0, 1]. Returns the frame's weights as draw().
  void setFaceColors(const std::vector<uint32_t>& rgba);
  FrameWeights drawFaceColorsTo(uint32_t framebuffer, const Camera& camera,
                                const RenderParams& params, float shade_mix);

  std::string description() const;  // GL_RENDERER and GL_VERSION

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What a method computes before its first frame, beyond the Bake (SPEC §6, paper Table 1's
// precompute columns): Exaggerated Shading's smoothed normals; nothing for the other methods.
struct MethodPrecompute {
  double seconds = 0.0;  // wall clock: geometry, smoothing and upload
  uint64_t bytes = 0;    // what the method keeps beyond the mesh (SmoothedNormals::precomputeBytes)
};
// Makes `renderer` (with `bake` uploaded) ready to draw `method`: for kExaggerated computes the
// smoothed normals of bake.mesh with `params` (unless the renderer has them already, when
// force is false) and uploads them; a no-op returning zeros for the others. Throws aer::Error as
// computeSmoothedNormals and uploadSmoothedNormals do.
// progress (progress.hpp) as computeSmoothedNormals reports it.
MethodPrecompute prepareMethod(Renderer& renderer, const Bake& bake, Method method,
                               const ExaggeratedParams& params = {}, bool force = false,
                               const ProgressCallback& progress = {});

}  // namespace aer
