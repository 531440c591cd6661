#pragma once
// The methods the paper compares against (SPEC §6), CPU side: their precompute and a CPU
// reference of their shading, which the GPU passes in src/gl/ must match.
//
// Index
//   [SECTION] Exaggerated Shading   Rusinkiewicz, Burns, DeCarlo, SIGGRAPH 2006 (paper ref. [13])
//   [SECTION] Radiance Scaling      Vergne et al. 2010 (paper ref. [6]); screen space
//   [SECTION] Hillshade             gdaldem hillshade and its -multidirectional form (issue 26)
// Errors (error.hpp): aer::Error for parameters out of range (each function says which);
// std::invalid_argument for a geometry of another mesh.
#include <cstddef>
#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "aer/camera.hpp"
#include "aer/mesh.hpp"
#include "aer/progress.hpp"

namespace aer {

//-------------------------------------------------------------------------------------------------
// [SECTION] Exaggerated Shading
//-------------------------------------------------------------------------------------------------
// Definitions, in the ES paper's notation; where it leaves a choice, ours is stated.
//
// Normals. Scales σ_i = σ_0 * r^i with σ_0 = sigma0_edges * median edge length (0.4) and
// r = scale_ratio (√2): the values of the ES paper's implementation (xs, on trimesh2, whose
// feature_size() is the median edge length). ñ_i, i = 1..b, is n smoothed at σ_i, every scale
// computed from the ORIGINAL normals n (not from ñ_{i-1}):
//     ñ_i(v) = normalise( Σ_j K(|p_j - p_v| / σ_i) * (n_v . n_j) * A_j * n_j ),
// where A_j is one third of the area of the faces around j and K is the compactly supported
// quartic K(t) = (1 - t^2 / 2.5^2)^2 for t < 2.5, else 0 (close to the Gaussian exp(-t^2/2)
// inside; the kernel of Rusinkiewicz's trimesh2 `diffuse_normals`, which xs uses). The sum runs
// over the vertices a flood fill from v reaches over mesh edges through vertices j with
// |p_j - p_v| < 2.5 σ_i and n_v . n_j > 0 (so not across a fold, nor onto a disconnected part
// that happens to be near); v itself always counts, with weight A_v.
// ñ_0 = n, the mesh's own vertex normal (SPEC §1), with scale σ_0 in the weights below. Our one
// departure from xs, which smooths ñ_0 at σ_0 too: there the kernel's support, 2.5 σ_0, is one
// median edge, so that smoothing reaches only neighbours nearer than the median edge, with small
// weights, and ñ_0 ≈ n (measured on the generated terrain and relief sphere: 0.05 and 0.03
// degrees apart on average, 2.3 and 2.5 at most); taking n itself makes b = 0 reduce exactly to
// half-Lambert and saves a pass.
//
// Shading (the ES paper's multi-scale formula), for a unit light l in mesh coordinates:
//   l_{i+1} = normalise( l - (l . ñ_{i+1}) ñ_{i+1} )  l projected on ñ_{i+1}'s tangent plane
//   c_i     = clamp( a * (ñ_i . l_{i+1}), -1, 1 )     i = 0 .. b-1  (detail at scale i)
//   c_b     = ñ_b . l                                  base coat: coarsest normal, true light
//   I       = albedo * ( 1/2 + 1/2 * Σ_{i=0..b} k_i c_i ),  k_i = σ_i^-λ / Σ_{j=0..b} σ_j^-λ
// Since Σ k_i = 1 and |c_i| <= 1, I lies in [0, albedo]. When l is parallel to ñ_{i+1}
// (|l - (l . ñ_{i+1}) ñ_{i+1}|^2 < 1e-12) the tangent light has no direction and c_i = 0: the
// term drops out rather than picking an arbitrary direction.
// b = 0 is allowed: only the base coat on the original normals, I = albedo (1/2 + 1/2 n . l)
// for every contrast (the "one scale, contrast 1" reduction: one normal field, no exaggeration).
//
// Parameters. The ES paper leaves a and λ to the user (its talk shows a = 1, 2, 4, 8 for the
// single-scale form 1/2 + 1/2 clamp(a n . l), and k_i ∝ σ_i, 1, σ_i^-1, σ_i^-2 as styles).
// With the light in the tangent plane of the next coarser normal, ñ_i . l_{i+1} is the sine of
// the tilt between neighbouring scales, which is small: on the generated terrain (161k faces)
// its 90th percentile is 0.005 at the fine scales to 0.06 at the coarsest. a = 20 saturates
// (the paper's toon-like hard transition) the steepest 8-16% of the two coarsest detail terms
// and leaves the rest graded; a = 10 leaves the terrain's hills faint. λ = 0 (the talk's
// "k_i const") gives every term, base coat included, 1/(b+1); λ = 0.5 already takes the base
// coat to 0.033 and the hills fade, λ < 0 favours the large shapes.
struct ExaggeratedParams {
  uint32_t scales = 10;             // b: smoothed normal fields ñ_1..ñ_b (SPEC §6: 10 scales)
  float contrast = 20.0f;           // a, the exaggeration (>= 0)
  float detail_falloff = 0.0f;      // λ: k_i ∝ σ_i^-λ (0: equal weights; > 0 favours detail)
  float sigma0_edges = 0.4f;        // σ_0 in median edge lengths (> 0)
  float scale_ratio = 1.41421356f;  // σ_{i+1} / σ_i (> 1)
  // The light follows the camera (exaggeratedLight): the direction toward the camera turned by
  // this angle toward the image's upper left. Used by the renderer, not by the precompute.
  float light_angle_deg = 45.0f;
};

// The precompute of Exaggerated Shading: b + 1 normal fields, field 0 the original normals.
struct SmoothedNormals {
  uint32_t vertex_count = 0;
  uint32_t scales = 0;              // b, smoothed fields; fieldCount() = b + 1
  float median_edge = 0.0f;         // median length of the mesh's distinct edges (upper median)
  std::vector<float> sigma;         // b + 1: σ_i in mesh units (σ_0: ñ_0 = n is not smoothed)
  std::vector<float> normals;       // (b + 1) * vertex_count * 3: ñ_i(v) at
                                    // [(i * vertex_count + v) * 3 + xyz], unit
  uint64_t kernel_evaluations = 0;  // Σ over scales and vertices of the gathered vertex counts

