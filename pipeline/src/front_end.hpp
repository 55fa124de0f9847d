// The draw's front end: the vertex stage, then for each primitive clipping,
// set-up and binning into one chunk's lists (draw.hpp has the whole flow).
// Tasks of the front end share a FrontEnd (per-draw constants) and each
// fill a Chunk of their own.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "softvk/pipeline/clipper.hpp"
#include "softvk/pipeline/draw.hpp"
#include "softvk/pipeline/setup.hpp"

namespace softvk {

// Set-up primitives buffered before the back end runs (bounds the binned
// memory); a draw with more is processed in batches of this many.
inline constexpr size_t kFlushPrimitives = 1u << 16;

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
  ClipContext clip;
  SetupContext setup;
  uint32_t stride = 0;  // floats per vertex record
  uint32_t tilesX = 0, tilesY = 0;
  VkPolygonMode polygonMode = VK_POLYGON_MODE_FILL;
  uint32_t primitiveVertices = 3;
  bool anyFlat = false;  // some varying is flat (unclipped polygons then take the provoking vertex's values)
  // More than one worker: the lines the front end writes (set-ups, planes,
  // vertex records) may be in another core's cache. It then streams the
  // set-ups (Chunk::SetupList::push) and prefetches the others for writing.
  bool otherCores = false;
};

// The front end's constants for a draw into fb.
FrontEnd makeFrontEnd(const DrawCall& call, const Framebuffer& fb, bool otherCores);

// The vertex stage of one instance of a draw: shades slots into records
// (clip space to window coordinates, then the clip code of each).
struct VertexStage {
  const DrawCall* call = nullptr;
  const FrontEnd* fe = nullptr;
  VertexFetchPlan fetch;
  uint32_t instanceIndex = 0;
  const uint32_t* slotVertex = nullptr;  // per slot: the vertex index it shades
  float* records = nullptr;              // per slot (from the batch's recordBase): the vertex record
  uint8_t* clipCodes = nullptr;          // per slot (from recordBase): clipCode of its record
};

// Shades slots [begin, end) into the records from slot `recordBase` on.
void shadeVertices(WorkerPool& pool, const VertexStage& stage, uint32_t begin, uint32_t end, uint32_t recordBase);

// Clips, sets up and bins primitives [first, end) of `primitiveSlots`
// (fe.primitiveVertices slots each) into `chunk`. records and codes: the
// vertex records and their clip codes, by slot.
void processPrimitives(const FrontEnd& fe, Chunk& chunk, const float* records, const uint8_t* codes, const uint32_t* primitiveSlots,
                       uint32_t first, uint32_t end);

}  // namespace softvk
