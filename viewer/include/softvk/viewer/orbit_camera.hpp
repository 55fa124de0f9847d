// The viewer's camera: an eye orbiting a target at a distance, as yaw and
// pitch, turned by mouse drags, moved across the view by pans and towards
// the target by the wheel. Converts to and from the scene's Camera.
#pragma once

#include "softvk/scene/scene.hpp"

namespace softvk::viewer {

class OrbitCamera {
 public:
  OrbitCamera() = default;
  // The orbit through `camera`'s eye around its target (its up is kept).
  explicit OrbitCamera(const scene::Camera& camera);

  // Until the first move, exactly the camera it was made from; the planes
  // and the field of view are always that camera's.
  scene::Camera camera() const;

  // A drag of (dx, dy) pixels: 0.25° per pixel, right turns the eye left
  // around the target, down raises it; pitch stays within ±89°.
  void orbit(float dx, float dy);
  // A drag of (dx, dy) pixels in a view `viewHeight` pixels high: the
  // target (and the eye) move with the pointer in the view plane.
  void pan(float dx, float dy, float viewHeight);
  // Wheel steps: each step in brings the eye 10% closer, out 10% further.
  void zoom(float steps);
  // Looks at a sphere so that it fills the view's height, from the current direction.
  void frame(const Vec3<float>& centre, float radius);

  float distance() const { return distance_; }
  float yawDegrees() const { return yaw_; }
  float pitchDegrees() const { return pitch_; }
  const Vec3<float>& target() const { return target_; }

 private:
  Vec3<float> direction() const;  // from the target towards the eye, unit length
  scene::Camera base_;            // fovy, planes, up
  Vec3<float> target_{0.0f, 0.0f, 0.0f};
  float distance_ = 4.0f, yaw_ = 0.0f, pitch_ = 0.0f;
  bool moved_ = false;
};

}  // namespace softvk::viewer
