// The draw executor (see draw.hpp for the overall flow).
#include "softvk/pipeline/mutation.hpp"
#include "softvk/pipeline/draw.hpp"

#include <algorithm>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "softvk/pipeline/clipper.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/pipeline/primitive_assembly.hpp"
#include "softvk/pipeline/rasterizer.hpp"
#include "softvk/pipeline/setup.hpp"

namespace softvk {
namespace {

constexpr uint32_t kVertexChunk = 1024;     // vertices per vertex-stage task
constexpr uint32_t kXyClipPlanes = 0xf;     // clip-code bits of the x and y planes (clipCode)
constexpr uint32_t kElementBlock = 65536;   // elements per index-fetch task
constexpr uint32_t kMinPrimitiveChunk = 256;
constexpr size_t kFlushPrimitives = 1u << 16;  // set-up primitives buffered before the back end runs (bounds the binned memory)
// Back end: primitives ahead in a tile's bin whose set-up and planes it asks
// for. A primitive's back-end work covers a read from memory, so a short
// distance suffices; a line fetched too early may be gone from L1 again,
// which the tile's own colour and depth (32 KiB together) fill.
constexpr size_t kPrefetchAhead = 2;
constexpr uint32_t kPrefetchRecords = 8;      // front end: primitives ahead whose vertex records it asks for
constexpr uint32_t kPrefetchVertexRecordsAhead = 16;  // vertex stage: vertices ahead whose records it asks for, for writing
// Front end: set-ups ahead of the last one whose planes' lines it asks for,
// for writing (the set-ups themselves are streamed: Chunk::SetupList::push).
// The back end of the previous flush read them on any worker, and a write to
// a line another core holds waits for that core. With one worker the lines
// are its own and the prefetches are not issued.
constexpr size_t kPrefetchSetupsAhead = 16;

// Asks for the cache lines of [p, p + bytes).
inline void prefetchLines(const void* p, size_t bytes) {
  const auto first = reinterpret_cast<uintptr_t>(p);
  for (uintptr_t line = first & ~uintptr_t{63}; line < first + bytes; line += 64) {
    __builtin_prefetch(reinterpret_cast<const void*>(line));
  }
}

// Asks for the cache lines of [base + offset, base + offset + bytes) for
// writing (PREFETCHW on x86: the line comes exclusive, so the store that
// follows does not wait for another core to give up its copy). The address
// may be past the end of base's allocation: a prefetch never faults.
inline void prefetchForWrite(const void* base, size_t offset, size_t bytes) {
  const uintptr_t first = reinterpret_cast<uintptr_t>(base) + offset;
  for (uintptr_t line = first & ~uintptr_t{63}; line < first + bytes; line += 64) {
#if defined(__x86_64__) || defined(__i386__)
    asm volatile("prefetchw %0" : : "m"(*reinterpret_cast<const char*>(line)));
#else
    __builtin_prefetch(reinterpret_cast<const void*>(line), 1);
#endif
  }
}

// Whether the primitives [begin, end) jump about their vertex slots: more
// than a quarter of the first 32 start over 64 slots from the one before.
inline bool scatteredSlots(const uint32_t* slots, uint32_t begin, uint32_t end, uint32_t verticesPerPrimitive) {
  const uint32_t last = std::min(end, begin + 32);
  uint32_t jumps = 0;
  for (uint32_t p = begin + 1; p < last; ++p) {
    const int64_t d = int64_t{slots[static_cast<size_t>(p) * verticesPerPrimitive]} -
                      int64_t{slots[static_cast<size_t>(p - 1) * verticesPerPrimitive]};
    jumps += (d > 64 || d < -64) ? 1u : 0u;
  }
  return jumps > 8;
}

// Set-ups as a chunk keeps them: 128-byte blocks (PrimitiveSetup's size
// and alignment) appended without being initialized first, so that one can
// be written with streaming stores (Chunk::SetupList::push).
struct alignas(PrimitiveSetup) SetupBlock {
  std::byte bytes[sizeof(PrimitiveSetup)];
};
static_assert(sizeof(SetupBlock) == sizeof(PrimitiveSetup) && sizeof(PrimitiveSetup) % 32 == 0 && alignof(PrimitiveSetup) % 32 == 0);
static_assert(std::is_trivially_copyable_v<PrimitiveSetup>);
// std::allocator whose construct() with no arguments default-initializes
// (leaves a SetupBlock's bytes as they are) instead of zeroing them.
template <class T>
struct UninitializedAllocator : std::allocator<T> {
  template <class U> struct rebind {
    using other = UninitializedAllocator<U>;
  };
  using std::allocator<T>::allocator;
  template <class U> void construct(U* p) noexcept { ::new (static_cast<void*>(p)) U; }
  template <class U, class... A> void construct(U* p, A&&... a) { ::new (static_cast<void*>(p)) U(std::forward<A>(a)...); }
};

// One front-end task's output: set-up primitives, their planes, and bins.
struct Chunk {
  // A chunk's set-ups, in the order emitted (a bin's indices point here).
  class SetupList {
   public:
    size_t size() const { return blocks_.size(); }
    void clear() { blocks_.clear(); }
    const PrimitiveSetup* data() const { return std::launder(reinterpret_cast<const PrimitiveSetup*>(blocks_.data())); }
    const PrimitiveSetup& operator[](size_t i) const { return data()[i]; }
    // Appends a copy of `s`. stream: with streaming (non-temporal) stores,
    // whole cache lines written without first being read for ownership:
    // with more than one worker the lines were last read by whichever
    // core's back end rasterized them, often another one, and taking them
    // back costs more than the back end's later read from memory. The task
    // fences (_mm_sfence) before the back end reads them.
    void push(const PrimitiveSetup& s, bool stream) {
      blocks_.emplace_back();
      void* to = &blocks_.back();
#if defined(__AVX2__)
      if (stream) {
        const auto* from = reinterpret_cast<const __m256i*>(&s);
        for (size_t i = 0; i < sizeof(PrimitiveSetup) / 32; ++i) _mm256_stream_si256(static_cast<__m256i*>(to) + i, _mm256_load_si256(from + i));
        return;
      }
#else
      (void)stream;
#endif
      std::memcpy(to, &s, sizeof(PrimitiveSetup));  // the block's bytes provide the set-up's storage
    }

