// Texture files that lie: HDR run lengths that never advance, files cut
// short of what their headers claim, and the legal top-down BMP.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <stb_image.h>

#include "softvk/scene/files.hpp"
#include "softvk/scene/texture.hpp"

namespace softvk::scene {
namespace {

namespace fs = std::filesystem;

std::vector<std::byte> bytesOf(const std::string& s) {
  std::vector<std::byte> b(s.size());
  std::memcpy(b.data(), s.data(), s.size());
  return b;
}

std::vector<std::byte> shared(const char* name) {
  std::vector<std::byte> b;
  const std::string e = readFile((fs::path(SOFTVK_SHARED_DATA) / "textures" / name).string(), 1 << 24, b);
  EXPECT_EQ(e, "");
  return b;
}

std::string decodeError(const std::vector<std::byte>& file) {
  TextureImage t;
  std::string error;
  return decodeTexture(file, "t", false, t, error) ? std::string() : error;
}

// Random RGBE texels, flat or in stb's run-length form (runs and literals).
std::string hdrFile(int w, int h, bool rle, uint32_t seed) {
  std::mt19937 rng(seed);
  std::string f = "#?RADIANCE\n# made by the test\nFORMAT=32-bit_rle_rgbe\n\n-Y " + std::to_string(h) + " +X " + std::to_string(w) + "\n";
  for (int y = 0; y < h; ++y) {
    std::vector<uint8_t> row(size_t(w) * 4);
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 4; ++c) row[size_t(x) * 4 + c] = uint8_t(c == 3 ? 120 + rng() % 16 : (x / 5) * 40 + rng() % 3);
    }
    if (!rle) {
      f.append(reinterpret_cast<const char*>(row.data()), row.size());
      continue;
    }
    f += {2, 2, char(w >> 8), char(w & 255)};
    for (int c = 0; c < 4; ++c) {
      for (int x = 0; x < w;) {
        const int n = std::min(w - x, 1 + int(rng() % 5));
        if (rng() % 2) {  // a run of the first value
          f += char(128 + n);
          f += char(row[size_t(x) * 4 + c]);
          for (int k = 0; k < n; ++k) row[size_t(x + k) * 4 + c] = row[size_t(x) * 4 + c];
        } else {
          f += char(n);
          for (int k = 0; k < n; ++k) f += char(row[size_t(x + k) * 4 + c]);
        }
        x += n;
      }
    }
  }
  return f;
}

TEST(ImageChecks, HdrDecodesAsStbDoes) {
  for (bool rle : {false, true}) {
    for (int w : {5, 8, 37}) {  // under 8 wide, stb reads every file flat
      SCOPED_TRACE((rle ? "run-length, width " : "flat, width ") + std::to_string(w));
      const std::vector<std::byte> file = bytesOf(hdrFile(w, 6, rle, uint32_t(w)));
      TextureImage t;
      std::string error;
      ASSERT_TRUE(decodeTexture(file, "t.hdr", false, t, error)) << error;
      int sw = 0, sh = 0, n = 0;
      float* ref = stbi_loadf_from_memory(reinterpret_cast<const stbi_uc*>(file.data()), int(file.size()), &sw, &sh, &n, 4);
      ASSERT_NE(ref, nullptr) << stbi_failure_reason();
      ASSERT_EQ(t.width, uint32_t(sw));
      ASSERT_EQ(t.height, uint32_t(sh));
      EXPECT_EQ(std::memcmp(t.levels[0].data(), ref, size_t(sw) * sh * 16), 0);
      stbi_image_free(ref);
    }
  }
}

