#pragma once
// The per-frame weights of SPEC §5 (eq. 2 with the corrected a): one weight per level from the
// on-screen size of its typical (dominant) patch, one for the view light from the on-screen size of
// a typical face, and the normalised blend factors the renderer multiplies the baked shading with;
// for the adaptive style SPEC §9's gains by what the pixels resolve instead (kResolve), or §8.4's
// band (kBand).
// O(parts x levels) on the CPU per frame (parts: see WeightParts); no OpenGL here.
// Errors (error.hpp): WeightParts::validate throws aer::Error naming the broken invariant (readAer
// reports it as a damaged file); the weight functions take a validated bake and do not throw.
#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <span>
#include <string_view>
#include <vector>

#include "aer/camera.hpp"
#include "aer/hierarchy.hpp"
#include "aer/mesh.hpp"

namespace aer {

struct Bake;

// What the per-frame size estimate reads: parts of the surface, each summarised by its centroid
// and vector area (sum of a_f n_f over its faces), and per level what relates the parts to the
// level's typical patch. Two forms, one per style:
//  - SPEC §5 (the paper style): the parts are the base patches (level 1, within theta_base of
//    their seed, so nearly planar), and for every level the dominant patch each part belongs to.
//    A level's dominant patch is visible when one of its parts faces the camera with its centroid
//    inside the frustum; its projected area is the sum over its parts of max(0, projected area of
//    the part) (SPEC: "full (unclipped)", front-facing). level_patch and dominant_count are set.
//  - SPEC §8.4 (the adaptive style): the parts are the patches of the finest level that has at
//    most max(256, F / 64) of them (about 500 bytes per thousand faces), with their world
//    area; level_area holds each level's mean dominant patch area. A level's typical patch then
//    covers level_area[l] * mu^2 pixels, mu^2 = sum of the visible parts' projected areas / sum of
//    their world areas (the visible surface's mean magnification). area and level_area are set.
// Built by weightPartsFromHierarchy; bakeMesh stores them in the Bake and the .aer.
struct WeightParts {
  std::vector<float> centroid;       // 3 * parts: area-weighted centroid, model units
  std::vector<float> vector_area;    // 3 * parts: sum of a_f n_f (model units^2)
  std::vector<uint32_t> face_count;  // parts: >= 1 each, summing to the mesh's face count
  uint32_t level_count = 0;
  // SPEC §5 form:
  std::vector<uint32_t> level_patch;     // level_count * parts: [l * parts + p] = index of the
                                         // level-l dominant patch containing part p (dominant
                                         // patches numbered in patch id order), or kInvalid
  std::vector<uint32_t> dominant_count;  // level_count: dominant patches of each level, <= parts
  // SPEC §8.4 form:
  std::vector<float> area;        // parts: world area (model units^2), > 0 unless degenerate
  std::vector<float> level_area;  // level_count: mean world area of the dominant patches

