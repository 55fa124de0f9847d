// The draw's back end (back_end.hpp).
#include "back_end.hpp"

#include <algorithm>

#include "prefetch.hpp"
#include "softvk/pipeline/rasterizer.hpp"

namespace softvk {
namespace {

// Back end: primitives ahead in a tile's bin whose set-up and planes it asks
// for. A primitive's back-end work covers a read from memory, so a short
// distance suffices; a line fetched too early may be gone from L1 again,
// which the tile's own colour and depth (32 KiB together) fill.
constexpr size_t kPrefetchAhead = 2;

using FragmentFn = void (*)(const void* fs, const FragmentJob& job);

DepthStencilOps makeDepthStencilOps(const DrawCall& call, const Framebuffer& fb) {
  DepthStencilOps ds;
  ds.state = &call.state->depthStencil;
  ds.dynamic = &call.dynamic;
  ds.target = fb.depthStencil;
  ds.depthClamp = call.state->rasterization.depthClampEnable;
  ds.viewportMinDepth = call.dynamic.viewport.minDepth;
  ds.viewportMaxDepth = call.dynamic.viewport.maxDepth;
  return ds;
}

OutputMergerOps makeOutputMergerOps(const DrawCall& call, const Framebuffer& fb) {
  const GraphicsState& st = *call.state;
  OutputMergerOps om;
  om.blend = &st.colorBlend;
  om.dynamic = &call.dynamic;
  om.dynamicBlendConstants = (st.dynamicMask & kDynamicBlendConstants) != 0;
  om.colorCount = std::min(fb.colorCount, st.colorBlend.attachmentCount);
  om.color = fb.color;
  return om;
}

// The tile buffers every executor needs for fb's targets.
void makeTileBuffers(std::vector<TileScratch>& scratch, const Framebuffer& fb) {
  const bool depthFits = fb.depthStencil.data != nullptr && fb.depthStencil.texelBytes <= kMaxTileTexelBytes;
  for (TileScratch& t : scratch) {
    if (depthFits && t.depth == nullptr) t.depth = std::make_unique<TileTexels>();
    for (uint32_t i = 0; i < fb.colorCount; ++i) {
      const bool fits = fb.color[i].data != nullptr && fb.color[i].texelBytes <= kMaxTileTexelBytes;
      if (fits && t.color[i] == nullptr) t.color[i] = std::make_unique<TileTexels>();
    }
  }
}

// Whether any draw of the flush has a primitive binned in the tile.
bool tileDrawn(const BackEndWork& work, uint32_t tile) {
  for (const auto& pd : work.pending) {
    for (size_t c = pd->chunkBegin; c < pd->chunkEnd; ++c) {
      if (!(*work.chunks)[c].bins[tile].empty()) return true;
    }
  }
  return false;
}

// TileTargets' startsCleared: the attachments whose first entry in the
// flush is a whole-texel clear covering the tile (a draw touches them all).
uint32_t clearedAtStart(const BackEndWork& work, const PixelRect& tile) {
  uint32_t decided = 0, cleared = 0;
  for (const auto& pd : work.pending) {
    if (!pd->isClear) break;
    const QueuedClear& c = pd->clear;
    const uint32_t bit = 1u << c.attachment;
    if ((decided & bit) != 0) continue;
    decided |= bit;
    const bool covers = c.wholeTexel && c.rect.offset.x <= tile.x0 && c.rect.offset.y <= tile.y0 &&
                        int64_t{c.rect.offset.x} + c.rect.extent.width >= tile.x1 &&
                        int64_t{c.rect.offset.y} + c.rect.extent.height >= tile.y1;
    if (covers) cleared |= bit;
  }
  return cleared;
}

// Rasterizes and shades one chunk's primitives binned in the tile; the
// quads shaded.
uint64_t shadeBin(const PendingDraw& pd, const Chunk& chunk, uint32_t tile, const PixelRect& rect, const FragmentJob& draw,
                  FragmentFn fragment, TileScratch& own, const Deadline& deadline) {
  const std::vector<uint32_t>& bin = chunk.bins[tile];
  const uint32_t varyings = pd.fe.clip.varyingCount;
  uint64_t quads = 0;
  for (size_t k = 0; k < bin.size(); ++k) {
    if (k % 64 == 0 && deadline.expired()) break;
    // A tile's primitives are scattered over the chunk (set-ups are written
    // by whichever core ran the front-end task, long before): fetch the
    // set-up and the planes a few primitives ahead (every set-up of a chunk
    // has varyingCount planes, so the planes' place needs no load of the
    // set-up).
    if (k + kPrefetchAhead < bin.size()) {
      const uint32_t ahead = bin[k + kPrefetchAhead];
      prefetchLines(&chunk.setups[ahead], sizeof(PrimitiveSetup));
      prefetchLines(chunk.planes.data() + static_cast<size_t>(ahead) * varyings, sizeof(Plane) * varyings);
    }
    const PrimitiveSetup& s = chunk.setups[bin[k]];
    own.quads.clear();
    rasterizePrimitive(s, rect, own.quads);
    if (own.quads.empty()) continue;
    FragmentJob job = draw;
    job.primitive = &s;
    job.planes = chunk.planes.data() + s.planeOffset;
    job.quads = own.quads.data();
    job.quadCount = static_cast<uint32_t>(own.quads.size());
    fragment(pd.call.program->fragmentShader.get(), job);
    quads += own.quads.size();
  }
  return quads;
}

// Runs every entry of the flush on one tile; the quads shaded.
uint64_t runTile(const BackEndWork& work, uint32_t tile, const PixelRect& rect, TileScratch& own) {
  TileTargets targets(*work.fb, own, rect, tileDrawn(work, tile), work.depthInTile, clearedAtStart(work, rect));
  OutputMergerOps outputCopy;
  uint64_t quads = 0;
  for (const auto& pd : work.pending) {
    if (work.deadline->expired()) break;  // the targets are left as they are: the submission failed
    if (pd->isClear) {
      targets.clear(pd->clear);
      continue;
    }
    const DepthStencilOps ds = targets.depthStencil(pd->ds);
    const ShaderProgram& prog = *pd->call.program;
    const FragmentFn fragment = work.avx512 && prog.fragmentAvx512 != nullptr ? prog.fragmentAvx512 : prog.fragment;
    FragmentJob draw;
    draw.resources = pd->call.resources;
    draw.depthStencil = &ds;
    draw.output = targets.output(pd->om, outputCopy);
    for (size_t c = pd->chunkBegin; c < pd->chunkEnd; ++c) quads += shadeBin(*pd, (*work.chunks)[c], tile, rect, draw, fragment, own, *work.deadline);
  }
  targets.finish();
  return quads;
}

}  // namespace

void PendingDraw::beginDraw(const DrawCall& drawCall, const Framebuffer& fb, bool otherCores, size_t chunk) {
  isClear = false;
  call = drawCall;
  resources = *drawCall.resources;
  call.resources = &resources;
  fe = makeFrontEnd(call, fb, otherCores);
  ds = makeDepthStencilOps(call, fb);
  om = makeOutputMergerOps(call, fb);
  chunkBegin = chunkEnd = chunk;
}

void PendingDraw::beginClear(const QueuedClear& c, size_t chunk) {
  isClear = true;
  clear = c;
  chunkBegin = chunkEnd = chunk;
}

void runBackEnd(WorkerPool& pool, const BackEndWork& work, std::vector<uint64_t>& quadCounts, std::vector<TileScratch>& scratch,
                DrawStats& stats) {
  const Framebuffer& fb = *work.fb;
  const uint32_t tilesX = (fb.width + kTileSize - 1) / kTileSize, tilesY = (fb.height + kTileSize - 1) / kTileSize;
  const uint32_t tileCount = tilesX * tilesY;
  quadCounts.assign(tileCount, 0);  // reused: no allocation per flush once grown
  makeTileBuffers(scratch, fb);
  pool.parallelForAffineOnExecutors(tileCount, [&](uint32_t task, uint32_t executor) {
    // Tasks run column by column, worker w starting on the w-th share of
    // the columns (then helping with the others): each flush gives a worker
    // mostly the same tiles, whose targets the previous frame left in its
    // own cache (a line another core wrote costs more to read than a local
    // one). Tiles that run at once share no cache lines of the targets
    // (horizontal neighbours meet only inside a row).
    const uint32_t tile = (task % tilesY) * tilesX + task / tilesY;
    const int32_t tx = static_cast<int32_t>(tile % tilesX), ty = static_cast<int32_t>(tile / tilesX);
    const PixelRect rect{tx * kTileSize, ty * kTileSize, std::min<int32_t>((tx + 1) * kTileSize, static_cast<int32_t>(fb.width)),
                         std::min<int32_t>((ty + 1) * kTileSize, static_cast<int32_t>(fb.height))};
    quadCounts[tile] = runTile(work, tile, rect, scratch[executor]);  // written once per tile: no false sharing between workers
  });
  for (uint64_t q : quadCounts) stats.quadsShaded += q;
}

}  // namespace softvk
