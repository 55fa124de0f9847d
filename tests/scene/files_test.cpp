// Files that are not what a loader expects: a FIFO (which must not block),
// a directory, a device, a file larger than accepted; and writes that fail.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <vector>

#include "softvk/scene/files.hpp"
#include "softvk/scene/image_file.hpp"
#include "softvk/scene/ply.hpp"
#include "softvk/scene/scene_file.hpp"
#include "softvk/scene/texture.hpp"

namespace softvk::scene {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const char* name) {
  const fs::path dir = fs::path(::testing::TempDir()) / "softvk-files-test";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove(p);
  return p;
}

// Every loader gives the same reason for the same kind of path.
void expectEveryLoaderSays(const std::string& path, const std::string& what) {
  std::vector<std::byte> bytes;
  EXPECT_EQ(readFile(path, 1 << 20, bytes), path + ": " + what);
  const PlyResult ply = loadPly(path);
  EXPECT_FALSE(ply.ok);
  EXPECT_EQ(ply.error, path + ": " + what);
  const SceneFileResult scene = loadSceneFile(path);
  EXPECT_FALSE(scene.ok);
  EXPECT_EQ(scene.error, path + ": " + what);
  TextureImage t;
  std::string error;
  EXPECT_FALSE(loadTexture(path, false, t, error));
  EXPECT_EQ(error, path + ": " + what);
}

TEST(Files, AFifoIsRefusedWithoutBlocking) {
  const fs::path fifo = scratch("fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expectEveryLoaderSays(fifo.string(), "is a FIFO, not a regular file");  // a blocking open would hang here
}

TEST(Files, ADirectoryAndADeviceAreRefused) {
  const fs::path dir = scratch("dir");
  fs::create_directories(dir);
  expectEveryLoaderSays(dir.string(), "is a directory, not a regular file");
  expectEveryLoaderSays("/dev/zero", "is a character device, not a regular file");
}

TEST(Files, AMissingFileGivesTheOsReason) {
  expectEveryLoaderSays(scratch("missing.json").string(), "cannot open: No such file or directory");
}

TEST(Files, TheSizeComesFromTheFileBeforeAnyRead) {
  const fs::path big = scratch("sparse");
  {
    std::FILE* f = std::fopen(big.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fclose(f);
  }
  fs::resize_file(big, uint64_t{3} << 30);  // sparse: no disk used
  std::vector<std::byte> bytes;
  EXPECT_EQ(readFile(big.string(), uint64_t{1} << 30, bytes),
            big.string() + ": 3221225472 bytes is larger than the 1073741824 bytes accepted");
  EXPECT_TRUE(bytes.empty());
  TextureImage t;
  std::string error;
  EXPECT_FALSE(loadTexture(big.string(), false, t, error));
  EXPECT_NE(error.find("3221225472 bytes is larger than"), std::string::npos) << error;
  fs::remove(big);
}

TEST(Files, AFullDeviceFailsEveryWriter) {
  ASSERT_TRUE(fs::exists("/dev/full"));
  EXPECT_EQ(writeTextFile("/dev/full", "x"), "/dev/full: write failed after 0 of 1 bytes: No space left on device");
  const std::vector<uint8_t> rgba(4 * 4 * 4, 128);
  std::string error;
  EXPECT_FALSE(writePng("/dev/full", 4, 4, rgba, &error));
  EXPECT_NE(error.find("No space left on device"), std::string::npos) << error;
  const std::vector<float> depth(16, 0.5f);
  EXPECT_FALSE(writePfm("/dev/full", 4, 4, depth, &error));
  EXPECT_NE(error.find("No space left on device"), std::string::npos) << error;
}

// A scene may name any file: an error never quotes a file that is not
// what it should be.
TEST(Files, ErrorsDoNotQuoteAFileOfTheWrongKind) {
  const fs::path p = scratch("secret");
  ASSERT_EQ(writeTextFile(p.string(), "root:$6$secret-hash:19000:0:99999:7:::\n\"secret-string\"\n"), "");
  const PlyResult ply = loadPly(p.string());
  EXPECT_FALSE(ply.ok);
  EXPECT_EQ(ply.error.find("secret", p.string().size()), std::string::npos) << ply.error;
  const SceneFileResult scene = loadSceneFile(p.string());
  EXPECT_FALSE(scene.ok);
  EXPECT_NE(scene.error.find("not valid JSON"), std::string::npos) << scene.error;
  EXPECT_EQ(scene.error.find("root", p.string().size()), std::string::npos) << scene.error;
  TextureImage t;
  std::string error;
  EXPECT_FALSE(loadTexture(p.string(), false, t, error));
  EXPECT_EQ(error.find("secret", p.string().size()), std::string::npos) << error;
}

TEST(Files, WritesAndReadsBackWhatItWrote) {
  const fs::path p = scratch("round-trip.txt");
  ASSERT_EQ(writeTextFile(p.string(), "hello"), "");
  std::string text;
  ASSERT_EQ(readTextFile(p.string(), 100, text), "");
  EXPECT_EQ(text, "hello");
  const std::string failed = writeTextFile((scratch("no-such-dir") / "x").string(), "x");
  EXPECT_NE(failed.find("cannot create: No such file or directory"), std::string::npos) << failed;
}

}  // namespace
}  // namespace softvk::scene
