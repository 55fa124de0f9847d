// Texture sampling: address modes, filters, mip selection, compare.
#include <gtest/gtest.h>

#include <cmath>

#include <initializer_list>
#include <limits>

#include <bit>

#include <random>
#include <vector>

#include "softvk/pipeline/draw.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/pipeline/sampler.hpp"

namespace softvk {
namespace {

// A 4x4 R32G32B32A32 texture whose red channel is the texel index x + 4y,
// with a 2x2 and a 1x1 mip level of constant value 100 and 200.
struct Texture {
  std::vector<float> l0, l1, l2;
  TextureView view;
  Texture() {
    for (int i = 0; i < 16; ++i) l0.insert(l0.end(), {float(i), 0, 0, 1});
    for (int i = 0; i < 4; ++i) l1.insert(l1.end(), {100, 0, 0, 1});
    l2 = {200, 0, 0, 1};
    view.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    view.levelCount = 3;
    view.layerCount = 1;
    view.levels[0] = {reinterpret_cast<const std::byte*>(l0.data()), 4, 4, 64, 256};
    view.levels[1] = {reinterpret_cast<const std::byte*>(l1.data()), 2, 2, 32, 64};
    view.levels[2] = {reinterpret_cast<const std::byte*>(l2.data()), 1, 1, 16, 16};
  }
};

float red(const Texture& t, const SamplerState& s, float u, float v, float lod = -10.0f) {
  return sampleLod(t.view, s, u, v, 0.0f, lod).x;
}

// An RGBA8 view of random texels: level l is widths[l] x heights[l], rows
// packed.
struct RandomRgba8 {
  std::vector<std::vector<uint8_t>> bytes;
  TextureView view;
  RandomRgba8(VkFormat format, std::initializer_list<uint32_t> widths, std::initializer_list<uint32_t> heights, std::mt19937& rng) {
    std::uniform_int_distribution<int> byte(0, 255);
    view.format = format;
    view.levelCount = static_cast<uint32_t>(widths.size());
    view.layerCount = 1;
    for (uint32_t l = 0; l < view.levelCount; ++l) {
      const uint32_t w = widths.begin()[l], h = heights.begin()[l];
      bytes.emplace_back(size_t(w) * h * 4);
      for (uint8_t& b : bytes.back()) b = uint8_t(byte(rng));
      view.levels[l] = {reinterpret_cast<const std::byte*>(bytes.back().data()), w, h, w * 4u, size_t(w) * h * 4};
    }
  }
};

TEST(Sampler, NearestWithEveryAddressMode) {
  Texture t;
  SamplerState s;
  EXPECT_EQ(red(t, s, 0.1f, 0.1f), 0.0f);
  EXPECT_EQ(red(t, s, 0.9f, 0.6f), 3.0f + 8.0f);
  s.addressModeU = s.addressModeV = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  EXPECT_EQ(red(t, s, 1.1f, 0.1f), 0.0f);    // wraps to x = 0
  EXPECT_EQ(red(t, s, -0.1f, 0.1f), 3.0f);   // x = -1 -> 3
  s.addressModeU = VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
  EXPECT_EQ(red(t, s, -0.1f, 0.1f), 0.0f);   // x = -1 mirrors to 0
  EXPECT_EQ(red(t, s, 1.1f, 0.1f), 3.0f);    // x = 4 mirrors to 3
  EXPECT_EQ(red(t, s, 1.6f, 0.1f), 1.0f);    // x = 6 mirrors to 1
  s.addressModeU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  EXPECT_EQ(red(t, s, 7.0f, 0.1f), 3.0f);
  EXPECT_EQ(red(t, s, -7.0f, 0.1f), 0.0f);
  s.addressModeU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER;
  s.borderColor = VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE;
  EXPECT_EQ(red(t, s, 1.1f, 0.1f), 1.0f);
  EXPECT_EQ(sampleLod(t.view, s, -0.2f, 0.1f, 0, -10).w, 1.0f);
}

TEST(Sampler, LinearFilterWeightsTexelCentres) {
  Texture t;
  SamplerState s;
  s.magFilter = s.minFilter = VK_FILTER_LINEAR;
  s.addressModeU = s.addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  // Exactly at texel (1,1)'s centre: that texel.
  EXPECT_FLOAT_EQ(red(t, s, 1.5f / 4, 1.5f / 4), 5.0f);
  // Halfway between (1,1) and (2,1): the mean.
  EXPECT_FLOAT_EQ(red(t, s, 2.0f / 4, 1.5f / 4), 5.5f);
  // A quarter of the way from (1,1) towards (1,2) and (2,1).
  EXPECT_FLOAT_EQ(red(t, s, 1.75f / 4, 1.75f / 4), 5.0f + 0.25f + 1.0f);
}

TEST(Sampler, MipSelection) {
  Texture t;
  SamplerState s;
  s.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  EXPECT_EQ(red(t, s, 0.1f, 0.1f, 0.0f), 0.0f);
  EXPECT_EQ(red(t, s, 0.1f, 0.1f, 0.49f), 0.0f);
  EXPECT_EQ(red(t, s, 0.1f, 0.1f, 0.51f), 100.0f);
  EXPECT_EQ(red(t, s, 0.1f, 0.1f, 1.6f), 200.0f);
  EXPECT_EQ(red(t, s, 0.1f, 0.1f, 9.0f), 200.0f);  // clamped to the last level
  s.mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
  EXPECT_FLOAT_EQ(red(t, s, 0.1f, 0.1f, 1.25f), 100.0f * 0.75f + 200.0f * 0.25f);
  s.maxLod = 1.0f;
  EXPECT_EQ(red(t, s, 0.1f, 0.1f, 5.0f), 100.0f);
  s.minLod = s.maxLod = 0.0f;
  EXPECT_EQ(red(t, s, 0.1f, 0.1f, 5.0f), 0.0f);
  s.minLod = 0.0f;
  s.maxLod = VK_LOD_CLAMP_NONE;
  s.mipLodBias = 1.0f;
  EXPECT_EQ(red(t, s, 0.1f, 0.1f, 0.0f), 100.0f);
}

TEST(Sampler, QuadLodFromDerivatives) {
  Texture t;
  // One texel per pixel on a 4-texel-wide texture: ρ = 1, λ = 0.
  Quad s{}, v{};
  s[0] = 0.0f, s[1] = 0.25f, s[2] = 0.0f, s[3] = 0.25f;
  v[0] = 0.0f, v[1] = 0.0f, v[2] = 0.25f, v[3] = 0.25f;
  EXPECT_FLOAT_EQ(quadLod(t.view, s, v), 0.0f);
  // Two texels per pixel in x: λ = 1.
  s[1] = s[3] = 0.5f;
  EXPECT_FLOAT_EQ(quadLod(t.view, s, v), 1.0f);
  // Constant coordinates: magnification (-inf), then sampling picks level 0.
  Quad c(0.3f);
  EXPECT_LT(quadLod(t.view, c, c), -100.0f);
}

// LodPrecision::FastLog2: exact at powers of two, linear in between, never
// more than 0.0861 (in log2) below the exact value; λ is half of it.
TEST(Sampler, FastLog2IsPiecewiseLinearAndExactAtPowersOfTwo) {
  for (int e = -20; e <= 20; ++e) EXPECT_EQ(fastLog2(std::ldexp(1.0f, e)), float(e)) << e;
  EXPECT_EQ(fastLog2(3.0f), 1.5f);  // 2^1 · 1.5 -> 1 + 0.5
  EXPECT_EQ(fastLog2(std::ldexp(1.0f, -140)), -140.0f);  // subnormals
  EXPECT_EQ(fastLog2(std::ldexp(1.5f, -140)), -139.5f);
  EXPECT_EQ(fastLog2(std::numeric_limits<float>::denorm_min()), -149.0f);
  EXPECT_EQ(fastLog2(std::numeric_limits<float>::max()), 128.0f);  // 127 + (1 - 2^-23), rounded
  float worst = 0, prev = -1e9f;
  for (float x = 0.01f; x < 1000.0f; x *= 1.001f) {
    const float f = fastLog2(x), d = std::log2(x) - f;
    EXPECT_GE(d, -1e-5f) << x;  // never above the exact value
    worst = std::max(worst, d);
    EXPECT_GE(f, prev) << x;    // monotone
    prev = f;
  }
  EXPECT_NEAR(worst, 0.0861f, 1e-3f);
  Texture t;
  Quad s{}, v{};
  s[1] = s[3] = 0.75f;  // 3 texels per pixel in x: ρ² = 9
  v[2] = v[3] = 0.25f;
  EXPECT_FLOAT_EQ(quadLod(t.view, s, v, LodPrecision::FastLog2), 0.5f * fastLog2(9.0f));
  EXPECT_FLOAT_EQ(quadLod(t.view, s, v, LodPrecision::Exact), 0.5f * std::log2(9.0f));
}

// The quad entry point (one level choice per quad) against sampleLod on each
// lane: bit-identical for every filter, mip mode, address mode and format,
// coordinates in and out of [0,1], λ over magnification and minification,
// on float, 8-bit UNORM and sRGB textures with odd sizes (wrap by division).
TEST(Sampler, QuadSamplingEqualsLaneSampling) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> coord(-1.5f, 2.5f), lod(-2.0f, 4.0f);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::vector<uint8_t>> bytes;
  const uint32_t sizes[4] = {7, 3, 1, 1};
  for (uint32_t w : sizes) {
    bytes.emplace_back(size_t(w) * w * 4);
    for (uint8_t& b : bytes.back()) b = uint8_t(byte(rng));
  }
  Texture f;
  for (VkFormat format : {VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_R8G8B8A8_SRGB}) {
    TextureView view = f.view;
    if (format != VK_FORMAT_R32G32B32A32_SFLOAT) {
      view.format = format;
      view.levelCount = 3;
      for (uint32_t l = 0; l < 3; ++l) {
        view.levels[l] = {reinterpret_cast<const std::byte*>(bytes[l].data()), sizes[l], sizes[l], sizes[l] * 4u, size_t(sizes[l]) * sizes[l] * 4};
      }
    }
    for (VkFilter filter : {VK_FILTER_NEAREST, VK_FILTER_LINEAR}) {
      for (VkSamplerMipmapMode mip : {VK_SAMPLER_MIPMAP_MODE_NEAREST, VK_SAMPLER_MIPMAP_MODE_LINEAR}) {
        for (VkSamplerAddressMode address : {VK_SAMPLER_ADDRESS_MODE_REPEAT, VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT,
                                             VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER}) {
          SamplerState smp;
          smp.magFilter = smp.minFilter = filter;
          smp.mipmapMode = mip;
          smp.addressModeU = smp.addressModeV = address;
          smp.borderColor = VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE;
          for (int trial = 0; trial < 50; ++trial) {
            Quad s, t;
            for (int l = 0; l < 4; ++l) {
              s[l] = coord(rng);
              t[l] = coord(rng);
            }
            const float lambda = lod(rng);
            const Vec4<Quad> q = sampleQuadLod(view, smp, s, t, lambda);
            for (int l = 0; l < 4; ++l) {
              const Vec4<float> one = sampleLod(view, smp, s[l], t[l], 0.0f, lambda);
              for (int c = 0; c < 4; ++c) ASSERT_EQ(q[c][l], one[c]) << "format " << format << " filter " << filter << " lane " << l;
            }
          }
        }
      }
    }
  }
}

// The vectorized path (8-bit RGBA, bilinear, REPEAT, power-of-two levels)
// against the per-lane path, bit for bit, on non-square levels, every mip
// mode, and coordinates that include negative, huge, infinite and NaN values.
// Address modes per axis and border colours the vectorized tests run.
struct AddressCase {
  VkSamplerAddressMode u, v;
  VkBorderColor border;
};
constexpr AddressCase kAddressCases[] = {
    {VK_SAMPLER_ADDRESS_MODE_REPEAT, VK_SAMPLER_ADDRESS_MODE_REPEAT, VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK},
    {VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK},
    {VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER, VK_SAMPLER_ADDRESS_MODE_REPEAT, VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE},
    {VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER, VK_BORDER_COLOR_INT_OPAQUE_BLACK},
    {VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER, VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT, VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK},
};

// samplePairLod, and sampleQuadLod on quad `h` of the pair, against
// sampleLod on each lane, bit for bit; a NaN against any NaN (which NaN
// input of a sum survives follows the compiler's operand order, which
// differs between optimization levels, and Vulkan leaves it open).
::testing::AssertionResult pairAndQuadEqualLanes(const TextureView& view, const SamplerState& smp, const QuadPair& s, const QuadPair& t,
                                                 float lambda0, float lambda1, int h) {
  auto differ = [](float a, float b) { return std::bit_cast<uint32_t>(a) != std::bit_cast<uint32_t>(b) && !(std::isnan(a) && std::isnan(b)); };
  const Vec4<QuadPair> pair = samplePairLod(view, smp, s, t, lambda0, lambda1);
  const Vec4<Quad> quad = sampleQuadLod(view, smp, quadOf(s, h), quadOf(t, h), h == 0 ? lambda0 : lambda1);
  for (int l = 0; l < 8; ++l) {
    const Vec4<float> one = sampleLod(view, smp, s[l], t[l], 0.0f, l < 4 ? lambda0 : lambda1);
    for (int c = 0; c < 4; ++c) {
      if (differ(pair[c][l], one[c])) {
        return ::testing::AssertionFailure() << "pair lane " << l << " channel " << c << ": " << pair[c][l] << " against " << one[c] << " (s "
                                             << s[l] << ", t " << t[l] << ")";
      }
      if (l / 4 == h && differ(quad[c][l % 4], one[c])) {
        return ::testing::AssertionFailure() << "quad lane " << l % 4 << " channel " << c << ": " << quad[c][l % 4] << " against " << one[c];
      }
    }
  }
  return ::testing::AssertionSuccess();
}

SamplerState samplerFor(VkFilter filter, VkSamplerMipmapMode mip, const AddressCase& a) {
  SamplerState smp;
  smp.magFilter = smp.minFilter = filter;
  smp.mipmapMode = mip;
  smp.addressModeU = a.u;
  smp.addressModeV = a.v;
  smp.borderColor = a.border;
  return smp;
}

TEST(Sampler, QuadFastPathEqualsLaneSampling) {
  std::mt19937 rng(29);
  std::uniform_real_distribution<float> coord(-3.0f, 4.0f), lod(-2.0f, 6.0f);
  std::uniform_int_distribution<int> byte(0, 255), pick(0, 19);
  const uint32_t widths[5] = {16, 8, 4, 2, 1}, heights[5] = {4, 2, 1, 1, 1};
  std::vector<std::vector<uint8_t>> bytes;
  for (int l = 0; l < 5; ++l) {
    bytes.emplace_back(size_t(widths[l]) * heights[l] * 4);
    for (uint8_t& b : bytes.back()) b = uint8_t(byte(rng));
  }
  auto special = [&](float x) {
    switch (pick(rng)) {
      case 0: return std::numeric_limits<float>::quiet_NaN();
      case 1: return std::numeric_limits<float>::infinity();
      case 2: return -std::numeric_limits<float>::infinity();
      case 3: return 3e9f;
      case 4: return -7e8f;
      case 5: return -0.0f;
      default: return x;
    }
  };
  for (const bool withDecodedCopy : {false, true}) {
  for (VkFormat format : {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_R8G8B8A8_SRGB}) {
    TextureView view;
    view.format = format;
    view.levelCount = 5;
    view.layerCount = 1;
    for (uint32_t l = 0; l < 5; ++l) {
      view.levels[l] = {reinterpret_cast<const std::byte*>(bytes[l].data()), widths[l], heights[l], widths[l] * 4u,
                        size_t(widths[l]) * heights[l] * 4};
    }
    DecodedTexels copy;
    if (withDecodedCopy) {
      ASSERT_TRUE(DecodedTexels::applies(view));
      copy.decode(view);
      for (uint32_t l = 0; l < 5; ++l) ASSERT_NE(view.levels[l].decoded, nullptr);
    }
    for (const AddressCase& address : kAddressCases) {
    for (VkFilter filter : {VK_FILTER_NEAREST, VK_FILTER_LINEAR}) {
      for (VkSamplerMipmapMode mip : {VK_SAMPLER_MIPMAP_MODE_NEAREST, VK_SAMPLER_MIPMAP_MODE_LINEAR}) {
        const SamplerState smp = samplerFor(filter, mip, address);
        for (int trial = 0; trial < 1000; ++trial) {
          Quad s, t;
          for (int l = 0; l < 4; ++l) {
            s[l] = special(coord(rng));
            t[l] = special(coord(rng));
          }
          const float lambda = lod(rng);
          const Vec4<Quad> q = sampleQuadLod(view, smp, s, t, lambda);
          for (int l = 0; l < 4; ++l) {
            const Vec4<float> one = sampleLod(view, smp, s[l], t[l], 0.0f, lambda);
            for (int c = 0; c < 4; ++c) {
              ASSERT_EQ(std::bit_cast<uint32_t>(q[c][l]), std::bit_cast<uint32_t>(one[c]))
                  << "decoded copy " << withDecodedCopy << " format " << format << " filter " << filter << " mip " << mip << " s " << s[l]
                  << " t " << t[l] << " lambda " << lambda;
            }
          }
          // A pair: this quad beside one with its lanes reversed, whose λ is
          // the same, in the same level, in another level, or integral.
          Quad rs, rt;
          for (int l = 0; l < 4; ++l) {
            rs[l] = s[3 - l];
            rt[l] = t[3 - l];
          }
          const float lambdas[4] = {lambda, lambda + 0.25f, lambda + 1.5f, std::floor(lambda)};
          const float lambda1 = lambdas[trial % 4];
          const Vec4<QuadPair> pair = samplePairLod(view, smp, pairOf(s, rs), pairOf(t, rt), lambda, lambda1);
          const Vec4<Quad> other = sampleQuadLod(view, smp, rs, rt, lambda1);
          for (int l = 0; l < 8; ++l) {
            for (int c = 0; c < 4; ++c) {
              const float want = l < 4 ? q[c][l] : other[c][l - 4];
              ASSERT_EQ(std::bit_cast<uint32_t>(pair[c][l]), std::bit_cast<uint32_t>(want))
                  << "pair lane " << l << " format " << format << " filter " << filter  << " mip " << mip << " address " << address.u << " "
                  << address.v << " lambdas " << lambda << " " << lambda1;
            }
          }
        }
      }
    }
    }
  }
  }
}

// Every sampleable colour format through its decoded copy (random bytes:
// float formats hold NaNs, infinities and subnormals too), rows padded,
// every address mode and filter, pairs and quads against lane sampling.
TEST(Sampler, DecodedCopyOfEveryColourFormatEqualsLaneSampling) {
  std::mt19937 rng(47);
  std::uniform_real_distribution<float> coord(-1.5f, 2.5f), lod(-1.0f, 3.0f);
  std::uniform_int_distribution<int> byte(0, 255);
  const uint32_t widths[4] = {8, 4, 2, 1}, heights[4] = {4, 2, 1, 1};
  for (const VkFormat format : {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_B8G8R8A8_SRGB,
                                VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32_SFLOAT}) {
    const uint32_t texelBytes = formatInfo(format).texelBytes;
    std::vector<std::vector<uint8_t>> bytes;
    TextureView view;
    view.format = format;
    view.levelCount = 4;
    view.layerCount = 1;
    for (uint32_t l = 0; l < 4; ++l) {
      const size_t pitch = size_t{widths[l]} * texelBytes + 8;  // padded rows
      bytes.emplace_back(pitch * heights[l]);
      for (uint8_t& b : bytes.back()) b = uint8_t(byte(rng));
      view.levels[l] = {reinterpret_cast<const std::byte*>(bytes.back().data()), widths[l], heights[l], pitch, pitch * heights[l]};
    }
    ASSERT_TRUE(DecodedTexels::applies(view)) << format;
    DecodedTexels copy;
    copy.decode(view);
    for (const AddressCase& address : kAddressCases) {
      for (VkFilter filter : {VK_FILTER_NEAREST, VK_FILTER_LINEAR}) {
        const SamplerState smp = samplerFor(filter, VK_SAMPLER_MIPMAP_MODE_LINEAR, address);
        for (int trial = 0; trial < 200; ++trial) {
          QuadPair s, t;
          for (int l = 0; l < 8; ++l) {
            s[l] = coord(rng);
            t[l] = coord(rng);
          }
          const float lambda0 = lod(rng), lambda1 = trial % 2 ? lambda0 : lod(rng);
          ASSERT_TRUE(pairAndQuadEqualLanes(view, smp, s, t, lambda0, lambda1, 1))
              << "format " << format << " filter " << filter << " address " << address.u << " " << address.v;
        }
      }
    }
  }
}

// Footprints at and across the level's edges, where the vectorized path
// switches between one 256-bit load per row of adjacent texels and a load
// per texel (a footprint that wraps, clamps to one column or takes a border
// texel): every address mode, the decoded copy, pairs against lane sampling.
TEST(Sampler, FootprintsAtTheEdgesEqualLaneSampling) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<float> near(-1.5f, 1.5f), spread(-0.6f, 0.6f);
  RandomRgba8 texture(VK_FORMAT_R8G8B8A8_UNORM, {16, 8, 4}, {4, 2, 1}, rng);
  TextureView& view = texture.view;
  DecodedTexels copy;
  copy.decode(view);
  ASSERT_NE(view.levels[0].decoded, nullptr);
  int inside = 0;  // pairs whose eight footprints lie inside level 0
  for (const AddressCase& address : kAddressCases) {
    const SamplerState smp = samplerFor(VK_FILTER_LINEAR, VK_SAMPLER_MIPMAP_MODE_NEAREST, address);
    for (int trial = 0; trial < 2000; ++trial) {
      // A corner of level 0 in texels (left or right edge, inside rows or
      // at the top or bottom), lanes within about a texel of it.
      const float cu = (trial % 2 ? 16.0f : 0.0f) + near(rng), cv = (trial % 3 == 0 ? 0.0f : 2.0f) + 0.5f * near(rng);
      QuadPair s, t;
      for (int l = 0; l < 8; ++l) {
        s[l] = (cu + spread(rng)) / 16.0f;
        t[l] = (cv + spread(rng)) / 4.0f;
      }
      bool in = true;
      for (int l = 0; l < 8; ++l) in = in && s[l] * 16.0f >= 0.5f && s[l] * 16.0f < 15.5f && t[l] * 4.0f >= 0.5f && t[l] * 4.0f < 3.5f;
      inside += in;
      const Vec4<QuadPair> pair = samplePairLod(view, smp, s, t, -1.0f, -1.0f);
      for (int l = 0; l < 8; ++l) {
        const Vec4<float> one = sampleLod(view, smp, s[l], t[l], 0.0f, -1.0f);
        for (int c = 0; c < 4; ++c) {
          ASSERT_EQ(std::bit_cast<uint32_t>(pair[c][l]), std::bit_cast<uint32_t>(one[c]))
              << "lane " << l << " address " << address.u << " " << address.v << " s " << s[l] << " t " << t[l];
        }
      }
    }
  }
  EXPECT_GT(inside, 100);  // the adjacent-texel loads ran, not only the per-texel ones
}

