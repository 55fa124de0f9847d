// The lane math's scalar building blocks.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <type_traits>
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

// Lanes are vector types with their own min/max/abs/sqrt/fma/select and
// compares; each lane must be bit for bit what the scalar function gives
// (float quads, 8 floats and double quads), on special values and random
// ones.
template <class E, int N>
void expectLanesMatchScalars() {
  using L = Lanes<E, N>;
  const E nan = std::numeric_limits<E>::quiet_NaN(), inf = std::numeric_limits<E>::infinity();
  std::vector<E> values = {E(0), -E(0), E(1), E(-1), E(0.5), E(1e-40), E(-1e-40), inf, -inf, nan, E(3.0e38), E(2), E(0.3)};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  for (int i = 0; i < 64; ++i) values.push_back(E(u(rng)));
  auto same = [](E x, E y) { return (std::isnan(x) && std::isnan(y)) || std::bit_cast<std::conditional_t<sizeof(E) == 8, uint64_t, uint32_t>>(x) == std::bit_cast<std::conditional_t<sizeof(E) == 8, uint64_t, uint32_t>>(y); };
  uint64_t checked = 0;
  for (size_t start = 0; start < values.size(); ++start) {
    L a, b, c;
    for (int l = 0; l < N; ++l) {
      a[l] = values[(start + size_t(l)) % values.size()];
      b[l] = values[(start * 7 + size_t(l) * 3 + 1) % values.size()];
      c[l] = values[(start * 5 + size_t(l) * 11 + 2) % values.size()];
    }
    const L mn = min(a, b), mx = max(a, b), ab = abs(a), sq = sqrt(a), f = fma(a, b, c);
    const L sum = a + b, diff = a - b, prod = a * b, quot = a / b, neg = -a;
    const L sel = select(a < b, a, c);
    const LaneMask<N> le = a <= b, ne = a != b, both = (a < b) && (b > c), either = (a < b) || !(b >= c);
    for (int l = 0; l < N; ++l) {
      const E x = a[l], y = b[l], z = c[l];
      ASSERT_TRUE(same(mn[l], min(x, y))) << "min " << x << " " << y;
      ASSERT_TRUE(same(mx[l], max(x, y))) << "max " << x << " " << y;
      ASSERT_TRUE(same(ab[l], std::fabs(x))) << "abs " << x;
      ASSERT_TRUE(same(sq[l], std::sqrt(x))) << "sqrt " << x;
      ASSERT_TRUE(same(f[l], std::fma(x, y, z))) << "fma " << x << " " << y << " " << z;
      ASSERT_TRUE(same(sum[l], x + y) && same(diff[l], x - y) && same(prod[l], x * y) && same(quot[l], x / y) && same(neg[l], -x));
      ASSERT_TRUE(same(sel[l], x < y ? x : z));
      ASSERT_EQ(le[l], x <= y);
      ASSERT_EQ(ne[l], x != y);
      ASSERT_EQ(both[l], x < y && y > z);
      ASSERT_EQ(either[l], x < y || !(y >= z));
      ++checked;
    }
  }
  EXPECT_EQ(checked, values.size() * N);
}

TEST(Math, FloatQuadLanesMatchTheScalarFunctions) { expectLanesMatchScalars<float, 4>(); }
TEST(Math, EightFloatLanesMatchTheScalarFunctions) { expectLanesMatchScalars<float, 8>(); }
TEST(Math, DoubleQuadLanesMatchTheScalarFunctions) { expectLanesMatchScalars<double, 4>(); }

// powWhere skips pow on the lanes the mask drops: it must equal
// select(m, pow(b, e), 0) on every lane, NaN, zeros and negatives included.
TEST(Math, PowWhereEqualsSelectOfPow) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> bases = {0.0f, -0.0f, 0.5f, 1.0f, 2.0f, -1.5f, nan, 1e-30f, 0.999f};
  const std::vector<float> exponents = {0.0f, 1.0f, 20.0f, 0.5f, 128.0f, nan};
  int checked = 0;
  for (size_t i = 0; i < bases.size(); ++i) {
    for (float e : exponents) {
      Quad b, ex(e);
      for (int l = 0; l < 4; ++l) b[l] = bases[(i + size_t(l)) % bases.size()];
      const LaneMask<4> m = b > Quad(0.0f) || b != b;
      const Quad got = powWhere(m, b, ex), want = select(m, pow(b, ex), Quad(0.0f));
      for (int l = 0; l < 4; ++l) {
        ASSERT_EQ(std::bit_cast<uint32_t>(got[l]), std::bit_cast<uint32_t>(want[l])) << b[l] << "^" << e;
        ASSERT_EQ(std::bit_cast<uint32_t>(powWhere(m[l], float(b[l]), e)), std::bit_cast<uint32_t>(want[l]));
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, int(bases.size() * exponents.size() * 4));
}

// A lane written through operator[] changes that lane only.
TEST(Math, LaneAssignmentWritesOneLane) {
  Quad q(1.0f);
  q[2] = 5.0f;
  q[1] += 2.0f;
  EXPECT_EQ(q[0], 1.0f);
  EXPECT_EQ(q[1], 3.0f);
  EXPECT_EQ(q[2], 5.0f);
  EXPECT_EQ(q[3], 1.0f);
  LaneMask<4> m;
  m.set(3, true);
  EXPECT_TRUE(m[3]);
  EXPECT_FALSE(m[0]);
}

}  // namespace
}  // namespace softvk
