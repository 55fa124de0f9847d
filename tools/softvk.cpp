// The softvk command-line program.
//
//   softvk render [scene.json | mesh.ply] [-o out.png] [--depth out.pfm]
//                 [--size WxH] [--mode MODE] [--threads N] [--lod exact|fast]
//   softvk compare SCENE… [--report DIR] [--validation] [--reference] [--lod exact|fast] …
//   softvk bench [SCENE…] [--threads N] [--frames N] [--smoke] [--out DIR]
//   softvk info
#include <cstdio>
#include <unistd.h>
#include <string>

#include <CLI/CLI.hpp>

#include <charconv>
#include <chrono>
#include <filesystem>

#include "softvk/conformance/compare.hpp"
#include "softvk/conformance/lavapipe.hpp"
#include "softvk/conformance/oracle.hpp"
#include "softvk/pipeline/mutation.hpp"
#include "softvk/conformance/reference.hpp"
#include "softvk/bench/bench.hpp"
#include "softvk/conformance/report.hpp"
#include "softvk/scene/files.hpp"
#include "softvk/scene/image_file.hpp"
#include "softvk/scene/plan.hpp"
#include "softvk/scene/scene.hpp"
#include "softvk/scene/shader_pairs.hpp"
#include "softvk/scene/scene_file.hpp"
#include "softvk/softvk.hpp"
#include "softvk/version.hpp"
#if defined(SOFTVK_HAVE_VIEWER)
#include "softvk/viewer/view.hpp"
#endif

