#pragma once
// The viewer's camera controller: orbit, pan, zoom and reset of a CameraPose by mouse input, as a
// small state machine with no OpenGL and no window system, so that it is tested without a window
// (tests/test_camera_controller.cpp). The pose it holds is what the viewer draws and what it saves
// as a camera file (camera.hpp), so `aer render --camera` draws the same view.
//
//   aer::CameraController controller(bake.sphere);          // home: the orbit of `aer render`
//   controller.pointerDown(aer::PointerButton::kLeft, false, x, y);
//   controller.pointerMove(x2, y2, height);                  // orbits
//   controller.pointerUp(aer::PointerButton::kLeft);
//   controller.scroll(1.0f);                                 // one wheel step closer
//   aer::Camera camera = aer::makeCamera(controller.pose(), bake.sphere);
// Errors (error.hpp): aer::Error only where a call says so (a home or pose makeCamera refuses);
// pointer and wheel input never throws.
#include "aer/camera.hpp"
#include "aer/mesh.hpp"

namespace aer {

enum class PointerButton { kLeft, kMiddle, kRight };

// What a drag does: left orbits, middle or shift+left pans.
enum class DragMode { kNone, kOrbit, kPan };

// Sensitivities. Pixels are window (cursor) coordinates, y down.
struct CameraControllerParams {
  float orbit_deg_per_px = 0.3f;  // azimuth per horizontal pixel, elevation per vertical pixel
  float zoom_per_step = 0.9f;     // distance factor per wheel step toward the target; in (0, 1)
  float min_distance = 1e-3f;     // eye-target distance, in bounding-sphere radii
  float max_distance = 100.0f;    // idem
  float min_pole_deg = 0.5f;      // orbiting stops this far from looking along +-up
};

// Holds a pose: eye, target, up (kept fixed: orbiting turns about it, a turntable), fov.
//  - orbit: the eye turns about the target: about `up` by the azimuth, then about the camera's
//    right axis by the elevation, which stops min_pole_deg short of the poles. Dragging right
//    turns the model to the right (the eye moves left around it); dragging down lifts the eye.
//  - pan: eye and target move in the image plane so that the point at the target's depth under
//    the cursor stays under it (the model follows the cursor).
//  - zoom: the eye moves toward the target, distance *= zoom_per_step^steps, clamped to
//    [min_distance, max_distance] radii.
//  - reset: back to the home pose, orbitPose(sphere, home).
//  - orthographic poses: pan moves ortho_height / viewport_height units per pixel; zoom scales
//    ortho_height with the distance; setProjection switches keeping the framing at the target
//    (ortho_height = 2 distance tan(fov / 2), the perspective view's height there).
// The pose is changed only by these calls, so a pose set by setPose is returned unchanged (bit
// for bit) until the next one.
class CameraController {
 public:
  // Throws aer::Error when home is not a valid orbit (orbitPose).
  explicit CameraController(const BoundingSphere& sphere, const OrbitParams& home = {},
                            const CameraControllerParams& params = {});

  const CameraPose& pose() const { return pose_; }
  const CameraPose& homePose() const { return home_pose_; }
  // Takes a pose, e.g. read from a camera file. Throws aer::Error (and keeps the current pose)
  // when makeCamera would refuse it (eye on target, up along the view, bad fov, non-finite).
  void setPose(const CameraPose& pose);
  // A new model: new home for the sphere; the pose is reset to it.
  void setSphere(const BoundingSphere& sphere);
  // A new home orbit (e.g. the distance that frames the model at the window's aspect, or another
  // up axis); the pose is reset to it. Throws aer::Error, keeping the old home, when orbitPose
  // does.
  void setHome(const OrbitParams& home);
  void reset();

  // Direct operations (the drag and wheel calls below use them). orbit adds to the angles of
  // orbitPose's convention: azimuth counter-clockwise about up (seen from above), elevation up.
  void orbit(float azimuth_deg, float elevation_deg);
  // dx_px, dy_px: cursor motion (y down) in a viewport of viewport_height pixels (the window's).
  void pan(float dx_px, float dy_px, float viewport_height);
  void zoom(float steps);  // > 0 closer, < 0 farther
  void setProjection(Projection projection);
  float distance() const;  // eye to target, model units

  // Mouse state machine. A press starts a drag (left: orbit, or pan with shift; middle: pan;
  // right: nothing); moves while dragging apply it; the release of the button that started it
  // ends it. A press during a drag is ignored.
  void pointerDown(PointerButton button, bool shift, float x, float y);
  // viewport_height: the window's height in the cursor's units (for pan).
  void pointerMove(float x, float y, float viewport_height);
  void pointerUp(PointerButton button);
  void scroll(float steps) { zoom(steps); }
  DragMode dragMode() const { return drag_; }

 private:
  BoundingSphere sphere_;
  OrbitParams home_;
  CameraControllerParams params_;
  CameraPose home_pose_;
  CameraPose pose_;
  DragMode drag_ = DragMode::kNone;
  PointerButton drag_button_ = PointerButton::kLeft;
  float last_x_ = 0.0f, last_y_ = 0.0f;
};

}  // namespace aer