// REPEAT and MIRRORED_REPEAT on a level 49 texels wide, whose multiples of
// 49 and 98 are where the vectorized remainder's quotient in double comes
// out one low: every multiple from -200 to 200 repeats away, against lane
// sampling.
TEST(Sampler, RepeatRemaindersAtExactMultiplesEqualLaneSampling) {
  std::mt19937 rng(43);
  RandomRgba8 texture(VK_FORMAT_R8G8B8A8_UNORM, {49}, {3}, rng);
  for (const bool withDecodedCopy : {false, true}) {
    DecodedTexels copy;
    if (withDecodedCopy) copy.decode(texture.view);
    for (const VkSamplerAddressMode mode : {VK_SAMPLER_ADDRESS_MODE_REPEAT, VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT}) {
      for (const VkFilter filter : {VK_FILTER_NEAREST, VK_FILTER_LINEAR}) {
        const SamplerState smp = samplerFor(filter, VK_SAMPLER_MIPMAP_MODE_NEAREST, {mode, mode, VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK});
        for (int k = -200; k < 200; k += 8) {
          QuadPair s, t;
          for (int l = 0; l < 8; ++l) {  // texel 49·(k + l), its centre (NEAREST) or its left edge (LINEAR's x0)
            s[l] = (49.0f * float(k + l) + (filter == VK_FILTER_NEAREST ? 0.5f : 1.0f)) / 49.0f;
            t[l] = 0.5f;
          }
          const Vec4<QuadPair> pair = samplePairLod(texture.view, smp, s, t, -1.0f, -1.0f);
          for (int l = 0; l < 8; ++l) {
            const Vec4<float> one = sampleLod(texture.view, smp, s[l], t[l], 0.0f, -1.0f);
            for (int c = 0; c < 4; ++c) {
              ASSERT_EQ(std::bit_cast<uint32_t>(pair[c][l]), std::bit_cast<uint32_t>(one[c]))
                  << "lane " << l << " mode " << mode << " filter " << filter << " texel " << 49 * (k + l) << " decoded " << withDecodedCopy;
            }
          }
        }
      }
    }
  }
}