namespace {

// --size WxH, each 1..16384.
bool parseSize(const std::string& size, uint32_t& width, uint32_t& height) {
  unsigned w = 0, h = 0;
  char extra = 0;
  if (std::sscanf(size.c_str(), "%ux%u%c", &w, &h, &extra) != 2 || w == 0 || h == 0 || w > 16384 || h > 16384) return false;
  width = w;
  height = h;
  return true;
}

using namespace softvk;

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

LodPrecision lodOf(const std::string& v) { return v == "fast" ? LodPrecision::FastLog2 : LodPrecision::Exact; }

struct RenderArgs {
  std::string input, output = "out.png", depthOut, size, mode, lod = "exact", memoryLimit = "4G";
  uint32_t threads = 2;
  double timeoutSeconds = 300;
  bool sandbox = false;
};

// "4G", "512M", "65536K" or bytes (binary units); 0 on a malformed value.
uint64_t parseBytes(const std::string& text) {
  uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  const std::string unit(end, text.data() + text.size());
  const int shift = unit.empty() ? 0 : unit == "K" ? 10 : unit == "M" ? 20 : unit == "G" ? 30 : -1;
  if (ec != std::errc() || shift < 0 || value > (UINT64_MAX >> shift)) return 0;
  return value << shift;
}

int render(const RenderArgs& a) {
  const std::string &input = a.input, &output = a.output, &depthOut = a.depthOut, &size = a.size, &mode = a.mode;
  const uint32_t threads = a.threads;
  const uint64_t memoryLimit = parseBytes(a.memoryLimit);
  if (memoryLimit == 0) {
    std::fprintf(stderr, "softvk render: --memory-limit must be a size such as 4G, 512M or 65536K, got '%s'\n", a.memoryLimit.c_str());
    return 2;
  }
  std::optional<scene::ShadingMode> modeOverride;
  if (!mode.empty()) {
    modeOverride = scene::parseShadingMode(mode);
    if (!modeOverride) {
      std::fprintf(stderr, "softvk render: unknown mode '%s' (%s)\n", mode.c_str(), scene::shadingModeList().c_str());
      return 2;
    }
  }
  scene::Scene s;
  if (input.empty() || input == "demo") {
    s = scene::demoScene();
  } else if (endsWith(input, ".ply") || endsWith(input, ".PLY")) {
    s = scene::meshScene(input, modeOverride.value_or(scene::ShadingMode::Phong));
  } else {
    scene::SceneFileResult r = scene::loadSceneFile(input);
    if (!r.ok) {
      std::fprintf(stderr, "softvk render: %s\n", r.error.c_str());
      return 1;
    }
    s = std::move(r.scene);
  }
  if (!size.empty() && !parseSize(size, s.image.width, s.image.height)) {
    std::fprintf(stderr, "softvk render: --size must be WxH with 1..16384 each, got '%s'\n", size.c_str());
    return 2;
  }
  scene::RenderOptions options;
  options.workers = threads;
  options.modeOverride = modeOverride;
  options.lodPrecision = lodOf(a.lod);
  options.memoryLimit = memoryLimit;
  options.timeoutMs = static_cast<uint64_t>(a.timeoutSeconds * 1000.0);
  options.sandbox = a.sandbox;
  const scene::RenderOutput out = scene::renderScene(s, options);
  for (const std::string& w : out.warnings) std::fprintf(stderr, "softvk render: warning: %s\n", w.c_str());
  if (!out.ok) {
    std::fprintf(stderr, "softvk render: %s\n", out.error.c_str());
    return 1;
  }
  std::string error;
  if (!scene::writePng(output, out.width, out.height, scene::toRgba8(out.format, out.color, out.width, out.height), &error)) {
    std::fprintf(stderr, "softvk render: %s\n", error.c_str());
    return 1;
  }
  if (!depthOut.empty() && !scene::writePfm(depthOut, out.width, out.height, out.depth, &error)) {
    std::fprintf(stderr, "softvk render: %s\n", error.c_str());
    return 1;
  }
  std::printf("softvk render: wrote %s (%ux%u, %llu triangles; load %.1f ms, render %.1f ms, %u threads)\n", output.c_str(),
              out.width, out.height, static_cast<unsigned long long>(out.triangles), out.loadMs, out.renderMs, threads);
  return 0;
}

// A scene from a command-line argument: "demo", a PLY file, or a scene file.
bool sceneFromArgument(const std::string& arg, scene::Scene& s, std::string& error) {
  scene::SceneFileResult r = scene::loadSceneArgument(arg);
  if (!r.ok) {
    error = r.error;
    return false;
  }
  s = std::move(r.scene);
  return true;
}

// Errors of both drivers against the oracle and the functor reference, on
// the plan's own format and on R32G32B32A32_SFLOAT.
void measureAccuracy(const scene::Scene& scene, const scene::RenderOptions& options, const scene::FramePlan& plan, uint32_t threads,
                     conformance::SceneReport& r) {
  r.oracle.measured = r.functorReference.measured = true;
  for (int pass = 0; pass < 2; ++pass) {
    scene::FramePlan p = plan;
    if (pass == 1) p.image.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    for (scene::PlanPipeline& pp : p.pipelines) {
      if (!pp.info.rendering.colorAttachmentFormats.empty()) pp.info.rendering.colorAttachmentFormats = {p.image.format};
    }
    const scene::RenderOutput ours = scene::executePlan(p, threads);
    conformance::LavapipeOptions lo;
    lo.threads = threads;
    const conformance::LavapipeOutput theirs = conformance::renderOnLavapipe(p, lo);
    if (!ours.ok || !theirs.image.ok) {
      r.oracle = r.functorReference = {false, "a driver failed", {}, {}, {}, {}};
      return;
    }
    const conformance::ReferenceOutput truth[2] = {conformance::renderOracle(scene, p, options), conformance::renderReference(p)};
    conformance::SceneReport::Accuracy* into[2] = {&r.oracle, &r.functorReference};
    for (int k = 0; k < 2; ++k) {
      if (!into[k]->measured) continue;
      if (!truth[k].ok) {
        *into[k] = {false, truth[k].error, {}, {}, {}, {}};
        std::fprintf(stderr, "  %s\n", truth[k].error.c_str());
        continue;
      }
      (pass == 0 ? into[k]->softvk8 : into[k]->softvkFloat) = conformance::errorAgainstReference(ours, truth[k]);
      (pass == 0 ? into[k]->lavapipe8 : into[k]->lavapipeFloat) = conformance::errorAgainstReference(theirs.image, truth[k]);
    }
  }
}

struct CompareArgs {
  std::vector<std::string> inputs;
  std::string reportDir = "conformance-report", mode;
  uint32_t threads = 2;
  bool validation = false;
  double minWithin = 0.995, maxMismatch = 1e-3;
  bool minWithinGiven = false, maxMismatchGiven = false;  // on the command line: over the scene's own
  bool allowUnexplained = false, reference = false;
  std::string accuracyOut;
  LodPrecision lod = LodPrecision::Exact;
};

// The report, the accuracy table and the summary; the exit status.
int writeCompareResults(const CompareArgs& a, const std::vector<conformance::SceneReport>& reports, size_t outside, size_t failed) {
  const std::string& reportDir = a.reportDir;
  const std::string& accuracyOut = a.accuracyOut;
  std::string error;
  if (!conformance::writeReport(reportDir, reports, error)) {
    std::fprintf(stderr, "softvk compare: %s\n", error.c_str());
    return 2;
  }
  if (!accuracyOut.empty()) {
    const std::string written = scene::writeTextFile(accuracyOut, conformance::accuracyMarkdown(reports));
    if (!written.empty()) {
      std::fprintf(stderr, "softvk compare: %s\n", written.c_str());
      return 2;
    }
  }
  std::string summary = failed == 0 && outside == 0 ? "all within tolerance" : "";
  if (outside > 0) summary = std::to_string(outside) + " OUTSIDE TOLERANCE";
  if (failed > 0) summary += (summary.empty() ? "" : ", ") + std::to_string(failed) + " NOT COMPARED (input or render errors)";
  std::printf("softvk compare: %zu scene%s, %s; report in %s/report.html\n", reports.size(), reports.size() == 1 ? "" : "s",
              summary.c_str(), reportDir.c_str());
  return failed > 0 ? 2 : outside > 0 ? 1 : 0;
}

int compare(const CompareArgs& a) {
  const std::vector<std::string>& inputs = a.inputs;
  const std::string& reportDir = a.reportDir;
  const std::string& mode = a.mode;
  const uint32_t threads = a.threads;
  const bool reference = a.reference || !a.accuracyOut.empty();
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(reportDir, ec);
  if (ec) {
    std::fprintf(stderr, "softvk compare: cannot create %s: %s\n", reportDir.c_str(), ec.message().c_str());
    return 2;
  }
  std::optional<scene::ShadingMode> modeOverride;
  if (!mode.empty() && !(modeOverride = scene::parseShadingMode(mode))) {
    std::fprintf(stderr, "softvk compare: unknown mode '%s' (%s)\n", mode.c_str(), scene::shadingModeList().c_str());
    return 2;
  }
  conformance::Tolerance tol;
  tol.minWithinOneLsbShare = a.minWithin;
  tol.maxCoverageMismatchShare = a.maxMismatch;
  tol.requireExplained = !a.allowUnexplained;
  std::vector<conformance::SceneReport> reports;
  std::vector<conformance::AcceptedDifference> accepted;
  if (std::string err; !conformance::loadAcceptedDifferences(SOFTVK_EXPECTED_DIFFS, accepted, err)) {
    std::fprintf(stderr, "softvk compare: %s\n", err.c_str());
    return 2;
  }
  size_t outside = 0, failed = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    conformance::SceneReport r;
    r.name = inputs[i] + (mode.empty() ? "" : " (" + mode + ")");
    std::fprintf(stderr, "[%zu/%zu] %s ...\n", i + 1, inputs.size(), r.name.c_str());
    scene::Scene s;
    std::string error;
    scene::RenderOptions options;
    options.workers = threads;
    options.modeOverride = modeOverride;
    options.lodPrecision = a.lod;
    scene::PlanResult plan;
    if (!sceneFromArgument(inputs[i], s, error)) {
      r.error = error;
    } else if (plan = scene::buildPlan(s, options); !plan.ok) {
      r.error = plan.error;
    }
    if (r.error.empty()) {
      const auto t0 = std::chrono::steady_clock::now();
      const scene::RenderOutput ours = scene::executePlan(plan.plan, threads);
      const auto t1 = std::chrono::steady_clock::now();
      conformance::LavapipeOptions lo;
      lo.validation = a.validation;
      lo.threads = threads;
      const conformance::LavapipeOutput theirs = conformance::renderOnLavapipe(plan.plan, lo);
      const auto t2 = std::chrono::steady_clock::now();
      r.softvkMs = std::chrono::duration<double, std::milli>(t1 - t0).count();
      r.lavapipeMs = std::chrono::duration<double, std::milli>(t2 - t1).count();
      r.lavapipeDevice = theirs.deviceName + " / " + theirs.driverInfo;
      r.validationRan = a.validation;
      r.validationErrors = theirs.validationErrors;
      if (!ours.ok) r.error = "softvk: " + ours.error;
      else if (!theirs.image.ok) r.error = theirs.image.error;
      if (theirs.validationErrors) std::fprintf(stderr, "  first validation error: %s\n", theirs.firstValidationError.c_str());
      if (r.error.empty() && reference) measureAccuracy(s, options, plan.plan, threads, r);
      if (r.error.empty()) {
        const conformance::CoverageImages coverage = conformance::renderCoverage(plan.plan, lo);
        if (!coverage.error.empty()) r.error = coverage.error;
        r.validationErrors += coverage.validationErrors;
        r.comparison = conformance::compareRenders(ours, theirs.image, &coverage);
        const std::string stem = "scene" + std::to_string(i);
        r.softvkPng = stem + "-softvk.png";
        r.lavapipePng = stem + "-lavapipe.png";
        r.heatmapPng = stem + "-difference.png";
        std::string werr;
        const bool written =
            scene::writePng(reportDir + "/" + r.softvkPng, ours.width, ours.height, scene::toRgba8(ours.format, ours.color, ours.width, ours.height), &werr) &&
            scene::writePng(reportDir + "/" + r.lavapipePng, ours.width, ours.height,
                            scene::toRgba8(theirs.image.format, theirs.image.color, ours.width, ours.height), &werr) &&
            scene::writePng(reportDir + "/" + r.heatmapPng, ours.width, ours.height, r.comparison.heatmap, &werr);
        if (!written) r.error = werr;
      }
    }
    const std::vector<const conformance::AcceptedDifference*> rules =
        conformance::rulesFor(accepted, inputs[i], plan.ok ? conformance::planFeatures(plan.plan) : std::vector<std::string>{});
    for (const conformance::AcceptedDifference* d : rules) r.acceptedRules.push_back(d->rule + ": " + d->reason);
    if (r.error.empty()) {
      r.comparison.pixelFeatures = conformance::featurePixels(plan.plan);
      r.comparison.pixelAtThreshold = conformance::thresholdPixels(s, plan.plan, options);
      r.attribution = conformance::attribute(r.comparison, rules);
    }
    conformance::Tolerance own = tol;
    if (s.compare.minWithinOneLsb && !a.minWithinGiven) own.minWithinOneLsbShare = *s.compare.minWithinOneLsb;
    if (s.compare.maxCoverageMismatch && !a.maxMismatchGiven) own.maxCoverageMismatchShare = *s.compare.maxCoverageMismatch;
    conformance::judge(r, own);
    if (!s.compare.reason.empty() && r.error.empty()) r.verdict += "; the scene's own tolerance: " + s.compare.reason;
    std::fprintf(stderr, "  %s: %s\n", r.passed ? "pass" : "FAIL", r.verdict.c_str());
    if (!r.error.empty()) ++failed;
    else if (!r.passed) ++outside;
    reports.push_back(std::move(r));
  }
  return writeCompareResults(a, reports, outside, failed);
}

