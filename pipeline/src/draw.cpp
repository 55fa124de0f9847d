// The draw executor (draw.hpp has the overall flow): the queue of draws
// and clears, and each draw's path through the stages. The stages live in
// slots (index -> vertex slot), vertex_schedule (when the vertex stage
// runs), front_end (vertex stage, clipping, set-up, binning), back_end (the
// tile loop) and tile_targets (where a tile finds its targets).
#include "softvk/pipeline/draw.hpp"

#include <algorithm>
#include <chrono>
#include <span>
#include <utility>

#include "back_end.hpp"
#include "front_end.hpp"
#include "slots.hpp"
#include "vertex_schedule.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/pipeline/primitive_assembly.hpp"

namespace softvk {
namespace {

constexpr uint32_t kMinPrimitiveChunk = 256;  // primitives per front-end task, at least

bool sameTargets(const Framebuffer& a, const Framebuffer& b) {
  if (a.width != b.width || a.height != b.height || a.colorCount != b.colorCount || a.depthStencil.data != b.depthStencil.data) {
    return false;
  }
  for (uint32_t i = 0; i < a.colorCount; ++i) {
    if (a.color[i].data != b.color[i].data) return false;
  }
  return true;
}

bool isListTopology(VkPrimitiveTopology t) {
  return t == VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST || t == VK_PRIMITIVE_TOPOLOGY_LINE_LIST || t == VK_PRIMITIVE_TOPOLOGY_POINT_LIST;
}

}  // namespace

struct Renderer::Scratch {
  SlotMap slots;
  std::vector<float> records;  // per slot: the vertex record
  // Per slot: clipCode of its record, in a byte (six plane bits): a line
  // holds 64 slots' codes, which both workers' front ends read.
  std::vector<uint8_t> clipCodes;
  std::vector<uint32_t> primitives;  // assembled primitives (slots)
  std::vector<uint64_t> quadCounts;  // per tile, for the statistics
  std::vector<Chunk> chunks;
  size_t chunksUsed = 0;
  size_t bufferedPrimitives = 0;
  // Draws binned but not yet rasterized, all into `framebuffer` (pooled:
  // records are reused, not reallocated, from frame to frame).
  std::vector<std::unique_ptr<PendingDraw>> pending;
  size_t pendingCount = 0;
  Framebuffer framebuffer;
  // Per executor of the pool, made on the caller's thread (not thread_local
  // on first use: a pool thread that a warm-up frame never woke would then
  // allocate in a later frame).
  std::vector<TileScratch> tiles;

