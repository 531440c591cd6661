#pragma once
// The camera of every render (SPEC §5): a pose (eye, target, up, vertical field of view), usually
// made by orbiting the model's bounding sphere, plus the near/far planes fitted to that sphere.
// No OpenGL here; matrices follow OpenGL conventions (right-handed view space looking down -z,
// clip-space depth in [-1, 1]) so that the renderer and the per-frame weights share them.
// Errors (error.hpp): aer::Error for unusable cameras and camera files (each function says which);
// the matrix functions of a Camera that makeCamera returned do not throw.
#include <cstdint>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <string>

#include "aer/mesh.hpp"

namespace aer {

enum class Projection : uint8_t { kPerspective = 0, kOrthographic = 1 };
const char* projectionName(Projection projection);  // "perspective", "ortho"
// "perspective" or "ortho" (also "orthographic"); throws aer::Error naming the choices.
Projection parseProjection(const std::string& text);

// What a camera file holds ({"eye": [x,y,z], "target": [x,y,z], "up": [x,y,z], "fov_deg": 40},
// and for an orthographic camera "projection": "ortho", "ortho_height": h).
// Units: model units; fov_deg is the vertical field of view in degrees, in (0, 180). An
// orthographic camera looks from eye toward target too (its clip planes and its headlight's
// direction come from them) and shows a view ortho_height model units high; fov_deg is kept but
// not used for its projection.
struct CameraPose {
  glm::vec3 eye{0.0f, -2.5f, 0.0f};
  glm::vec3 target{0.0f};
  glm::vec3 up{0.0f, 0.0f, 1.0f};
  float fov_deg = 40.0f;
  Projection projection = Projection::kPerspective;
  float ortho_height = 0.0f;  // orthographic only: > 0
  // Orthographic only: the view's width in model units when > 0 (pixels then need not be square:
  // the map of a geographic DEM, whose cells are not, aer map); 0: ortho_height times the
  // viewport's aspect.
  float ortho_width = 0.0f;
};

// The frame an orbit turns in, for a model whose up is `up`: `front` points from the model toward
// the camera at azimuth 0 and `side` toward screen right there (side = up x front); unit,
// orthogonal. Up +z (aer's own frame, the generators'): front -y, side +x. Up +y (glTF, most
// scans): front +z, side +x, glTF's "the front of an asset faces +Z". Otherwise front is -y made
// perpendicular to up, or +z where up is along y. Throws aer::Error on a zero or non-finite up.
struct OrbitFrame {
  glm::vec3 up, front, side;
};
OrbitFrame orbitFrame(glm::vec3 up);

// SPEC §3.1's default key direction for a model whose up is `up`: up-left-front in its orbit
// frame, 2 up + front - side with the frame's unit vectors, not normalised (BakeParams::key_light
// is normalised on use): exactly (-1, -1, 2) for +z (BakeParams' default) and (-1, 2, 1) for +y.
glm::vec3 keyLightForUp(glm::vec3 up);

// The value of the apps' --up option: "x", "y", "z", "-x", "-y" or "-z" as a unit axis; anything
// else throws aer::Error "up axis ...".
glm::vec3 parseUpAxis(const std::string& text);
// The reverse: "z", "-y", ... for an axis parseUpAxis gives, "(x, y, z)" (%g) for any other vector.
std::string upAxisText(glm::vec3 up);

// An orbit around the bounding-sphere centre, in orbitFrame(up). With up = +z: azimuth 0 puts the
// camera on the -y side looking toward +y (front view, +x to the right), azimuth 90 on the +x
// side (counter-clockwise about up, seen from above); elevation 90 looks straight down. distance
// is in bounding-sphere radii, measured from the centre to the eye.
// With Projection::kOrthographic the eye is placed as for a perspective orbit and the view is
// as high as the perspective one at the sphere centre: ortho_height = 2 distance radius
// tan(fov / 2), so switching the projection keeps the framing of the model's centre.
struct OrbitParams {
  float azimuth_deg = 30.0f;
  float elevation_deg = 30.0f;
  float distance = 2.5f;  // radii; > 0
  float fov_deg = 40.0f;  // vertical
  glm::vec3 up{0.0f, 0.0f, 1.0f};
  Projection projection = Projection::kPerspective;
};

// The orbit distance (bounding-sphere radii, centre to eye) at which the whole sphere is in a
// perspective view of vertical field of view fov_deg and aspect ratio width / height, with a
// 5% margin: the sphere's angular radius asin(1 / d) is sin^-1(sin(h) / 1.05) where h is the
// narrower of the vertical and horizontal half-angles. 3.07 at 40 degrees and any aspect >= 1.
// An orthographic orbit at that distance (OrbitParams) frames the sphere too. Throws aer::Error
// on a fov outside (0, 180) or a non-positive or non-finite aspect.
float framingDistance(float fov_deg, float aspect);

// A pose plus the clip planes. near/far enclose the bounding sphere along the view direction
// (with a 2% margin); when the eye is inside or close to the sphere near is clamped to
// 1e-3 radius so the depth buffer keeps its precision.
struct Camera {
  CameraPose pose;
  float near_plane = 0.1f;
  float far_plane = 100.0f;

