// Format conversions: UNORM rounding, exact sRGB, half floats, depth.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <random>

#include <cctype>
#include <string>
#include <vulkan/vulkan_format_traits.hpp>
#include <vulkan/vulkan_to_string.hpp>

#include "softvk/pipeline/format.hpp"

namespace softvk {
namespace {

TEST(Format, UnormRoundsToNearestEvenAndClamps) {
  for (uint32_t c = 0; c < 256; ++c) EXPECT_EQ(floatToUnorm(unormToFloat(c, 8), 8), c);
  EXPECT_EQ(floatToUnorm(0.5f, 8), 128u);  // 127.5 -> 128 (even)
  EXPECT_EQ(floatToUnorm(1.5f / 255.0f, 8), 2u);
  EXPECT_EQ(floatToUnorm(-1.0f, 8), 0u);
  EXPECT_EQ(floatToUnorm(7.0f, 8), 255u);
  EXPECT_EQ(floatToUnorm(std::nanf(""), 8), 0u);
  EXPECT_EQ(floatToUnorm(INFINITY, 8), 255u);
  EXPECT_EQ(floatToUnorm(-INFINITY, 8), 0u);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 100000; ++i) {
    const float f = u(rng);
    const double exact = static_cast<double>(f) * 255.0;
    const uint32_t got = floatToUnorm(f, 8);
    EXPECT_LE(std::fabs(static_cast<double>(got) - exact), 0.5) << f;
  }
}

double srgbEncode(double x) { return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055; }
double srgbDecode(double s) { return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4); }

TEST(Format, SrgbEncodeIsExactlyRounded) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 200000; ++i) {
    const float x = i < 65536 ? static_cast<float>(i) / 65535.0f : u(rng);
    const double exact = srgbEncode(x) * 255.0;
    const int got = linearToSrgb8(x);
    // The nearest integer (exact ties are measure-zero and not met here).
    EXPECT_LE(std::fabs(got - exact), 0.5 + 1e-9) << x;
  }
  EXPECT_EQ(linearToSrgb8(0.0f), 0);
  EXPECT_EQ(linearToSrgb8(1.0f), 255);
  EXPECT_EQ(linearToSrgb8(-3.0f), 0);
  EXPECT_EQ(linearToSrgb8(std::nanf("")), 0);
  EXPECT_EQ(linearToSrgb8(5.0f), 255);
}

TEST(Format, SrgbDecodeRoundTripsEveryCode) {
  for (int c = 0; c < 256; ++c) {
    const float lin = srgb8ToLinear(static_cast<uint8_t>(c));
    EXPECT_NEAR(lin, srgbDecode(c / 255.0), 1e-7);
    EXPECT_EQ(linearToSrgb8(lin), c);
  }
}

TEST(Format, HalfFloatRoundTripsAndRoundsToNearestEven) {
  for (uint32_t h = 0; h < 65536; ++h) {
    const float f = halfToFloat(static_cast<uint16_t>(h));
    if (std::isnan(f)) {
      EXPECT_TRUE(std::isnan(halfToFloat(floatToHalf(f))));
      continue;
    }
    EXPECT_EQ(floatToHalf(f), h) << h;
  }
  // Halfway between 1.0 and the next half (1 + 2^-10): ties to even (1.0).
  EXPECT_EQ(floatToHalf(1.0f + 1.0f / 2048), 0x3c00);
  EXPECT_EQ(floatToHalf(1.0f + 3.0f / 2048), 0x3c02);
  EXPECT_EQ(floatToHalf(65520.0f), 0x7c00);  // rounds to infinity
  EXPECT_EQ(floatToHalf(65519.0f), 0x7bff);
  EXPECT_EQ(floatToHalf(1e-8f), 0x0000);
  EXPECT_EQ(floatToHalf(-0.0f), 0x8000);
  // Random floats: the result is one of the two neighbours, the nearer one.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-70000.0f, 70000.0f);
  for (int i = 0; i < 100000; ++i) {
    const float f = u(rng);
    const float g = halfToFloat(floatToHalf(f));
    if (std::fabs(f) >= 65520.0f) {
      EXPECT_TRUE(std::isinf(g));
      continue;
    }
    const float ulp = std::fabs(f) < 6.1035e-5f ? 5.96e-8f : std::exp2(std::floor(std::log2(std::fabs(f))) - 10);
    EXPECT_LE(std::fabs(g - f), 0.5f * ulp * 1.0001f) << f;
  }
}

