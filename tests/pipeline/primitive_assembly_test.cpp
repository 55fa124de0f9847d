// Topologies, provoking-vertex order and primitive restart.
#include <gtest/gtest.h>

#include <vector>

#include "softvk/pipeline/primitive_assembly.hpp"

namespace softvk {
namespace {

std::vector<uint32_t> assemble(VkPrimitiveTopology t, std::vector<uint32_t> slots) {
  std::vector<uint32_t> out;
  assemblePrimitives(t, slots, out);
  return out;
}

TEST(PrimitiveAssembly, Lists) {
  EXPECT_EQ(assemble(VK_PRIMITIVE_TOPOLOGY_POINT_LIST, {0, 1, 2}), (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(assemble(VK_PRIMITIVE_TOPOLOGY_LINE_LIST, {0, 1, 2, 3, 4}), (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(assemble(VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST, {0, 1, 2, 3, 4, 5, 6}), (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
}

TEST(PrimitiveAssembly, StripsAndFansKeepTheProvokingVertexFirst) {
  EXPECT_EQ(assemble(VK_PRIMITIVE_TOPOLOGY_LINE_STRIP, {0, 1, 2}), (std::vector<uint32_t>{0, 1, 1, 2}));
  // Vulkan: triangle i = (i, i+1+i%2, i+2-i%2).
  EXPECT_EQ(assemble(VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP, {0, 1, 2, 3, 4}),
            (std::vector<uint32_t>{0, 1, 2, 1, 3, 2, 2, 3, 4}));
  // Vulkan: triangle i = (i+1, i+2, 0).
  EXPECT_EQ(assemble(VK_PRIMITIVE_TOPOLOGY_TRIANGLE_FAN, {0, 1, 2, 3}), (std::vector<uint32_t>{1, 2, 0, 2, 3, 0}));
}

TEST(PrimitiveAssembly, RestartBeginsANewStrip) {
  EXPECT_EQ(assemble(VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP, {0, 1, 2, kRestart, 3, 4, 5, 6}),
            (std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 4, 6, 5}));
  EXPECT_EQ(assemble(VK_PRIMITIVE_TOPOLOGY_TRIANGLE_FAN, {0, 1, kRestart, 2, 3, 4}), (std::vector<uint32_t>{3, 4, 2}));
  EXPECT_TRUE(assemble(VK_PRIMITIVE_TOPOLOGY_LINE_STRIP, {kRestart, kRestart}).empty());
}

}  // namespace
}  // namespace softvk
