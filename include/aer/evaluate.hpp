#pragma once
// Image metrics that turn the paper's visual claims (§4, Figs. 8 and 9; SPEC §7) into numbers:
// per feature class, the local contrast of a rendered image inside the pixels that show that class,
// and a noise figure outside every feature. No OpenGL here: the inputs are a grey image, the ID
// image of the same camera (Renderer::renderFaceIds: face id + 1 per pixel, 0 for background) and
// the per-face feature tags of the generated models (Mesh::face_feature). docs/evaluation.md
// gives the definitions with the measured tables; `aer eval` drives it.
//
// Definitions (all images width x height, rows top first, pixel p = y * width + x):
//   covered      ID != 0.
//   interior     covered, and all 8 neighbours inside the image and covered (the 1-pixel erosion
//                that keeps the outer silhouette, where brightness jumps to the background, out).
//   class(p)     the Feature of the face seen at p (1 small, 2 mid, 3 large, 0 none).
//   mask_c       interior pixels with class c (not eroded against other classes: a feature's
//                contrast lives at its border with the rest of the surface).
//   component    a connected feature on the mesh: faces of the same class joined over shared
//                edges (featureComponents). Without a mesh (images made in code): 4-connected
//                pixels of the same class.
//   D_c          the on-screen diameter of class c. A component's diameter is that of the largest
//                disc inside its visible pixels: 2 e + 1, e the largest Euclidean distance from
//                one of its pixels to its boundary (a pixel of it with a 4-neighbour outside it,
//                or on the image edge), so a square or disc of odd side s gives s and a band
//                of odd width t gives t (disc centres are pixel centres: even sides lose one). D_c
//                is the pixel-weighted median over the components of class c that show: the
//                diameter of the component its middle pixel belongs to, with the class's pixels
//                ordered by their component's diameter (fragments that a few pixels of a feature
//                make at a silhouette or around a finer feature do not decide it).
//   W_c          the window: the odd box side nearest D_c, at least 3: 2 floor(D_c / 2) + 1.
//   mu_c(p)      the mean of I over the covered pixels of the W_c x W_c box centred at p (clipped
//                to the image), from summed-area tables, so background never enters.
//   contrast_c   sqrt( mean_{p in mask_c} (I_p - mu_c(p))^2 ) / mean_{p in mask_c} I_p;
//                0 for a flat image; NaN when mask_c is empty or its mean brightness is 0.
//   plain        interior pixels of class 0 whose 4 neighbours are interior and of class 0 too
//                (so the Laplacian's stencil sees no feature and no background: in a
//                supersampled image the pixels next to the silhouette are partly background
//                although their centres are covered, and at 1.2 radii those few pixels made 80%
//                of the generated terrain's noise figure for every method).
//   noise        sqrt( mean_{p in plain} L_p^2 ) / mean_{p in plain} I_p, with the 5-point
//                Laplacian L_p = 4 I_p - I_left - I_right - I_up - I_down: the RMS of the
//                high-frequency part relative to the brightness there; noise_energy is the
//                unnormalised mean L_p^2 (I in [0, 1]). NaN when plain is empty.
// Enhancement of class c for a method = its contrast_c / Lambert's contrast_c for the same camera
// (computed by the caller; `aer eval` does).
// Errors (error.hpp): std::invalid_argument when the images, ID image, masks and per-face arrays
// handed in do not match in size; no aer::Error (nothing here reads user input).
#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <span>
#include <vector>

#include "aer/image.hpp"
#include "aer/mesh.hpp"