int info() {
  auto device = Device::create({});
  if (!device) return 1;
  const DeviceProperties& p = device->properties();
  const DeviceLimits& l = p.limits;
  std::printf("deviceName                %s\n", p.deviceName);
  std::printf("deviceType                CPU\n");
  std::printf("fragmentCode              %s\n", device->usesAvx512() ? "x86-64-v4 (AVX-512)" : "the build's target (SOFTVK_ARCH)");
  std::printf("apiVersion                %u.%u.%u\n", VK_API_VERSION_MAJOR(p.apiVersion), VK_API_VERSION_MINOR(p.apiVersion),
              VK_API_VERSION_PATCH(p.apiVersion));
  std::printf("maxImageDimension2D       %u\n", l.maxImageDimension2D);
  std::printf("maxImageArrayLayers       %u\n", l.maxImageArrayLayers);
  std::printf("maxFramebufferWidth       %u\n", l.maxFramebufferWidth);
  std::printf("maxFramebufferHeight      %u\n", l.maxFramebufferHeight);
  std::printf("maxColorAttachments       %u\n", l.maxColorAttachments);
  std::printf("maxViewportDimensions     %u x %u\n", l.maxViewportDimensions[0], l.maxViewportDimensions[1]);
  std::printf("viewportBoundsRange       [%g, %g]\n", l.viewportBoundsRange[0], l.viewportBoundsRange[1]);
  std::printf("subPixelPrecisionBits     %u\n", l.subPixelPrecisionBits);
  std::printf("subTexelPrecisionBits     %u\n", l.subTexelPrecisionBits);
  std::printf("mipmapPrecisionBits       %u\n", l.mipmapPrecisionBits);
  std::printf("maxVertexInputBindings    %u\n", l.maxVertexInputBindings);
  std::printf("maxVertexInputAttributes  %u\n", l.maxVertexInputAttributes);
  std::printf("maxVertexOutputComponents %u\n", l.maxVertexOutputComponents);
  std::printf("maxBoundDescriptorSets    %u\n", l.maxBoundDescriptorSets);
  std::printf("maxPushConstantsSize      %u\n", l.maxPushConstantsSize);
  std::printf("maxUniformBufferRange     %u\n", l.maxUniformBufferRange);
  if (mutation::kBuilt) std::printf("mutant                    %s (a mutation-testing build: SOFTVK_MUTANT)\n", mutation::name(mutation::active()));
  std::printf("minUniformBufferOffsetAlignment %llu\n", static_cast<unsigned long long>(l.minUniformBufferOffsetAlignment));
  std::printf("maxDrawCount              %u\n", l.maxDrawCount);
  std::printf("maxInstanceCount          %u\n", l.maxInstanceCount);
  std::printf("maxDrawInvocations        %u\n", l.maxDrawInvocations);
  std::printf("maxSamplerLodBias         %g\n", l.maxSamplerLodBias);
  std::printf("lineWidthRange            [%g, %g]\n", l.lineWidthRange[0], l.lineWidthRange[1]);
  std::printf("pointSizeRange            [%g, %g]\n", l.pointSizeRange[0], l.pointSizeRange[1]);
  std::printf("strictLines               %s\n", l.strictLines ? "true" : "false");
  std::printf("formats:");
  for (const FormatInfo& f : supportedFormats()) {
    if (f.renderable) std::printf(" %s", std::string(f.name).c_str());
  }
  std::printf("\n");
  return 0;
}