   private:
    std::vector<SetupBlock, UninitializedAllocator<SetupBlock>> blocks_;
  };
  SetupList setups;
  std::vector<Plane> planes;
  std::vector<std::vector<uint32_t>> bins;  // per tile: indices into setups
  // What setup writes into before the primitive is kept: built once, so a
  // rejected primitive (culled, or covering no pixel centre) costs no
  // initialization of a set-up or of its planes. Setup writes every field
  // the rasterizer and the fragment stage read (edges up to edgeCount).
  PrimitiveSetup scratch;
  std::array<Plane, kMaxVaryingFloats> scratchPlanes;
  void reset(size_t tileCount) {
    setups.clear();
    planes.clear();
    if (bins.size() < tileCount) bins.resize(tileCount);
    for (auto& b : bins) b.clear();
  }
};

// Per-draw constants shared by the front-end tasks.
struct FrontEnd {
  const DrawCall* call = nullptr;
  ClipContext clip;
  SetupContext setup;
  uint32_t stride = 0;
  uint32_t tilesX = 0, tilesY = 0;
  VkPolygonMode polygonMode = VK_POLYGON_MODE_FILL;
  uint32_t primitiveVertices = 3;
  bool anyFlat = false;  // some varying is flat (unclipped polygons then take the provoking vertex's values)
  // More than one worker: the lines the front end writes (set-ups, planes,
  // vertex records) may be in another core's cache. It then streams the
  // set-ups (Chunk::SetupList::push) and prefetches the others for writing
  // (kPrefetchSetupsAhead, kPrefetchVertexRecordsAhead).
  bool otherCores = false;
};

uint32_t restartValue(VkIndexType type) { return type == VK_INDEX_TYPE_UINT16 ? 0xffffu : 0xffffffffu; }

bool isTriangleTopology(VkPrimitiveTopology t) {
  return t == VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST || t == VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP ||
         t == VK_PRIMITIVE_TOPOLOGY_TRIANGLE_FAN;
}

void binPrimitive(const FrontEnd& fe, Chunk& chunk, const PrimitiveSetup& s) {
  const uint32_t index = static_cast<uint32_t>(chunk.setups.size() - 1);
  const int32_t tx0 = s.bounds.x0 / kTileSize, tx1 = (s.bounds.x1 - 1) / kTileSize;
  const int32_t ty0 = s.bounds.y0 / kTileSize, ty1 = (s.bounds.y1 - 1) / kTileSize;
  for (int32_t ty = ty0; ty <= ty1; ++ty) {
    for (int32_t tx = tx0; tx <= tx1; ++tx) {
      chunk.bins[static_cast<size_t>(ty) * fe.tilesX + static_cast<size_t>(tx)].push_back(index);
    }
  }
}

// Adds one set-up primitive to the chunk (planes first, so setup can fill them).
template <class SetupFn>
void emit(const FrontEnd& fe, Chunk& chunk, SetupFn setupFn) {
  PrimitiveSetup& s = chunk.scratch;
  if (!setupFn(s, chunk.scratchPlanes.data())) return;
  if (fe.otherCores) {
    prefetchForWrite(chunk.planes.data(), (chunk.planes.size() + kPrefetchSetupsAhead * fe.clip.varyingCount) * sizeof(Plane),
                     fe.clip.varyingCount * sizeof(Plane));
  }
  s.planeOffset = static_cast<uint32_t>(chunk.planes.size());  // = index × varyingCount (the back end's prefetch relies on it)
  chunk.planes.insert(chunk.planes.end(), chunk.scratchPlanes.begin(), chunk.scratchPlanes.begin() + fe.clip.varyingCount);
  chunk.setups.push(s, fe.otherCores);
  binPrimitive(fe, chunk, s);
}

// Polygon mode LINE/POINT for one (possibly clipped) polygon: its records
// are v[0..count), in order.
void emitUnfilled(const FrontEnd& fe, Chunk& chunk, const float* const* v, uint32_t count) {
  const uint32_t stride = fe.stride;
  if (count < 3) return;
  const int64_t area = snappedArea(v[0], v[1], v[2]);
  if (area == 0) return;
  const bool front = ((area > 0) == (fe.setup.frontFace == VK_FRONT_FACE_COUNTER_CLOCKWISE)) !=
                     mutation::on(mutation::Mutant::FrontFaceFlipped);
  if ((fe.setup.cullMode & VK_CULL_MODE_FRONT_BIT) && front) return;
  if ((fe.setup.cullMode & VK_CULL_MODE_BACK_BIT) && !front) return;
  for (uint32_t i = 0; i < count; ++i) {
    const float* a = v[i];
    if (fe.polygonMode == VK_POLYGON_MODE_POINT) {
      float point[vertexStride(kMaxVaryingFloats)];
      std::memcpy(point, a, stride * sizeof(float));
      point[kPointSize] = 1.0f;
      emit(fe, chunk, [&](PrimitiveSetup& s, Plane* planes) { return setupPoint(point, fe.setup, s, planes); });
    } else {
      const float* b = v[(i + 1) % count];
      emit(fe, chunk, [&](PrimitiveSetup& s, Plane* planes) { return setupLine(a, b, fe.setup, s, planes); });
    }
  }
}

// The same for a polygon stored contiguously in `poly` (count records),
// which depth bias may offset in place first.
void emitUnfilledPolygon(const FrontEnd& fe, Chunk& chunk, float* poly, uint32_t count) {
  const uint32_t stride = fe.stride;
  if (count < 3) return;
  if (fe.setup.depthBiasEnable) {
    if (snappedArea(poly, poly + stride, poly + 2 * stride) == 0) return;  // emitUnfilled drops it too; no bias to compute
    const float offset = polygonDepthOffset(poly, poly + stride, poly + 2 * stride, fe.setup);
    for (uint32_t i = 0; i < count; ++i) poly[i * stride + kWinZ] = std::clamp(poly[i * stride + kWinZ] + offset, 0.0f, 1.0f);
  }
  const float* v[kMaxClipVertices];
  for (uint32_t i = 0; i < count; ++i) v[i] = poly + i * stride;
  emitUnfilled(fe, chunk, v, count);
}

void processTriangle(const FrontEnd& fe, Chunk& chunk, const float* v0, const float* v1, const float* v2, uint32_t c0, uint32_t c1,
                     uint32_t c2) {
  const uint32_t stride = fe.stride;
  if (c0 & c1 & c2) return;  // entirely outside one plane
  float poly[(kMaxClipVertices)*vertexStride(kMaxVaryingFloats)];
  uint32_t count = 3;
  if ((c0 | c1 | c2) == 0) {
    if (fe.polygonMode == VK_POLYGON_MODE_FILL) {
      emit(fe, chunk, [&](PrimitiveSetup& s, Plane* planes) { return setupTriangle(v0, v1, v2, fe.setup, s, planes); });
      return;
    }
    if (!fe.setup.depthBiasEnable && !fe.anyFlat) {  // nothing to change in the records: use them where they are
      const float* v[3] = {v0, v1, v2};
      emitUnfilled(fe, chunk, v, 3);
      return;
    }
    std::memcpy(poly, v0, stride * sizeof(float));
    std::memcpy(poly + stride, v1, stride * sizeof(float));
    std::memcpy(poly + 2 * stride, v2, stride * sizeof(float));
    for (uint32_t j = 0; j < fe.clip.varyingCount; ++j) {  // flat values from the provoking vertex
      if ((*fe.clip.interpolation)[j] == Interpolation::Flat) {
        poly[stride + kVaryingBase + j] = poly[2 * stride + kVaryingBase + j] = v0[kVaryingBase + j];
      }
    }
  } else {
    count = clipTriangle(v0, v1, v2, fe.clip, poly);
    if (count < 3) return;
    if (fe.polygonMode == VK_POLYGON_MODE_FILL) {
      for (uint32_t i = 2; i < count; ++i) {  // fan from the provoking vertex
        const float* a = poly;
        const float* b = poly + (i - 1) * stride;
        const float* c = poly + i * stride;
        emit(fe, chunk, [&](PrimitiveSetup& s, Plane* planes) { return setupTriangle(a, b, c, fe.setup, s, planes); });
      }
      return;
    }
  }
  emitUnfilledPolygon(fe, chunk, poly, count);
}

// records: the vertex records by slot; codes: their clip codes (clipCode,
// computed once per vertex by the vertex stage).
void processPrimitive(const FrontEnd& fe, Chunk& chunk, const float* records, const uint8_t* codes, const uint32_t* vertexSlots) {
  const uint32_t stride = fe.stride;
  const float* v0 = records + static_cast<size_t>(vertexSlots[0]) * stride;
  if (fe.primitiveVertices == 1) {
    // A point is dropped outside the near and far planes only: as lavapipe,
    // x and y are not clipped, the draw region cuts the point's square.
    if ((codes[vertexSlots[0]] & ~kXyClipPlanes) != 0) return;
    emit(fe, chunk, [&](PrimitiveSetup& s, Plane* planes) { return setupPoint(v0, fe.setup, s, planes); });
    return;
  }
  const float* v1 = records + static_cast<size_t>(vertexSlots[1]) * stride;
  if (fe.primitiveVertices == 2) {
    const uint32_t c0 = codes[vertexSlots[0]], c1 = codes[vertexSlots[1]];
    if (c0 & c1) return;
    if ((c0 | c1) == 0) {
      emit(fe, chunk, [&](PrimitiveSetup& s, Plane* planes) { return setupLine(v0, v1, fe.setup, s, planes); });
      return;
    }
    float line[2 * vertexStride(kMaxVaryingFloats)];
    if (!clipLine(v0, v1, fe.clip, line)) return;
    emit(fe, chunk, [&](PrimitiveSetup& s, Plane* planes) { return setupLine(line, line + stride, fe.setup, s, planes); });
    return;
  }
  const float* v2 = records + static_cast<size_t>(vertexSlots[2]) * stride;
  processTriangle(fe, chunk, v0, v1, v2, codes[vertexSlots[0]], codes[vertexSlots[1]], codes[vertexSlots[2]]);
}

// Stores `width` copies of the 4-byte texel `v` from p on, with streaming
// (non-temporal) stores where 32-byte aligned: the lines go to memory
// without first being read into the cache. The caller fences (_mm_sfence)
// before anything else reads them.
void streamRow4(std::byte* p, size_t width, uint32_t v) {
  size_t x = 0;
#if defined(__AVX2__)
  for (; x < width && (reinterpret_cast<uintptr_t>(p + x * 4) & 31) != 0; ++x) std::memcpy(p + x * 4, &v, 4);
  const __m256i eight = _mm256_set1_epi32(static_cast<int32_t>(v));
  for (; x + 8 <= width; x += 8) _mm256_stream_si256(reinterpret_cast<__m256i*>(p + x * 4), eight);
#endif
  for (; x < width; ++x) std::memcpy(p + x * 4, &v, 4);
}

// Applies the part of a clear inside `tile`. stream: no later entry of the
// flush reads or writes the tile (it has no primitive binned), so a clear of
// 4-byte texels goes straight to memory (streamRow4), not through the
// cache: a tile that only gets cleared costs a write of its lines instead
// of a read for ownership and a write back.
void applyClear(const QueuedClear& c, const PixelRect& tile, bool stream = false) {
  const int32_t x0 = std::max(tile.x0, c.rect.offset.x), y0 = std::max(tile.y0, c.rect.offset.y);
  const auto x1 = static_cast<int32_t>(std::min<int64_t>(tile.x1, int64_t{c.rect.offset.x} + c.rect.extent.width));
  const auto y1 = static_cast<int32_t>(std::min<int64_t>(tile.y1, int64_t{c.rect.offset.y} + c.rect.extent.height));
  if (x0 >= x1 || y0 >= y1) return;
  const size_t width = static_cast<size_t>(x1 - x0);
  for (int32_t y = y0; y < y1; ++y) {
    std::byte* p = c.data + static_cast<size_t>(y) * c.rowPitch + static_cast<size_t>(x0) * c.texelBytes;
    if (!c.wholeTexel) {
      for (size_t x = 0; x < width; ++x, p += c.texelBytes) {
        if (c.depth) storeDepth(c.format, p, c.depthValue);
        if (c.stencil) storeStencil(c.format, p, c.stencilValue);
      }
    } else if (c.texelBytes == 4) {
      uint32_t v;
      std::memcpy(&v, c.texel.data(), 4);
      if (stream) {
        streamRow4(p, width, v);
      } else {
        for (size_t x = 0; x < width; ++x) std::memcpy(p + x * 4, &v, 4);
      }
    } else {
      for (size_t x = 0; x < width; ++x, p += c.texelBytes) std::memcpy(p, c.texel.data(), c.texelBytes);
    }
  }
}

// A draw (or a clear) whose front end has run and whose back end waits for
// the flush: its own copies of the call and its resources, so the command
// stream can move on. The pointers inside point into the record itself.
struct PendingDraw {
  bool isClear = false;
  QueuedClear clear;  // when isClear
  DrawCall call;
  ShaderResources resources;
  FrontEnd fe;
  DepthStencilOps ds;
  OutputMergerOps om;
  size_t chunkBegin = 0, chunkEnd = 0;  // its chunks in Scratch::chunks