namespace aer {

struct FaceAdjacency;

inline constexpr uint32_t kFeatureClassCount = 3;  // small, mid, large: Feature 1..3
// "small", "mid", "large" for class index 0..2 (Feature 1..3).
const char* featureClassName(uint32_t class_index);

// A grey image: width * height values, rows top first, nominally in [0, 1].
struct GreyImage {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<float> value;
};
// (R + G + B) / (3 * 255) per pixel, or channel / 255 for channel 0..2; alpha ignored. `aer eval`
// reads the green channel of images drawn in grey over pure red: a supersampled edge pixel then
// counts its covered share only, not the red of the background mixed into it.
GreyImage greyImage(const Image& image, int channel = -1);

// Per face, the id of its connected feature component (faces of the same non-zero Feature joined
// over the adjacency's edges), numbered 0.. in order of their lowest face; kInvalid for faces of
// class 0 and for every face when the mesh has no tags. adjacency = buildFaceAdjacency(mesh).
std::vector<uint32_t> featureComponents(const Mesh& mesh, const FaceAdjacency& adjacency);

// On-screen size of one feature class for one camera.
struct FeatureScale {
  uint32_t components = 0;   // components with at least one covered pixel
  float diameter_px = 0.0f;  // D_c (pixel-weighted median inscribed diameter); 0 when none shows
  uint32_t window_px = 0;    // W_c; 0 when no component shows
  uint32_t mask_pixels = 0;  // |mask_c|
};

// Everything that depends on the ID image and the tags only, shared by every method's image.
struct EvalLayout {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> pixel_class;  // 0..3 per pixel; 255 for background
  std::vector<uint8_t> interior;     // 1 where interior (see above)
  std::vector<uint8_t> plain;        // 1 where plain
  std::array<FeatureScale, kFeatureClassCount> scale;
  uint32_t covered_pixels = 0;
  uint32_t plain_pixels = 0;
};

// ids: width * height values (face id + 1, 0 background); face_feature: one Feature per face
// (ids must be <= its size; throws aer::Error otherwise, or when it is empty while ids are not all
// background). face_component: featureComponents() of the mesh, or empty for 4-connected pixel
// components of each class.
EvalLayout evalLayout(std::span<const uint32_t> ids, uint32_t width, uint32_t height,
                      std::span<const uint8_t> face_feature,
                      std::span<const uint32_t> face_component = {});

// Local contrast of the pixels where mask != 0, against the box mean over the pixels where
// support != 0 (window_px odd, >= 1): sqrt(mean (I - mu)^2) / mean I over the mask. NaN when the
// mask is empty or its mean is 0; 0 for a flat image. mask and support have width * height bytes.
struct ContrastValue {
  double contrast = 0.0;  // rms / mean
  double rms = 0.0;
  double mean = 0.0;
  uint32_t pixels = 0;
};
ContrastValue localContrast(const GreyImage& image, std::span<const uint8_t> mask,
                            std::span<const uint8_t> support, uint32_t window_px);

// Laplacian energy over the pixels where mask != 0 (every such pixel must have its 4 neighbours
// inside the image). NaN fields when the mask is empty.
struct NoiseValue {
  double noise = 0.0;   // sqrt(mean L^2) / mean I
  double energy = 0.0;  // mean L^2
  double mean = 0.0;    // mean I
  uint32_t pixels = 0;
};
NoiseValue laplacianNoise(const GreyImage& image, std::span<const uint8_t> mask);

// The metrics of one rendered image under a layout of the same size.
struct ImageMetrics {
  std::array<ContrastValue, kFeatureClassCount> contrast;  // per class, with W_c of the layout
  NoiseValue noise;
};
ImageMetrics evaluateImage(const GreyImage& image, const EvalLayout& layout);

// Pixels whose RGB differs from background (8-bit, exact): the silhouette of a rendered image
// drawn over a background colour no shaded pixel can have (`aer eval` draws over pure red; every
// method shades grey when the albedo is white). One byte per pixel, 1 covered.
std::vector<uint8_t> silhouetteMask(const Image& image, const uint8_t background_rgb[3]);

// Band tags for any height field (SPEC §9; `aer eval` on a mesh without feature tags): the
// class of each face from the height's band energies, so that the per-class measures run on real
// DEMs too. The surface is seen as z = up . p over the ground plane (groundFrame(up)), rasterised
// over its triangles at a cell of the median edge length (coarser where that would pass 16M
// cells; cells no triangle covers are left out of every sum). With widths w_1 < w_2 < w_3 (model
// units; features about that wide), band k's energy at a cell is the slope of a difference of
// Gaussians of the height, |grad (G(w_k / 6) - G(w_k / 3)) * z| (G(s): a Gaussian of standard
// deviation s, as three box passes), its local RMS over G(w_k / 3), divided by its own 80th
// percentile over the covered cells. A face takes the band of the largest of the three at its
// centroid's cell, Feature kSmall, kMid, kLarge for bands 1-3, or kNone where that is under 1.
// (The slope, not the height itself: taller, larger features leak into every finer band of the
// height and win it; the slope makes features of equal steepness equal. docs/evaluation.md.)
// Throws aer::Error on widths that are not positive, finite and increasing, or a mesh without
// faces.
std::vector<uint8_t> heightBandTags(const Mesh& mesh, glm::vec3 up,
                                    const std::array<float, 3>& widths);

// Whether the mesh is a height field seen along up: every face of positive area faces up
// (normal . up > 0), so that no two sheets lie over the same ground point.
bool isHeightField(const Mesh& mesh, glm::vec3 up);

// The default widths of heightBandTags: 2, 10 and 50 median edge lengths (SPEC §9: cells of a
// DEM's grid).
std::array<float, 3> defaultBandWidths(const Mesh& mesh);

}  // namespace aer
