// Google Benchmark microbenchmarks of softvk's stages.
//
//   build/release/bench/softvk_microbench [--benchmark_filter=…]
//
// Stage benchmarks call the pipeline stages directly (setup per triangle,
// coverage per pixel, blending per pixel, texture sampling per quad). The
// per-mode shading and vertex benchmarks run a whole frame plan through the
// driver (recorded once, submitted every iteration) and report the frame
// time per pixel or per vertex; manual time is the submit-to-fence time.
// BM_CoreRoundTrip measures the machine: a cache line between two cores.
#include <benchmark/benchmark.h>
#include <sched.h>

#include <array>
#include <atomic>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include "softvk/bench/cpus.hpp"
#include "softvk/pipeline/blend.hpp"
#include "softvk/pipeline/rasterizer.hpp"
#include "softvk/pipeline/sampler.hpp"
#include "softvk/pipeline/setup.hpp"
#include "softvk/pipeline/vertex_record.hpp"
#include "softvk/scene/plan.hpp"

namespace softvk {
namespace {

constexpr uint32_t kVaryings = 4;

std::vector<float> randomRecords(uint32_t count, float extent, float size, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> c(0, extent), d(-size, size);
  std::vector<float> r(size_t(count) * 3 * vertexStride(kVaryings));
  for (uint32_t t = 0; t < count; ++t) {
    const float cx = c(rng), cy = c(rng);
    for (uint32_t k = 0; k < 3; ++k) {
      float* v = r.data() + (size_t(t) * 3 + k) * vertexStride(kVaryings);
      v[0] = v[1] = v[2] = 0;
      v[3] = 1;
      v[kWinX] = cx + d(rng);
      v[kWinY] = cy + d(rng);
      v[kWinZ] = 0.5f;
      v[kWinOOW] = 1.0f;
      for (uint32_t j = 0; j < kVaryings; ++j) v[kVaryingBase + j] = float(j);
    }
  }
  return r;
}

SetupContext setupContext() {
  static const std::array<Interpolation, kMaxVaryingFloats> interp{};
  SetupContext s;
  s.varyingCount = kVaryings;
  s.interpolation = &interp;
  s.depthFormat = VK_FORMAT_D32_SFLOAT;
  s.drawRect = {0, 0, 1024, 1024};
  return s;
}

// Triangle setup (snapping, edges, planes for 4 varyings) per triangle.
void BM_SetupTriangle(benchmark::State& state) {
  const std::vector<float> r = randomRecords(4096, 1024, 8, 1);
  const SetupContext ctx = setupContext();
  const uint32_t stride = vertexStride(kVaryings);
  PrimitiveSetup s;
  std::array<Plane, kVaryings> planes;
  size_t i = 0;
  for (auto _ : state) {
    const float* v = r.data() + (i++ % 4096) * 3 * stride;
    benchmark::DoNotOptimize(setupTriangle(v, v + stride, v + 2 * stride, ctx, s, planes.data()));
  }
  state.SetItemsProcessed(int64_t(state.iterations()));
}
BENCHMARK(BM_SetupTriangle);

// Coverage of one large triangle over a 64x64 tile, per pixel of the tile.
void BM_CoveragePerPixel(benchmark::State& state) {
  const SetupContext ctx = setupContext();
  const uint32_t stride = vertexStride(kVaryings);
  std::vector<float> v(3 * stride, 0.0f);
  const float xy[3][2] = {{-10, -10}, {200, 20}, {10, 150}};
  for (int k = 0; k < 3; ++k) {
    v[k * stride + kWinX] = xy[k][0];
    v[k * stride + kWinY] = xy[k][1];
    v[k * stride + kWinZ] = 0.5f;
    v[k * stride + kWinOOW] = 1.0f;
    v[k * stride + 3] = 1.0f;
  }
  PrimitiveSetup s;
  std::array<Plane, kVaryings> planes;
  if (!setupTriangle(v.data(), v.data() + stride, v.data() + 2 * stride, ctx, s, planes.data())) {
    state.SkipWithError("triangle culled");
    return;
  }
  std::vector<QuadCoverage> quads;
  for (auto _ : state) {
    quads.clear();
    rasterizePrimitive(s, {0, 0, 64, 64}, quads);
    benchmark::DoNotOptimize(quads.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * 64 * 64);
}
BENCHMARK(BM_CoveragePerPixel);

// Alpha blending (SRC_ALPHA, ONE_MINUS_SRC_ALPHA) per pixel, in float.
void BM_BlendPerPixel(benchmark::State& state) {
  VkPipelineColorBlendAttachmentState st{};
  st.blendEnable = VK_TRUE;
  st.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
  st.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
  st.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
  st.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
  st.colorWriteMask = 0xf;
  Vec4<float> d{0.2f, 0.3f, 0.4f, 1.0f};
  const Vec4<float> s{0.9f, 0.5f, 0.1f, 0.35f};
  for (auto _ : state) {
    d = blend(st, s, d, {0, 0, 0, 0}, true);
    benchmark::DoNotOptimize(d);
  }
  state.SetItemsProcessed(int64_t(state.iterations()));
}
BENCHMARK(BM_BlendPerPixel);

// A square RGBA8 texture of `size` texels with its whole mip chain (texel
// bytes i * 37), and its view.
struct MipChain {
  MipChain(uint32_t size, VkFormat format) {
    view.format = format;
    view.layerCount = 1;
    for (uint32_t w = size; w >= 1; w /= 2) {
      levels.emplace_back(size_t(w) * w * 4);
      for (size_t i = 0; i < levels.back().size(); ++i) levels.back()[i] = std::byte(i * 37);
    }
    view.levelCount = uint32_t(levels.size());
    for (uint32_t l = 0; l < view.levelCount; ++l) {
      const uint32_t w = size >> l;
      view.levels[l] = {levels[l].data(), w, w, size_t(w) * 4, size_t(w) * w * 4};
    }
  }
  MipChain(const MipChain&) = delete;
  MipChain& operator=(const MipChain&) = delete;
  std::vector<std::vector<std::byte>> levels;
  TextureView view;
};

// Texture sampling of one quad (four lanes) on a 256x256 RGBA8 texture with
// its mip chain, per filter: 0 nearest, 1 bilinear, 2 trilinear.
void BM_SampleQuad(benchmark::State& state) {
  const MipChain chain(256, VK_FORMAT_R8G8B8A8_UNORM);
  const TextureView& view = chain.view;
  SamplerState smp;
  const int64_t filter = state.range(0);
  smp.magFilter = smp.minFilter = filter == 0 ? VK_FILTER_NEAREST : VK_FILTER_LINEAR;
  smp.mipmapMode = filter == 2 ? VK_SAMPLER_MIPMAP_MODE_LINEAR : VK_SAMPLER_MIPMAP_MODE_NEAREST;
  float u = 0.1f;
  for (auto _ : state) {
    Vec2<Quad> uv;
    for (int l = 0; l < 4; ++l) {
      uv.x[l] = u + 0.0061f * float(l & 1);
      uv.y[l] = 0.3f + 0.0047f * float(l >> 1);
    }
    const Vec4<Quad> c = sampleTexture(view, smp, uv);
    benchmark::DoNotOptimize(c);
    u += 0.001f;
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * 4);
}
BENCHMARK(BM_SampleQuad)->Arg(0)->Arg(1)->Arg(2)->ArgName("filter");

// Texture sampling of a quad pair (eight lanes, each quad its own λ) on a
// 512x512 sRGB texture with its mip chain and decoded copy, the floor
// scene's case: trilinear, REPEAT. Argument minify: 0 magnifies (a quarter
// texel per pixel: level 0 alone), 1 minifies (about 2.8 texels per pixel:
// two levels). Argument sampler: 0 that case, 1 CLAMP_TO_EDGE, 2 NEAREST
// filters (REPEAT), 3 REPEAT on a 500x500 texture (remainders, not masks).
// The coordinates walk along a row and wrap back at u = 1. The sampler is
// planned once, as a draw's binding is (planSampling).
void BM_SamplePair(benchmark::State& state) {
  const int64_t kind = state.range(1);
  const uint32_t size = kind == 3 ? 500 : 512;
  MipChain chain(size, VK_FORMAT_R8G8B8A8_SRGB);
  TextureView& view = chain.view;
  DecodedTexels decoded;
  decoded.decode(view);
  SamplerState smp;
  smp.magFilter = smp.minFilter = kind == 2 ? VK_FILTER_NEAREST : VK_FILTER_LINEAR;
  smp.mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
  if (kind == 1) smp.addressModeU = smp.addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  const float step = (state.range(0) == 0 ? 0.25f : 2.8f) / float(size);
  const SamplePlan plan = planSampling(view, smp);
  float u = 0.1f;
  for (auto _ : state) {
    Vec2<QuadPair> uv;
    for (int l = 0; l < 8; ++l) {
      uv.x[l] = u + step * float((l & 1) + 2 * (l >> 2));
      uv.y[l] = 0.3f + 1.1f * step * float((l >> 1) & 1);
    }
    const Vec4<QuadPair> c = samplePairImplicit(view, smp, plan, uv.x, uv.y, 0.0f);
    benchmark::DoNotOptimize(c);
    u += 4.0f * step;
    if (u > 1.0f) u -= 1.0f;
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * 8);
}
BENCHMARK(BM_SamplePair)->ArgsProduct({{0, 1}, {0, 1, 2, 3}})->ArgNames({"minify", "sampler"});

// BM_SamplePair's trilinear case, kMaxPairsPerBatch pairs a call through
// samplePairsImplicit (the fragment stage's batches) against the same
// pairs one call each. Argument minify as BM_SamplePair's; argument batch:
// 0 one call per pair, 1 one call per batch.
void BM_SamplePairBatch(benchmark::State& state) {
  MipChain chain(512, VK_FORMAT_R8G8B8A8_SRGB);
  TextureView& view = chain.view;
  DecodedTexels decoded;
  decoded.decode(view);
  SamplerState smp;
  smp.magFilter = smp.minFilter = VK_FILTER_LINEAR;
  smp.mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
  const float step = (state.range(0) == 0 ? 0.25f : 2.8f) / 512.0f;
  const SamplePlan plan = planSampling(view, smp);
  constexpr uint32_t kN = kMaxPairsPerBatch;
  // The coordinates of 256 batches along a row, made beforehand: built
  // lane by lane inside the loop, they cost more than the sampling.
  constexpr size_t kBatches = 256;
  std::vector<std::array<QuadPair, kN>> ss(kBatches), ts(kBatches);
  for (size_t b = 0; b < kBatches; ++b) {
    for (uint32_t k = 0; k < kN; ++k) {
      for (int l = 0; l < 8; ++l) {
        ss[b][k][l] = 0.1f + step * float((l & 1) + 2 * (l >> 2) + 4 * int(k + kN * b));
        ts[b][k][l] = 0.3f + 1.1f * step * float((l >> 1) & 1);
      }
    }
  }
  size_t b = 0;
  for (auto _ : state) {
    const QuadPair* s = ss[b].data();
    const QuadPair* t = ts[b].data();
    Vec4<QuadPair> c[kN];
    if (state.range(1) == 0) {
      for (uint32_t k = 0; k < kN; ++k) c[k] = samplePairImplicit(view, smp, plan, s[k], t[k], 0.0f);
    } else {
      samplePairsImplicit(view, smp, plan, s, t, 0.0f, kN, c);
    }
    benchmark::DoNotOptimize(c);
    b = (b + 1) % kBatches;
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * 8 * kN);
}
BENCHMARK(BM_SamplePairBatch)->ArgsProduct({{0, 1}, {0, 1}})->ArgNames({"minify", "batch"});

// The decoded copy of a 1024x1024 texture (no mip levels), per texel: what
// a draw pays after each write to an image it samples. Argument: 0 sRGB,
// 1 UNORM, 2 R16G16B16A16_SFLOAT.
void BM_DecodeTexels(benchmark::State& state) {
  constexpr uint32_t kSize = 1024;
  const VkFormat format = state.range(0) == 0   ? VK_FORMAT_R8G8B8A8_SRGB
                          : state.range(0) == 1 ? VK_FORMAT_R8G8B8A8_UNORM
                                                : VK_FORMAT_R16G16B16A16_SFLOAT;
  const size_t texelBytes = state.range(0) == 2 ? 8 : 4;
  std::vector<std::byte> bytes(size_t{kSize} * kSize * texelBytes);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = std::byte(i * 37);
  TextureView view;
  view.format = format;
  view.levelCount = view.layerCount = 1;
  view.levels[0] = {bytes.data(), kSize, kSize, kSize * texelBytes, bytes.size()};
  DecodedTexels copy;
  for (auto _ : state) {
    copy.decode(view);
    benchmark::DoNotOptimize(view.levels[0].decoded);
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * kSize * kSize);
}
BENCHMARK(BM_DecodeTexels)->Arg(0)->Arg(1)->Arg(2)->ArgName("format")->Unit(benchmark::kMillisecond);

// A whole frame through the driver: `frames` timed frames of a plan,
// reported per pixel (or per vertex).
void runPlanFrames(benchmark::State& state, const scene::Scene& s, double itemsPerFrame) {
  scene::PlanResult plan = scene::buildPlan(s);
  if (!plan.ok) {
    state.SkipWithError(plan.error.c_str());
    return;
  }
  scene::ExecuteOptions eo;
  eo.workers = 2;
  eo.warmupFrames = 1;
  eo.frames = 10;
  const scene::RenderOutput out = scene::executePlan(plan.plan, eo);
  if (!out.ok) {
    state.SkipWithError(out.error.c_str());
    return;
  }
  size_t i = 0;
  for (auto _ : state) state.SetIterationTime(out.frameMs[i++ % out.frameMs.size()] * 1e-3);
  state.SetItemsProcessed(int64_t(double(state.iterations()) * itemsPerFrame));
}

scene::Scene sphereScene(scene::ShadingMode mode, uint32_t size, uint32_t segments, uint32_t rings) {
  scene::Scene s;
  s.image = {size, size, VK_FORMAT_R8G8B8A8_UNORM, {0, 0, 0, 1}};
  s.camera.eye = {0, 0, 2.2f};
  scene::Object ball;
  ball.mesh.generator = "sphere";
  ball.mesh.segments = segments;
  ball.mesh.rings = rings;
  ball.mode = mode;
  ball.material.specular = {0.5f, 0.5f, 0.5f};
  s.objects = {ball};
  s.lights = {scene::Light{}};
  return s;
}

// Shading per covered pixel, per mode: a 64x32-segment sphere filling most
// of a 512x512 target (the frame time over the sphere's pixels, so it also
// includes the small vertex and setup cost).
void BM_ShadePerPixel(benchmark::State& state) {
  const auto mode = static_cast<scene::ShadingMode>(state.range(0));
  const double pixels = 3.14159 * 0.5 * 512 * 512 * 0.5;  // about the disc the sphere covers
  runPlanFrames(state, sphereScene(mode, 512, 64, 32), pixels);
  state.SetLabel(scene::shadingModeName(mode));
}
BENCHMARK(BM_ShadePerPixel)
    ->ArgName("mode")
    ->Arg(int(scene::ShadingMode::Constant))
    ->Arg(int(scene::ShadingMode::Flat))
    ->Arg(int(scene::ShadingMode::Gouraud))
    ->Arg(int(scene::ShadingMode::Phong))
    ->Arg(int(scene::ShadingMode::Cel))
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// Vertex stage, clipping, setup and binning per vertex: a 500x250-segment
// sphere on a 64x64 target (front-end bound).
void BM_FrontEndPerVertex(benchmark::State& state) {
  const double vertices = 501.0 * 251.0;
  runPlanFrames(state, sphereScene(scene::ShadingMode::Gouraud, 64, 500, 250), vertices);
}
BENCHMARK(BM_FrontEndPerVertex)->UseManualTime()->Unit(benchmark::kMillisecond);

// The machine, not softvk: a cache line handed from one thread to another
// and back, the two pinned to the first two CPUs the process may use. It
// is what a worker pays for a line another core wrote, and the front end's
// thread scaling follows it: on the benchmark VM the same two vCPUs have
// measured about 360 ns and 110-160 ns at different times
// (docs/performance.md). Items: round trips.
void BM_CoreRoundTrip(benchmark::State& state) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) {
    state.SkipWithError("sched_getaffinity failed");
    return;
  }
  int cpus[2];
  if (!bench::firstTwoCpus(cpus)) {
    state.SkipWithError("needs two CPUs");
    return;
  }
  const auto pin = bench::pinThisThread;
  if (!pin(cpus[0])) {
    state.SkipWithError("pthread_setaffinity_np failed");
    return;
  }
  alignas(64) std::atomic<uint32_t> turn{0};
  alignas(64) std::atomic<bool> stop{false};
  std::thread partner([&] {
    pin(cpus[1]);
    for (uint32_t expect = 1;; expect += 2) {
      while (turn.load(std::memory_order_acquire) != expect) {
        if (stop.load(std::memory_order_relaxed)) return;
      }
      turn.store(expect + 1, std::memory_order_release);
    }
  });
  uint32_t next = 1;
  for (auto _ : state) {
    turn.store(next, std::memory_order_release);
    while (turn.load(std::memory_order_acquire) != next + 1) {
    }
    next += 2;
  }
  stop.store(true);
  partner.join();
  sched_setaffinity(0, sizeof allowed, &allowed);  // the main thread's mask back, for the benchmarks after
  state.SetItemsProcessed(int64_t(state.iterations()));
}
BENCHMARK(BM_CoreRoundTrip)->UseRealTime();

}  // namespace
}  // namespace softvk

BENCHMARK_MAIN();
