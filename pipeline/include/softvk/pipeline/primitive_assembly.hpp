// Primitive assembly: turns a stream of vertex slots into points, lines or
// triangles per the topology ("Primitive Topologies").
//
// Vertex order within each primitive follows the spec's tables with the
// provoking vertex first (VK_PROVOKING_VERTEX_MODE_FIRST_VERTEX):
// strips alternate (i, i+1, i+2) / (i, i+2, i+1), fans are (i+1, i+2, 0).
// A restart marker in the stream (kRestart) ends the current strip or fan.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <vulkan/vulkan_core.h>

namespace softvk {

inline constexpr uint32_t kRestart = 0xffffffffu;

// How many vertices each primitive of `topology` has (1, 2 or 3).
uint32_t verticesPerPrimitive(VkPrimitiveTopology topology);

// Appends primitives (verticesPerPrimitive slots each) to `out`.
void assemblePrimitives(VkPrimitiveTopology topology, std::span<const uint32_t> slots, std::vector<uint32_t>& out);

}  // namespace softvk
