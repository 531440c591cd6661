// The viewer's camera controller (camera_controller.hpp): orbit, pan, zoom, reset, the mouse state
// machine, and camera files written from its pose read back bit for bit. No GL, no window.
//
// Suites: CameraControllerHome, CameraControllerOrbit, CameraControllerPan, CameraControllerZoom,
// CameraControllerDrag, CameraControllerOrtho, CameraControllerJson; CameraFraming (the default
// orbit distance, camera.hpp framingDistance).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>
#include <string>

#include "aer/camera.hpp"
#include "aer/camera_controller.hpp"
#include "aer/error.hpp"
#include "aer/mesh.hpp"

namespace aer::camera_controller_test {
namespace {

BoundingSphere testSphere() {
  BoundingSphere s;
  s.center = glm::vec3(1.0f, -2.0f, 0.5f);
  s.radius = 2.0f;
  return s;
}

bool samePose(const CameraPose& a, const CameraPose& b) {
  return std::memcmp(&a.eye, &b.eye, sizeof a.eye) == 0 &&
         std::memcmp(&a.target, &b.target, sizeof a.target) == 0 &&
         std::memcmp(&a.up, &b.up, sizeof a.up) == 0 && a.fov_deg == b.fov_deg &&
         a.projection == b.projection &&
         std::memcmp(&a.ortho_height, &b.ortho_height, sizeof(float)) == 0;
}

void expectNear(glm::vec3 a, glm::vec3 b, float tolerance) {
  EXPECT_NEAR(a.x, b.x, tolerance);
  EXPECT_NEAR(a.y, b.y, tolerance);
  EXPECT_NEAR(a.z, b.z, tolerance);
}

// Azimuth and elevation of the eye about the target, in orbitPose's convention (up = +z).
void anglesOf(const CameraPose& pose, float& azimuth_deg, float& elevation_deg) {
  const glm::vec3 d = glm::normalize(pose.eye - pose.target);
  elevation_deg = std::asin(d.z) * 180.0f / 3.14159265f;
  azimuth_deg = std::atan2(d.x, -d.y) * 180.0f / 3.14159265f;  // 0 at -y, 90 at +x
}

// Pixel position (x right, y down) of a world point in a width x height viewport.
glm::vec2 project(const Camera& camera, glm::vec3 p, float width, float height) {
  const glm::vec4 clip = camera.projection(width / height) * camera.view() * glm::vec4(p, 1.0f);
  const glm::vec2 ndc(clip.x / clip.w, clip.y / clip.w);
  return {(ndc.x * 0.5f + 0.5f) * width, (0.5f - ndc.y * 0.5f) * height};
}

TEST(CameraControllerHome, StartsAtTheOrbitOfAerRenderAndResetReturnsThere) {
  const BoundingSphere sphere = testSphere();
  OrbitParams home;
  home.azimuth_deg = 10.0f;
  home.distance = 3.0f;
  CameraController controller(sphere, home);
  EXPECT_TRUE(samePose(controller.pose(), orbitPose(sphere, home)));
  EXPECT_TRUE(samePose(controller.homePose(), orbitPose(sphere, home)));
  controller.orbit(40.0f, 20.0f);
  controller.pan(30.0f, -12.0f, 600.0f);
  controller.zoom(3.0f);
  EXPECT_FALSE(samePose(controller.pose(), controller.homePose()));
  controller.reset();
  EXPECT_TRUE(samePose(controller.pose(), orbitPose(sphere, home)));

  // Default home = OrbitParams{}'s orbit.
  CameraController plain(sphere);
  EXPECT_TRUE(samePose(plain.pose(), orbitPose(sphere, OrbitParams{})));

  // A new model moves the home and resets.
  BoundingSphere other = sphere;
  other.center = glm::vec3(0.0f);
  other.radius = 10.0f;
  plain.orbit(30.0f, 0.0f);
  plain.setSphere(other);
  EXPECT_TRUE(samePose(plain.pose(), orbitPose(other, OrbitParams{})));
  EXPECT_THROW(CameraController(sphere, OrbitParams{.distance = -1.0f}), Error);

  // A new home (the viewer's framing distance for its window, another up) resets to it; a bad
  // one changes nothing.
  const OrbitParams framed{.distance = framingDistance(40.0f, 0.5f),
                           .up = glm::vec3(0.0f, 1.0f, 0.0f)};
  plain.orbit(30.0f, 0.0f);
  plain.setHome(framed);
  EXPECT_TRUE(samePose(plain.pose(), orbitPose(other, framed)));
  EXPECT_TRUE(samePose(plain.homePose(), orbitPose(other, framed)));
  EXPECT_THROW(plain.setHome(OrbitParams{.distance = 0.0f}), Error);
  plain.reset();
  EXPECT_TRUE(samePose(plain.pose(), orbitPose(other, framed)));
}

// Issue 15: the default orbit frames the whole bounding sphere at every aspect ratio, in both
// projections, without leaving it small: the sphere's outline (points where the view ray grazes
// it) lies inside the image and reaches beyond 85% of the narrower half-extent.
TEST(CameraFraming, TheWholeSphereIsInViewAtEveryAspect) {
  const BoundingSphere sphere = testSphere();
  EXPECT_NEAR(framingDistance(40.0f, 1.0f), 1.05 / std::sin(20.0 * M_PI / 180.0), 1e-4);
  EXPECT_FLOAT_EQ(framingDistance(40.0f, 2.0f), framingDistance(40.0f, 1.0f));
  EXPECT_GT(framingDistance(40.0f, 0.5f), framingDistance(40.0f, 1.0f));
  EXPECT_THROW(framingDistance(40.0f, 0.0f), Error);
  EXPECT_THROW(framingDistance(0.0f, 1.0f), Error);
  for (Projection projection : {Projection::kPerspective, Projection::kOrthographic})
    for (float fov : {20.0f, 40.0f, 90.0f})
      for (float aspect : {0.3f, 0.75f, 1.0f, 16.0f / 9.0f, 4.0f})
        for (float azimuth : {0.0f, 70.0f})
          for (float elevation : {-60.0f, 30.0f, 89.0f}) {
            const OrbitParams orbit{.azimuth_deg = azimuth,
                                    .elevation_deg = elevation,
                                    .distance = framingDistance(fov, aspect),
                                    .fov_deg = fov,
                                    .projection = projection};
            const Camera camera = makeCamera(orbitPose(sphere, orbit), sphere);
            const glm::mat4 clip = camera.projection(aspect) * camera.view();
            // Outline points: perpendicular to the view direction for an orthographic camera;
            // for a perspective one, on the cone from the eye tangent to the sphere.
            const glm::vec3 eye = camera.pose.eye, f = camera.forward();
            const glm::vec3 right = glm::normalize(glm::cross(f, camera.pose.up));
            const glm::vec3 up = glm::cross(right, f);
            float reach_x = 0.0f, reach_y = 0.0f;
            for (int i = 0; i < 360; ++i) {
              const float a = float(i) * float(M_PI) / 180.0f;
              const glm::vec3 dir = std::cos(a) * right + std::sin(a) * up;
              glm::vec3 p;
              if (projection == Projection::kOrthographic) {
                p = sphere.center + sphere.radius * dir;
              } else {
                const glm::vec3 to_c = sphere.center - eye;
                const float d = glm::length(to_c);
                const float s = sphere.radius / d;  // sin of the cone's half-angle
                const float c = std::sqrt(1.0f - s * s);
                p = sphere.center - sphere.radius * s * (to_c / d) + sphere.radius * c * dir;
              }
              const glm::vec4 q = clip * glm::vec4(p, 1.0f);
              const float x = q.x / q.w, y = q.y / q.w;
              ASSERT_LE(std::abs(x), 1.0f) << fov << " " << aspect << " " << int(projection);
              ASSERT_LE(std::abs(y), 1.0f) << fov << " " << aspect << " " << int(projection);
              reach_x = std::max(reach_x, std::abs(x));
              reach_y = std::max(reach_y, std::abs(y));
            }
            // An orthographic view is as high as the perspective one at the centre, so it shows
            // more around the sphere (cos(fov / 2) / 1.05 of the half-height at square aspect).
            const float tight = projection == Projection::kPerspective ? 0.85f : 0.6f;
            EXPECT_GT(std::max(reach_x, reach_y), tight)
                << fov << " " << aspect << " " << int(projection);
          }
}

TEST(CameraControllerOrbit, TurnsAboutTheTargetKeepingDistanceUpAndTarget) {
  const BoundingSphere sphere = testSphere();
  CameraController controller(sphere, OrbitParams{.azimuth_deg = 0.0f, .elevation_deg = 0.0f});
  const CameraPose start = controller.pose();
  controller.orbit(90.0f, 0.0f);  // counter-clockwise seen from above: -y side to +x side
  float az = 0, el = 0;
  anglesOf(controller.pose(), az, el);
  EXPECT_NEAR(az, 90.0f, 1e-3f);
  EXPECT_NEAR(el, 0.0f, 1e-3f);
  controller.orbit(0.0f, 30.0f);
  anglesOf(controller.pose(), az, el);
  EXPECT_NEAR(az, 90.0f, 1e-3f);
  EXPECT_NEAR(el, 30.0f, 1e-3f);
  EXPECT_NEAR(controller.distance(), glm::length(start.eye - start.target), 1e-4f);
  EXPECT_TRUE(controller.pose().target == start.target);
  EXPECT_TRUE(controller.pose().up == start.up);
  EXPECT_EQ(controller.pose().fov_deg, start.fov_deg);

  // Equivalent to orbitPose at the summed angles.
  const CameraPose expected =
      orbitPose(sphere, OrbitParams{.azimuth_deg = 90.0f, .elevation_deg = 30.0f});
  expectNear(controller.pose().eye, expected.eye, 1e-4f);

  // Elevation stops short of the pole and makeCamera still accepts the pose; it comes back down.
  controller.orbit(0.0f, 500.0f);
  anglesOf(controller.pose(), az, el);
  EXPECT_NEAR(el, 89.5f, 1e-2f);
  EXPECT_NO_THROW(makeCamera(controller.pose(), sphere));
  controller.orbit(0.0f, -500.0f);
  anglesOf(controller.pose(), az, el);
  EXPECT_NEAR(el, -89.5f, 1e-2f);
  EXPECT_NO_THROW(makeCamera(controller.pose(), sphere));

  // A full turn comes back; a zero orbit changes nothing, bit for bit.
  controller.reset();
  for (int i = 0; i < 8; ++i) controller.orbit(45.0f, 0.0f);
  expectNear(controller.pose().eye, start.eye, 1e-4f);
  const CameraPose before = controller.pose();
  controller.orbit(0.0f, 0.0f);
  EXPECT_TRUE(samePose(controller.pose(), before));
}

TEST(CameraControllerOrbit, TurnsAboutAnotherUpVector) {
  const BoundingSphere sphere = testSphere();
  CameraController controller(sphere, OrbitParams{.up = glm::vec3(0.0f, 1.0f, 0.0f)});
  const glm::vec3 up(0.0f, 1.0f, 0.0f);
  const float height_before = glm::dot(controller.pose().eye - sphere.center, up);
  controller.orbit(70.0f, 0.0f);
  EXPECT_NEAR(glm::dot(controller.pose().eye - sphere.center, up), height_before, 1e-4f);
  EXPECT_TRUE(controller.pose().up == up);
}

TEST(CameraControllerPan, TheTargetPointFollowsTheCursor) {
  const BoundingSphere sphere = testSphere();
  CameraController controller(sphere);
  const float width = 800.0f, height = 600.0f;
  const CameraPose start = controller.pose();
  const glm::vec3 anchor = start.target;
  controller.pan(40.0f, -25.0f, height);
  const CameraPose& moved = controller.pose();
  // Eye and target moved by the same vector, perpendicular to the view.
  const glm::vec3 delta = moved.target - start.target;
  expectNear(moved.eye - start.eye, delta, 1e-5f);
  EXPECT_NEAR(glm::dot(delta, glm::normalize(start.target - start.eye)), 0.0f, 1e-5f);
  EXPECT_GT(glm::length(delta), 0.0f);
  // The old target is now 40 px right and 25 px up of the image centre.
  const glm::vec2 px = project(makeCamera(moved, sphere), anchor, width, height);
  EXPECT_NEAR(px.x, width / 2 + 40.0f, 0.05f);
  EXPECT_NEAR(px.y, height / 2 - 25.0f, 0.05f);
  // Back again.
  controller.pan(-40.0f, 25.0f, height);
  expectNear(controller.pose().target, start.target, 1e-5f);
  expectNear(controller.pose().eye, start.eye, 1e-5f);
}

TEST(CameraControllerZoom, ScalesTheDistanceAndClamps) {
  const BoundingSphere sphere = testSphere();
  CameraControllerParams params;
  CameraController controller(sphere, OrbitParams{}, params);
  const CameraPose start = controller.pose();
  const float d0 = controller.distance();
  const glm::vec3 dir0 = glm::normalize(start.eye - start.target);
  controller.zoom(2.0f);
  EXPECT_NEAR(controller.distance(), d0 * 0.81f, 1e-4f);
  expectNear(glm::normalize(controller.pose().eye - controller.pose().target), dir0, 1e-5f);
  EXPECT_TRUE(controller.pose().target == start.target);
  controller.scroll(-2.0f);
  EXPECT_NEAR(controller.distance(), d0, 1e-4f);
  controller.zoom(1000.0f);
  EXPECT_NEAR(controller.distance(), params.min_distance * sphere.radius, 1e-6f);
  EXPECT_NO_THROW(makeCamera(controller.pose(), sphere));
  controller.zoom(-1000.0f);
  EXPECT_NEAR(controller.distance(), params.max_distance * sphere.radius, 1e-2f);
  EXPECT_NO_THROW(makeCamera(controller.pose(), sphere));
}

TEST(CameraControllerOrtho, SwitchingKeepsTheFramingAndZoomAndPanWork) {
  const BoundingSphere sphere = testSphere();
  CameraController controller(sphere);
  const float width = 800.0f, height = 600.0f;
  // A point beside the target, in the plane through the target facing the camera: perspective
  // and orthographic put it at the same pixel once switched.
  const CameraPose start = controller.pose();
  const Camera perspective = makeCamera(start, sphere);
  const glm::vec3 right = glm::normalize(glm::cross(perspective.forward(), start.up));
  const glm::vec3 camera_up = glm::cross(right, perspective.forward());
  const glm::vec3 beside = start.target + 0.7f * right + 0.4f * camera_up;
  const glm::vec2 before = project(perspective, beside, width, height);
  controller.setProjection(Projection::kOrthographic);
  ASSERT_EQ(controller.pose().projection, Projection::kOrthographic);
  EXPECT_NEAR(controller.pose().ortho_height,
              2.0f * controller.distance() * std::tan(0.5f * start.fov_deg * 3.14159265f / 180.0f),
              1e-5f);
  const glm::vec2 after = project(makeCamera(controller.pose(), sphere), beside, width, height);
  EXPECT_NEAR(after.x, before.x, 0.01f);
  EXPECT_NEAR(after.y, before.y, 0.01f);
  // Zoom scales the view's height (moving the eye alone would change nothing on screen).
  const float h0 = controller.pose().ortho_height;
  controller.zoom(2.0f);
  EXPECT_NEAR(controller.pose().ortho_height, h0 * 0.81f, 1e-5f);
  controller.zoom(-2.0f);
  EXPECT_NEAR(controller.pose().ortho_height, h0, 1e-5f);
  // Pan: the target follows the cursor in orthographic too.
  const glm::vec3 anchor = controller.pose().target;
  controller.pan(40.0f, -25.0f, height);
  const glm::vec2 px = project(makeCamera(controller.pose(), sphere), anchor, width, height);
  EXPECT_NEAR(px.x, width / 2 + 40.0f, 0.05f);
  EXPECT_NEAR(px.y, height / 2 - 25.0f, 0.05f);
  // And back to perspective: a valid pose again.
  controller.setProjection(Projection::kPerspective);
  EXPECT_EQ(controller.pose().projection, Projection::kPerspective);
  EXPECT_NO_THROW(makeCamera(controller.pose(), sphere));
  // A home orbit may be orthographic (aer-view --projection ortho); reset returns to it.
  CameraController ortho(sphere, OrbitParams{.projection = Projection::kOrthographic});
  ortho.zoom(3.0f);
  ortho.reset();
  EXPECT_EQ(ortho.pose().projection, Projection::kOrthographic);
  EXPECT_TRUE(samePose(ortho.pose(), ortho.homePose()));
}

TEST(CameraControllerDrag, ButtonsSelectTheModeAndOnlyTheirReleaseEndsIt) {
  const BoundingSphere sphere = testSphere();
  CameraController controller(sphere);
  const CameraPose start = controller.pose();

  // Moves without a drag do nothing.
  controller.pointerMove(10.0f, 10.0f, 600.0f);
  controller.pointerMove(200.0f, 50.0f, 600.0f);
  EXPECT_TRUE(samePose(controller.pose(), start));

  // Left: orbit. Dragging right turns the eye clockwise seen from above (azimuth falls).
  controller.pointerDown(PointerButton::kLeft, false, 100.0f, 100.0f);
  EXPECT_EQ(controller.dragMode(), DragMode::kOrbit);
  controller.pointerDown(PointerButton::kMiddle, false, 100.0f, 100.0f);  // ignored mid-drag
  EXPECT_EQ(controller.dragMode(), DragMode::kOrbit);
  controller.pointerMove(150.0f, 100.0f, 600.0f);
  float az0 = 0, el0 = 0, az = 0, el = 0;
  anglesOf(start, az0, el0);
  anglesOf(controller.pose(), az, el);
  EXPECT_NEAR(az, az0 - 50.0f * 0.3f, 1e-3f);
  EXPECT_NEAR(el, el0, 1e-3f);
  controller.pointerMove(150.0f, 120.0f, 600.0f);  // down: the eye rises
  anglesOf(controller.pose(), az, el);
  EXPECT_NEAR(el, el0 + 20.0f * 0.3f, 1e-3f);
  controller.pointerUp(PointerButton::kMiddle);  // not the button that started it
  EXPECT_EQ(controller.dragMode(), DragMode::kOrbit);
  controller.pointerUp(PointerButton::kLeft);
  EXPECT_EQ(controller.dragMode(), DragMode::kNone);

  // Shift+left and middle pan: the target moves, the view direction does not.
  for (const bool middle : {false, true}) {
    controller.reset();
    controller.pointerDown(middle ? PointerButton::kMiddle : PointerButton::kLeft, !middle, 0.0f,
                           0.0f);
    EXPECT_EQ(controller.dragMode(), DragMode::kPan);
    controller.pointerMove(30.0f, 0.0f, 600.0f);
    EXPECT_FALSE(controller.pose().target == start.target);
    expectNear(glm::normalize(controller.pose().target - controller.pose().eye),
               glm::normalize(start.target - start.eye), 1e-5f);
    controller.pointerUp(middle ? PointerButton::kMiddle : PointerButton::kLeft);
    EXPECT_EQ(controller.dragMode(), DragMode::kNone);
  }

  // Right: nothing.
  controller.reset();
  controller.pointerDown(PointerButton::kRight, false, 0.0f, 0.0f);
  EXPECT_EQ(controller.dragMode(), DragMode::kNone);
  controller.pointerMove(100.0f, 100.0f, 600.0f);
  EXPECT_TRUE(samePose(controller.pose(), start));

  // Reset ends a drag.
  controller.pointerDown(PointerButton::kLeft, false, 0.0f, 0.0f);
  controller.reset();
  EXPECT_EQ(controller.dragMode(), DragMode::kNone);
}

TEST(CameraControllerJson, PoseRoundTripsThroughACameraFileBitForBit) {
  const BoundingSphere sphere = testSphere();
  CameraController controller(sphere);
  controller.orbit(37.3f, -12.9f);
  controller.pan(13.0f, 7.5f, 480.0f);
  controller.zoom(1.7f);
  const CameraPose pose = controller.pose();

  // Text round trip.
  const CameraPose parsed = cameraPoseFromJson(cameraPoseToJson(pose), "test");
  EXPECT_TRUE(samePose(parsed, pose));

  // File round trip, then into another controller: the same pose, so the same image.
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("aer-camera-controller-" + std::to_string(getpid()) + ".json"))
                               .string();
  saveCameraPose(path, pose);
  CameraController other(sphere);
  other.setPose(loadCameraPose(path));
  EXPECT_TRUE(samePose(other.pose(), pose));
  std::filesystem::remove(path);

  // An unusable pose is refused and the current one kept.
  CameraPose bad = pose;
  bad.target = bad.eye;
  EXPECT_THROW(other.setPose(bad), Error);
  EXPECT_TRUE(samePose(other.pose(), pose));
  bad = pose;
  bad.up = glm::normalize(pose.target - pose.eye);
  EXPECT_THROW(other.setPose(bad), Error);
  EXPECT_TRUE(samePose(other.pose(), pose));
}

}  // namespace
}  // namespace aer::camera_controller_test
