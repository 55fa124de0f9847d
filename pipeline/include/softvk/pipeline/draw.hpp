// The draw executor: runs draw calls through every stage.
//
// Front end, in parallel over chunks of work: vertex fetch and the vertex
// stage (each vertex shaded once per instance), viewport transform,
// primitive assembly, clipping, setup; each chunk bins its primitives into
// 64x64-pixel tiles. Vertex tasks and primitive chunks are handed out with
// affinity (WorkerPool::parallelForAffine), so a worker mostly sets up the
// primitives whose vertices it shaded, from its own cache. Back end,
// deferred to flush() so that consecutive draws into the same targets share
// it, in parallel over tiles, also with affinity (a worker mostly gets the
// same tiles every frame, their targets in its cache): each tile visits
// the queued draws and clears in order, their chunks in order and their
// primitives in order, so every pixel sees clears and primitives in API order
// and the image does not depend on the number of workers. A tile is written
// by one worker only; no lock guards the framebuffer. A tile with a draw
// that starts by clearing all of it works on its worker's own copy of each
// target (at most 8 bytes per texel), written back with streaming stores at
// the end; a tile with no primitive streams its clears to the image (so the
// image's lines are never read for ownership; tile_targets.hpp).
//
// The stages, in pipeline/src: slots (each element's vertex slot),
// vertex_schedule (when the vertex stage runs on which slots), front_end
// (vertex stage, clipping, set-up, binning into chunks), back_end (the
// queue of draws and clears, the tile loop), tile_targets (where a tile
// finds its targets); draw.cpp runs a draw through them.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "softvk/pipeline/depth_stencil.hpp"
#include "softvk/pipeline/output_merger.hpp"
#include "softvk/pipeline/program.hpp"
#include "softvk/pipeline/state.hpp"
#include "softvk/pipeline/threads.hpp"
#include "softvk/pipeline/vertex_fetch.hpp"

namespace softvk {

inline constexpr int32_t kTileSize = 64;

// Which pieces of state come from the command buffer instead of the pipeline.
enum DynamicStateBit : uint32_t {
  kDynamicViewport = 1u << 0,
  kDynamicScissor = 1u << 1,
  kDynamicDepthBias = 1u << 2,
  kDynamicBlendConstants = 1u << 3,
  kDynamicLineWidth = 1u << 4,
  kDynamicStencilReference = 1u << 5,
  kDynamicStencilCompareMask = 1u << 6,
  kDynamicStencilWriteMask = 1u << 7,
};

struct GraphicsState {
  VertexInputState vertexInput;
  InputAssemblyState inputAssembly;
  RasterizationState rasterization;
  DepthStencilState depthStencil;
  ColorBlendState colorBlend;
  uint32_t dynamicMask = 0;
  DynamicValues staticValues;  // values of the state that is not dynamic
};

struct Framebuffer {
  uint32_t width = 0, height = 0;
  uint32_t colorCount = 0;
  std::array<ColorTarget, kMaxColorAttachments> color{};
  DepthStencilTarget depthStencil;
};

struct DrawCall {
  const ShaderProgram* program = nullptr;
  const GraphicsState* state = nullptr;
  DynamicValues dynamic;  // the effective values (static ones already merged in)
  const ShaderResources* resources = nullptr;
  VertexBuffersView vertexBuffers;
  bool indexed = false;
  BufferView indexBuffer;
  VkIndexType indexType = VK_INDEX_TYPE_UINT32;
  uint32_t count = 0;  // vertices or indices
  uint32_t instanceCount = 1;
  uint32_t first = 0;  // first vertex or first index
  int32_t vertexOffset = 0;
  uint32_t firstInstance = 0;
};

// Statistics of the last draw (for tests and benchmarks).
struct DrawStats {
  uint64_t verticesShaded = 0;
  uint64_t primitivesAssembled = 0;
  uint64_t primitivesSetUp = 0;
  uint64_t quadsShaded = 0;
};

// The same summed over draws and flushes since resetTotals(), with the time
// spent in the front end (draw(): vertex stage, clipping, set-up, binning)
// and in the back end (flush(): rasterization, fragment stage, output).
struct RenderTotals {
  DrawStats counts;
  double frontEndMs = 0, backEndMs = 0;
};

// A clear queued with the draws: the back end applies it to each tile's
// part of `rect`, in order with the draws, while the tile is in cache (one
// pass over the targets' memory instead of a clear pass and a shading pass).
struct QueuedClear {
  uint32_t attachment = 0;    // the colour attachment's index, or kMaxColorAttachments: the depth/stencil target
  std::byte* data = nullptr;  // the target's texel of (originX, originY) (texelAddress)
  size_t rowPitch = 0;
  uint32_t texelBytes = 0;
  int32_t originX = 0, originY = 0;
  VkRect2D rect{};
  // Either every byte of the texel is replaced by `texel`, or only the depth
  // and/or stencil aspect of a combined depth-stencil texel.
  bool wholeTexel = true;
  std::array<std::byte, 16> texel{};
  VkFormat format = VK_FORMAT_UNDEFINED;
  bool depth = false, stencil = false;
  float depthValue = 0.0f;
  uint8_t stencilValue = 0;
};

// Whether this CPU runs x86-64-v4 code (AVX-512 F, BW, CD, DQ, VL).
bool cpuHasX86_64V4();

struct PendingDraw;

// A time after which the renderer abandons its work: the rest of the draws
// and tiles do nothing (what they leave in the targets is undefined). Checked
// between instances, primitive batches, tiles and every 64 primitives of a
// bin; set and read by one thread at a time, expired() from any worker.
class Deadline {
 public:
  using Clock = std::chrono::steady_clock;
  void set(Clock::time_point at) {
    at_ = at;
    armed_ = true;
    expired_.store(false, std::memory_order_relaxed);
  }
  void disarm() {
    armed_ = false;
    expired_.store(false, std::memory_order_relaxed);
  }
  bool expired() const {
    if (!armed_) return false;
    if (expired_.load(std::memory_order_relaxed)) return true;
    if (Clock::now() < at_) return false;
    expired_.store(true, std::memory_order_relaxed);
    return true;
  }