// Levels of any size (5x3, 2x1, 1x1) under every address mode, the
// repeating ones by remainders that are not masks, gathered from the RGBA8
// texels and loaded from the decoded copy: quads and pairs against lane
// sampling, bit for bit. Coordinates far out (thousands of repeats) check
// the remainder's quotient.
TEST(Sampler, NonPowerOfTwoLevelsEqualLaneSampling) {
  std::mt19937 rng(37);
  std::uniform_real_distribution<float> coord(-1.5f, 2.5f), lod(-1.0f, 3.0f);
  RandomRgba8 texture(VK_FORMAT_R8G8B8A8_SRGB, {5, 2, 1}, {3, 1, 1}, rng);
  TextureView& view = texture.view;
  ASSERT_TRUE(DecodedTexels::applies(view));
  DecodedTexels copy;
  for (const bool withDecodedCopy : {false, true}) {
  if (withDecodedCopy) copy.decode(view);
  for (const AddressCase& address : kAddressCases) {
    for (VkFilter filter : {VK_FILTER_NEAREST, VK_FILTER_LINEAR}) {
      const SamplerState smp = samplerFor(filter, VK_SAMPLER_MIPMAP_MODE_LINEAR, address);
      for (int trial = 0; trial < 500; ++trial) {
        QuadPair s, t;
        const float far = trial % 4 == 3 ? 3001.0f : 0.0f;  // thousands of repeats to the left
        for (int l = 0; l < 8; ++l) {
          s[l] = coord(rng) - far;
          t[l] = coord(rng) + far;
        }
        if (trial % 8 == 5) {  // past the coordinate clamp (±2^30 texels), and NaN
          s[1] = 3e9f;
          t[2] = -7e8f;
          s[6] = std::numeric_limits<float>::quiet_NaN();
        }
        const float lambda0 = lod(rng), lambda1 = trial % 2 ? lambda0 : lod(rng);
        ASSERT_TRUE(pairAndQuadEqualLanes(view, smp, s, t, lambda0, lambda1, 0))
            << "filter " << filter << " address " << address.u << " " << address.v << " decoded " << withDecodedCopy;
      }
    }
  }
  }
}