  PendingDraw& nextPending() {
    if (pendingCount == pending.size()) pending.push_back(std::make_unique<PendingDraw>());
    return *pending[pendingCount++];
  }
};

// One draw's front end, instance after instance.
struct Renderer::DrawJob {
  PendingDraw* pd = nullptr;
  VertexStage stage;
  VertexSchedule schedule;  // as it starts, for every instance
  const uint32_t* primitiveSlots = nullptr;
  uint32_t primitiveCount = 0;
};

bool cpuHasX86_64V4() {
#if defined(__GNUC__) && defined(__x86_64__) && defined(__AVX2__)
  // The AVX-512 subsets of x86-64-v4 (the CPU and the OS's register state).
  // Only builds for AVX2 or more use the AVX-512 fragment code: it shares
  // the lanes' types with code built for the build's own ISA, whose vector
  // arguments and alignment it must match.
  static const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
                          __builtin_cpu_supports("avx512vl");
  return has;
#else
  return false;
#endif
}

Renderer::Renderer(uint32_t workerCount, bool allowAvx512)
    : pool_(workerCount), scratch_(std::make_unique<Scratch>()), avx512_(allowAvx512 && cpuHasX86_64V4()) {
  scratch_->tiles.resize(pool_.executorCount());
  // A tile's quads are aligned to even coordinates, each pixel in at most
  // one of a primitive's: never more than a quarter of the tile's pixels.
  for (TileScratch& t : scratch_->tiles) t.quads.reserve(size_t{kTileSize} * kTileSize / 4);
}
Renderer::~Renderer() = default;

void Renderer::flush(bool discardDepthStencil) {
  Scratch& sc = *scratch_;
  const DepthStencilTarget& ds = sc.framebuffer.depthStencil;
  if (sc.pendingCount > 0) {
    BackEndWork work;
    work.pending = std::span(sc.pending.data(), sc.pendingCount);
    work.chunks = &sc.chunks;
    work.fb = &sc.framebuffer;
    work.avx512 = avx512_;
    work.depthInTile = discardDepthStencil && ds.data != nullptr && ds.texelBytes <= kMaxTileTexelBytes;
    work.deadline = &deadline_;
    const uint64_t quadsBefore = stats_.quadsShaded;
    const auto t0 = std::chrono::steady_clock::now();
    runBackEnd(pool_, work, sc.quadCounts, sc.tiles, stats_);
    totals_.backEndMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    totals_.counts.quadsShaded += stats_.quadsShaded - quadsBefore;
  }
  stats_.primitivesSetUp += sc.bufferedPrimitives;
  totals_.counts.primitivesSetUp += sc.bufferedPrimitives;
  sc.pendingCount = 0;
  sc.chunksUsed = 0;
  sc.bufferedPrimitives = 0;
}

void Renderer::draw(const DrawCall& drawCall, const Framebuffer& fb) {
  // The front end's time, whichever way the draw returns (a flush it makes counts as back end).
  struct FrontEndTimer {
    RenderTotals& totals;
    const std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    const double backEndBefore = totals.backEndMs;
    ~FrontEndTimer() {
      const double all = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      totals.frontEndMs += all - (totals.backEndMs - backEndBefore);
    }
  } timer{totals_};
  Scratch& sc = *scratch_;
  if (sc.pendingCount > 0 && (!sameTargets(sc.framebuffer, fb) || sc.bufferedPrimitives >= kFlushPrimitives)) flush();
  if (sc.pendingCount == 0) stats_ = {};
  if (fb.width == 0 || fb.height == 0 || drawCall.count == 0 || drawCall.instanceCount == 0) return;
  sc.framebuffer = fb;
  PendingDraw& pd = sc.nextPending();
  pd.beginDraw(drawCall, fb, pool_.workerCount() > 1, sc.chunksUsed);  // no chunk until binned (early returns leave it so)
  const DrawCall& call = pd.call;
  const VkPrimitiveTopology topology = call.state->inputAssembly.topology;
  const bool restart = call.indexed && call.state->inputAssembly.primitiveRestartEnable;
  const bool list = isListTopology(topology);
  const uint32_t slotsPerBatch = static_cast<uint32_t>(kFlushPrimitives) * pd.fe.primitiveVertices;
  const bool perBatch = !call.indexed && list;
  if (!assignSlots(pool_, call, restart, perBatch ? slotsPerBatch : 0, sc.slots)) return;
  const VertexOrder order = perBatch                                           ? VertexOrder::PerBatch
                            : call.indexed && !restart && list && sc.slots.rangeSlots ? VertexOrder::Windowed
                                                                                : VertexOrder::AllFirst;
  DrawJob job{&pd, {}, VertexSchedule(order, sc.slots, pd.fe.primitiveVertices, slotsPerBatch)};
  // Lists without restart are their own primitive stream (whole primitives
  // only); everything else goes through primitive assembly.
  if (list && !restart) {
    job.primitiveSlots = sc.slots.stream.data();
    job.primitiveCount = call.count / pd.fe.primitiveVertices;
  } else {
    sc.primitives.clear();
    assemblePrimitives(topology, sc.slots.stream, sc.primitives);
    job.primitiveSlots = sc.primitives.data();
    job.primitiveCount = static_cast<uint32_t>(sc.primitives.size() / pd.fe.primitiveVertices);
  }
  sc.records.resize(size_t{job.schedule.recordSlots()} * pd.fe.stride);
  sc.clipCodes.resize(job.schedule.recordSlots());
  job.stage = {&call, &pd.fe, planVertexFetch(call.state->vertexInput, call.vertexBuffers), 0, sc.slots.vertex.data(),
               sc.records.data(), sc.clipCodes.data()};
  for (uint32_t instance = 0; instance < call.instanceCount && !deadline_.expired(); ++instance) drawInstance(job, instance);
}

void Renderer::drawInstance(DrawJob& job, uint32_t instance) {
  const DrawCall& call = job.pd->call;
  VertexStage stage = job.stage;
  stage.instanceIndex = call.firstInstance + instance;
  auto shade = [&](uint32_t begin, uint32_t end, uint32_t recordBase) {
    shadeVertices(pool_, stage, begin, end, recordBase);
    stats_.verticesShaded += end - begin;
    totals_.counts.verticesShaded += end - begin;
  };
  VertexSchedule schedule = job.schedule;
  if (call.state->rasterization.rasterizerDiscardEnable || job.primitiveCount == 0) {
    schedule.shadeOnly(shade);  // nothing to rasterize; the vertex stage still runs (as on a GPU)
    return;
  }
  schedule.start(shade);
  stats_.primitivesAssembled += job.primitiveCount;
  totals_.counts.primitivesAssembled += job.primitiveCount;
  // At most kFlushPrimitives at a time, so that the binned set-ups and
  // planes of a huge draw stay bounded.
  for (uint32_t batchBegin = 0; batchBegin < job.primitiveCount; batchBegin += static_cast<uint32_t>(kFlushPrimitives)) {
    if (deadline_.expired()) return;
    const auto batchEnd = static_cast<uint32_t>(std::min<size_t>(job.primitiveCount, batchBegin + kFlushPrimitives));
    schedule.beforeBatch(batchBegin, batchEnd, shade);
    binBatch(job, batchBegin, batchEnd);
    const bool more = batchEnd < job.primitiveCount || instance + 1 < call.instanceCount;
    if (scratch_->bufferedPrimitives >= kFlushPrimitives && more) flushMidDraw(*job.pd);
  }
  schedule.finish(shade);
}

void Renderer::binBatch(DrawJob& job, uint32_t batchBegin, uint32_t batchEnd) {
  Scratch& sc = *scratch_;
  const FrontEnd& fe = job.pd->fe;
  const uint32_t workers = std::max(1u, pool_.workerCount());
  const uint32_t batchCount = batchEnd - batchBegin;
  const uint32_t primitiveChunk = std::max(kMinPrimitiveChunk, (batchCount + 4 * workers - 1) / (4 * workers));
  const uint32_t chunkCount = (batchCount + primitiveChunk - 1) / primitiveChunk;
  const size_t tileCount = size_t{fe.tilesX} * fe.tilesY;
  if (sc.chunks.size() < sc.chunksUsed + chunkCount) sc.chunks.resize(sc.chunksUsed + chunkCount);
  const size_t base = sc.chunksUsed;
  pool_.parallelForAffine(chunkCount, [&](uint32_t task) {
    Chunk& chunk = sc.chunks[base + task];
    chunk.reset(tileCount);
    const uint32_t first = batchBegin + task * primitiveChunk;
    const uint32_t end = std::min(batchEnd, first + primitiveChunk);
    processPrimitives(fe, chunk, sc.records.data(), sc.clipCodes.data(), job.primitiveSlots, first, end);
  });
  sc.chunksUsed += chunkCount;
  for (size_t c = base; c < sc.chunksUsed; ++c) sc.bufferedPrimitives += sc.chunks[c].setups.size();
  job.pd->chunkEnd = sc.chunksUsed;
}

// Too much binned: rasterize what there is, then go on with the draw, its
// record first in the queue again. The record stays where it is (it holds
// pointers into itself): the queue swaps its place with the first one's.
void Renderer::flushMidDraw(PendingDraw& pd) {
  Scratch& sc = *scratch_;
  const size_t last = sc.pendingCount - 1;  // the draw is the last entry queued
  flush();
  std::swap(sc.pending[0], sc.pending[last]);
  sc.pendingCount = 1;
  pd.chunkBegin = pd.chunkEnd = 0;
}

void Renderer::queueClear(const Framebuffer& fb, const QueuedClear& clear) {
  Scratch& sc = *scratch_;
  if (sc.pendingCount > 0 && !sameTargets(sc.framebuffer, fb)) flush();
  if (sc.pendingCount == 0) stats_ = {};
  if (fb.width == 0 || fb.height == 0 || clear.rect.extent.width == 0 || clear.rect.extent.height == 0) return;
  sc.framebuffer = fb;
  sc.nextPending().beginClear(clear, sc.chunksUsed);
}

void Renderer::clearColor(const Framebuffer& fb, uint32_t attachment, const VkClearColorValue& value,
                          const VkRect2D& rect) {
  const ColorTarget& t = fb.color[attachment];
  if (t.data == nullptr) return;
  QueuedClear c;
  c.attachment = attachment;
  c.data = t.data;
  c.rowPitch = t.rowPitch;
  c.texelBytes = t.texelBytes;
  c.rect = rect;
  storeColor(t.format, c.texel.data(), {value.float32[0], value.float32[1], value.float32[2], value.float32[3]});
  queueClear(fb, c);
}

void Renderer::clearDepthStencil(const Framebuffer& fb, VkImageAspectFlags aspects, const VkClearDepthStencilValue& value,
                                 const VkRect2D& rect) {
  const DepthStencilTarget& t = fb.depthStencil;
  if (t.data == nullptr) return;
  const FormatInfo& info = formatInfo(t.format);
  QueuedClear c;
  c.attachment = kDepthStencilAttachment;
  c.data = t.data;
  c.rowPitch = t.rowPitch;
  c.texelBytes = t.texelBytes;
  c.rect = rect;
  c.format = t.format;
  c.depth = (aspects & VK_IMAGE_ASPECT_DEPTH_BIT) && info.hasDepth;
  c.stencil = (aspects & VK_IMAGE_ASPECT_STENCIL_BIT) && info.hasStencil;
  if (!c.depth && !c.stencil) return;
  c.depthValue = std::clamp(value.depth, 0.0f, 1.0f);
  c.stencilValue = static_cast<uint8_t>(value.stencil);
  // When every byte of the texel is replaced, fill with one encoded texel.
  c.wholeTexel = (c.depth || !info.hasDepth) && (c.stencil || !info.hasStencil);
  if (c.wholeTexel) {
    if (c.depth) storeDepth(t.format, c.texel.data(), c.depthValue);
    if (c.stencil) storeStencil(t.format, c.texel.data(), c.stencilValue);
  }
  queueClear(fb, c);
}

}  // namespace softvk
