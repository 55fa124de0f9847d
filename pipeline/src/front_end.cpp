// The draw's front end (front_end.hpp).
#include "front_end.hpp"

#include <algorithm>
#include <cstring>
#include <type_traits>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "prefetch.hpp"
#include "softvk/pipeline/mutation.hpp"
#include "softvk/pipeline/primitive_assembly.hpp"

namespace softvk {

namespace {

constexpr uint32_t kVertexChunk = 1024;  // vertices per vertex-stage task
constexpr uint32_t kXyClipPlanes = 0xf;  // clip-code bits of the x and y planes (clipCode)
// Primitives ahead whose vertex records the front end asks for.
constexpr uint32_t kPrefetchRecords = 8;
// Vertex stage: vertices ahead whose records it asks for, for writing.
constexpr uint32_t kPrefetchVertexRecordsAhead = 16;
// Set-ups ahead of the last one whose planes' lines the front end asks
// for, for writing (the set-ups themselves are streamed). The back end of
// the previous flush read them on any worker, and a write to a line another
// core holds waits for that core. With one worker the lines are its own and
// the prefetches are not issued.
constexpr size_t kPrefetchSetupsAhead = 16;

// Whether the primitives [begin, end) jump about their vertex slots: more
// than a quarter of the first 32 start over 64 slots from the one before.
bool scatteredSlots(const uint32_t* slots, uint32_t begin, uint32_t end, uint32_t verticesPerPrimitive) {
  const uint32_t last = std::min(end, begin + 32);
  uint32_t jumps = 0;
  for (uint32_t p = begin + 1; p < last; ++p) {
    const int64_t d = int64_t{slots[static_cast<size_t>(p) * verticesPerPrimitive]} -
                      int64_t{slots[static_cast<size_t>(p - 1) * verticesPerPrimitive]};
    jumps += (d > 64 || d < -64) ? 1u : 0u;
  }
  return jumps > 8;
}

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
      std::memcpy(point, a, fe.stride * sizeof(float));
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
    // Copied, so that depth bias and the provoking vertex's flat values can change them.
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

ClipContext makeClipContext(const DrawCall& call, const Framebuffer& fb) {
  const ShaderProgram& prog = *call.program;
  ClipContext clip;
  clip.varyingCount = prog.varyingCount;
  clip.interpolation = &prog.interpolation;
  clip.depthClip = !call.state->rasterization.depthClampEnable;
  clip.guardBand = fb.colorCount == 1 && fb.depthStencil.data == nullptr && fb.color[0].format == VK_FORMAT_B8G8R8A8_UNORM;
  clip.viewport = ViewportTransform::from(call.dynamic.viewport);
  return clip;
}

SetupContext makeSetupContext(const DrawCall& call, const Framebuffer& fb) {
  const RasterizationState& rs = call.state->rasterization;
  const DynamicValues& dyn = call.dynamic;
  SetupContext sx;
  sx.varyingCount = call.program->varyingCount;
  sx.interpolation = &call.program->interpolation;
  sx.cullMode = rs.cullMode;
  sx.frontFace = rs.frontFace;
  sx.depthBiasEnable = rs.depthBiasEnable;
  sx.depthBiasConstant = dyn.depthBiasConstantFactor;
  sx.depthBiasSlope = dyn.depthBiasSlopeFactor;
  sx.depthBiasClamp = dyn.depthBiasClamp;
  sx.depthFormat = fb.depthStencil.data != nullptr ? fb.depthStencil.format : VK_FORMAT_D24_UNORM_S8_UINT;
  sx.lineWidth = dyn.lineWidth;
  sx.lineMode = rs.lineMode;
  const PixelRect fbRect{0, 0, static_cast<int32_t>(fb.width), static_cast<int32_t>(fb.height)};
  const VkRect2D& sc = dyn.scissor;
  const PixelRect scissor{sc.offset.x, sc.offset.y,
                          static_cast<int32_t>(std::min<int64_t>(int64_t{sc.offset.x} + sc.extent.width, INT32_MAX)),
                          static_cast<int32_t>(std::min<int64_t>(int64_t{sc.offset.y} + sc.extent.height, INT32_MAX))};
  sx.drawRect = fbRect.intersect(scissor).intersect(viewportRect(dyn.viewport));
  return sx;
}

}  // namespace

FrontEnd makeFrontEnd(const DrawCall& call, const Framebuffer& fb, bool otherCores) {
  const ShaderProgram& prog = *call.program;
  const VkPrimitiveTopology topology = call.state->inputAssembly.topology;
  FrontEnd fe;
  fe.clip = makeClipContext(call, fb);
  fe.setup = makeSetupContext(call, fb);
  fe.stride = vertexStride(prog.varyingCount);
  fe.tilesX = (fb.width + kTileSize - 1) / kTileSize;
  fe.tilesY = (fb.height + kTileSize - 1) / kTileSize;
  fe.polygonMode = isTriangleTopology(topology) ? call.state->rasterization.polygonMode : VK_POLYGON_MODE_FILL;
  fe.primitiveVertices = verticesPerPrimitive(topology);
  for (uint32_t j = 0; j < prog.varyingCount; ++j) fe.anyFlat = fe.anyFlat || prog.interpolation[j] == Interpolation::Flat;
  fe.otherCores = otherCores;
  return fe;
}

void shadeVertices(WorkerPool& pool, const VertexStage& stage, uint32_t begin, uint32_t end, uint32_t recordBase) {
  const ShaderProgram& prog = *stage.call->program;
  const ShaderResources& resources = *stage.call->resources;
  const FrontEnd& fe = *stage.fe;
  const size_t recordBytes = sizeof(float) * fe.stride;
  auto record = [&](uint32_t slot) { return stage.records + static_cast<size_t>(slot - recordBase) * fe.stride; };
  auto finish = [&](uint32_t slot, float* rec) {
    fe.clip.viewport.applyFused(rec);
    stage.clipCodes[slot - recordBase] = static_cast<uint8_t>(clipCode(rec, fe.clip));
  };
  pool.parallelForAffine((end - begin + kVertexChunk - 1) / kVertexChunk, [&](uint32_t task) {
    VertexInput<float> in[4];
    for (VertexInput<float>& i : in) resetVertexInput(i);
    const uint32_t taskEnd = std::min(end, begin + (task + 1) * kVertexChunk);
    uint32_t s = begin + task * kVertexChunk;
    if (prog.vertex4 != nullptr) {  // four vertices per call, one per lane
      for (; s + 4 <= taskEnd; s += 4) {
        // The records and clip codes a few calls ahead, for writing: the
        // other worker read them in the last frame's set-up, and a store to
        // a line it still holds waits for it to give its copy up. (A line
        // of codes, 64 slots, is nearly always read by both workers.)
        if (fe.otherCores) {
          prefetchForWrite(stage.records, (s + kPrefetchVertexRecordsAhead - recordBase) * recordBytes, 4 * recordBytes);
          prefetchForWrite(stage.clipCodes, s + kPrefetchVertexRecordsAhead - recordBase, 4);
        }
        float* recs[4];
        for (uint32_t l = 0; l < 4; ++l) {
          fetchVertexPlanned(stage.fetch, stage.slotVertex[s + l], stage.instanceIndex, in[l]);
          recs[l] = record(s + l);
        }
        prog.vertex4(prog.vertexShader.get(), in, resources, recs);
        for (uint32_t l = 0; l < 4; ++l) finish(s + l, recs[l]);
      }
    }
    for (; s < taskEnd; ++s) {
      float* rec = record(s);
      fetchVertexPlanned(stage.fetch, stage.slotVertex[s], stage.instanceIndex, in[0]);
      prog.vertex(prog.vertexShader.get(), in[0], resources, rec);
      finish(s, rec);
    }
  });
}

void processPrimitives(const FrontEnd& fe, Chunk& chunk, const float* records, const uint8_t* codes, const uint32_t* primitiveSlots,
                       uint32_t first, uint32_t end) {
  const uint32_t pv = fe.primitiveVertices;
  // A mesh whose primitives jump about its vertices (the bunny's do, a
  // generated grid's do not) misses the cache on its records, half of them
  // written by the other worker: then fetch those of the primitive a few
  // ahead. For a local order the prefetches would be pure cost.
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
}

}  // namespace softvk