// planSampling's decisions: the level masks follow the view, the address
// modes and the level sizes; λ = 0's choice is chooseLevels' (minLod above
// 0 moves it); an empty view plans zeros.
TEST(Sampler, PlanFollowsTheViewAndTheSampler) {
  std::mt19937 rng(5);
  RandomRgba8 pow2(VK_FORMAT_R8G8B8A8_UNORM, {8, 4, 2, 1}, {8, 4, 2, 1}, rng);
  RandomRgba8 odd(VK_FORMAT_R8G8B8A8_UNORM, {6, 3, 1}, {6, 3, 1}, rng);
  SamplerState smp;
  smp.magFilter = smp.minFilter = VK_FILTER_LINEAR;
  smp.mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
  SamplePlan p = planSampling(pow2.view, smp);
  EXPECT_TRUE(p.ready);
  EXPECT_FALSE(p.empty);
  EXPECT_TRUE(p.noRaise);
  EXPECT_EQ(p.atZero.filter, VK_FILTER_LINEAR);
  EXPECT_EQ(p.atZero.hi, 0u);
  EXPECT_EQ(p.atZero.delta, 0.0f);
#if !defined(__AVX2__)
  EXPECT_EQ(p.repeatLevels, 0u);  // without AVX2 no level takes the vectorized path
  EXPECT_EQ(p.fastLevels, 0u);
#else
  EXPECT_EQ(p.repeatLevels, 0xfu);
  EXPECT_EQ(p.fastLevels, 0xfu);
  EXPECT_EQ(planSampling(odd.view, smp).repeatLevels, 0x4u);  // only the 1x1 level: 6 and 3 are no powers of two
  TextureView depth = pow2.view;
  depth.depth = true;
  EXPECT_EQ(planSampling(depth, smp).fastLevels, 0u);
  TextureView other = pow2.view;
  other.format = VK_FORMAT_R16G16B16A16_UNORM;  // no decoded copy: the per-lane path
  EXPECT_EQ(planSampling(other, smp).fastLevels, 0u);
#endif
  smp.addressModeU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  EXPECT_EQ(planSampling(pow2.view, smp).repeatLevels, 0u);
  smp.minLod = 1.5f;
  smp.mipLodBias = 0.5f;
  p = planSampling(pow2.view, smp);
  EXPECT_FALSE(p.noRaise);
  EXPECT_EQ(p.atZero.hi, 1u);  // λ = 0 + 0.5, clamped to minLod 1.5: levels 1 and 2, half each
  EXPECT_EQ(p.atZero.lo, 2u);
  EXPECT_EQ(p.atZero.delta, 0.5f);
  TextureView empty;
  EXPECT_TRUE(planSampling(empty, smp).empty);
  const Vec4<QuadPair> zero = samplePairImplicit(empty, smp, planSampling(empty, smp), QuadPair(0.5f), QuadPair(0.5f), 0.0f);
  for (int c = 0; c < 4; ++c) EXPECT_EQ(zero[c][0], 0.0f);
}