// A first argument that is neither an option nor a command: CLI11 would
// only say that a command is required.
bool unknownCommand(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return false;
  const std::string a = argv[1];
  if (a == "render" || a == "info" || a == "compare" || a == "bench" || a == "view") return false;
  std::fprintf(stderr, "softvk: unknown command '%s' (commands: render, info, compare, bench, view; softvk --help)\n", a.c_str());
  return true;
}

}  // namespace

// softvk render's options.
CLI::App* addRenderCommand(CLI::App& app, RenderArgs& ra) {
  CLI::App* r = app.add_subcommand("render", "Render a scene file, a PLY mesh, or (with no argument) the built-in demo scene");
  r->add_option("input", ra.input, "scene.json, mesh.ply, or 'demo' (the default)");
  r->add_option("-o,--output", ra.output, "PNG to write")->capture_default_str();
  r->add_option("--depth", ra.depthOut, "also write the depth buffer as PFM");
  r->add_option("--size", ra.size, "image size WxH (overrides the scene's)");
  r->add_option("--mode", ra.mode, "shading mode for every object: " + scene::shadingModeList());
  r->add_option("--threads", ra.threads, "worker threads (0: synchronous)")->capture_default_str()->check(CLI::Range(0u, 64u));
  r->add_option("--memory-limit", ra.memoryLimit, "memory the render may take: meshes, textures, plan and device (K, M, G)")
      ->capture_default_str();
  r->add_option("--timeout", ra.timeoutSeconds, "seconds the frame may take before it is abandoned with an error (0: no limit)")
      ->capture_default_str()->check(CLI::Range(0.0, 1e6));
  r->add_flag("--sandbox", ra.sandbox, "read mesh and texture files only from the scene's folder tree");
  r->add_option("--lod", ra.lod, "texture LOD: exact, or fast (lavapipe's piecewise-linear log2)")
      ->capture_default_str()->check(CLI::IsMember({"exact", "fast"}));
  return r;
}

