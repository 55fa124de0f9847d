// Reading and writing whole files with every failure reported: only regular
// files are read (a FIFO, a directory or a device is an error, and opening
// never blocks), the size comes from the file before anything is allocated,
// and every write and the close are checked.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace softvk::scene {

// The largest files the loaders read.
inline constexpr uint64_t kMaxSceneFileBytes = uint64_t{64} << 20;
inline constexpr uint64_t kMaxPlyFileBytes = uint64_t{4} << 30;
inline constexpr uint64_t kMaxTextureFileBytes = uint64_t{1} << 30;

// Reads the regular file at `path`, of at most `maxBytes` bytes, into `out`.
// Returns an empty string, or "PATH: what is wrong" (with the OS's reason).
std::string readFile(const std::string& path, uint64_t maxBytes, std::vector<std::byte>& out);
std::string readTextFile(const std::string& path, uint64_t maxBytes, std::string& out);

// "12.5": bytes in MiB with one decimal, for messages about limits.
std::string mebibytes(uint64_t bytes);

// Creates or truncates `path` and writes `bytes` to it. Returns an empty
// string, or "PATH: what failed" (with the OS's reason: a full disk too).
std::string writeFile(const std::string& path, std::span<const std::byte> bytes);
std::string writeTextFile(const std::string& path, std::string_view text);

}  // namespace softvk::scene