  uint32_t partCount() const { return static_cast<uint32_t>(face_count.size()); }
  bool magnificationForm() const { return !level_area.empty(); }
  // Throws aer::Error ("weight parts: <what>") on the first broken invariant above, for a mesh
  // of face_count faces: array sizes, exactly one of the two forms, face counts, patch indices in
  // range, finite values.
  void validate(uint32_t mesh_face_count) const;
};

// SPEC §5 (the paper style, the base patches and their level membership) or SPEC §8.4 (LevelRule
// ::kSpan hierarchies: the magnification form). geometry (computeGeometry) and hierarchy
// (buildHierarchy) of the same mesh; bakeMesh calls it.
WeightParts weightPartsFromHierarchy(const Geometry& geometry, const Hierarchy& hierarchy);

// SPEC §5 eq. 2: w(s) = 0 if s < 1 or s > S_c, else 1 - a (s - b)^2 with b = (S_c + 1) / 2 and
// a = 4 / (S_c - 1)^2 (the paper prints 4 / (1 - S_c^2), an upward parabola; see SPEC).
// s and viewport_area (S_c) in pixels; S_c > 1. Result in [0, 1], w(1) = w(S_c) = 0, w(b) = 1.
float areaWeight(double s, double viewport_area);
// The same parabola over log s (option `--weight log`): 0 outside [1, S_c], 1 at sqrt(S_c).
float areaWeightLog(double s, double viewport_area);

// SPEC §8.4: the band-pass weight of an on-screen diameter d (pixels) around the target d_star:
// exp(-(log2(d / d_star))^2 / (2 width^2)), width in octaves (> 0). 0 for d <= 0.
float bandWeight(double d, double d_star, double width_octaves);

// The weight curve. kDefault is the bake's style's: kLinear for the paper's (SPEC §5, eq. 2),
// kResolve for the adaptive style (SPEC §9). kBand is SPEC §8.4's band of shares, which §9
// replaced; it stays for comparison (`--weight band`).
enum class WeightScale { kDefault, kLinear, kLog, kBand, kResolve };
// "default", "linear", "log", "band", "resolve"
const char* weightScaleName(WeightScale scale);
// The reverse of weightScaleName. Throws aer::Error
// "\"x\" is not default, linear, log, band or resolve" (callers prefix what named it:
// "--weight: ..." on the command line).
WeightScale parseWeightScale(std::string_view name);
// The curve a frame uses: scale itself, or for kDefault the style's (kResolve for parts of the
// SPEC §8.4 magnification form, kLinear otherwise).
WeightScale resolvedWeightScale(WeightScale scale, const WeightParts& parts);

struct WeightParams {
  WeightScale scale = WeightScale::kDefault;
  float view_floor = 0.0f;  // the view light's blend factor is never below this, in [0, 1]
  // kBand (SPEC §8.4): d_l is the diameter of a disc of the level's typical projected area
  // (2 sqrt(s_l / pi)), the view light's that of a face's; the levels peak at
  // d_star = band_target * viewport height, the view light at band_view_target * height (a face
  // spanning about two pixels at 512: where the mesh's own finest shape starts to be resolved).
  float band_target = 0.09f;        // in (0, 1]
  float band_view_target = 0.004f;  // in (0, 1]
  float band_width = 0.8f;          // beta, octaves, > 0
  // kResolve (SPEC §9): a level's gain is resolveGain of its typical patch's on-screen diameter,
  // in output pixels (not a share of the height: what a pixel can show does not scale with the
  // window), times resolve_contrast; the levels' signals are summed in the logit domain of the
  // tone and the exponent bounded by resolve_bound (see FrameWeights::gains).
  float resolve_low = 1.5f;        // px: below this a level's features alias; gain 0
  float resolve_high = 4.0f;       // px: from this on the gain is full; > resolve_low
  float resolve_contrast = 0.09f;  // C: log modulation per logit unit of a level's tilt
  float resolve_bound = 1.0f;      // B: the exponent is B tanh(e / B), |log modulation| < B
  float view_mix_px = 2.0f;  // kResolve: the view normal smooths where faces are under this (px)
};

// SPEC §9: the gain of a level whose typical patch spans d pixels on screen, in an image
// `height` pixels high: smoothstep(low, high, d) (0 below low: sub-pixel features fade instead of
// aliasing; 1 over the resolvable range) times 1 - smoothstep(0.6 height, 1.2 height, d) (a
// level larger than the view is the form the view light already shows). In [0, 1]; 0 for d <= 0.
float resolveGain(double d, uint32_t height, const WeightParams& params = {});
// SPEC §9 close up: every gain is multiplied by 1 / (1 + (f / kCloseUpFacePx)^2), f the
// on-screen diameter of a typical visible face (px): where faces span tens of pixels the
// per-vertex values show the triangles, and the view light takes over (paper §3.2).
inline constexpr double kCloseUpFacePx = 12.0;

// The projected area in pixels of a small planar element (area in model units^2, unit normal n,
// at point p) under a perspective camera with focal length focal_px (Camera::focalPixels):
// area * focal_px^2 * (n . (eye - p)) / z^3, z = depth of p along the view direction. This is the
// Jacobian of the perspective map, exact for an infinitesimal element; negative when the element
// faces away, 0 when p is not in front of the eye.
double projectedArea(double area, glm::vec3 n, glm::vec3 p, const Camera& camera, double focal_px);

// Result of one frame. Arrays have one entry per level (index 0 = the paper's level 1).
struct FrameWeights {
  std::vector<float> level_area;        // s_l: mean projected area of visible dominant patches (px)
  std::vector<uint32_t> level_visible;  // how many dominant patches counted as visible (§8.4 form:
                                        // visible parts, the same for every level)
  std::vector<float> level_weight;      // w_l = w(s_l); 0 when none is visible
  float view_area = 0.0f;               // s_v: mean projected area of a visible face (px)
  float object_area = 0.0f;             // band curve, magnification form: the object's (px)
  float view_weight = 0.0f;             // w_v = w(s_v); the band curve: see computeFrameWeights
  // Normalised: level_blend[l] = w_l / W, view_blend = w_v / W with W = sum_l w_l + w_v, so the
  // frame is I = albedo * (sum_l level_blend[l] E_l + view_blend V). When W = 0 every level_blend
  // is 0 and view_blend is 1 (SPEC: I = albedo * V). view_floor is applied after normalising.
  // With gains (kResolve, SPEC §9) they are not shares: level_weight[l] = g_l (resolveGain and
  // the close-up factor), level_blend[l] = resolveLevelShare(l) * resolve_contrast * g_l,
  // view_blend = 1, and the frame is
  // I = albedo * frameShoulder(exposure V (1 + (exp(B tanh(e / B)) - 1) fade)),
  // fade = smoothstep(0, 0.9, |n . v|), e = sum_l level_blend[l] toneLogit(E_l)
  // (modulationExponent); all_zero when every g_l is 0.
  std::vector<float> level_blend;
  float view_blend = 1.0f;
  bool all_zero = true;  // W == 0
  bool gains = false;    // level_blend are SPEC §9's independent gains (above)
  float bound = 1.0f;    // gains: B
  // gains: the frame's exposure (frameExposure of the mean n . v over the visible surface), a
  // factor on V M before the shoulder (1 for the band and the paper's curves), and the share of
  // brightBound's white point in the levels' bright bound (0 for the band and the curves).
  float exposure = 1.0f;
  float bright_share = 0.0f;
  float view_mix_px = 0.0f;  // the adaptive view normal smooths where faces are under this (px)
};

// SPEC §9: a level's signal at a vertex, its baked value E (in [0, 1]) back in the logit domain
// of the adaptive tone (bake.hpp AdaptiveParams floor, mid): logit((E - floor) / (1 - floor)) -
// logit((mid - floor) / (1 - floor)), i.e. the cored exposed tilt: 0 on the reference surface,
// symmetric about it (a log ratio E / mid would darken four times as far as it can lighten). E is
// clamped half an 8-bit step inside (floor, 1) first, so the result is finite (about +-6).
float toneLogit(float value, float floor, float mid);
// toneLogit of every byte value i / 255, i = 0..255: what the renderer's vertex stage looks up
// (u_logit) and frameColours indexes, so that both take the same logits without a log a level and
// vertex.
std::array<float, 256> toneLogitTable(float floor, float mid);
// tanh by its Pade form t (27 + t^2) / (27 + 9 t^2) on t in [-3, 3], +-1 beyond: within 2.5% of
// it, monotone, continuous, and no exp in the shaders (aer.*.glsl compute the same).
float tanhPade(float t);
// The log modulation of SPEC §9 for a sum e of gained signals at a vertex: B tanhPade(e / B). The
// frame's modulation is M = 1 + (exp(it) - 1) fade, faded toward occluding contours by
// fade = smoothstep(0, kGrazingFadeGains, |n . v|) as the band's is, both at the vertex
// (aer.vert.glsl forms M - 1 there, the fragments interpolate it: no transcendental and no fade
// per pixel).
float modulationExponent(float e, float bound);
// SPEC §9's bound where a level lightens (e > 0) a vertex whose view light is `view`, in a frame
// of exposure `exposure` and bright share t (FrameWeights::bright_share):
// mix(bound, clamp(log(kWhitePoint / (exposure view)), min(kBrightBoundMin, bound), bound), t).
// At t = 1 the brightest a level makes the vertex is kWhitePoint, below the shoulder's flat top,
// so that where the levels saturate (a DEM from above, whose coarse levels' tilts sum past the
// bound over much of the image) they keep their gradation instead of laying flat white; t = 0
// (every orbit view whose surface does not face the camera on the whole) keeps B. Darkening
// keeps B. aer.vert.glsl computes the same.
inline constexpr float kWhitePoint = 1.1f;
inline constexpr float kBrightBoundMin = 0.1f;
float brightBound(float view, float exposure, float bound, float bright_share);
// SPEC §9: the coarse levels' part c of e (level index >= kShareFineLevels, whose detail field
// is smoothed: the large forms) at a vertex whose view light is `view`, in a frame of exposure
// `exposure`, before it joins the fine levels' part: lightening is bounded softly, b tanhPade(c
// / b) with b = clamp(log(kCoarseWhite / (exposure view)), kCoarseBoundMin, bound), so that the
// large forms take the exposed view light at most to kCoarseWhite (white is 1); darkening is
// kCoarseDarken times c. Without it the coarse levels lightened the parts that face the camera,
// already near white, past the shoulder's top: 4.8-10.5% of the terrain's pixels and up to 13.4%
// of the relief sphere's were flat white (255) in the orbit views (Lambert 0-1.4%), and the fine
// features in them were gone (docs/adaptive.md §4, *Headroom for the fine levels*). The darkening
// gives back the large forms' contrast that their lightening no longer can there. The fine levels
// keep the whole bound: their features are what the headroom is kept for. aer.vert.glsl and
// web/src/render.js compute the same.
inline constexpr float kCoarseWhite = 1.05f;
inline constexpr float kCoarseBoundMin = 1e-3f;
inline constexpr float kCoarseDarken = 1.15f;
float coarseExponent(float coarse, float view, float exposure, float bound);
// The exponent with the two bounds: modulationExponent(e, e > 0 ? bright : bound).
float modulationExponent(float e, float bound, float bright);
// The adaptive levels' modulation fades out where |n . v| falls below this: the band's
// (SPEC §8.4), and SPEC §9's gains, whose levels all take part at once, from further out.
inline constexpr float kGrazingFade = 0.7f;
inline constexpr float kGrazingFadeGains = 0.9f;
// SPEC §9's per-level constant c_l / C for level index `level` (0 = level 1): 0.7 for levels
// 1-3, whose detail field is the vertex normals alike (detail_lag 3), so that they overlap on the
// finest features and together give about one level's contrast; times 1.45 a level above, at most
// 3: coarse levels' tilts vary slowly across the pixels, and a large feature's local contrast
// needs more of them (docs/adaptive.md §4). Except level 4 (kHaloLevel), the first whose detail
// field is smoothed: kHaloLevelShare, half the rule's 1.015, since its reference field reaches
// past the small features onto the flat ground round them, and that halo was the most of any
// level's in the noise off the features (terrain 0.96-1.16x Radiance Scaling's with 1.015,
// 0.93-1.14x with 0.5; the small features keep >= 1.05x their bar where resolved).
inline constexpr uint32_t kHaloLevel = 3;
inline constexpr float kHaloLevelShare = 0.5f;
// And the levels above it (5 and up) times kLargeLevelShare: with their lightening bounded
// below white where the view light is bright (coarseExponent), the large forms need more of them
// elsewhere (the relief sphere's large features at 3.5 radii, whose bar is 1.15: 1.13 of
// Lambert's contrast with the bound and even a darkening of 1.45 but no more share, 1.16 with
// this share and kCoarseDarken; docs/adaptive.md §4).
inline constexpr float kLargeLevelShare = 1.3f;
float resolveLevelShare(uint32_t level);
// The factor on level index `level`'s share in a bake of `levels` levels: 1 for the fine levels
// (index < kShareFineLevels, whose detail field is the vertex normals) and for bakes of up to
// kShareLevels levels; else S(3, 6) / S(3, levels), S(a, b) the sum of resolveLevelShare over
// indices a..b-1, so that seven or eight levels' coarse ones share what six levels' give instead
// of adding to it (an 8-level DEM's coarse levels would otherwise hold the modulation at its
// bound over much of the image, and lay it flat white and grey in patches).
inline constexpr uint32_t kShareLevels = 6;
inline constexpr uint32_t kShareFineLevels = 3;
float resolveShareScale(uint32_t level, uint32_t levels);
// SPEC §9's soft shoulder on the frame's value x = exposure V M: x up to s = kShoulderStart,
// then s + (1 - s) (t - t^2 / 4), t = min((x - s) / (1 - s), 2): a quadratic knee, continuous
// in value and slope, reaching 1 at x = s + 2 (1 - s) (1.25), so that lightened parts keep their
// shape instead of clipping to flat white at 1. Within 0.03 of a tanh shoulder at a few
// multiplies a pixel (the tanh cost llvmpipe 3% of the frame; the rational s + (1 - s) t / (1 +
// t) 5-20% of the contrast). aer.frag.glsl computes the same.
inline constexpr float kShoulderStart = 0.75f;
// SPEC §9: the mean view light above which a frame is exposed down (FrameWeights::exposure), so
// that the levels can lighten as well as darken a surface that faces the view (a DEM from above
// is about 0.99; a terrain seen from 30 degrees about 0.65, which keeps exposure 1). Between
// kHeadroom and 1 the exposed mean goes from kHeadroom down to kFacingBase (the adaptive tone's
// default mid, where a hillshade puts flat ground: sin 45 = 0.71), and the bright share
// (brightBound) from 0 to 1 by smoothstep(kHeadroom, kFacingFull, mean): where the view light
// is flat the levels hold all the form, as a hillshade's light does. frameExposure gives both.
inline constexpr float kHeadroom = 0.85f;
inline constexpr float kFacingBase = 0.72f;
inline constexpr float kFacingFull = 0.95f;
struct FrameExposure {
  float exposure = 1.0f;
  float bright_share = 0.0f;
};
FrameExposure frameExposure(double mean_view);
float frameShoulder(float x);

// Why parts and not per-level summaries (each dominant patch as one part of vector area
// area * pn): pn is eq. 1's normal smoothed over two rings of neighbours, which on coarse curved
// patches (the relief sphere's top level) is far from the patch's own orientation, and that
// estimate erred by up to +70% there; the parts stay within 25% on every level
// (tests/test_render.cpp).

// One frame's weights, O(parts x levels): first each level's typical projected area s_l (by the
// parts' form, above) and the view light's s_v, the face-weighted mean projected area of the
// visible parts (sum of their projected areas / sum of their face counts; with none visible,
// mean_face_area projected at the sphere centre, facing the camera); then the curve of
// params.scale (kDefault: kResolve for parts of the magnification form, else kLinear) over them.
// With kResolve (SPEC §9) the levels' weights are gains, not normalised (FrameWeights::gains),
// times the close-up factor, and the frame's exposure comes from the visible parts' mean n . v.
// With kBand the view light's weight is that of a face (the finest "level": full once a face spans
// band_view_target of the height, growing with it beyond) plus that of the whole object as the
// coarsest (a disc of the bounding radius), SPEC §8.4.
// width, height: the output viewport in pixels (S_c = width * height), not the supersampled one.
// With an orthographic camera the projected areas do not depend on depth (Camera::projectedArea).
FrameWeights computeFrameWeights(const WeightParts& parts, float mean_face_area,
                                 const BoundingSphere& sphere, const Camera& camera, uint32_t width,
                                 uint32_t height, const WeightParams& params = {});
// The same from the Bake's weight_parts, mean_face_area and sphere (what the renderer does).
FrameWeights computeFrameWeights(const Bake& bake, const Camera& camera, uint32_t width,
                                 uint32_t height, const WeightParams& params = {});

// The blend of SPEC §5 for one pixel on the CPU, the reference the shader is tested against:
// sum_l level_blend[l] * level_value[l] / 255 + view_blend * max(0, n . v), times albedo.
glm::vec3 blendPixel(const FrameWeights& weights, std::span<const uint8_t> level_value,
                     float n_dot_v, glm::vec3 albedo);

// SPEC §8.4, the adaptive style's view light: its normal at a vertex at p is
// mix(n_v, smoothed n_v, viewNormalMix(...)), the smoothed normals those of smoothVertexNormals
// (kViewLightSmoothingPasses): 0 where a face spans kViewNormalMixTarget times the view light's
// target on screen (band_view_target of the height) or more, rising to 1 as the face shrinks
// toward nothing, so that features the pixels cannot resolve leave the image instead of aliasing
// (1.5 times the target: a face of one to two pixels still aliases the vertex normals' relief
// into the plain surface around it, docs/adaptive.md §3). A face's size at p
// is the diameter of a disc of mean_face_area at p's depth (perspective), or anywhere
// (orthographic). aer.vert.glsl evaluates the same per vertex.
// With kResolve (SPEC §9) the target is WeightParams::view_mix_px alone (2 px): only faces of
// about a pixel and less smooth, since the levels' gains already fade what the pixels cannot
// show (a target of 1 px left 3% more noise off the features close up, docs/adaptive.md).
inline constexpr float kViewNormalMixTarget = 1.5f;
// The face size (px) below which the view normal smooths: view_mix_px for kResolve and kDefault
// (the adaptive style's), kViewNormalMixTarget * band_view_target * height for the others.
float viewNormalMixTargetPx(const WeightParams& params, uint32_t height);
float viewNormalMix(const Camera& camera, glm::vec3 p, float mean_face_area, uint32_t height,
                    const WeightParams& params = {});

// SPEC §8.4's view light, V = max(|n . v|, |n_face . v| / 2) (aer.frag.glsl), has its floor of
// half the face's own light for faces whose vertex normals average faces far apart (a welded
// cube's corners, a coarse tetrahedron), where the interpolated normal turns edge-on in the middle
// of a face that looks at the camera and a black band would cross it. A face whose three vertex
// normals and three smoothed normals (smoothVertexNormals, kViewLightSmoothingPasses) all lie
// within kViewFloorAngleDeg of its own normal is drawn without the floor: its interpolated and
// mixed normals stay within that angle of the face's, so the floor could lift its light by at most
// sin(10 deg) / 2 = 0.087, and only where the face is seen within 10 degrees of edge-on (an
// occluding contour). On a CPU rasteriser the floor's screen derivatives cost a twentieth of the
// frame (docs/benchmarks.md); the generated terrain and relief sphere have 6% and 2% of their
// faces beyond 10 degrees.
inline constexpr double kViewFloorAngleDeg = 10.0;
// 1 for each face drawn with the floor (and every face of no area), 0 for the others; in double
// from the float inputs (web/src/render.js computes the same). The faces are mesh.indices', or
// `triangles` where given (3 mesh vertex ids a face, e.g. a draw split's faces mapped back).
// vertex_normals, smooth_normals: 3 * vertices, unit.
std::vector<uint8_t> viewFloorFaces(const Mesh& mesh, const std::vector<float>& vertex_normals,
                                    const std::vector<float>& smooth_normals,
                                    std::span<const uint32_t> triangles = {});

// One frame of aer baked into colours, for viewers that know nothing of aer (`aer export`). The
// view light is evaluated per vertex, V_v = max(0, n . normalise(eye.xyz - p_v eye.w)) (the
// adaptive style: the absolute value, two-sided), eye homogeneous as Camera::eyeHomogeneous
// gives it, n the vertex normal (the adaptive style: mixed as viewNormalMix says); the renderer
// evaluates it per pixel from the interpolated normal;
// everything else is the frame: paper (SPEC §5) e + w_v V, adaptive (SPEC §8.4)
// min(1, V (1 + (w_v + e / mid - 1) smoothstep(0, 0.7, V_v))) (the levels fade toward
// occluding contours; V_v before the face floor).
// Face colours (3 * faces bytes): round(255 clamp(blendPixel(weights, E(f), mean of f's three
// V_v, albedo))) (the adaptive style: the mean of its vertices' colours, or where the face looks
// at the eye more than that mean V, the frame with half its own light, as the renderer's floor
// does on the faces viewFloorFaces gives it), i.e. the image's values at the face's vertices,
// averaged as the bake averages its vertex brightness (SPEC §4). Vertex colours (3 * vertices
// bytes): the area-weighted mean of the enhancement term over the incident faces, plus the vertex's
// own view term (a smooth approximation for viewers that interpolate colours; a vertex of no valid
// face gets the view term alone). weights: computeFrameWeights for the same bake and camera. albedo
// in [0, 1].
enum class ColourAt { kFace, kVertex };
std::vector<uint8_t> frameColours(const Bake& bake, const FrameWeights& weights,
                                  const Camera& camera, uint32_t height, glm::vec3 albedo,
                                  ColourAt at, const WeightParams& params = {});

}  // namespace aer