TEST(Format, DepthQuantizationIsExact) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 100000; ++i) {
    const float z = u(rng);
    std::byte t[4]{};
    storeDepth(VK_FORMAT_D16_UNORM, t, z);
    EXPECT_EQ(loadDepth(VK_FORMAT_D16_UNORM, t), unormToFloat(static_cast<uint32_t>(std::nearbyint(double(z) * 65535.0)), 16));
    storeDepth(VK_FORMAT_D24_UNORM_S8_UINT, t, z);
    EXPECT_EQ(loadDepth(VK_FORMAT_D24_UNORM_S8_UINT, t),
              unormToFloat(static_cast<uint32_t>(std::nearbyint(double(z) * 16777215.0)), 24));
  }
  // D24S8: depth and stencil live side by side without disturbing each other.
  std::byte t[4]{};
  storeStencil(VK_FORMAT_D24_UNORM_S8_UINT, t, 0xa5);
  storeDepth(VK_FORMAT_D24_UNORM_S8_UINT, t, 1.0f);
  EXPECT_EQ(loadStencil(VK_FORMAT_D24_UNORM_S8_UINT, t), 0xa5);
  EXPECT_EQ(loadDepth(VK_FORMAT_D24_UNORM_S8_UINT, t), 1.0f);
}

TEST(Format, ColorRoundTripsPerFormat) {
  const Vec4<float> c{0.25f, 0.5f, 0.75f, 1.0f};
  for (VkFormat f : {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_B8G8R8A8_SRGB,
                     VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R16G16B16A16_SFLOAT}) {
    std::byte t[16]{};
    storeColor(f, t, c);
    const Vec4<float> back = loadColor(f, t);
    const float tol = formatInfo(f).componentBits == 8 ? 0.5f / 255 + 1e-6f + (formatInfo(f).numeric == NumericType::Srgb ? 0.01f : 0.0f) : 1e-6f;
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(back[k], c[k], tol) << formatName(f) << " component " << k;
  }
  std::byte t[4]{};
  storeColor(VK_FORMAT_B8G8R8A8_UNORM, t, {1.0f, 0.0f, 0.0f, 1.0f});
  EXPECT_EQ(std::to_integer<int>(t[2]), 255);  // red is the third byte
  EXPECT_EQ(std::to_integer<int>(t[0]), 0);
  storeColor(VK_FORMAT_R32_SFLOAT, t, {0.125f, 9.0f, 9.0f, 9.0f});
  EXPECT_EQ(loadColor(VK_FORMAT_R32_SFLOAT, t).x, 0.125f);
  EXPECT_EQ(loadColor(VK_FORMAT_R32_SFLOAT, t).w, 1.0f);
}

TEST(Format, VertexAttributesFillMissingComponents) {
  float xy[2] = {3.0f, 4.0f};
  const Vec4<float> a = loadAttribute(VK_FORMAT_R32G32_SFLOAT, reinterpret_cast<const std::byte*>(xy));
  EXPECT_EQ(a.x, 3.0f);
  EXPECT_EQ(a.z, 0.0f);
  EXPECT_EQ(a.w, 1.0f);
  uint32_t u = 123456;
  EXPECT_EQ(loadAttribute(VK_FORMAT_R32_UINT, reinterpret_cast<const std::byte*>(&u)).x, 123456.0f);
  uint8_t rgba[4] = {0, 51, 255, 128};
  const Vec4<float> c = loadAttribute(VK_FORMAT_R8G8B8A8_UNORM, reinterpret_cast<const std::byte*>(rgba));
  EXPECT_FLOAT_EQ(c.y, 0.2f);
  EXPECT_EQ(c.z, 1.0f);
}

// softvk's format table agrees with Vulkan-Headers' format traits: the
// name, the texel size, the component count and bits, the numeric type.
TEST(FormatTable, AgreesWithVulkanHeaders) {
  auto folded = [](std::string_view s) {
    std::string out;
    for (char c : s) {
      if (c != '_') out += char(std::tolower(static_cast<unsigned char>(c)));
    }
    return out;
  };
  const char* numeric[] = {"UNORM", "SRGB", "SFLOAT", "UINT"};
  ASSERT_GE(supportedFormats().size(), 10u);
  for (const FormatInfo& f : supportedFormats()) {
    const auto vf = static_cast<vk::Format>(f.format);
    EXPECT_EQ(folded(f.name), folded(vk::to_string(vf))) << f.name;
    EXPECT_EQ(f.texelBytes, vk::blockSize(vf)) << f.name;
    const uint8_t components = vk::componentCount(vf);
    EXPECT_EQ(f.components, components) << f.name;
    EXPECT_EQ(f.componentBits, vk::componentBits(vf, 0)) << f.name;
    EXPECT_STREQ(numeric[int(f.numeric)], vk::componentNumericFormat(vf, 0)) << f.name;
    EXPECT_EQ(f.hasDepth, std::string(vk::componentName(vf, 0)) == "D") << f.name;
    EXPECT_EQ(f.hasStencil, std::string(vk::componentName(vf, components - 1)) == "S") << f.name;
    EXPECT_EQ(f.bgra, std::string(vk::componentName(vf, 0)) == "B") << f.name;
  }
}

}  // namespace
}  // namespace softvk