  void pointIntoSelf() {
    call.resources = &resources;
    fe.call = &call;
    ds.dynamic = &call.dynamic;
    om.dynamic = &call.dynamic;
  }
};

// A tile's own copy of a target (runBackEnd's TileTargets): the tile's
// texels at kTileSize texels per row.
constexpr size_t kMaxTileTexelBytes = 8;
struct TileTexels {
  alignas(64) std::byte texels[size_t{kTileSize} * kTileSize * kMaxTileTexelBytes];
};

// What one executor of the back end works in, tile after tile. The buffers
// are made by the first flush that has a target for them. Cache lines of
// its own: the rasterizer rewrites `quads`' end for every primitive.
struct alignas(64) TileScratch {
  std::vector<QuadCoverage> quads;    // one primitive's quads in the tile: reserved for all of them
  std::unique_ptr<TileTexels> depth;  // the depth/stencil target (discarded by the flush, or stored from the tile)
  std::array<std::unique_ptr<TileTexels>, kMaxColorAttachments> color;
};

}  // namespace

struct Renderer::Scratch {
  std::vector<uint32_t> slotStream;      // per element: vertex slot, or kRestart
  std::vector<uint32_t> slotVertex;      // per slot: the vertex index it shades
  std::vector<float> records;            // per slot: the vertex record
  // Per slot: clipCode of its record, in a byte (six plane bits): a line
  // holds 64 slots' codes, which both workers' front ends read.
  std::vector<uint8_t> clipCodes;
  std::vector<uint32_t> primitives;      // assembled primitives (slots)
  std::vector<uint32_t> blockLo, blockHi;  // per element block: index range
  std::vector<uint64_t> quadCounts;        // per tile, for the statistics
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

namespace {

// The base address through which the back end's arithmetic on a target
// (data + y·pitch + x·texelBytes) reaches texel (x, y) of `tile` in the
// tile buffer, at `pitch` bytes per buffer row. The base itself lies
// outside the buffer, so it is formed as an integer; only addresses of
// the tile's texels, inside the buffer, are ever formed from it.
std::byte* tileBase(TileTexels& buffer, const PixelRect& tile, size_t pitch, uint32_t texelBytes) {
  const uintptr_t origin = static_cast<uintptr_t>(tile.y0) * pitch + static_cast<uintptr_t>(tile.x0) * texelBytes;
  return reinterpret_cast<std::byte*>(reinterpret_cast<uintptr_t>(buffer.texels) - origin);
}

// Whether the first of the queued entries that touches the target at
// `data` replaces every byte of the tile's texels (a whole-texel clear
// covering the tile), so that a tile buffer of it need not be loaded.
bool tileStartsCleared(const std::vector<std::unique_ptr<PendingDraw>>& pending, size_t pendingCount, const std::byte* data,
                       const PixelRect& tile) {
  for (size_t d = 0; d < pendingCount; ++d) {
    const PendingDraw& pd = *pending[d];
    if (!pd.isClear) return false;
    const QueuedClear& c = pd.clear;
    if (c.data != data) continue;  // a clear of another target
    return c.wholeTexel && c.rect.offset.x <= tile.x0 && c.rect.offset.y <= tile.y0 &&
           int64_t{c.rect.offset.x} + c.rect.extent.width >= tile.x1 && int64_t{c.rect.offset.y} + c.rect.extent.height >= tile.y1;
  }
  return false;
}

// Copies `bytes` bytes to dst with streaming stores where dst is 32-byte
// aligned (as streamRow4; the caller fences).
void streamCopy(std::byte* dst, const std::byte* src, size_t bytes) {
  size_t k = 0;
#if defined(__AVX2__)
  k = std::min(bytes, (32 - (reinterpret_cast<uintptr_t>(dst) & 31)) & 31);
  std::memcpy(dst, src, k);
  for (; k + 32 <= bytes; k += 32) {
    _mm256_stream_si256(reinterpret_cast<__m256i*>(dst + k), _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src + k)));
  }
#endif
  std::memcpy(dst + k, src + k, bytes - k);
}

// The targets as one tile's entries address them: the images, or this
// executor's tile buffers, which stay in its cache while the tile runs.
//  - Depth/stencil, when the flush discards it (Renderer::flush's
//    discardDepthStencil): loaded from the image unless the tile starts
//    with a clear of it (or has no draw), never written back.
//  - Any target of at most kMaxTileTexelBytes per texel, colour or a
//    stored depth/stencil, in a tile with a draw that starts by clearing
//    the whole tile: written to the image at the end with streaming
//    stores, so the image's lines are never read into the cache (a clear
//    through the cache reads each line for ownership first, and the images
//    are far larger than the cache).
// A tile with no draw keeps its other targets in the images, its clears
// of 4-byte texels streamed (applyClear's stream). The values are the same
// whichever way a tile goes.
class TileTargets {
 public:
  TileTargets(const std::vector<std::unique_ptr<PendingDraw>>& pending, size_t pendingCount, const Framebuffer& fb, TileScratch& scratch,
              const PixelRect& rect, bool drawn, bool depthInTile)
      : fb_(fb), rect_(rect), drawn_(drawn) {
    const DepthStencilTarget& image = fb.depthStencil;
    depthData_ = image.data;
    depthPitch_ = image.rowPitch;
    const bool depthCleared = image.data != nullptr && drawn && tileStartsCleared(pending, pendingCount, image.data, rect);
    depthStored_ = !depthInTile && depthCleared && scratch.depth != nullptr && image.texelBytes <= kMaxTileTexelBytes;
    if (depthInTile || depthStored_) {
      depthPitch_ = size_t{kTileSize} * image.texelBytes;
      depthData_ = tileBase(*scratch.depth, rect, depthPitch_, image.texelBytes);
      // (A tile without a draw never reads it: its contents do not matter.)
      if (depthInTile && drawn && !depthCleared) {
        const size_t rowBytes = static_cast<size_t>(rect.x1 - rect.x0) * image.texelBytes;
        const size_t x0 = static_cast<size_t>(rect.x0) * image.texelBytes;
        for (int32_t y = rect.y0; y < rect.y1; ++y) {
          std::memcpy(depthData_ + static_cast<size_t>(y) * depthPitch_ + x0, image.data + static_cast<size_t>(y) * image.rowPitch + x0, rowBytes);
        }
      }
    }
    if (!drawn) return;
    for (uint32_t i = 0; i < fb.colorCount; ++i) {
      const ColorTarget& c = fb.color[i];
      if (scratch.color[i] == nullptr || c.data == nullptr || c.texelBytes > kMaxTileTexelBytes ||
          !tileStartsCleared(pending, pendingCount, c.data, rect)) {
        continue;
      }
      colorData_[i] = tileBase(*scratch.color[i], rect, size_t{kTileSize} * c.texelBytes, c.texelBytes);
      held_ = true;
    }
  }