// samplePairImplicit (each quad's λ from quadLod, plus the bias, computed
// inside the sampler; magnifying quads skip the logarithm when no bias can
// raise λ) against samplePairLod given those λ, bit for bit: both LOD
// precisions, fragment and sampler biases below, at and above zero, LOD
// clamps, derivatives from far below to far above one texel per pixel, on
// an 8-bit sRGB texture with and without its decoded copy; given a plan
// made once per sampler, and planning for itself.
TEST(Sampler, PairImplicitLodEqualsQuadLodSampling) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> coord(-2.0f, 3.0f), logStep(-14.0f, 1.0f);
  std::uniform_int_distribution<int> byte(0, 255), pick(0, 5);
  RandomRgba8 texture(VK_FORMAT_R8G8B8A8_SRGB, {8, 4, 2, 1}, {8, 4, 2, 1}, rng);
  TextureView& view = texture.view;
  const float biases[6] = {-1.5f, -0.0f, 0.0f, 0.25f, 2.0f, -std::numeric_limits<float>::infinity()};
  DecodedTexels copy;
  int skipped = 0;  // quads with λ ≤ 0, the side of λ = 0 where the magnification shortcut can apply
  for (const bool withDecodedCopy : {false, true}) {
    if (withDecodedCopy) copy.decode(view);
    for (const LodPrecision precision : {LodPrecision::Exact, LodPrecision::FastLog2}) {
      for (int trial = 0; trial < 3000; ++trial) {
        SamplerState smp;
        smp.magFilter = trial % 3 == 0 ? VK_FILTER_NEAREST : VK_FILTER_LINEAR;
        smp.minFilter = VK_FILTER_LINEAR;
        smp.mipmapMode = trial % 2 ? VK_SAMPLER_MIPMAP_MODE_LINEAR : VK_SAMPLER_MIPMAP_MODE_NEAREST;
        smp.lodPrecision = precision;
        smp.mipLodBias = biases[pick(rng)];
        if (std::isinf(smp.mipLodBias)) smp.mipLodBias = 0.0f;
        if (trial % 5 == 1) smp.minLod = 0.5f;
        if (trial % 7 == 2) smp.minLod = -3.0f, smp.maxLod = -1.0f;
        const float bias = biases[pick(rng)];
        QuadPair s, t;
        for (int h = 0; h < 2; ++h) {
          // A quad: a corner and steps of 2^logStep texture widths per pixel.
          const float s0 = coord(rng), t0 = coord(rng);
          const float dx = std::exp2(logStep(rng)), dy = std::exp2(logStep(rng)) * (trial % 4 == 0 ? 0.0f : 1.0f);
          const float lane[4][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
          for (int l = 0; l < 4; ++l) {
            s[4 * h + l] = s0 + dx * lane[l][0] + 0.3f * dy * lane[l][1];
            t[4 * h + l] = t0 + dy * lane[l][1] + 0.2f * dx * lane[l][0];
          }
        }
        const float lambda0 = quadLod(view, quadOf(s, 0), quadOf(t, 0), precision) + bias;
        const float lambda1 = quadLod(view, quadOf(s, 1), quadOf(t, 1), precision) + bias;
        skipped += (lambda0 <= 0.0f) + (lambda1 <= 0.0f);
        const Vec4<QuadPair> want = samplePairLod(view, smp, s, t, lambda0, lambda1);
        const Vec4<QuadPair> got = samplePairImplicit(view, smp, s, t, bias);
        // One plan for the sampler serves every pair (as a draw's binding
        // does): this one and the same quads swapped.
        const SamplePlan plan = planSampling(view, smp);
        const Vec4<QuadPair> gotPlanned = samplePairImplicit(view, smp, plan, s, t, bias);
        const QuadPair swappedS = pairOf(quadOf(s, 1), quadOf(s, 0)), swappedT = pairOf(quadOf(t, 1), quadOf(t, 0));
        const Vec4<QuadPair> wantSwapped = samplePairLod(view, smp, swappedS, swappedT, lambda1, lambda0);
        const Vec4<QuadPair> gotSwapped = samplePairImplicit(view, smp, plan, swappedS, swappedT, bias);
        for (int l = 0; l < 8; ++l) {
          for (int c = 0; c < 4; ++c) {
            ASSERT_EQ(std::bit_cast<uint32_t>(gotPlanned[c][l]), std::bit_cast<uint32_t>(want[c][l])) << "planned, lane " << l;
            ASSERT_EQ(std::bit_cast<uint32_t>(gotSwapped[c][l]), std::bit_cast<uint32_t>(wantSwapped[c][l])) << "planned, swapped, lane " << l;
            ASSERT_EQ(std::bit_cast<uint32_t>(got[c][l]), std::bit_cast<uint32_t>(want[c][l]))
                << "lane " << l << " decoded " << withDecodedCopy << " precision " << int(precision) << " bias " << bias << " sampler bias "
                << smp.mipLodBias << " minLod " << smp.minLod << " lambdas " << lambda0 << " " << lambda1;
          }
        }
      }
    }
  }
  EXPECT_GT(skipped, 3000);  // both sides of λ = 0 were exercised
  EXPECT_LT(skipped, 21000);
  // The samplers the vectorized path (and so the decoded copy) serves.
  SamplerState smp;
  smp.minFilter = VK_FILTER_LINEAR;
  EXPECT_TRUE(DecodedTexels::servesSampler(smp));
  smp.addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER;
  EXPECT_TRUE(DecodedTexels::servesSampler(smp));
  smp = {};
  EXPECT_TRUE(DecodedTexels::servesSampler(smp));  // NEAREST both ways
  smp.compareEnable = true;
  EXPECT_FALSE(DecodedTexels::servesSampler(smp));  // depth compare: depth views only
}

