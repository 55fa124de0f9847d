// The viewer's orbit camera: what drags, pans, the wheel and F do.
#include <gtest/gtest.h>

#include <cmath>

#include "softvk/viewer/orbit_camera.hpp"

namespace softvk::viewer {
namespace {

scene::Camera start() {
  scene::Camera c;
  c.eye = {0.0f, 2.6f, 6.2f};
  c.target = {0.0f, 0.6f, 0.0f};
  c.fovyDegrees = 45.0f;
  return c;
}

float dist(const Vec3<float>& a, const Vec3<float>& b) { return length(a - b); }

TEST(OrbitCamera, UnmovedItIsTheCameraItWasMadeFrom) {
  const scene::Camera c = start();
  const scene::Camera o = OrbitCamera(c).camera();
  EXPECT_EQ(o.eye.x, c.eye.x);
  EXPECT_EQ(o.eye.y, c.eye.y);
  EXPECT_EQ(o.eye.z, c.eye.z);
  EXPECT_EQ(o.target.y, c.target.y);
  EXPECT_EQ(o.nearPlane, c.nearPlane);
}

TEST(OrbitCamera, DragsTurnTheEyeAroundTheTarget) {
  OrbitCamera o(start());
  const float d0 = o.distance();
  o.orbit(360.0f, 0.0f);  // 90° to the side
  const scene::Camera c = o.camera();
  EXPECT_NEAR(dist(c.eye, c.target), d0, 1e-4f);
  EXPECT_NEAR(c.eye.y, 2.6f, 1e-4f);    // no pitch change
  EXPECT_LT(c.eye.x, -5.0f);            // right drag: the eye goes left (-x)
  o.orbit(1080.0f, 0.0f);               // the rest of the turn
  EXPECT_NEAR(o.camera().eye.z, 6.2f, 1e-3f);
  o.orbit(0.0f, 10000.0f);              // far down: pitch stops at 89°
  EXPECT_FLOAT_EQ(o.pitchDegrees(), 89.0f);
}

TEST(OrbitCamera, PanMovesTheTargetAcrossTheView) {
  OrbitCamera o(start());
  const Vec3<float> t0 = o.target();
  const Vec3<float> view = normalize(start().target - start().eye);
  o.pan(100.0f, 0.0f, 600.0f);
  const Vec3<float> moved = o.target() - t0;
  EXPECT_GT(length(moved), 0.1f);
  EXPECT_NEAR(dot(moved, view), 0.0f, 1e-4f);  // in the view plane
  EXPECT_LT(moved.x, 0.0f);                    // dragging right moves the scene right: the target left
  EXPECT_NEAR(dist(o.camera().eye, o.camera().target), o.distance(), 1e-4f);
}

TEST(OrbitCamera, TheWheelZoomsAndFFrames) {
  OrbitCamera o(start());
  const float d0 = o.distance();
  o.zoom(1.0f);
  EXPECT_NEAR(o.distance(), d0 * 0.9f, 1e-5f);
  o.zoom(-1.0f);
  EXPECT_NEAR(o.distance(), d0, 1e-4f);
  o.frame({1.0f, 2.0f, 3.0f}, 2.0f);
  EXPECT_NEAR(o.distance(), 2.0f / std::sin(22.5f * 3.14159265f / 180.0f), 1e-4f);
  EXPECT_EQ(o.camera().target.z, 3.0f);
}

}  // namespace
}  // namespace softvk::viewer
