// The viewer's renderer, on a thread of its own: it takes the latest
// request (camera, modes, size, threads), rebuilds the plan only when
// something other than the camera changed, renders, and hands the frame
// back. Requests made while it renders replace each other: only the latest
// is rendered.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "softvk/scene/plan.hpp"
#include "softvk/scene/scene.hpp"

namespace softvk::viewer {

// What the frame shows.
struct Request {
  uint64_t serial = 0;
  scene::Camera camera;
  std::optional<scene::ShadingMode> mode;  // every object's, or each its own
  bool shadows = true, pcf = false;
  int filter = -1;  // -1: the scene's; 0 nearest, 1 bilinear, 2 trilinear for every texture stage
  LodPrecision lod = LodPrecision::Exact;
  uint32_t threads = 2, width = 0, height = 0;
  bool wantDepth = false;
  bool compare = false;  // also render the frame on lavapipe and compare (softvk compare's figures)
};

// The frame on lavapipe beside softvk's, as softvk compare gives it.
struct Comparison {
  std::string error;  // lavapipe could not render it
  std::string device;  // lavapipe's device and Mesa version
  std::vector<uint8_t> lavapipe, heatmap;  // RGBA8, the frame's size
  uint64_t coverageMismatches = 0;
  double withinOneLsb = 0;  // share of the pixels both cover
  double maxDifference = 0;  // in 8-bit steps
};

struct Frame {
  uint64_t serial = 0;  // the request it answers
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgba;
  std::vector<float> depth;  // when the request wanted it
  double renderMs = 0, planMs = 0;  // planMs: rebuilding the plan and the device, when this frame did
  uint64_t triangles = 0;
  SubmissionStatistics statistics;  // the device's, for the frame
  std::optional<Comparison> comparison;  // when the request asked
  std::string error;
};

class RenderThread {
 public:
  // `ready` is called on the render thread after each frame (to wake the window).
  RenderThread(scene::Scene scene, std::function<void()> ready);
  ~RenderThread();
  RenderThread(const RenderThread&) = delete;
  RenderThread& operator=(const RenderThread&) = delete;

  void request(const Request& r);
  // The newest frame, if one arrived since the last call.
  std::optional<Frame> take();
  // The scene as the first plan placed it: the camera, and its bounding sphere.
  scene::Camera initialCamera() const { return initialCamera_; }
  Vec3<float> boundsCentre() const { return centre_; }
  float boundsRadius() const { return radius_; }
  // Empty, or why the scene cannot be planned at all.
  const std::string& startError() const { return startError_; }
  bool scenePcf() const { return scene_.pcf; }

 private:
  void loop();
  Frame render(const Request& r);
  bool rebuild(const Request& r, std::string& error);
  Comparison compare(const scene::RenderOutput& ours);

  scene::Scene scene_;
  std::function<void()> ready_;
  std::unique_ptr<scene::PlanRenderer> renderer_;
  Request built_;  // what renderer_ was built for (its camera aside)
  scene::Camera initialCamera_;
  Vec3<float> centre_{0.0f, 0.0f, 0.0f};
  float radius_ = 1.0f;
  std::string startError_;

  std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<Request> pending_;
  std::optional<Frame> done_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace softvk::viewer