// samplePairsImplicit (and its x86-64-v4 build, where the CPU has it)
// against samplePairImplicit pair by pair, bit for bit. The batches are
// made to reach each of its paths: four pairs magnified close together on
// a REPEAT texture (interleaved, one level), minified ones whose quads
// share their levels (interleaved, two levels and each quad's own mip
// weight), footprints that wrap at the last column, quads on different
// levels, other address modes and filters, fragment biases, NaN
// coordinates, batches of fewer pairs; with and without the decoded copy,
// on power-of-two and other sizes.
TEST(Sampler, PairBatchEqualsPairByPair) {
  std::mt19937 rng(37);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f), jitter(-0.02f, 0.02f);
  std::uniform_int_distribution<int> pick(0, 9);
  const bool wide = cpuHasX86_64V4();
  int batches = 0;
  for (const uint32_t size : {64u, 48u}) {
    std::vector<uint32_t> widths, heights;
    for (uint32_t w = size; w >= 1; w /= 2) widths.push_back(w), heights.push_back(std::max(1u, w / 2));
    TextureView view;
    view.format = VK_FORMAT_R8G8B8A8_SRGB;
    view.layerCount = 1;
    view.levelCount = static_cast<uint32_t>(widths.size());
    std::vector<std::vector<uint8_t>> bytes;
    std::uniform_int_distribution<int> byte(0, 255);
    for (uint32_t l = 0; l < view.levelCount; ++l) {
      bytes.emplace_back(size_t(widths[l]) * heights[l] * 4);
      for (uint8_t& b : bytes.back()) b = uint8_t(byte(rng));
      view.levels[l] = {reinterpret_cast<const std::byte*>(bytes.back().data()), widths[l], heights[l], widths[l] * 4u,
                        size_t(widths[l]) * heights[l] * 4};
    }
    DecodedTexels copy;
    for (const bool withDecodedCopy : {false, true}) {
      if (withDecodedCopy) copy.decode(view);
      for (int trial = 0; trial < 4000; ++trial) {
        SamplerState smp;
        smp.magFilter = trial % 11 == 0 ? VK_FILTER_NEAREST : VK_FILTER_LINEAR;
        smp.minFilter = trial % 13 == 0 ? VK_FILTER_NEAREST : VK_FILTER_LINEAR;
        smp.mipmapMode = trial % 3 == 0 ? VK_SAMPLER_MIPMAP_MODE_NEAREST : VK_SAMPLER_MIPMAP_MODE_LINEAR;
        if (trial % 7 == 0) smp.addressModeU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
        if (trial % 17 == 0) smp.addressModeV = VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
        if (trial % 19 == 0) smp.mipLodBias = 0.75f;
        if (trial % 23 == 0) smp.lodPrecision = LodPrecision::FastLog2;
        const float bias = trial % 29 == 0 ? -0.5f : (trial % 31 == 0 ? 1.25f : 0.0f);
        const SamplePlan plan = planSampling(view, smp);
        // Texels per pixel: a quarter (magnified), 1.5 to 6 (minified, one or
        // two levels), or a different scale for each pair.
        const int kind = pick(rng);
        const float base = kind < 5 ? 0.25f : (kind < 8 ? 1.5f + 4.5f * unit(rng) : 0.0f);
        float s0 = unit(rng), t0 = unit(rng);
        if (kind == 4) s0 = 1.0f - 0.3f / float(size);  // the last column: footprints wrap
        const uint32_t count = trial % 5 == 0 ? 1 + static_cast<uint32_t>(pick(rng)) % kMaxPairsPerBatch : kMaxPairsPerBatch;
        QuadPair s[kMaxPairsPerBatch], t[kMaxPairsPerBatch];
        for (uint32_t k = 0; k < count; ++k) {
          const float step = (base > 0.0f ? base : 0.1f + 5.0f * unit(rng)) / float(size);
          for (int l = 0; l < 8; ++l) {
            // Pair k four pixels right of pair k - 1, its quads side by side.
            const float x = float((l & 1) + 2 * (l >> 2) + 4 * static_cast<int>(k)), y = float((l >> 1) & 1);
            s[k][l] = s0 + step * x + (kind == 9 ? jitter(rng) : 0.0f);
            t[k][l] = t0 + step * 1.1f * y;
          }
          if (trial % 37 == 0 && k == 1) s[k][3] = std::numeric_limits<float>::quiet_NaN();
        }
        Vec4<QuadPair> got[kMaxPairsPerBatch], gotWide[kMaxPairsPerBatch];
        samplePairsImplicit(view, smp, plan, s, t, bias, count, got);
#if SOFTVK_SAMPLER_AVX512
        if (wide) samplePairsImplicitAvx512(view, smp, plan, s, t, bias, count, gotWide);
#endif
        for (uint32_t k = 0; k < count; ++k) {
          const Vec4<QuadPair> want = samplePairImplicit(view, smp, plan, s[k], t[k], bias);
          for (int l = 0; l < 8; ++l) {
            for (int c = 0; c < 4; ++c) {
              const uint32_t bits = std::bit_cast<uint32_t>(float(want[c][l]));
              ASSERT_EQ(std::bit_cast<uint32_t>(float(got[k][c][l])), bits)
                  << "size " << size << " decoded " << withDecodedCopy << " trial " << trial << " pair " << k << " lane " << l;
              if (wide) {
                ASSERT_EQ(std::bit_cast<uint32_t>(float(gotWide[k][c][l])), bits) << "x86-64-v4, trial " << trial;
              }
            }
          }
        }
        ++batches;
      }
    }
  }
  EXPECT_EQ(batches, 16000);
}

