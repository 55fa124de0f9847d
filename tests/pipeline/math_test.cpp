// The lane math's scalar building blocks.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <vector>

#include "softvk/pipeline/math.hpp"

namespace softvk {
namespace {

// min/max are written out to inline; they must equal the C library's
// fmin/fmax bit for bit on every kind of input (NaN, infinities, denormals,
// ordinary values) except the +0/-0 tie, which C leaves unspecified and
// softvk decides: the second operand.
TEST(Math, MinMaxEqualTheCLibraryBitForBit) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const std::vector<float> values = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, 1e-40f, -1e-40f, inf, -inf, nan, -nan, 3.0e38f, 1.0f + 1e-7f};
  for (float a : values) {
    for (float b : values) {
      if (a == 0.0f && b == 0.0f) {  // the signed-zero tie
        EXPECT_EQ(std::bit_cast<uint32_t>(min(a, b)), std::bit_cast<uint32_t>(b));
        EXPECT_EQ(std::bit_cast<uint32_t>(max(a, b)), std::bit_cast<uint32_t>(b));
        EXPECT_EQ(std::bit_cast<uint64_t>(min(double(a), double(b))), std::bit_cast<uint64_t>(double(b)));
        continue;
      }
      const float m = min(a, b), M = max(a, b);
      const float rm = std::fmin(a, b), rM = std::fmax(a, b);
      if (std::isnan(rm)) {
        EXPECT_TRUE(std::isnan(m)) << a << " " << b;
      } else {
        EXPECT_EQ(std::bit_cast<uint32_t>(m), std::bit_cast<uint32_t>(rm)) << "min(" << a << ", " << b << ")";
      }
      if (std::isnan(rM)) {
        EXPECT_TRUE(std::isnan(M)) << a << " " << b;
      } else {
        EXPECT_EQ(std::bit_cast<uint32_t>(M), std::bit_cast<uint32_t>(rM)) << "max(" << a << ", " << b << ")";
      }
      const double dm = min(double(a), double(b)), drm = std::fmin(double(a), double(b));
      if (!std::isnan(drm)) {
        EXPECT_EQ(std::bit_cast<uint64_t>(dm), std::bit_cast<uint64_t>(drm));
      }
    }
  }
}

}  // namespace
}  // namespace softvk
