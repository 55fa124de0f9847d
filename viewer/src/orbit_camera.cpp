#include "softvk/viewer/orbit_camera.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace softvk::viewer {
namespace {
constexpr float kDegrees = std::numbers::pi_v<float> / 180.0f;
}

OrbitCamera::OrbitCamera(const scene::Camera& c) : base_(c), target_(c.target) {
  const Vec3<float> d = c.eye - c.target;
  distance_ = std::max(length(d), 1e-4f);
  const Vec3<float> n = d * (1.0f / distance_);
  pitch_ = std::asin(std::clamp(n.y, -1.0f, 1.0f)) / kDegrees;
  yaw_ = std::atan2(n.x, n.z) / kDegrees;
}

Vec3<float> OrbitCamera::direction() const {
  const float y = yaw_ * kDegrees, p = pitch_ * kDegrees;
  return {std::cos(p) * std::sin(y), std::sin(p), std::cos(p) * std::cos(y)};
}

scene::Camera OrbitCamera::camera() const {
  scene::Camera c = base_;
  c.autoFit = false;
  if (!moved_) return c;  // exactly the camera it was made from
  c.target = target_;
  c.eye = target_ + direction() * distance_;
  return c;
}

void OrbitCamera::orbit(float dx, float dy) {
  moved_ = true;
  yaw_ -= dx * 0.25f;
  yaw_ = std::fmod(yaw_, 360.0f);
  pitch_ = std::clamp(pitch_ + dy * 0.25f, -89.0f, 89.0f);
}

void OrbitCamera::pan(float dx, float dy, float viewHeight) {
  moved_ = true;
  const Vec3<float> forward = -direction();
  const Vec3<float> right = normalize_or(cross(forward, base_.up), Vec3<float>(1, 0, 0));
  const Vec3<float> up = cross(right, forward);
  // World units per pixel at the target's depth.
  const float perPixel = 2.0f * distance_ * std::tan(base_.fovyDegrees * kDegrees * 0.5f) / std::max(viewHeight, 1.0f);
  target_ = target_ - right * (dx * perPixel) + up * (dy * perPixel);
}

void OrbitCamera::zoom(float steps) {
  moved_ = true;
  distance_ = std::max(distance_ * std::pow(0.9f, steps), 1e-4f); }

void OrbitCamera::frame(const Vec3<float>& centre, float radius) {
  moved_ = true;
  target_ = centre;
  distance_ = std::max(radius, 1e-4f) / std::sin(base_.fovyDegrees * kDegrees * 0.5f);
}

}  // namespace softvk::viewer