  // The clear as the tile applies it.
  void clear(const QueuedClear& c) {
    QueuedClear own = c;
    if (rebase(own.data, own.rowPitch)) {
      applyClear(own, rect_);
      return;
    }
    applyClear(c, rect_, !drawn_);
    streamed_ = streamed_ || !drawn_;
  }
  // A draw's depth/stencil and output operations as the tile addresses them
  // (`ops` when no target of it is in a tile buffer, else `copy`).
  DepthStencilOps depthStencil(const DepthStencilOps& ops) const {
    DepthStencilOps own = ops;
    if (own.target.data == fb_.depthStencil.data) {
      own.target.data = depthData_;
      own.target.rowPitch = depthPitch_;
    }
    return own;
  }
  const OutputMergerOps* output(const OutputMergerOps& ops, OutputMergerOps& copy) const {
    if (!held_) return &ops;
    copy = ops;
    for (uint32_t i = 0; i < copy.colorCount; ++i) rebase(copy.color[i].data, copy.color[i].rowPitch);
    return &copy;
  }

  // The end of the tile: the held colour written to the images, and the
  // streaming stores fenced, before the flush returns.
  void finish() {
    if (depthStored_) writeBack(fb_.depthStencil.data, fb_.depthStencil.rowPitch, depthData_, fb_.depthStencil.texelBytes);
    for (uint32_t i = 0; i < fb_.colorCount; ++i) {
      if (colorData_[i] != nullptr) writeBack(fb_.color[i].data, fb_.color[i].rowPitch, colorData_[i], fb_.color[i].texelBytes);
    }
#if defined(__AVX2__)
    if (held_ || depthStored_ || streamed_) _mm_sfence();
#endif
  }