 private:
  Clock::time_point at_{};
  bool armed_ = false;
  mutable std::atomic<bool> expired_{false};
};

class Renderer {
 public:
  // allowAvx512: run programs' AVX-512 fragment entries on a CPU that has
  // x86-64-v4 (the images are the same either way).
  explicit Renderer(uint32_t workerCount, bool allowAvx512 = true);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Runs the draw's front end (vertex stage, clipping, setup, binning) and
  // queues its back end: draws into the same targets are rasterized together
  // at flush(), tile by tile, each tile through every queued draw in order
  // (so a tile stays in cache across draws). The call's resources are copied;
  // the targets, buffers, images and the program must stay alive until the
  // flush. Too much binned work flushes by itself.
  void draw(const DrawCall& call, const Framebuffer& fb);
  // Rasterizes and shades every queued draw and applies the queued clears.
  // Called at the end of a render pass, after clearing an image outside one,
  // and by the command executor at the end of each command buffer: the
  // targets' memory holds the results only after a flush.
  //
  // discardDepthStencil: nothing reads the depth/stencil target's contents
  // after this flush (a render pass that stores neither aspect, storeOp
  // DONT_CARE, ends with it). Each tile then keeps its part of the target
  // in a buffer of its own, cleared or loaded from the image at the start,
  // and never writes it back: the image keeps its former contents (which
  // the spec leaves undefined after such a pass) and the frame saves the
  // target's memory traffic.
  void flush(bool discardDepthStencil = false);
  // Queue a fill of `rect` (clipped to the framebuffer) of a colour target /
  // the depth-stencil target with one value, in order with the draws: the
  // back end clears each tile just before shading it, while it is in cache.
  void clearColor(const Framebuffer& fb, uint32_t attachment, const VkClearColorValue& value, const VkRect2D& rect);
  void clearDepthStencil(const Framebuffer& fb, VkImageAspectFlags aspects, const VkClearDepthStencilValue& value,
                         const VkRect2D& rect);

  uint32_t workerCount() const { return pool_.workerCount(); }
  // Whether fragment stages run their AVX-512 entries.
  bool usesAvx512() const { return avx512_; }
  // Statistics since the last flush (quads: of the last flush).
  const DrawStats& lastStats() const { return stats_; }
  const RenderTotals& totals() const { return totals_; }
  void resetTotals() { totals_ = {}; }
  // When to abandon the work of draw() and flush() (disarmed: never).
  Deadline& deadline() { return deadline_; }

 private:
  struct Scratch;
  struct DrawJob;
  void drawInstance(DrawJob& job, uint32_t instance);
  void binBatch(DrawJob& job, uint32_t batchBegin, uint32_t batchEnd);
  void flushMidDraw(PendingDraw& pd);
  void queueClear(const Framebuffer& fb, const QueuedClear& clear);
  WorkerPool pool_;
  std::unique_ptr<Scratch> scratch_;  // reused between draws: no allocation in steady state
  DrawStats stats_;
  RenderTotals totals_;
  bool avx512_ = false;
  Deadline deadline_;
};

}  // namespace softvk