// softvk view: the window (built with SDL2; see docs/viewer.md).
struct ViewArgs {
  std::string input = "demo", size, script, prefix = "softvk-view";
  uint32_t threads = 2;
};

CLI::App* addViewCommand(CLI::App& app, ViewArgs& va) {
  CLI::App* v = app.add_subcommand("view", "Open a window onto a scene file, a PLY mesh or the demo: orbit, switch modes, see the frame time");
  v->add_option("input", va.input, "scene.json, mesh.ply, or 'demo' (the default)");
  v->add_option("--size", va.size, "window size WxH at the start (default 1024x768)");
  v->add_option("--threads", va.threads, "worker threads")->capture_default_str()->check(CLI::Range(1u, 64u));
  v->add_option("--script", va.script, "scripted input, one command per line (tests; docs/viewer.md)");
  v->add_option("--screenshot-prefix", va.prefix, "S writes PREFIX-N.png, D PREFIX-N-depth.pfm")->capture_default_str();
#if defined(SOFTVK_HAVE_VIEWER)
  v->footer(viewer::controlsText());
#endif
  return v;
}

int view(const ViewArgs& va) {
#if defined(SOFTVK_HAVE_VIEWER)
  scene::Scene s;
  std::string error;
  if (!sceneFromArgument(va.input, s, error)) {
    std::fprintf(stderr, "softvk view: %s\n", error.c_str());
    return 2;
  }
  viewer::ViewOptions o;
  o.width = 1024;
  o.height = 768;
  if (!va.size.empty() && !parseSize(va.size, o.width, o.height)) {
    std::fprintf(stderr, "softvk view: --size must be WxH with 1..16384 each, got '%s'\n", va.size.c_str());
    return 2;
  }
  o.threads = va.threads;
  o.script = va.script;
  o.screenshotPrefix = va.prefix;
  return viewer::runViewer(s, o);
#else
  (void)va;
  std::fprintf(stderr, "softvk view: this build has no viewer (SDL2 was not found; scripts/install-deps installs libsdl2-dev)\n");
  return 2;
#endif
}

