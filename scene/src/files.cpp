#include "softvk/scene/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

namespace softvk::scene {
namespace {

std::string reason() { return std::strerror(errno); }

const char* kindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

// Opens without blocking (a FIFO without a writer would block forever), then
// checks what was opened: the file itself, not a name that may change.
std::string openRegular(const std::string& path, uint64_t maxBytes, int& fd, uint64_t& size) {
  Fd f(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
  if (f.get() < 0) return path + ": cannot open: " + reason();
  struct stat st{};
  if (::fstat(f.get(), &st) != 0) return path + ": cannot stat: " + reason();
  if (!S_ISREG(st.st_mode)) {
    const std::string kind = kindOf(st.st_mode);
    return path + ": is " + kind + (kind.starts_with("not") ? "" : ", not a regular file");
  }
  size = static_cast<uint64_t>(st.st_size);
  if (size > maxBytes) {
    return path + ": " + std::to_string(size) + " bytes is larger than the " + std::to_string(maxBytes) + " bytes accepted";
  }
  fd = f.release();
  return {};
}

template <class Buffer>
std::string readInto(const std::string& path, uint64_t maxBytes, Buffer& out) {
  int raw = -1;
  uint64_t size = 0;
  if (std::string e = openRegular(path, maxBytes, raw, size); !e.empty()) return e;
  Fd f(raw);
  out.resize(static_cast<size_t>(size));
  auto* p = reinterpret_cast<char*>(out.data());
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::read(f.get(), p + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return path + ": read failed: " + reason();
    if (n == 0) return path + ": read " + std::to_string(done) + " of its " + std::to_string(size) + " bytes (it shrank while being read)";
    done += static_cast<size_t>(n);
  }
  return {};
}

}  // namespace

std::string readFile(const std::string& path, uint64_t maxBytes, std::vector<std::byte>& out) {
  return readInto(path, maxBytes, out);
}

std::string readTextFile(const std::string& path, uint64_t maxBytes, std::string& out) {
  return readInto(path, maxBytes, out);
}

std::string mebibytes(uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", double(bytes) / double(1u << 20));
  return text;
}

std::string writeFile(const std::string& path, std::span<const std::byte> bytes) {
  Fd f(::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOCTTY, 0666));
  if (f.get() < 0) return path + ": cannot create: " + reason();
  const auto* p = reinterpret_cast<const char*>(bytes.data());
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(f.get(), p + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n == 0) errno = EIO;
    if (n <= 0) return path + ": write failed after " + std::to_string(done) + " of " + std::to_string(bytes.size()) + " bytes: " + reason();
    done += static_cast<size_t>(n);
  }
  if (::close(f.release()) != 0) return path + ": write failed (on close): " + reason();
  return {};
}

std::string writeTextFile(const std::string& path, std::string_view text) {
  return writeFile(path, std::as_bytes(std::span(text.data(), text.size())));
}

}  // namespace softvk::scene