// Which views get a decoded copy, and that decoding a view it does not
// apply to leaves no pointer behind.
TEST(Sampler, DecodedTexelsApplyToColourFormatsOnly) {
  std::vector<uint8_t> bytes(64 * 4, 7);
  TextureView view;
  view.format = VK_FORMAT_R8G8B8A8_SRGB;
  view.levelCount = 1;
  view.layerCount = 1;
  view.levels[0] = {reinterpret_cast<const std::byte*>(bytes.data()), 8, 8, 32, 256};
  EXPECT_TRUE(DecodedTexels::applies(view));
  DecodedTexels copy;
  copy.decode(view);
  ASSERT_NE(view.levels[0].decoded, nullptr);
  EXPECT_EQ(view.levels[0].decoded[0], srgb8DecodeTable()[7]);
  EXPECT_EQ(view.levels[0].decoded[3], unormToFloat(7, 8));
  // The level's lanes come with the copy.
  ASSERT_NE(view.levels[0].lanes, nullptr);
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(view.levels[0].lanes->width[k], 8.0f);
    EXPECT_EQ(view.levels[0].lanes->height[k], 8.0f);
    EXPECT_EQ(view.levels[0].lanes->maskU[k], 7);
    EXPECT_EQ(view.levels[0].lanes->maskV[k], 7);
    EXPECT_EQ(view.levels[0].lanes->pitch[k], 32);  // floats: 8 texels of 4
    EXPECT_EQ(view.levels[0].lanes->lastColumn[k], 28);
  }
  TextureView other = view;
  other.format = VK_FORMAT_R8G8B8A8_SNORM;  // not a format softvk samples
  EXPECT_FALSE(DecodedTexels::applies(other));
  other.format = VK_FORMAT_R32_UINT;  // integer
  EXPECT_FALSE(DecodedTexels::applies(other));
  other.format = VK_FORMAT_D32_SFLOAT;
  EXPECT_FALSE(DecodedTexels::applies(other));
  for (VkFormat f : {VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32_SFLOAT}) {
    other.format = f;  // the level's bytes are enough for each (64 texels of at most 16 bytes: the sizes below are not read)
    EXPECT_TRUE(DecodedTexels::applies(other)) << f;
  }
  other = view;
  other.levels[0].width = 6;  // not a power of two: served too
  other.levels[0].rowPitch = 24;
  EXPECT_TRUE(DecodedTexels::applies(other));
  other.levels[0].width = 0;
  other.levels[0].rowPitch = 0;
  EXPECT_FALSE(DecodedTexels::applies(other));
  other = view;
  other.levels[0].width = (1u << 20) + 1;  // wider than the vectorized wrap takes (one row: few texels)
  other.levels[0].height = 1;
  other.levels[0].rowPitch = size_t{other.levels[0].width} * 4;
  EXPECT_FALSE(DecodedTexels::applies(other));
  other = view;
  other.levels[0].rowPitch = 64;  // padded rows: the copy is packed
  EXPECT_TRUE(DecodedTexels::applies(other));
  other = view;
  other.depth = true;
  EXPECT_FALSE(DecodedTexels::applies(other));
  other = view;
  other.levels[0].width = other.levels[0].height = 4096;  // 2^24 texels
  other.levels[0].rowPitch = 4096 * 4;
  EXPECT_FALSE(DecodedTexels::applies(other));
  other = view;
  other.format = VK_FORMAT_R8G8B8A8_SNORM;
  copy.decode(other);
  EXPECT_EQ(other.levels[0].decoded, nullptr);
  EXPECT_EQ(other.levels[0].lanes, nullptr);
}