int main(int argc, char** argv) {
  if (unknownCommand(argc, argv)) return 2;
  CLI::App app{"softvk: a software GPU with a Vulkan-like API"};
  app.set_version_flag("--version", std::string("softvk ") + kVersion);
  app.require_subcommand(1);
  RenderArgs ra;
  CLI::App* r = addRenderCommand(app, ra);
  ViewArgs va;
  CLI::App* v = addViewCommand(app, va);
  app.add_subcommand("info", "Print the device's properties and limits");
  CompareArgs ca;
  std::string compareLod = "exact";
  CLI::App* c = app.add_subcommand("compare", "Render scenes on softvk and on lavapipe and compare them");
  c->add_option("scenes", ca.inputs, "scene files, PLY files, or 'demo'")->required();
  c->add_option("--report", ca.reportDir, "folder for report.html, report.json and the images")->capture_default_str();
  c->add_option("--mode", ca.mode, "shading mode for every object: " + scene::shadingModeList());
  c->add_option("--threads", ca.threads, "worker threads for both drivers")->capture_default_str()->check(CLI::Range(0u, 64u));
  c->add_flag("--validation", ca.validation, "run lavapipe under the Khronos validation layer (errors fail the scene)");
  CLI::Option* minWithin =
      c->add_option("--min-within-1lsb", ca.minWithin, "tolerance: share of covered pixels within 1 LSB (over a scene's own \"compare\")")
          ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  CLI::Option* maxMismatch =
      c->add_option("--max-coverage-mismatch", ca.maxMismatch, "tolerance: coverage mismatches per covered pixel (over a scene's own)")
          ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  c->footer("Exit status: 0 every scene within tolerance, 1 some outside tolerance, 2 an input, render or usage error.");
  c->add_flag("--allow-unexplained", ca.allowUnexplained,
              "pass scenes whose coverage, depth, stencil or >1 LSB colour mismatches no rule in conformance/expected_diffs.txt explains");
  c->add_flag("--reference", ca.reference, "also measure both drivers against the oracle and the functor reference, in double (8-bit and float targets)");
  c->add_option("--accuracy-table", ca.accuracyOut, "with --reference: write the accuracy table (Markdown) to this file");
  c->add_option("--lod", compareLod, "softvk's texture LOD: exact, or fast (lavapipe's piecewise-linear log2)")
      ->capture_default_str()->check(CLI::IsMember({"exact", "fast"}));
  bench::Options bo;
  bench::ChildOptions child;
  std::string benchLod = "exact";
  bool smoke = false, noReference = false, noScaling = false, noTunables = false;
  CLI::App* b = app.add_subcommand("bench", "Benchmark scenes on softvk and on lavapipe, side by side, with error beside speed");
  b->add_option("scenes", bo.scenes, "scene files, PLY files or 'demo' (default: bench/scenes/*.json and demo)");
  b->add_option("--threads", bo.threads, "worker threads for both drivers")->capture_default_str()->check(CLI::Range(1u, 64u));
  b->add_option("--warmup", bo.warmup, "untimed frames per driver")->capture_default_str()->check(CLI::Range(0u, 1000u));
  b->add_option("--frames", bo.frames, "timed frames per driver (median, min, max)")->capture_default_str()->check(CLI::Range(1u, 10000u));
  b->add_option("--rounds", bo.rounds, "runs per driver, the drivers taking turns; statistics over all rounds' frames")
      ->capture_default_str()->check(CLI::Range(1u, 100u));
  b->add_option("--out", bo.outDir, "folder for results.json, table.md and speed-vs-error.svg")->capture_default_str();
  b->add_flag("--smoke", smoke, "one frame per driver, no warm-up, no thread scaling (CI: keeps the command working)");
  b->add_flag("--no-reference", noReference, "skip the error against the oracle");
  b->add_flag("--no-scaling", noScaling, "skip the 1-thread softvk run");
  b->add_flag("--no-malloc-tunables", noTunables, "run both drivers without the GLIBC_TUNABLES allocator settings");
  // Internal: one driver on one scene in a child process.
  b->add_option("--child", child.driver)->group("");
  b->add_option("--lod", benchLod)->group("")->check(CLI::IsMember({"exact", "fast"}));
  CLI11_PARSE(app, argc, argv);
  if (r->parsed()) return render(ra);
  if (v->parsed()) return view(va);
  if (c->parsed()) {
    ca.minWithinGiven = minWithin->count() > 0;
    ca.maxMismatchGiven = maxMismatch->count() > 0;
    ca.lod = lodOf(compareLod);
    return compare(ca);
  }
  if (b->parsed()) {
    if (!child.driver.empty()) {
      if (bo.scenes.size() != 1) {
        std::fprintf(stderr, "softvk bench --child: exactly one scene\n");
        return 2;
      }
      child.scene = bo.scenes[0];
      child.out = bo.outDir;
      child.threads = bo.threads;
      child.warmup = bo.warmup;
      child.frames = bo.frames;
      child.lod = lodOf(benchLod);
      return bench::runChild(child);
    }
    if (smoke) {
      bo.smoke = true;
      bo.warmup = 0;
      bo.frames = 1;
      bo.rounds = 1;
      bo.scaling = false;
    }
    bo.reference = !noReference;
    bo.scaling = bo.scaling && !noScaling;
    bo.mallocTunables = !noTunables;
    char self[4096];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) {
      std::fprintf(stderr, "softvk bench: cannot find this executable (/proc/self/exe)\n");
      return 1;
    }
    bo.self.assign(self, size_t(n));
    return bench::run(bo);
  }
  return info();
}