 private:
  // The tile's texels from the buffer addressed through `buffer` (tileBase)
  // to the image, streamed.
  void writeBack(std::byte* image, size_t rowPitch, const std::byte* buffer, uint32_t texelBytes) const {
    const size_t pitch = size_t{kTileSize} * texelBytes, x0 = static_cast<size_t>(rect_.x0) * texelBytes;
    const size_t rowBytes = static_cast<size_t>(rect_.x1 - rect_.x0) * texelBytes;
    for (int32_t y = rect_.y0; y < rect_.y1; ++y) {
      streamCopy(image + static_cast<size_t>(y) * rowPitch + x0, buffer + static_cast<size_t>(y) * pitch + x0, rowBytes);
    }
  }

  // Points (data, rowPitch) of an image target at its tile buffer, if it
  // has one; whether it did.
  bool rebase(std::byte*& data, size_t& rowPitch) const {
    if (data == nullptr) return false;
    if (data == fb_.depthStencil.data && depthData_ != fb_.depthStencil.data) {
      data = depthData_;
      rowPitch = depthPitch_;
      return true;
    }
    for (uint32_t i = 0; i < fb_.colorCount; ++i) {
      if (colorData_[i] != nullptr && data == fb_.color[i].data) {
        data = colorData_[i];
        rowPitch = size_t{kTileSize} * fb_.color[i].texelBytes;
        return true;
      }
    }
    return false;
  }

  const Framebuffer& fb_;
  PixelRect rect_;
  bool drawn_;
  std::byte* depthData_ = nullptr;
  size_t depthPitch_ = 0;
  bool depthStored_ = false;  // depth/stencil held in the tile buffer, written back at the end
  std::array<std::byte*, kMaxColorAttachments> colorData_{};  // nullptr: in the image
  bool held_ = false, streamed_ = false;
};

// Back end: every tile visits the pending draws in order, each draw's
// chunks in order and their primitives in order, so each pixel sees the
// primitives of the whole batch in API order while its tile stays in cache.
// depthInTile: the depth/stencil target lives in a tile buffer for the
// flush (Renderer::flush's discardDepthStencil).
void runBackEnd(WorkerPool& pool, const std::vector<std::unique_ptr<PendingDraw>>& pending, size_t pendingCount,
                std::vector<Chunk>& chunks, const Framebuffer& fb, std::vector<uint64_t>& quadCounts, std::vector<TileScratch>& scratch,
                DrawStats& stats, bool avx512, bool depthInTile) {
  const uint32_t tilesX = (fb.width + kTileSize - 1) / kTileSize, tilesY = (fb.height + kTileSize - 1) / kTileSize;
  const uint32_t tileCount = tilesX * tilesY;
  quadCounts.assign(tileCount, 0);  // reused: no allocation per flush once grown
  const bool depthFits = fb.depthStencil.data != nullptr && fb.depthStencil.texelBytes <= kMaxTileTexelBytes;
  for (TileScratch& t : scratch) {
    if (depthFits && t.depth == nullptr) t.depth = std::make_unique<TileTexels>();
    for (uint32_t i = 0; i < fb.colorCount; ++i) {
      const bool fits = fb.color[i].data != nullptr && fb.color[i].texelBytes <= kMaxTileTexelBytes;
      if (fits && t.color[i] == nullptr) t.color[i] = std::make_unique<TileTexels>();
    }
  }
  pool.parallelForAffineOnExecutors(tileCount, [&](uint32_t task, uint32_t executor) {
    TileScratch& own = scratch[executor];
    // Tasks run column by column, worker w starting on the w-th share of
    // the columns (then helping with the others): each flush gives a worker
    // mostly the same tiles, whose targets the previous frame left in its
    // own cache (a line another core wrote costs more to read than a local
    // one). Tiles that run at once
    // share no cache lines of the targets (horizontal neighbours meet only
    // inside a row).
    const uint32_t tile = (task % tilesY) * tilesX + task / tilesY;
    const int32_t tx = static_cast<int32_t>(tile % tilesX), ty = static_cast<int32_t>(tile / tilesX);
    const PixelRect rect{tx * kTileSize, ty * kTileSize, std::min<int32_t>((tx + 1) * kTileSize, static_cast<int32_t>(fb.width)),
                         std::min<int32_t>((ty + 1) * kTileSize, static_cast<int32_t>(fb.height))};
    uint64_t tileQuads = 0;  // written once per tile: no false sharing between workers
    // Whether any draw of the flush has a primitive binned in the tile.
    bool drawn = false;
    for (size_t d = 0; d < pendingCount && !drawn; ++d) {
      const PendingDraw& pd = *pending[d];
      for (size_t c = pd.chunkBegin; c < pd.chunkEnd && !drawn; ++c) drawn = !chunks[c].bins[tile].empty();
    }
    TileTargets targets(pending, pendingCount, fb, own, rect, drawn, depthInTile);
    OutputMergerOps outputCopy;
    for (size_t d = 0; d < pendingCount; ++d) {
      const PendingDraw& pd = *pending[d];
      if (pd.isClear) {
        targets.clear(pd.clear);
        continue;
      }
      const DepthStencilOps ds = targets.depthStencil(pd.ds);
      const OutputMergerOps* output = targets.output(pd.om, outputCopy);
      const DrawCall& call = pd.call;
      const auto fragment = avx512 && call.program->fragmentAvx512 != nullptr ? call.program->fragmentAvx512 : call.program->fragment;
      for (size_t c = pd.chunkBegin; c < pd.chunkEnd; ++c) {
        const Chunk& chunk = chunks[c];
        const std::vector<uint32_t>& bin = chunk.bins[tile];
        const uint32_t varyings = pd.fe.clip.varyingCount;
        for (size_t k = 0; k < bin.size(); ++k) {
          // A tile's primitives are scattered over the chunk (set-ups are
          // written by whichever core ran the front-end task, long before):
          // fetch the set-up and the planes a few primitives ahead (every
          // set-up of a chunk has varyingCount planes, so the planes' place
          // needs no load of the set-up).
          if (k + kPrefetchAhead < bin.size()) {
            const uint32_t ahead = bin[k + kPrefetchAhead];
            prefetchLines(&chunk.setups[ahead], sizeof(PrimitiveSetup));
            prefetchLines(chunk.planes.data() + static_cast<size_t>(ahead) * varyings, sizeof(Plane) * varyings);
          }
          const PrimitiveSetup& s = chunk.setups[bin[k]];
          own.quads.clear();
          rasterizePrimitive(s, rect, own.quads);
          if (own.quads.empty()) continue;
          FragmentJob job;
          job.primitive = &s;
          job.planes = chunk.planes.data() + s.planeOffset;
          job.quads = own.quads.data();
          job.quadCount = static_cast<uint32_t>(own.quads.size());
          job.resources = call.resources;
          job.depthStencil = &ds;
          job.output = output;
          fragment(call.program->fragmentShader.get(), job);
          tileQuads += own.quads.size();
        }
      }
    }
    targets.finish();
    quadCounts[tile] = tileQuads;
  });
  for (uint64_t q : quadCounts) stats.quadsShaded += q;
}

bool sameTargets(const Framebuffer& a, const Framebuffer& b) {
  if (a.width != b.width || a.height != b.height || a.colorCount != b.colorCount || a.depthStencil.data != b.depthStencil.data) {
    return false;
  }
  for (uint32_t i = 0; i < a.colorCount; ++i) {
    if (a.color[i].data != b.color[i].data) return false;
  }
  return true;
}

}  // namespace