// Each level of a mip chain gets its own lanes, odd sizes included.
TEST(Sampler, DecodedTexelsGiveEveryLevelItsLanes) {
  std::vector<uint8_t> level0(6 * 5 * 4, 1), level1(3 * 2 * 4, 2);
  TextureView view;
  view.format = VK_FORMAT_R8G8B8A8_UNORM;
  view.levelCount = 2;
  view.layerCount = 1;
  view.levels[0] = {reinterpret_cast<const std::byte*>(level0.data()), 6, 5, 24, level0.size()};
  view.levels[1] = {reinterpret_cast<const std::byte*>(level1.data()), 3, 2, 12, level1.size()};
  DecodedTexels copy;
  copy.decode(view);
  for (uint32_t l = 0; l < 2; ++l) {
    const TextureLevel& lv = view.levels[l];
    ASSERT_NE(lv.decoded, nullptr);
    ASSERT_NE(lv.lanes, nullptr);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(lv.lanes) % 32, 0u);  // loaded whole, aligned
    for (int k = 0; k < 8; ++k) {
      EXPECT_EQ(lv.lanes->width[k], static_cast<float>(lv.width)) << l;
      EXPECT_EQ(lv.lanes->height[k], static_cast<float>(lv.height)) << l;
      EXPECT_EQ(lv.lanes->maskU[k], static_cast<int32_t>(lv.width) - 1) << l;
      EXPECT_EQ(lv.lanes->maskV[k], static_cast<int32_t>(lv.height) - 1) << l;
      EXPECT_EQ(lv.lanes->pitch[k], static_cast<int32_t>(lv.width) * 4) << l;
      EXPECT_EQ(lv.lanes->lastColumn[k], (static_cast<int32_t>(lv.width) - 1) * 4) << l;
    }
  }
  EXPECT_EQ(view.levels[2].lanes, nullptr);  // beyond the view's levels
}

// The vectorized depth-compare path (D32, CLAMP_TO_EDGE, one level) against
// the per-lane path, bit for bit: every compare op, NEAREST and LINEAR (PCF),
// an odd-sized map, NaN and infinite coordinates and references.
TEST(Sampler, CompareQuadEqualsLaneSampling) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> coord(-0.5f, 1.5f), depth(0.0f, 1.0f);
  std::uniform_int_distribution<int> pick(0, 15);
  const uint32_t w = 13, h = 9;
  std::vector<float> texels(size_t(w) * h);
  for (float& d : texels) d = pick(rng) == 0 ? std::numeric_limits<float>::quiet_NaN() : depth(rng);
  TextureView view;
  view.format = VK_FORMAT_D32_SFLOAT;
  view.depth = true;
  view.levelCount = view.layerCount = 1;
  view.levels[0] = {reinterpret_cast<const std::byte*>(texels.data()), w, h, w * 4u, size_t(w) * h * 4};
  auto special = [&](float x) {
    switch (pick(rng)) {
      case 0: return std::numeric_limits<float>::quiet_NaN();
      case 1: return std::numeric_limits<float>::infinity();
      case 2: return -2e9f;
      default: return x;
    }
  };
  for (VkSamplerAddressMode address : {VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, VK_SAMPLER_ADDRESS_MODE_REPEAT}) {
    for (VkFilter filter : {VK_FILTER_NEAREST, VK_FILTER_LINEAR}) {
      for (int op = 0; op <= VK_COMPARE_OP_ALWAYS; ++op) {
        for (bool enable : {true, false}) {
          SamplerState smp;
          smp.magFilter = smp.minFilter = filter;
          smp.addressModeU = smp.addressModeV = address;
          smp.compareEnable = enable;
          smp.compareOp = static_cast<VkCompareOp>(op);
          for (int trial = 0; trial < 300; ++trial) {
            Quad s, t, dref;
            for (int l = 0; l < 4; ++l) {
              s[l] = special(coord(rng));
              t[l] = special(coord(rng));
              dref[l] = special(depth(rng));
            }
            const Quad q = sampleCompareQuad(view, smp, s, t, dref);
            for (int l = 0; l < 4; ++l) {
              const float one = sampleCompareLod(view, smp, s[l], t[l], dref[l], 0.0f);
              ASSERT_EQ(std::bit_cast<uint32_t>(q[l]), std::bit_cast<uint32_t>(one))
                  << "op " << op << " filter " << filter << " s " << s[l] << " t " << t[l] << " dref " << dref[l];
            }
            // Both quads of a pair at once: this quad and its lanes reversed.
            Quad rs, rt, rd;
            for (int l = 0; l < 4; ++l) {
              rs[l] = s[3 - l];
              rt[l] = t[3 - l];
              rd[l] = dref[3 - l];
            }
            const QuadPair ps = pairOf(s, rs), pt = pairOf(t, rt), pd = pairOf(dref, rd);
            const QuadPair pq = sampleComparePair(view, smp, ps, pt, pd);
            for (int l = 0; l < 8; ++l) {
              const float one = sampleCompareLod(view, smp, ps[l], pt[l], pd[l], 0.0f);
              ASSERT_EQ(std::bit_cast<uint32_t>(pq[l]), std::bit_cast<uint32_t>(one)) << "pair lane " << l << " op " << op;
            }
          }
        }
      }
    }
  }
}

TEST(Sampler, DepthCompare) {
  std::vector<float> depth = {0.25f, 0.75f, 0.25f, 0.75f};
  TextureView view;
  view.format = VK_FORMAT_D32_SFLOAT;
  view.depth = true;
  view.levelCount = view.layerCount = 1;
  view.levels[0] = {reinterpret_cast<const std::byte*>(depth.data()), 2, 2, 8, 16};
  SamplerState s;
  s.compareEnable = true;
  s.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
  s.addressModeU = s.addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  EXPECT_EQ(sampleCompareLod(view, s, 0.25f, 0.25f, 0.5f, 0), 0.0f);  // 0.5 <= 0.25 fails
  EXPECT_EQ(sampleCompareLod(view, s, 0.75f, 0.25f, 0.5f, 0), 1.0f);
  s.magFilter = s.minFilter = VK_FILTER_LINEAR;  // 2x2 PCF: half the texels pass
  EXPECT_FLOAT_EQ(sampleCompareLod(view, s, 0.5f, 0.5f, 0.5f, 0), 0.5f);
}

}  // namespace
}  // namespace softvk
