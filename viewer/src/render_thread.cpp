#include "render_thread.hpp"

#include <chrono>

#include "softvk/conformance/compare.hpp"
#include "softvk/conformance/lavapipe.hpp"
#include "softvk/scene/image_file.hpp"

namespace softvk::viewer {
namespace {

// The scene as the request shows it (everything but the camera).
scene::Scene adjusted(const scene::Scene& original, const Request& r) {
  scene::Scene s = original;
  s.image.width = r.width;
  s.image.height = r.height;
  s.pcf = r.pcf;
  for (scene::Light& l : s.lights) l.shadows = l.shadows && r.shadows;
  if (r.filter >= 0) {
    for (scene::Object& o : s.objects) {
      for (scene::TextureStage& st : o.material.stages) {
        st.magFilter = st.minFilter = r.filter == 0 ? VK_FILTER_NEAREST : VK_FILTER_LINEAR;
        st.mipmapMode = r.filter == 2 ? VK_SAMPLER_MIPMAP_MODE_LINEAR : VK_SAMPLER_MIPMAP_MODE_NEAREST;
        st.mipmaps = r.filter == 2;
      }
    }
  }
  return s;
}

bool samePlan(const Request& a, const Request& b) {
  return a.mode == b.mode && a.shadows == b.shadows && a.pcf == b.pcf && a.filter == b.filter && a.lod == b.lod &&
         a.threads == b.threads && a.width == b.width && a.height == b.height;
}

}  // namespace

RenderThread::RenderThread(scene::Scene scene, std::function<void()> ready) : scene_(std::move(scene)), ready_(std::move(ready)) {
  // The first plan places the camera (a scene's autoFit) and measures the scene.
  const scene::PlanResult p = scene::buildPlan(scene_);
  if (!p.ok) {
    startError_ = p.error;
    return;
  }
  initialCamera_ = p.plan.camera;
  centre_ = p.plan.boundsCentre;
  radius_ = p.plan.boundsRadius;
  thread_ = std::thread([this] { loop(); });
}

RenderThread::~RenderThread() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void RenderThread::request(const Request& r) {
  {
    std::lock_guard lock(mutex_);
    pending_ = r;
  }
  wake_.notify_all();
}

std::optional<Frame> RenderThread::take() {
  std::lock_guard lock(mutex_);
  std::optional<Frame> f = std::move(done_);
  done_.reset();
  return f;
}

void RenderThread::loop() {
  for (;;) {
    Request r;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || pending_.has_value(); });
      if (stop_) return;
      r = *pending_;
      pending_.reset();
    }
    Frame f = render(r);
    {
      std::lock_guard lock(mutex_);
      done_ = std::move(f);
    }
    if (ready_) ready_();
  }
}

bool RenderThread::rebuild(const Request& r, std::string& error) {
  renderer_.reset();
  scene::RenderOptions options;
  options.workers = r.threads;
  options.modeOverride = r.mode;
  options.lodPrecision = r.lod;
  scene::PlanResult p = scene::buildPlan(adjusted(scene_, r), options);
  if (!p.ok) {
    error = p.error;
    return false;
  }
  scene::ExecuteOptions run;
  run.workers = r.threads;
  renderer_ = scene::PlanRenderer::create(std::move(p.plan), run, error);
  built_ = r;
  return renderer_ != nullptr;
}

Frame RenderThread::render(const Request& r) {
  Frame f;
  f.serial = r.serial;
  if (!renderer_ || !samePlan(r, built_)) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!rebuild(r, f.error)) return f;
    f.planMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  if (std::string e = renderer_->setCamera(r.camera); !e.empty()) {
    f.error = e;
    return f;
  }
  scene::RenderOutput out = renderer_->render(r.wantDepth || r.compare);
  if (!out.ok) {
    f.error = out.error;
    return f;
  }
  f.width = out.width;
  f.height = out.height;
  f.rgba = scene::toRgba8(out.format, out.color, out.width, out.height);
  f.renderMs = out.renderMs;
  f.triangles = out.triangles;
  f.statistics = out.statistics;
  if (r.compare) f.comparison = compare(out);
  f.depth = std::move(out.depth);
  return f;
}

// The plan as it stands (camera included) on lavapipe, compared with
// softvk's frame as softvk compare compares them.
Comparison RenderThread::compare(const scene::RenderOutput& ours) {
  Comparison c;
  conformance::LavapipeOptions lo;
  lo.threads = built_.threads;
  const scene::FramePlan& plan = renderer_->plan();
  const conformance::LavapipeOutput theirs = conformance::renderOnLavapipe(plan, lo);
  if (!theirs.image.ok) {
    c.error = theirs.image.error;
    return c;
  }
  const conformance::CoverageImages coverage = conformance::renderCoverage(plan, lo);
  const conformance::Comparison cmp = conformance::compareRenders(ours, theirs.image, coverage.error.empty() ? &coverage : nullptr);
  c.device = theirs.deviceName + " / " + theirs.driverInfo;
  c.lavapipe = scene::toRgba8(theirs.image.format, theirs.image.color, theirs.image.width, theirs.image.height);
  c.heatmap = cmp.heatmap;
  c.coverageMismatches = cmp.coverageMismatches;
  c.withinOneLsb = cmp.withinOneLsbShareOfCovered();
  c.maxDifference = cmp.maxDifference;
  return c;
}

}  // namespace softvk::viewer
