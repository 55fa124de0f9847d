#include "softvk/pipeline/primitive_assembly.hpp"

namespace softvk {

uint32_t verticesPerPrimitive(VkPrimitiveTopology topology) {
  switch (topology) {
    case VK_PRIMITIVE_TOPOLOGY_POINT_LIST: return 1;
    case VK_PRIMITIVE_TOPOLOGY_LINE_LIST:
    case VK_PRIMITIVE_TOPOLOGY_LINE_STRIP: return 2;
    default: return 3;
  }
}

namespace {

// Calls emit(first, count) for each run of slots between restart markers.
template <class F> void forEachRun(std::span<const uint32_t> slots, F emit) {
  size_t start = 0;
  for (size_t i = 0; i <= slots.size(); ++i) {
    if (i == slots.size() || slots[i] == kRestart) {
      if (i > start) emit(slots.subspan(start, i - start));
      start = i + 1;
    }
  }
}

}  // namespace

void assemblePrimitives(VkPrimitiveTopology topology, std::span<const uint32_t> slots, std::vector<uint32_t>& out) {
  forEachRun(slots, [&](std::span<const uint32_t> s) {
    const size_t n = s.size();
    switch (topology) {
      case VK_PRIMITIVE_TOPOLOGY_POINT_LIST:
        for (size_t i = 0; i < n; ++i) out.push_back(s[i]);
        break;
      case VK_PRIMITIVE_TOPOLOGY_LINE_LIST:
        for (size_t i = 0; i + 1 < n; i += 2) out.insert(out.end(), {s[i], s[i + 1]});
        break;
      case VK_PRIMITIVE_TOPOLOGY_LINE_STRIP:
        for (size_t i = 0; i + 1 < n; ++i) out.insert(out.end(), {s[i], s[i + 1]});
        break;
      case VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST:
        for (size_t i = 0; i + 2 < n; i += 3) out.insert(out.end(), {s[i], s[i + 1], s[i + 2]});
        break;
      case VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP:
        for (size_t i = 0; i + 2 < n; ++i) {
          if (i % 2 == 0) out.insert(out.end(), {s[i], s[i + 1], s[i + 2]});
          else out.insert(out.end(), {s[i], s[i + 2], s[i + 1]});
        }
        break;
      case VK_PRIMITIVE_TOPOLOGY_TRIANGLE_FAN:
        for (size_t i = 0; i + 2 < n; ++i) out.insert(out.end(), {s[i + 1], s[i + 2], s[0]});
        break;
      default:
        break;  // other topologies are rejected at pipeline creation
    }
  });
}

}  // namespace softvk