  glm::mat4 view() const;                    // world -> view (eye at origin, looking down -z)
  glm::mat4 projection(float aspect) const;  // perspective or orthographic, aspect = w / h
  glm::vec3 forward() const;                 // unit, eye -> target
  bool orthographic() const { return pose.projection == Projection::kOrthographic; }
  // Perspective: the focal length in pixels for a viewport height, (height / 2) / tan(fov / 2).
  // Orthographic: pixels per model unit, height / ortho_height.
  float focalPixels(float viewport_height) const;
  // Where the camera is in homogeneous coordinates: (eye, 1) for a perspective camera, (unit
  // direction toward the camera, 0) for an orthographic one. The shaders' view vector is
  // normalise(eye.xyz - p * eye.w), so one formula serves both.
  glm::vec4 eyeHomogeneous() const;
  // The projected area in pixels of a small planar element of vector area va (area times unit
  // normal, model units^2) at point p, for a viewport `viewport_height` pixels high: the Jacobian
  // of the projection, f^2 (va . (eye - p)) / z^3 in perspective (z: depth of p, f: focalPixels),
  // s^2 (va . -forward) in orthographic (s: pixels per unit). Negative when the element faces
  // away; 0 when p is not in front of a perspective eye. An orthographic camera with an
  // ortho_width and a viewport_width > 0 has pixels (viewport_width / ortho_width) x s of a unit.
  double projectedArea(glm::vec3 va, glm::vec3 p, float viewport_height,
                       float viewport_width = 0.0f) const;
};

// The orbit's pose; throws aer::Error on a non-positive distance, fov outside (0, 180) or a
// zero up vector. Elevation is clamped to [-90, 90]. At +-90 the camera looks along the up axis
// (straight down at 90, a map view: SPEC §10) and the image's top is north, -front (+y for up
// +z, as a DEM's rows run), whatever the azimuth: a map is north-up, and the azimuth of an orbit
// has no direction left to turn there.
CameraPose orbitPose(const BoundingSphere& sphere, const OrbitParams& params);

// The pose with `projection`: a perspective pose made orthographic is as high as its view at the
// target, ortho_height = 2 |target - eye| tan(fov / 2) (orbitPose's rule at the model's centre);
// an orthographic one made perspective keeps eye, target and fov. The same pose when it has it.
CameraPose withProjection(const CameraPose& pose, Projection projection);

// A camera for a pose, with near/far fitted to the sphere. Throws aer::Error when the pose is
// unusable (eye == target, up parallel to the view direction, fov outside (0, 180), non-finite,
// an orthographic pose without a positive finite ortho_height).
Camera makeCamera(const CameraPose& pose, const BoundingSphere& sphere);

// Camera files (JSON, see CameraPose). parse throws aer::Error "<name>: <why>" naming the missing
// or malformed key; save is atomic.
std::string cameraPoseToJson(const CameraPose& pose);
// says_projection (when not null) is set to whether the file names its "projection".
CameraPose cameraPoseFromJson(const std::string& text, const std::string& name,
                              bool* says_projection = nullptr);
CameraPose loadCameraPose(const std::string& path, bool* says_projection = nullptr);
void saveCameraPose(const std::string& path, const CameraPose& pose);

}  // namespace aer