  uint32_t fieldCount() const { return scales + 1; }
  glm::vec3 normal(uint32_t field, uint32_t v) const {
    const size_t o = (static_cast<size_t>(field) * vertex_count + v) * 3;
    return {normals[o], normals[o + 1], normals[o + 2]};
  }
  // What ES stores beyond the mesh and its normals: b fields of float3 per vertex (12 b bytes
  // per vertex; field 0 is the mesh's own vertex normals, which every method has).
  size_t precomputeBytes() const {
    return static_cast<size_t>(scales) * vertex_count * 3 * sizeof(float);
  }
  // Throws aer::Error naming the first broken invariant: sizes, finite unit normals (within
  // 1e-4), finite non-negative non-decreasing sigma.
  void validate() const;
};

// Computes ñ_1..ñ_b (and copies ñ_0 = geometry.vertex_normals). `geometry` must belong to
// `mesh` (computeGeometry); its vertex normals must be unit. Deterministic: each vertex's result
// depends only on the inputs (OpenMP over vertices, no shared accumulation). Cost: about
// Σ_{i=1..b} π (2.5 σ_i / e)^2 = π Σ 2^i ≈ 6400 kernel evaluations per vertex at the defaults on
// a regular mesh with edge e (the coarsest scale, σ_10 = 12.8 e, reaches 32 edges: half the
// total), with one flood fill per vertex shared by all scales (each scale's region contains the
// previous one's).
// progress (progress.hpp) gets ("smoothing normals", share of the vertices done) from the
// calling thread about every 1%; an exception it throws stops the work and propagates.
SmoothedNormals computeSmoothedNormals(const Mesh& mesh, const Geometry& geometry,
                                       const ExaggeratedParams& params,
                                       const ProgressCallback& progress = {});

// k_0..k_b of the shading formula for these fields and λ = params.detail_falloff; sums to 1.
// (The GPU pass uploads these as uniforms.)
std::vector<float> exaggeratedScaleWeights(const SmoothedNormals& normals,
                                           const ExaggeratedParams& params);

// CPU reference of the shading formula at vertex v: I / albedo, in [0, 1]. `light` is unit, in
// the space of the mesh's positions (world space for an unmoved mesh). Uses normals.scales as b
// and params.contrast, params.detail_falloff. The overload with `weights`
// (exaggeratedScaleWeights) skips recomputing them.
float exaggeratedShade(const SmoothedNormals& normals, uint32_t v, glm::vec3 light,
                       const ExaggeratedParams& params);
float exaggeratedShade(const SmoothedNormals& normals, uint32_t v, glm::vec3 light,
                       const ExaggeratedParams& params, const std::vector<float>& weights);

// The light of the renderer's Exaggerated Shading pass, in world space: with b the unit vector
// from the target toward the eye, r and u the image's right and up (orthonormal, from the pose),
//   l = cos(θ) b + sin(θ) (u - r) / √2,   θ = light_angle_deg,
// a directional light that moves with the camera and comes from the upper left (θ = 0 is a
// headlight; 45, the default, is halfway between the view direction and the image plane's
// upper-left diagonal). Unit. Precondition: the pose is valid (makeCamera accepts it).
glm::vec3 exaggeratedLight(const CameraPose& pose, float light_angle_deg);

//-------------------------------------------------------------------------------------------------
// [SECTION] Radiance Scaling
//-------------------------------------------------------------------------------------------------
// Vergne, Pacanowski, Barla, Granier, Schlick, "Radiance Scaling for Versatile Surface
// Enhancement", I3D 2010 (and "Improving Shape Depiction under Arbitrary Rendering", TVCG 2011).
// Screen space, two passes, with the constants of the authors' own implementation (Vergne and
// Dumas, MeshLab's render_radiance_scaling plugin, 2010); where they are ours, it says so.
//
// Pass 1, per pixel of the mesh (src/gl/shaders/rs_buffers.frag.glsl), from the interpolated
// vertex normal: n_w = normalise(n) in world space, n = R_view n_w in view space (x right, y up,
// z toward the viewer), and
//   δ = max(0, n_w . normalise(eye - p))                the Lambert headlight of SPEC §6, as is
//   g = -(n.x, n.y) * (1 / max(n.z, ε))^f              the depth field's gradient, ε = 0.01
//   d = (-z_view - z_c) / (2 r)                         linear depth in bounding-sphere diameters
//                                                       (z_c: the sphere centre's depth)
// The exact gradient of a height field is -(n.x, n.y) / n.z (f = 1); f = foreshortening = 0.4
// (the implementation's value) compensates foreshortening only partly, so that grazing parts,
// where 1 / n.z explodes, do not swamp the rest. (d in model diameters is our choice; the jump
// thresholds below are then fractions of the model's size, at any distance.)
// Pass 2, per output pixel X (radiance_scaling.frag.glsl), with the 8 neighbours A B C / D X E /
// F G H at ±h pixels (h = the supersampling factor, so that a "pixel" is an output pixel):
//   H  = ((g_x(E) - g_x(D)) + (g_y(B) - g_y(G))) / 2   divergence of g, central differences
//                                                       over 2 pixels, not divided by the step
//   w  = (1/8) Σ_N s(|d_N - d_X|),  s(t) = smoothstep(0.96, 0.97, max(1 - t, 0.9))
//        (s = 1 for a depth step t <= 0.03, 0 for t >= 0.04: neighbours across a silhouette
//        or depth jump do not count; background neighbours always count as jumps)
//   κ  = ± tanh(-H * 15 γ / 3.11622) * max(w - 1/2, 0)  γ = enhancement in [0, 1]; - with invert
//        (tanh(3.11622) = 0.996: at γ = 1, |H| = 0.21 per pixel gives tanh(1) = 0.76 and 0.65
//        gives 0.996; the weight makes |κ| <= 1/2 inside the surface and 0 at silhouettes)
//   I  = albedo * min(1, δ σ(δ, κ))
// with the scaling function (the RS paper's σ; its "warp" in the implementation), α = 0.1:
//   σ(δ, c) = (α e^-c + δ (1 - α - α e^-c)) / (α + δ (e^-c - α - α e^-c)),
// a rational function with σ(0, c) = e^-c, σ(α, c) = 1, σ(1, c) = e^c, monotone in δ (rising for
// c > 0, falling for c < 0; the denominator is positive on [0, 1]), σ(δ, 0) = 1.
// Signs: on a bump toward the viewer g points inward, H < 0 and κ > 0, so every δ > α is
// scaled up (convex parts brighten) and the dark ones down; dents the reverse. γ = 0 is Lambert
// exactly. Background pixels keep the background colour: the silhouette is Lambert's.
struct RadianceScalingParams {
  float enhancement = 0.5f;     // γ in [0, 1] (the paper's and the plugin's default 0.5)
  bool invert = false;          // swap convex and concave (κ -> -κ)
  float alpha = 0.1f;           // α: the reflectance σ leaves unchanged, in (0, 1)
  float foreshortening = 0.4f;  // f, in [0, 1]
};

// σ(δ, c) above, for δ in [0, 1]; the renderer's shader evaluates the same expression.
float radianceScalingSigma(float delta, float c, float alpha = 0.1f);
// κ before the silhouette weight and the sign of invert: tanh(-divergence * 15 γ / 3.11622).
float radianceScalingCurvature(float divergence, float enhancement);

//-------------------------------------------------------------------------------------------------
// [SECTION] Hillshade
//-------------------------------------------------------------------------------------------------
// The terrain users' reference: a fixed directional light in the model's frame, Lambertian, as
// `gdaldem hillshade` computes it (there from the DEM's Horn gradient, here from the vertex
// normal). The light at azimuth az (degrees clockwise from north) and altitude alt (degrees above
// the ground) is L = cos(alt) (sin(az) east + cos(az) north) + sin(alt) up, in the ground frame
// of the model's up axis (groundFrame: for up +z, east +x and north +y, the DEM convention).
//   hillshade:       I = albedo * max(0, n . L)       (gdaldem: 1 + 254 max(0, n . L))
//   hillshade-multi: gdaldem -multidirectional's four lights at 225, 270, 315 and 360 degrees
//     (the azimuth is not used), weighted by the aspect (Mark 1992): with a = n . east,
//     b = n . north, w = ((a^2+b^2)/2 + ab, a^2, (a^2+b^2)/2 - ab, b^2) / (2 (a^2+b^2)),
//     I = albedo * sum_k w_k max(0, n . L_k); on flat ground (a = b = 0) sin(alt).
struct HillshadeParams {
  float azimuth_deg = 315.0f;  // gdaldem -az; any value (wrapped)
  float altitude_deg = 45.0f;  // gdaldem -alt, in [0, 90]
};

// The east and north of a model whose up axis is `up`: camera.hpp orbitFrame's side and -front,
// so that north is what a view straight down shows at the top: +y made orthogonal to up (-z when
// up is +-y), east = north x up, (east, north, up) right-handed; up +z gives +x, +y. Throws
// aer::Error on a zero or non-finite up, as orbitFrame does.
struct GroundFrame {
  glm::vec3 east, north, up;
};
// gdaldem -multidirectional's four lights (degrees clockwise from north), in the order of the
// weights above.
inline constexpr float kMultiHillshadeAzimuths[4] = {225.0f, 270.0f, 315.0f, 360.0f};
GroundFrame groundFrame(glm::vec3 up);
// L above, unit.
glm::vec3 hillshadeLight(const GroundFrame& frame, float azimuth_deg, float altitude_deg);
// I / albedo above for a unit normal n: the CPU reference the renderer's shader is tested against.
float hillshadeValue(glm::vec3 n, const GroundFrame& frame, const HillshadeParams& params,
                     bool multidirectional);

}  // namespace aer