void Renderer::flush(bool discardDepthStencil) {
  Scratch& sc = *scratch_;
  const DepthStencilTarget& ds = sc.framebuffer.depthStencil;
  const bool depthInTile = discardDepthStencil && ds.data != nullptr && ds.texelBytes <= kMaxTileTexelBytes;
  if (sc.pendingCount > 0) {
    runBackEnd(pool_, sc.pending, sc.pendingCount, sc.chunks, sc.framebuffer, sc.quadCounts, sc.tiles, stats_, avx512_,
               depthInTile);
  }
  stats_.primitivesSetUp += sc.bufferedPrimitives;
  sc.pendingCount = 0;
  sc.chunksUsed = 0;
  sc.bufferedPrimitives = 0;
}

void Renderer::draw(const DrawCall& drawCall, const Framebuffer& fb) {
  Scratch& sc = *scratch_;
  if (sc.pendingCount > 0 && (!sameTargets(sc.framebuffer, fb) || sc.bufferedPrimitives >= kFlushPrimitives)) flush();
  if (sc.pendingCount == 0) stats_ = {};
  if (fb.width == 0 || fb.height == 0 || drawCall.count == 0 || drawCall.instanceCount == 0) return;
  sc.framebuffer = fb;
  PendingDraw* pd = &sc.nextPending();
  pd->isClear = false;
  pd->call = drawCall;
  pd->resources = *drawCall.resources;
  pd->pointIntoSelf();
  pd->chunkBegin = pd->chunkEnd = sc.chunksUsed;  // empty until binned (early returns leave it so)
  const DrawCall& call = pd->call;
  const GraphicsState& st = *call.state;
  const ShaderProgram& prog = *call.program;
  FrontEnd& fe = pd->fe;
  fe = {};
  fe.call = &call;
  fe.stride = vertexStride(prog.varyingCount);
  fe.tilesX = (fb.width + kTileSize - 1) / kTileSize;
  fe.otherCores = pool_.workerCount() > 1;
  fe.tilesY = (fb.height + kTileSize - 1) / kTileSize;
  fe.polygonMode = st.rasterization.polygonMode;
  const VkPrimitiveTopology topology = st.inputAssembly.topology;
  fe.primitiveVertices = verticesPerPrimitive(topology);
  if (!isTriangleTopology(topology)) fe.polygonMode = VK_POLYGON_MODE_FILL;

  fe.clip.varyingCount = prog.varyingCount;
  fe.clip.interpolation = &prog.interpolation;
  for (uint32_t j = 0; j < prog.varyingCount; ++j) fe.anyFlat = fe.anyFlat || prog.interpolation[j] == Interpolation::Flat;
  fe.clip.depthClip = !st.rasterization.depthClampEnable;
  fe.clip.guardBand = fb.colorCount == 1 && fb.depthStencil.data == nullptr &&
                      fb.color[0].format == VK_FORMAT_B8G8R8A8_UNORM;
  fe.clip.viewport = ViewportTransform::from(call.dynamic.viewport);

  SetupContext& sx = fe.setup;
  sx.varyingCount = prog.varyingCount;
  sx.interpolation = &prog.interpolation;
  sx.cullMode = st.rasterization.cullMode;
  sx.frontFace = st.rasterization.frontFace;
  sx.depthBiasEnable = st.rasterization.depthBiasEnable;
  sx.depthBiasConstant = call.dynamic.depthBiasConstantFactor;
  sx.depthBiasSlope = call.dynamic.depthBiasSlopeFactor;
  sx.depthBiasClamp = call.dynamic.depthBiasClamp;
  sx.depthFormat = fb.depthStencil.data != nullptr ? fb.depthStencil.format : VK_FORMAT_D24_UNORM_S8_UINT;
  sx.lineWidth = call.dynamic.lineWidth;
  sx.lineMode = st.rasterization.lineMode;
  const PixelRect fbRect{0, 0, static_cast<int32_t>(fb.width), static_cast<int32_t>(fb.height)};
  const VkRect2D& sc2 = call.dynamic.scissor;
  const PixelRect scissor{sc2.offset.x, sc2.offset.y,
                          static_cast<int32_t>(std::min<int64_t>(int64_t{sc2.offset.x} + sc2.extent.width, INT32_MAX)),
                          static_cast<int32_t>(std::min<int64_t>(int64_t{sc2.offset.y} + sc2.extent.height, INT32_MAX))};
  sx.drawRect = fbRect.intersect(scissor).intersect(viewportRect(call.dynamic.viewport));

  DepthStencilOps& ds = pd->ds;
  ds = {};
  ds.state = &st.depthStencil;
  ds.dynamic = &call.dynamic;
  ds.target = fb.depthStencil;
  ds.depthClamp = st.rasterization.depthClampEnable;
  ds.viewportMinDepth = call.dynamic.viewport.minDepth;
  ds.viewportMaxDepth = call.dynamic.viewport.maxDepth;
  OutputMergerOps& om = pd->om;
  om = {};
  om.blend = &st.colorBlend;
  om.dynamic = &call.dynamic;
  om.dynamicBlendConstants = (st.dynamicMask & kDynamicBlendConstants) != 0;
  om.colorCount = std::min(fb.colorCount, st.colorBlend.attachmentCount);
  om.color = fb.color;

  // Element stream -> vertex slots. Indexed draws shade the referenced index
  // range once when it is compact, else one slot per element.
  sc.slotStream.resize(call.count);
  sc.slotVertex.clear();
  const bool restart = call.indexed && st.inputAssembly.primitiveRestartEnable;
  const bool list = topology == VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST || topology == VK_PRIMITIVE_TOPOLOGY_LINE_LIST ||
                    topology == VK_PRIMITIVE_TOPOLOGY_POINT_LIST;
  // Non-indexed lists are shaded batch by batch (the slots of a batch of
  // primitives are its own elements), so their vertex records stay small
  // and in cache between the vertex stage and set-up; a batch's slots are
  // numbered from 0.
  const bool batchedVertices = !call.indexed && list;
  const uint32_t slotsPerBatch = static_cast<uint32_t>(kFlushPrimitives) * fe.primitiveVertices;
  const uint32_t blocks = (call.count + kElementBlock - 1) / kElementBlock;
  auto blockRange = [&](uint32_t b) {
    return std::pair<uint32_t, uint32_t>{b * kElementBlock, std::min(call.count, (b + 1) * kElementBlock)};
  };
  if (!call.indexed) {
    sc.slotVertex.resize(call.count);
    pool_.parallelFor(blocks, [&](uint32_t b) {
      const auto [begin, end] = blockRange(b);
      for (uint32_t i = begin; i < end; ++i) {
        sc.slotStream[i] = batchedVertices ? i % slotsPerBatch : i;
        sc.slotVertex[i] = call.first + i;
      }
    });
  }
  // Indexed lists whose slots are the compact index range: the vertex stage
  // runs batch by batch too, on the slots up to the highest one a batch's
  // blocks reference (blockHi, relative to the range), so that a batch's
  // primitives mostly read records shaded just before, by the same worker
  // (the affine shares of both calls split the batch alike when the index
  // order is local), while they are in cache. Every slot is shaded once,
  // before any primitive reads it, whatever the order.
  bool windowedVertices = false;
  if (call.indexed && !restart) {
    // Without restart every element is a vertex: fetch and find the range in
    // parallel blocks, then make the slots relative to the range.
    sc.blockLo.assign(blocks, UINT32_MAX);
    sc.blockHi.assign(blocks, 0);
    pool_.parallelFor(blocks, [&](uint32_t b) {
      const auto [begin, end] = blockRange(b);
      uint32_t* stream = sc.slotStream.data();
      fetchIndices(call.indexBuffer, call.indexType, uint64_t{call.first} + begin, end - begin, stream + begin);
      uint32_t lo = UINT32_MAX, hi = 0;
      for (uint32_t i = begin; i < end; ++i) {
        const uint32_t vertex = stream[i] + static_cast<uint32_t>(call.vertexOffset);  // wraps like Vulkan's uint32
        stream[i] = vertex;
        lo = std::min(lo, vertex);
        hi = std::max(hi, vertex);
      }
      sc.blockLo[b] = lo;
      sc.blockHi[b] = hi;
    });
    const uint32_t lo = *std::min_element(sc.blockLo.begin(), sc.blockLo.end());
    const uint32_t hi = *std::max_element(sc.blockHi.begin(), sc.blockHi.end());
    const uint64_t range = uint64_t{hi} - lo + 1;
    if (range <= uint64_t{call.count} * 2 + 1024) {
      sc.slotVertex.resize(range);
      for (uint64_t v = 0; v < range; ++v) sc.slotVertex[v] = static_cast<uint32_t>(lo + v);
      pool_.parallelFor(blocks, [&](uint32_t b) {
        const auto [begin, end] = blockRange(b);
        for (uint32_t i = begin; i < end; ++i) sc.slotStream[i] -= lo;
      });
      for (uint32_t& h : sc.blockHi) h -= lo;
      windowedVertices = list;
    } else {
      for (uint32_t i = 0; i < call.count; ++i) {
        sc.slotVertex.push_back(sc.slotStream[i]);
        sc.slotStream[i] = static_cast<uint32_t>(sc.slotVertex.size() - 1);
      }
    }
  } else if (call.indexed) {
    const uint32_t restartIndex = restartValue(call.indexType);
    uint32_t lo = UINT32_MAX, hi = 0;
    for (uint32_t i = 0; i < call.count; ++i) {
      const uint32_t index = fetchIndex(call.indexBuffer, call.indexType, uint64_t{call.first} + i);
      if (restart && index == restartIndex) {
        sc.slotStream[i] = kRestart;
        continue;
      }
      const uint32_t vertex = index + static_cast<uint32_t>(call.vertexOffset);  // wraps like Vulkan's uint32
      sc.slotStream[i] = vertex;
      lo = std::min(lo, vertex);
      hi = std::max(hi, vertex);
    }
    if (lo > hi) return;  // only restarts
    const uint64_t range = uint64_t{hi} - lo + 1;
    if (range <= uint64_t{call.count} * 2 + 1024) {
      sc.slotVertex.resize(range);
      for (uint64_t v = 0; v < range; ++v) sc.slotVertex[v] = static_cast<uint32_t>(lo + v);
      for (uint32_t& s : sc.slotStream) {
        if (s != kRestart) s -= lo;
      }
    } else {
      for (uint32_t i = 0; i < call.count; ++i) {
        if (sc.slotStream[i] == kRestart) continue;
        sc.slotVertex.push_back(sc.slotStream[i]);
        sc.slotStream[i] = static_cast<uint32_t>(sc.slotVertex.size() - 1);
      }
    }
  }
  // Lists without restart are their own primitive stream (whole primitives
  // only); everything else goes through primitive assembly.
  const uint32_t* primitiveSlots;
  uint32_t primitiveCount;
  if (list && !restart) {
    primitiveSlots = sc.slotStream.data();
    primitiveCount = call.count / fe.primitiveVertices;
  } else {
    sc.primitives.clear();
    assemblePrimitives(topology, sc.slotStream, sc.primitives);
    primitiveSlots = sc.primitives.data();
    primitiveCount = static_cast<uint32_t>(sc.primitives.size() / fe.primitiveVertices);
  }
  const uint32_t slotCount = static_cast<uint32_t>(sc.slotVertex.size());
  sc.records.resize(static_cast<size_t>(batchedVertices ? std::min(slotCount, slotsPerBatch) : slotCount) * fe.stride);
  sc.clipCodes.resize(sc.records.size() / fe.stride);

  const uint32_t workers = std::max(1u, pool_.workerCount());
  const size_t tileCount = size_t{fe.tilesX} * fe.tilesY;
  pd->chunkBegin = pd->chunkEnd = sc.chunksUsed;

  const VertexFetchPlan fetchPlan = planVertexFetch(st.vertexInput, call.vertexBuffers);
  for (uint32_t instance = 0; instance < call.instanceCount; ++instance) {
    const uint32_t instanceIndex = call.firstInstance + instance;
    // Vertex stage: slots [begin, end) into records from slot `recordBase`.
    const auto shadeVertices = [&](uint32_t begin, uint32_t end, uint32_t recordBase) {
      pool_.parallelForAffine((end - begin + kVertexChunk - 1) / kVertexChunk, [&](uint32_t task) {
        VertexInput<float> in[4];
        for (VertexInput<float>& i : in) resetVertexInput(i);
        const uint32_t taskEnd = std::min(end, begin + (task + 1) * kVertexChunk);
        uint32_t s = begin + task * kVertexChunk;
        auto record = [&](uint32_t slot) { return sc.records.data() + static_cast<size_t>(slot - recordBase) * fe.stride; };
        const size_t recordBytes = sizeof(float) * fe.stride;
        if (prog.vertex4 != nullptr) {  // four vertices per call, one per lane
          for (; s + 4 <= taskEnd; s += 4) {
            // The records and clip codes a few calls ahead, for writing: the
            // other worker read them in the last frame's set-up, and a store
            // to a line it still holds waits for it to give its copy up. (A
            // line of codes, 64 slots, is nearly always read by both
            // workers.)
            if (fe.otherCores) {
              prefetchForWrite(sc.records.data(), (s + kPrefetchVertexRecordsAhead - recordBase) * recordBytes, 4 * recordBytes);
              prefetchForWrite(sc.clipCodes.data(), s + kPrefetchVertexRecordsAhead - recordBase, 4);
            }
            float* recs[4];
            for (uint32_t l = 0; l < 4; ++l) {
              fetchVertexPlanned(fetchPlan, sc.slotVertex[s + l], instanceIndex, in[l]);
              recs[l] = record(s + l);
            }
            prog.vertex4(prog.vertexShader.get(), in, *call.resources, recs);
            for (uint32_t l = 0; l < 4; ++l) {
              fe.clip.viewport.applyFused(recs[l]);
              sc.clipCodes[s + l - recordBase] = static_cast<uint8_t>(clipCode(recs[l], fe.clip));
            }
          }
        }
        for (; s < taskEnd; ++s) {
          float* rec = record(s);
          fetchVertexPlanned(fetchPlan, sc.slotVertex[s], instanceIndex, in[0]);
          prog.vertex(prog.vertexShader.get(), in[0], *call.resources, rec);
          fe.clip.viewport.applyFused(rec);
          sc.clipCodes[s - recordBase] = static_cast<uint8_t>(clipCode(rec, fe.clip));
        }
      });
      stats_.verticesShaded += end - begin;
    };
    if (st.rasterization.rasterizerDiscardEnable || primitiveCount == 0) {
      // Nothing to rasterize; the vertex stage still runs (as on a GPU).
      for (uint32_t b = 0; b < slotCount; b += slotsPerBatch) {
        const uint32_t e = std::min(slotCount, b + slotsPerBatch);
        shadeVertices(b, e, batchedVertices ? b : 0);
      }
      continue;
    }
    if (!batchedVertices && !windowedVertices) shadeVertices(0, slotCount, 0);
    stats_.primitivesAssembled += primitiveCount;
    uint32_t shadedSlots = 0, blocksSeen = 0, highestSlot = 0;  // windowedVertices: slots [0, shadedSlots) are shaded

    // Primitive processing into chunks, at most kFlushPrimitives at a time so
    // that the binned set-ups and planes of a huge draw stay bounded.
    for (uint32_t batchBegin = 0; batchBegin < primitiveCount; batchBegin += static_cast<uint32_t>(kFlushPrimitives)) {
      const uint32_t batchEnd = static_cast<uint32_t>(std::min<size_t>(primitiveCount, batchBegin + kFlushPrimitives));
      const uint32_t batchCount = batchEnd - batchBegin;
      const uint32_t primitiveChunk = std::max(kMinPrimitiveChunk, (batchCount + 4 * workers - 1) / (4 * workers));
      const uint32_t chunkCount = (batchCount + primitiveChunk - 1) / primitiveChunk;
      if (batchedVertices) {
        const uint32_t slotBegin = batchBegin * fe.primitiveVertices;
        shadeVertices(slotBegin, batchEnd * fe.primitiveVertices, slotBegin);
      } else if (windowedVertices) {
        const uint32_t lastBlock = static_cast<uint32_t>((uint64_t{batchEnd} * fe.primitiveVertices - 1) / kElementBlock);
        for (; blocksSeen <= lastBlock; ++blocksSeen) highestSlot = std::max(highestSlot, sc.blockHi[blocksSeen]);
        if (highestSlot >= shadedSlots) {
          shadeVertices(shadedSlots, highestSlot + 1, 0);
          shadedSlots = highestSlot + 1;
        }
      }
      if (sc.chunks.size() < sc.chunksUsed + chunkCount) sc.chunks.resize(sc.chunksUsed + chunkCount);
      const size_t base = sc.chunksUsed;
      pool_.parallelForAffine(chunkCount, [&](uint32_t task) {
        Chunk& chunk = sc.chunks[base + task];
        chunk.reset(tileCount);
        const uint32_t end = std::min(batchEnd, batchBegin + (task + 1) * primitiveChunk);
        const uint32_t first = batchBegin + task * primitiveChunk;
        const float* records = sc.records.data();
        const uint8_t* codes = sc.clipCodes.data();
        const uint32_t pv = fe.primitiveVertices;
        // A mesh whose primitives jump about its vertices (the bunny's do,
        // a generated grid's do not) misses the cache on its records, half
        // of them written by the other worker: then fetch those of the
        // primitive a few ahead. For a local order the prefetches would be
        // pure cost.
        const bool prefetch = scatteredSlots(primitiveSlots, first, end, pv);
        const size_t recordBytes = sizeof(float) * fe.stride;
        for (uint32_t p = first; p < end; ++p) {
          if (prefetch && p + kPrefetchRecords < end) {
            const uint32_t* ahead = primitiveSlots + static_cast<size_t>(p + kPrefetchRecords) * pv;
            for (uint32_t j = 0; j < pv; ++j) prefetchLines(records + static_cast<size_t>(ahead[j]) * fe.stride, recordBytes);
          }
          processPrimitive(fe, chunk, records, codes, primitiveSlots + static_cast<size_t>(p) * pv);
        }
#if defined(__AVX2__)
        if (fe.otherCores) _mm_sfence();  // the streamed set-ups, before the pool hands them on
#endif
      });
      sc.chunksUsed += chunkCount;
      for (size_t c = base; c < sc.chunksUsed; ++c) sc.bufferedPrimitives += sc.chunks[c].setups.size();
      pd->chunkEnd = sc.chunksUsed;
      const bool more = batchEnd < primitiveCount || instance + 1 < call.instanceCount;
      if (sc.bufferedPrimitives >= kFlushPrimitives && more) {
        // Too much binned: rasterize what there is, then go on with this draw
        // in a fresh record (the pool keeps the old one valid to copy from).
        flush();
        PendingDraw* next = &sc.nextPending();
        if (next != pd) {
          *next = *pd;
          next->pointIntoSelf();
          pd = next;
        }
        pd->chunkBegin = pd->chunkEnd = 0;
      }
    }
    // Slots only an incomplete last primitive references (the vertex stage
    // still runs on them, as on a GPU).
    if (windowedVertices && shadedSlots < slotCount) shadeVertices(shadedSlots, slotCount, 0);
  }
}

void Renderer::queueClear(const Framebuffer& fb, const QueuedClear& clear) {
  Scratch& sc = *scratch_;
  if (sc.pendingCount > 0 && !sameTargets(sc.framebuffer, fb)) flush();
  if (sc.pendingCount == 0) stats_ = {};
  if (fb.width == 0 || fb.height == 0 || clear.rect.extent.width == 0 || clear.rect.extent.height == 0) return;
  sc.framebuffer = fb;
  PendingDraw& pd = sc.nextPending();
  pd.isClear = true;
  pd.clear = clear;
  pd.chunkBegin = pd.chunkEnd = sc.chunksUsed;
}

void Renderer::clearColor(const Framebuffer& fb, uint32_t attachment, const VkClearColorValue& value,
                          const VkRect2D& rect) {
  const ColorTarget& t = fb.color[attachment];
  if (t.data == nullptr) return;
  QueuedClear c;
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
