// The orbit camera and its clip planes (SPEC §5 needs the same projection on the CPU, for the
// weights, as on the GPU, for the image: both come from here).
#include "aer/camera.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <string>

#include "aer/error.hpp"

namespace aer {

namespace {

constexpr float kPi = 3.14159265358979323846f;
float radians(float deg) {
  return deg * kPi / 180.0f;
}

bool finite(glm::vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

void checkFov(float fov_deg) {
  if (!(fov_deg > 0.0f && fov_deg < 180.0f)) {
    throw Error("camera: fov must be between 0 and 180 degrees (got " + std::to_string(fov_deg) +
                ")");
  }
}

}  // namespace

glm::mat4 Camera::view() const {
  return glm::lookAt(pose.eye, pose.target, pose.up);
}

const char* projectionName(Projection projection) {
  return projection == Projection::kOrthographic ? "ortho" : "perspective";
}

Projection parseProjection(const std::string& text) {
  if (text == "perspective") return Projection::kPerspective;
  if (text == "ortho" || text == "orthographic") return Projection::kOrthographic;
  throw Error("projection \"" + text + "\" is not perspective or ortho");
}

glm::mat4 Camera::projection(float aspect) const {
  if (orthographic()) {
    const float h = 0.5f * pose.ortho_height;
    const float w = pose.ortho_width > 0.0f ? 0.5f * pose.ortho_width : h * aspect;
    return glm::ortho(-w, w, -h, h, near_plane, far_plane);
  }
  return glm::perspective(radians(pose.fov_deg), aspect, near_plane, far_plane);
}

glm::vec3 Camera::forward() const {
  return glm::normalize(pose.target - pose.eye);
}

float Camera::focalPixels(float viewport_height) const {
  if (orthographic()) return viewport_height / pose.ortho_height;
  return 0.5f * viewport_height / std::tan(0.5f * radians(pose.fov_deg));
}

glm::vec4 Camera::eyeHomogeneous() const {
  if (orthographic()) return glm::vec4(-forward(), 0.0f);
  return glm::vec4(pose.eye, 1.0f);
}

double Camera::projectedArea(glm::vec3 va, glm::vec3 p, float viewport_height,
                             float viewport_width) const {
  const double f = focalPixels(viewport_height);
  if (orthographic()) {
    const double fx = pose.ortho_width > 0.0f && viewport_width > 0.0f
                          ? double(viewport_width) / double(pose.ortho_width)
                          : f;
    return f * fx * double(glm::dot(va, -forward()));
  }
  const glm::vec3 eye = pose.eye;
  const double z = glm::dot(p - eye, forward());
  if (!(z > 0.0)) return 0.0;
  return f * f * double(glm::dot(va, eye - p)) / (z * z * z);
}

OrbitFrame orbitFrame(glm::vec3 up_in) {
  if (!finite(up_in) || glm::length(up_in) == 0.0f)
    throw Error("camera: up must be a non-zero vector");
  OrbitFrame f;
  f.up = glm::normalize(up_in);
  // -y made perpendicular to up; where up is (nearly) along y, +z (glTF's front).
  glm::vec3 front =
      glm::vec3(0.0f, -1.0f, 0.0f) - glm::dot(glm::vec3(0.0f, -1.0f, 0.0f), f.up) * f.up;
  if (glm::length(front) < 1e-3f)
    front = glm::vec3(0.0f, 0.0f, 1.0f) - glm::dot(glm::vec3(0.0f, 0.0f, 1.0f), f.up) * f.up;
  f.front = glm::normalize(front);
  f.side = glm::cross(f.up, f.front);  // +x for up = +z, front = -y
  return f;
}

glm::vec3 keyLightForUp(glm::vec3 up) {
  const OrbitFrame f = orbitFrame(up);
  return 2.0f * f.up + f.front - f.side;
}

glm::vec3 parseUpAxis(const std::string& text) {
  const bool negative = !text.empty() && text[0] == '-';
  const std::string axis = negative ? text.substr(1) : text;
  glm::vec3 up(0.0f);
  if (axis == "x") {
    up.x = 1.0f;
  } else if (axis == "y") {
    up.y = 1.0f;
  } else if (axis == "z") {
    up.z = 1.0f;
  } else {
    throw Error("up axis \"" + text + "\" is not one of x, y, z, -x, -y, -z");
  }
  return negative ? -up : up;
}

std::string upAxisText(glm::vec3 up) {
  for (const char* name : {"x", "y", "z", "-x", "-y", "-z"})
    if (parseUpAxis(name) == up) return name;
  char text[96];
  std::snprintf(text, sizeof text, "(%g, %g, %g)", up.x, up.y, up.z);
  return text;
}

float framingDistance(float fov_deg, float aspect) {
  checkFov(fov_deg);
  if (!(aspect > 0.0f) || !std::isfinite(aspect))
    throw Error("camera: aspect ratio must be positive");
  const double half_v = glm::radians(double(fov_deg)) / 2.0;
  const double half = std::min(half_v, std::atan(std::tan(half_v) * double(aspect)));
  constexpr double kMargin = 1.05;
  return static_cast<float>(kMargin / std::sin(half));
}

CameraPose orbitPose(const BoundingSphere& sphere, const OrbitParams& params) {
  if (!(params.distance > 0.0f) || !std::isfinite(params.distance)) {
    throw Error("camera: distance must be positive (got " + std::to_string(params.distance) + ")");
  }
  checkFov(params.fov_deg);
  if (!std::isfinite(params.azimuth_deg) || !std::isfinite(params.elevation_deg)) {
    throw Error("camera: azimuth and elevation must be finite");
  }
  const OrbitFrame frame = orbitFrame(params.up);
  const glm::vec3 up = frame.up, front = frame.front, side = frame.side;
  const float az = radians(params.azimuth_deg);
  const float elevation = std::clamp(params.elevation_deg, -90.0f, 90.0f);
  const bool along_up = std::abs(elevation) == 90.0f;
  const float el = radians(elevation);
  const glm::vec3 dir =
      along_up ? std::copysign(1.0f, elevation) * up
               : std::cos(el) * (std::cos(az) * front + std::sin(az) * side) + std::sin(el) * up;
  const float radius = sphere.radius > 0.0f ? sphere.radius : 1.0f;
  CameraPose pose;
  pose.target = sphere.center;
  pose.eye = sphere.center + params.distance * radius * dir;
  pose.up = along_up ? -front : up;  // straight down: north at the top
  pose.fov_deg = params.fov_deg;
  pose.projection = params.projection;
  if (params.projection == Projection::kOrthographic)
    pose.ortho_height = 2.0f * params.distance * radius * std::tan(0.5f * radians(params.fov_deg));
  return pose;
}

CameraPose withProjection(const CameraPose& pose, Projection projection) {
  if (pose.projection == projection) return pose;
  CameraPose out = pose;
  out.projection = projection;
  out.ortho_height = 0.0f;
  if (projection == Projection::kOrthographic) {
    checkFov(pose.fov_deg);
    out.ortho_height =
        2.0f * glm::length(pose.target - pose.eye) * std::tan(0.5f * radians(pose.fov_deg));
  }
  return out;
}

Camera makeCamera(const CameraPose& pose, const BoundingSphere& sphere) {
  checkFov(pose.fov_deg);
  if (!finite(pose.eye) || !finite(pose.target) || !finite(pose.up)) {
    throw Error("camera: eye, target and up must be finite");
  }
  const glm::vec3 d = pose.target - pose.eye;
  if (glm::length(d) == 0.0f) throw Error("camera: eye and target are the same point");
  const glm::vec3 fwd = glm::normalize(d);
  if (glm::length(pose.up) == 0.0f ||
      glm::length(glm::cross(fwd, glm::normalize(pose.up))) < 1e-4f) {
    throw Error("camera: up must not be parallel to the view direction");
  }
  if (pose.projection == Projection::kOrthographic &&
      !(pose.ortho_height > 0.0f && std::isfinite(pose.ortho_height))) {
    throw Error("camera: an orthographic camera needs a positive ortho_height (got " +
                std::to_string(pose.ortho_height) + ")");
  }
  Camera camera;
  camera.pose = pose;
  camera.pose.up = glm::normalize(pose.up);
  const float radius = sphere.radius > 0.0f ? sphere.radius : 1.0f;
  const float centre_depth = glm::dot(sphere.center - pose.eye, fwd);
  const float margin = 1.02f * radius;
  if (camera.orthographic()) {
    // Depth is linear: the planes may lie behind the eye, and the whole sphere fits at any eye.
    camera.near_plane = centre_depth - margin;
    camera.far_plane = centre_depth + margin;
    return camera;
  }
  camera.far_plane = std::max(centre_depth + margin, 2e-3f * radius);
  camera.near_plane = std::max(centre_depth - margin, 1e-3f * radius);
  // Keep far / near at most 1e5: 24-bit depth still resolves the model then.
  camera.near_plane = std::max(camera.near_plane, camera.far_plane * 1e-5f);
  return camera;
}

}  // namespace aer