TEST(ImageChecks, HdrRunsThatNeverAdvanceAreAnError) {
  // A run-length count of 0: stb's decoder loops on it forever.
  const std::string zeroRun("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 8\n\x02\x02\x00\x08\x00", 50);
  EXPECT_NE(decodeError(bytesOf(zeroRun)).find("a run of 0 does not fit the scanline"), std::string::npos) << decodeError(bytesOf(zeroRun));
  const std::string good = hdrFile(37, 6, true, 1);
  for (size_t cut : {good.size() - 1, good.size() / 2}) {
    const std::string e = decodeError(bytesOf(good.substr(0, cut)));
    EXPECT_NE(e.find("truncated"), std::string::npos) << cut << ": " << e;
  }
  EXPECT_NE(decodeError(bytesOf(good.substr(0, 30))), "");  // inside the header
  const std::string flat = hdrFile(5, 6, false, 1);
  EXPECT_NE(decodeError(bytesOf(flat.substr(0, flat.size() - 3))).find("truncated: a scanline needs 20 bytes, 17 are left"),
            std::string::npos);
  std::string tooLong = good;
  tooLong[tooLong.find("+X 37\n") + 10] = char(128 + 100);  // the first run longer than the row
  EXPECT_NE(decodeError(bytesOf(tooLong)).find("does not fit the scanline"), std::string::npos) << decodeError(bytesOf(tooLong));
}

TEST(ImageChecks, FilesShorterThanTheirHeadersAreRejected) {
  for (const char* name : {"mitsuba/tga_uncompressed.tga", "mitsuba/tga_compressed.tga", "assimp/holygrail.tga",
                           "mitsuba/flower.bmp", "assimp/faerie2.bmp", "mitsuba/gradient.jpg"}) {
    SCOPED_TRACE(name);
    std::vector<std::byte> file = shared(name);
    ASSERT_EQ(decodeError(file), "");
    for (size_t keep : {size_t(100), file.size() / 2}) {  // stb decoded both as garbage, with zeros past the end
      std::vector<std::byte> cut(file.begin(), file.begin() + std::ptrdiff_t(keep));
      const std::string e = decodeError(cut);
      if (keep == 100 && e.find("cannot read as an image") != std::string::npos) continue;  // stb refuses that one itself
      const bool jpeg = std::string(name).ends_with(".jpg");
      EXPECT_NE(e.find(jpeg ? "JPEG: Premature end of JPEG file" : "truncated"), std::string::npos) << keep << " bytes: " << e;
    }
  }
  // A BMP header patched to claim 8192x8192 over its own pixels.
  std::vector<std::byte> bmp = shared("mitsuba/flower.bmp");
  const uint32_t big = 8192;
  std::memcpy(&bmp[18], &big, 4);
  std::memcpy(&bmp[22], &big, 4);
  EXPECT_NE(decodeError(bmp).find("truncated: the header needs"), std::string::npos) << decodeError(bmp);
}

TEST(ImageChecks, TopDownBmpLoadsFlipped) {
  std::vector<std::byte> up = shared("mitsuba/flower.bmp");
  int32_t h = 0;
  std::memcpy(&h, &up[22], 4);
  ASSERT_GT(h, 1);
  // The same pixels stored top row first, as a negative height says.
  int32_t w = 0;
  std::memcpy(&w, &up[18], 4);
  uint32_t offset = 0, bits = 0;
  std::memcpy(&offset, &up[10], 4);
  std::memcpy(&bits, &up[28], 2);
  const size_t stride = (size_t(w) * bits + 31) / 32 * 4;
  std::vector<std::byte> down = up;
  for (int32_t y = 0; y < h; ++y) {
    std::memcpy(&down[offset + size_t(y) * stride], &up[offset + size_t(h - 1 - y) * stride], stride);
  }
  const int32_t negative = -h;
  std::memcpy(&down[22], &negative, 4);
  TextureImage a, b;
  std::string error;
  ASSERT_TRUE(decodeTexture(up, "up.bmp", false, a, error)) << error;
  ASSERT_TRUE(decodeTexture(down, "down.bmp", false, b, error)) << error;
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_TRUE(a.levels[0] == b.levels[0]);
}

TEST(ImageChecks, FormatsOutsideTheDocumentedFiveAreRejected) {
  EXPECT_NE(decodeError(bytesOf("GIF89a\x01\x00\x01\x00\x00\x00\x00;")).find("not a PNG, JPEG, TGA, BMP or HDR file"), std::string::npos);
  EXPECT_NE(decodeError(bytesOf("P6\n1 1\n255\nabc")).find("not a PNG, JPEG, TGA, BMP or HDR file"), std::string::npos);
}

}  // namespace
}  // namespace softvk::scene
