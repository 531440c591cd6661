// The viewer's orbit / pan / zoom controller (camera_controller.hpp). A turntable: the pose's up
// never changes, so a view found by hand keeps the up of the camera file it may have come from.
#include "aer/camera_controller.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "aer/error.hpp"

namespace aer {

namespace {

constexpr float kPi = 3.14159265358979323846f;
float radians(float deg) {
  return deg * kPi / 180.0f;
}
float degrees(float rad) {
  return rad * 180.0f / kPi;
}

// Moves value by delta toward a limit without crossing it; a value already past the limit may
// move back but not further out.
float clampedStep(float value, float delta, float lo, float hi) {
  const float next = value + delta;
  if (delta > 0.0f) return std::min(next, std::max(value, hi));
  if (delta < 0.0f) return std::max(next, std::min(value, lo));
  return value;
}

}  // namespace

CameraController::CameraController(const BoundingSphere& sphere, const OrbitParams& home,
                                   const CameraControllerParams& params)
    : sphere_(sphere), home_(home), params_(params) {
  home_pose_ = orbitPose(sphere_, home_);
  pose_ = home_pose_;
}

void CameraController::setPose(const CameraPose& pose) {
  (void)makeCamera(pose, sphere_);  // throws when unusable
  pose_ = pose;
}

void CameraController::setSphere(const BoundingSphere& sphere) {
  home_pose_ = orbitPose(sphere, home_);
  sphere_ = sphere;
  reset();
}

void CameraController::setHome(const OrbitParams& home) {
  home_pose_ = orbitPose(sphere_, home);
  home_ = home;
  reset();
}

void CameraController::reset() {
  pose_ = home_pose_;
  drag_ = DragMode::kNone;
}

float CameraController::distance() const {
  return glm::length(pose_.eye - pose_.target);
}

void CameraController::orbit(float azimuth_deg, float elevation_deg) {
  if (azimuth_deg == 0.0f && elevation_deg == 0.0f) return;
  if (!std::isfinite(azimuth_deg) || !std::isfinite(elevation_deg)) return;
  const glm::vec3 up = glm::normalize(pose_.up);
  const glm::vec3 offset = pose_.eye - pose_.target;
  const float d = glm::length(offset);
  if (!(d > 0.0f)) return;
  // Elevation of the eye above the plane perpendicular to up, and the horizontal direction.
  const float sin_el = std::clamp(glm::dot(offset / d, up), -1.0f, 1.0f);
  const float el = degrees(std::asin(sin_el));
  glm::vec3 horizontal = offset - glm::dot(offset, up) * up;
  if (glm::length(horizontal) < 1e-6f * d) return;  // on the pole: no azimuth defined
  horizontal = glm::normalize(horizontal);
  // Azimuth as in orbitPose: counter-clockwise about up, h' = cos a h + sin a (up x h).
  const float az = radians(azimuth_deg);
  horizontal =
      glm::normalize(std::cos(az) * horizontal + std::sin(az) * glm::cross(up, horizontal));
  const float limit = 90.0f - params_.min_pole_deg;
  const float new_el = radians(clampedStep(el, elevation_deg, -limit, limit));
  pose_.eye = pose_.target + d * (std::cos(new_el) * horizontal + std::sin(new_el) * up);
}

void CameraController::pan(float dx_px, float dy_px, float viewport_height) {
  if ((dx_px == 0.0f && dy_px == 0.0f) || !(viewport_height > 0.0f)) return;
  if (!std::isfinite(dx_px) || !std::isfinite(dy_px)) return;
  const glm::vec3 offset = pose_.target - pose_.eye;
  const float d = glm::length(offset);
  if (!(d > 0.0f)) return;
  const glm::vec3 forward = offset / d;
  const glm::vec3 right = glm::normalize(glm::cross(forward, glm::normalize(pose_.up)));
  const glm::vec3 camera_up = glm::cross(right, forward);
  // Model units per pixel at the target's depth (anywhere, orthographic).
  const float view_height = pose_.projection == Projection::kOrthographic
                                ? pose_.ortho_height
                                : 2.0f * d * std::tan(0.5f * radians(pose_.fov_deg));
  const float scale = view_height / viewport_height;
  // The model follows the cursor, so the camera moves the other way (cursor y grows downward).
  const glm::vec3 delta = scale * (-dx_px * right + dy_px * camera_up);
  pose_.eye += delta;
  pose_.target += delta;
}

void CameraController::zoom(float steps) {
  if (steps == 0.0f || !std::isfinite(steps)) return;
  const glm::vec3 offset = pose_.eye - pose_.target;
  const float d = glm::length(offset);
  if (!(d > 0.0f)) return;
  const float radius = sphere_.radius > 0.0f ? sphere_.radius : 1.0f;
  const float wanted = d * std::pow(params_.zoom_per_step, steps);
  const float next =
      clampedStep(d, wanted - d, params_.min_distance * radius, params_.max_distance * radius);
  if (next == d) return;
  pose_.eye = pose_.target + offset * (next / d);
  // Orthographic: moving the eye changes nothing on screen, the view's height does; both move
  // together so that switching the projection keeps the framing.
  if (pose_.projection == Projection::kOrthographic) pose_.ortho_height *= next / d;
}

void CameraController::setProjection(Projection projection) {
  if (projection == pose_.projection) return;
  if (projection == Projection::kOrthographic)
    pose_.ortho_height = 2.0f * distance() * std::tan(0.5f * radians(pose_.fov_deg));
  else
    pose_.ortho_height = 0.0f;
  pose_.projection = projection;
}

void CameraController::pointerDown(PointerButton button, bool shift, float x, float y) {
  if (drag_ != DragMode::kNone) return;
  if (button == PointerButton::kLeft)
    drag_ = shift ? DragMode::kPan : DragMode::kOrbit;
  else if (button == PointerButton::kMiddle)
    drag_ = DragMode::kPan;
  else
    return;
  drag_button_ = button;
  last_x_ = x;
  last_y_ = y;
}

void CameraController::pointerMove(float x, float y, float viewport_height) {
  const float dx = x - last_x_, dy = y - last_y_;
  last_x_ = x;
  last_y_ = y;
  if (drag_ == DragMode::kOrbit) {
    // Grab the model: dragging right turns it right (the eye goes clockwise, seen from above),
    // dragging down tips its top toward the viewer (the eye rises).
    orbit(-dx * params_.orbit_deg_per_px, dy * params_.orbit_deg_per_px);
  } else if (drag_ == DragMode::kPan) {
    pan(dx, dy, viewport_height);
  }
}

void CameraController::pointerUp(PointerButton button) {
  if (drag_ != DragMode::kNone && button == drag_button_) drag_ = DragMode::kNone;
}

}  // namespace aer
