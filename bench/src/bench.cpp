#include "softvk/bench/bench.hpp"
#include "softvk/bench/cpus.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "softvk/conformance/compare.hpp"
#include "softvk/conformance/lavapipe.hpp"
#include "lean.hpp"
#include "softvk/conformance/oracle.hpp"
#include "softvk/conformance/report.hpp"
#include "softvk/pipeline/draw.hpp"
#include "softvk/scene/files.hpp"
#include "softvk/scene/plan.hpp"
#include "softvk/scene/scene_file.hpp"

extern char** environ;

namespace softvk::bench {
namespace fs = std::filesystem;
namespace {

// lavapipe allocates and frees its large per-frame buffers (scene bins,
// vertex buffers) with malloc; above glibc's mmap threshold each one is a
// fresh mmap, so every frame page-faults its memory in again, which in this
// VM costs more than the rendering. With mmap off and trimming effectively
// off, freed memory is reused and the frame time is the rendering work.
// Both drivers' processes get the same setting.
constexpr const char* kMallocTunables = "glibc.malloc.mmap_max=0:glibc.malloc.trim_threshold=17179869184";

// ------------------------------------------------------------ image files --
constexpr char kMagic[8] = {'S', 'V', 'K', 'I', 'M', 'G', '0', '1'};

std::string writeImage(const std::string& path, const scene::RenderOutput& o) {
  const uint64_t header[6] = {o.width, o.height, uint64_t(o.format), o.color.size(), o.depth.size(), o.stencil.size()};
  std::vector<std::byte> bytes;
  auto append = [&](const void* p, size_t n) {
    const auto* b = static_cast<const std::byte*>(p);
    bytes.insert(bytes.end(), b, b + n);
  };
  append(kMagic, sizeof kMagic);
  append(header, sizeof header);
  append(o.color.data(), o.color.size());
  append(o.depth.data(), o.depth.size() * sizeof(float));
  append(o.stencil.data(), o.stencil.size());
  return scene::writeFile(path, bytes);
}

bool readImage(const std::string& path, scene::RenderOutput& o, std::string& error) {
  std::ifstream f(path, std::ios::binary);
  char magic[8];
  uint64_t h[6];
  if (!f.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0 || !f.read(reinterpret_cast<char*>(h), sizeof h)) {
    error = path + ": not a bench image";
    return false;
  }
  if (h[0] > 16384 || h[1] > 16384 || h[3] > h[0] * h[1] * 16 || h[4] > h[0] * h[1] || h[5] > h[0] * h[1]) {
    error = path + ": bad header";
    return false;
  }
  o.width = uint32_t(h[0]);
  o.height = uint32_t(h[1]);
  o.format = VkFormat(h[2]);
  o.color.resize(h[3]);
  o.depth.resize(h[4]);
  o.stencil.resize(h[5]);
  f.read(reinterpret_cast<char*>(o.color.data()), std::streamsize(h[3]));
  f.read(reinterpret_cast<char*>(o.depth.data()), std::streamsize(h[4] * sizeof(float)));
  f.read(reinterpret_cast<char*>(o.stencil.data()), std::streamsize(h[5]));
  if (!f) {
    error = path + ": truncated";
    return false;
  }
  o.ok = true;
  return true;
}

// This process's peak resident memory (VmHWM). Not wait4's ru_maxrss: a
// spawned child's ru_maxrss also counts the parent's memory at spawn time.
long peakRssKb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return 0;
}

// ------------------------------------------------------------- statistics --
struct Timing {
  std::vector<double> frameMs;
  double median = 0, min = 0, max = 0;
  long peakRssKb = 0;
  bool ok = false;
  std::string error;
  scene::RenderOutput image;
};

void summarize(Timing& t) {
  if (t.frameMs.empty()) return;
  std::vector<double> v = t.frameMs;
  std::sort(v.begin(), v.end());
  t.min = v.front();
  t.max = v.back();
  t.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// Pools a further round's frames into `into` (the first round's image is kept).
void pool(Timing& into, Timing&& round) {
  if (!into.ok && into.error.empty() && into.frameMs.empty()) {
    into = std::move(round);
    return;
  }
  if (!round.ok) {
    if (into.error.empty()) into.error = round.error.empty() ? "a later round failed" : round.error;
    into.ok = false;
    return;
  }
  into.frameMs.insert(into.frameMs.end(), round.frameMs.begin(), round.frameMs.end());
  into.peakRssKb = std::max(into.peakRssKb, round.peakRssKb);
  summarize(into);
}

// ---------------------------------------------------------------- children --
struct Config {
  std::string driver;
  uint32_t threads;
  LodPrecision lod;
  std::string tag() const {
    return driver + "-t" + std::to_string(threads) + (lod == LodPrecision::FastLog2 ? "-fastlod" : "");
  }
};

Timing runConfig(const Options& o, const std::string& scene, const Config& c, const std::string& stem) {
  Timing t;
  const std::string out = stem + "-" + c.tag();
  std::vector<std::string> args = {o.self, "bench", "--child", c.driver, "--threads", std::to_string(c.threads),
                                   "--warmup", std::to_string(o.warmup), "--frames", std::to_string(o.frames),
                                   "--lod", c.lod == LodPrecision::FastLog2 ? "fast" : "exact", "--out", out, scene};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> envStrings;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, "GLIBC_TUNABLES=", 15) != 0) envStrings.emplace_back(*e);
  }
  if (o.mallocTunables) envStrings.push_back(std::string("GLIBC_TUNABLES=") + kMallocTunables);
  std::vector<char*> envp;
  for (std::string& e : envStrings) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid;
  if (posix_spawn(&pid, o.self.c_str(), nullptr, nullptr, argv.data(), envp.data()) != 0) {
    t.error = "cannot start " + o.self + ": " + std::strerror(errno);
    return t;
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) {
    t.error = std::string("waitpid: ") + std::strerror(errno);
    return t;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::ifstream ef(out + ".error");
    std::string msg((std::istreambuf_iterator<char>(ef)), {});
    t.error = c.tag() + " failed (" + (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status)) : "signal " + std::to_string(WTERMSIG(status))) +
              ")" + (msg.empty() ? "" : ": " + msg);
    return t;
  }
  std::ifstream jf(out + ".json");
  const nlohmann::json j = nlohmann::json::parse(jf, nullptr, false);
  if (j.is_discarded() || !j.contains("frameMs")) {
    t.error = out + ".json: unreadable";
    return t;
  }
  t.frameMs = j["frameMs"].get<std::vector<double>>();
  t.peakRssKb = j.value("peakRssKb", 0L);
  if (!readImage(out + ".bin", t.image, t.error)) return t;
  summarize(t);
  t.ok = !t.frameMs.empty();
  return t;
}

// ----------------------------------------------------------------- machine --
struct Machine {
  std::string cpu;
  double mhz = 0;  // /proc/cpuinfo's: a VM's nominal figure
  double measuredGHz = 0;  // measuredClockGHz(); 0: not measured
  unsigned cores = 0;
  bool avx2 = false, avx512 = false;
  double bandwidthGBs = 0;  // memcpy, bytes read + written per second
  double roundTripNs = 0;   // coreRoundTripNs() at the start of the run
  std::vector<double> cpuMs;  // cpuSpeedMs() at the start of the run
};

// The clock the cores run at: a chain of dependent adds (one cycle each),
// best of 3 runs of 2·10^8. /proc/cpuinfo shows a VM's nominal clock (2096
// MHz on the benchmark machine, which measures 3.6 GHz). 0 off x86.
double measuredClockGHz() {
#if defined(__x86_64__)
  constexpr uint64_t kIterations = 25'000'000;  // 8 adds each
  double best = 1e30;
  for (int r = 0; r < 3; ++r) {
    uint64_t x = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (uint64_t i = 0; i < kIterations; ++i) {
      asm volatile("add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
                   "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0"
                   : "+r"(x));
    }
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return 8.0 * double(kIterations) / best / 1e9;
#else
  return 0;
#endif
}

// A cache line's round trip between the first two CPUs the process may run
// on, in ns: median of 5 runs of 20,000 trips, each side on a thread of its
// own pinned to its CPU (the process's own affinity, which the drivers'
// children inherit, is left alone). 0 with fewer than two CPUs, or when the
// trips take over a second (the two threads then share a CPU). On the
// benchmark machine the two vCPUs are sometimes close (about 110 ns, a
// shared cache) and sometimes far apart (300-400 ns), for minutes at a time;
// the drivers' two-thread figures move with it.
double coreRoundTripNs() {
  int cpus[2];
  if (!firstTwoCpus(cpus)) return 0;
  const auto pin = pinThisThread;  // unpinned, the deadline below still ends the trips
  constexpr uint32_t kTrips = 20000, kRuns = 5;
  alignas(64) std::atomic<uint32_t> turn{0};
  alignas(64) std::atomic<bool> stop{false};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  std::vector<double> ns;
  // Waits for `turn` to become `want`; false once stop is set or past the deadline.
  auto await = [&](uint32_t want) {
    for (uint32_t k = 1; turn.load(std::memory_order_acquire) != want; ++k) {
      if (k % 4096 == 0 && (stop.load(std::memory_order_relaxed) || std::chrono::steady_clock::now() > deadline)) return false;
    }
    return true;
  };
  std::thread partner([&] {
    pin(cpus[1]);
    for (uint32_t expect = 1; expect < 2 * kTrips * kRuns && await(expect); expect += 2) turn.store(expect + 1, std::memory_order_release);
  });
  std::thread leader([&] {
    pin(cpus[0]);
    uint32_t next = 1;
    for (uint32_t r = 0; r < kRuns; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      for (uint32_t k = 0; k < kTrips; ++k, next += 2) {
        turn.store(next, std::memory_order_release);
        if (!await(next + 1)) {
          stop = true;
          return;
        }
      }
      ns.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / kTrips);
    }
  });
  leader.join();
  stop = true;
  partner.join();
  if (ns.size() < kRuns) return 0;
  std::sort(ns.begin(), ns.end());
  return ns[kRuns / 2];
}

// How fast each of the first two CPUs runs arithmetic right now: ms for a
// fixed amount of independent vector multiply-adds (throughput-bound, as
// the drivers' shading is), on a thread pinned to each CPU in turn, median
// of 3 runs of about 2.2 ms. On the benchmark machine one vCPU has run such
// work 1.4 times slower than the other for minutes at a time, which the
// round trip does not show and which slows any two-thread figure; the
// probe runs at the start (Machine::cpuMs) and before and after each scene
// (Row::cpuBefore, cpuAfter). Empty with fewer than two CPUs.
#if defined(__AVX__)
constexpr int kProbeVectorBytes = 32;
#else
constexpr int kProbeVectorBytes = 16;
#endif
std::vector<double> cpuSpeedMs() {
  int cpus[2];
  if (!firstTwoCpus(cpus)) return {};
  std::vector<double> out;
  for (const int cpu : cpus) {
    double ms = 0;
    std::thread t([&] {
      pinThisThread(cpu);
      // One register of the build's widest vectors (16 bytes without AVX).
      typedef float V __attribute__((vector_size(kProbeVectorBytes)));
      const V mul = V{} + 0.999999f, add = V{} + 1e-7f;
      std::vector<double> runs;
      for (int r = 0; r < 3; ++r) {
        // Started afresh in each run: live across the clock calls, GCC kept them on the stack.
        V a0 = V{} + 1, a1 = V{} + 2, a2 = V{} + 3, a3 = V{} + 4, a4 = V{} + 5, a5 = V{} + 6, a6 = V{} + 7, a7 = V{} + 8;
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < 1000000; ++i) {
          a0 = a0 * mul + add, a1 = a1 * mul + add, a2 = a2 * mul + add, a3 = a3 * mul + add;
          a4 = a4 * mul + add, a5 = a5 * mul + add, a6 = a6 * mul + add, a7 = a7 * mul + add;
          asm volatile("" : "+v"(a0), "+v"(a1), "+v"(a2), "+v"(a3), "+v"(a4), "+v"(a5), "+v"(a6), "+v"(a7));  // kept in registers, not folded
        }
        const auto t1 = std::chrono::steady_clock::now();
        asm volatile("" : : "v"(a0), "v"(a1), "v"(a2), "v"(a3), "v"(a4), "v"(a5), "v"(a6), "v"(a7));
        runs.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      }
      std::sort(runs.begin(), runs.end());
      ms = runs[1];
    });
    t.join();
    out.push_back(ms);
  }
  return out;
}

std::string placementNote(double roundTripNs) {
  if (roundTripNs <= 0) return "not measured";
  char b[96];
  std::snprintf(b, sizeof b, "%.0f ns (%s)", roundTripNs, roundTripNs > 200 ? "the CPUs far apart" : "the CPUs close");
  return b;
}

Machine probeMachine() {
  Machine m;
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    auto value = [&] { return line.substr(line.find(':') + 2); };
    if (m.cpu.empty() && line.rfind("model name", 0) == 0) m.cpu = value();
    if (m.mhz == 0 && line.rfind("cpu MHz", 0) == 0) m.mhz = std::atof(value().c_str());
    if (line.rfind("processor", 0) == 0) ++m.cores;
    if (line.rfind("flags", 0) == 0) {
      m.avx2 = line.find(" avx2") != std::string::npos;
      m.avx512 = line.find(" avx512f") != std::string::npos;
    }
  }
  // Memory bandwidth: copy 256 MiB, best of 3 (bytes read + written).
  const size_t n = size_t{256} << 20;
  std::vector<char> a(n, 1), b(n, 2);
  double best = 1e30;
  for (int r = 0; r < 3; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    std::memcpy(b.data(), a.data(), n);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    a[size_t(r)] = b[n - 1 - size_t(r)];
  }
  m.bandwidthGBs = 2.0 * double(n) / best / 1e9;
  m.measuredGHz = measuredClockGHz();
  m.roundTripNs = coreRoundTripNs();
  m.cpuMs = cpuSpeedMs();
  return m;
}

std::string fmt(double v, int precision = 2) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", precision, v);
  return b;
}
std::string sci(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.2g", v);
  return b;
}

// ------------------------------------------------------------------- rows --
struct ErrorPair {
  bool ok = false;
  conformance::ErrorStats stats;
};

struct Row {
  std::string scene;
  uint32_t width = 0, height = 0;
  uint64_t triangles = 0;
  Timing softvk, softvk1, lavapipe, fastLod;
  Timing lavapipeLean;   // the lean calibration pairs (lean.hpp), when the scene has them
  std::string leanNote;  // why it has not, else empty
  conformance::Comparison leanVsTwins;
  bool hasFastLod = false;
  conformance::Comparison vsLavapipe, fastVsLavapipe;
  ErrorPair errSoftvk, errLavapipe, errFastLod;
  std::string referenceNote;
  std::string error;
  std::vector<double> cpuBefore, cpuAfter;  // cpuSpeedMs() before and after the scene's runs
};

// Whether a CPU probe of the row ran more than 15% slower than the fastest
// probe at the start of the run, or than the other CPU in the same probe.
bool cpusUnequal(const Row& r, const Machine& m) {
  if (m.cpuMs.empty()) return false;
  const double base = *std::min_element(m.cpuMs.begin(), m.cpuMs.end());
  for (const std::vector<double>* probe : {&r.cpuBefore, &r.cpuAfter}) {
    if (probe->empty()) continue;
    const auto [lo, hi] = std::minmax_element(probe->begin(), probe->end());
    if (*hi > 1.15 * base || *hi > 1.15 * *lo) return true;
  }
  return false;
}

std::string cpuProbeText(const std::vector<double>& ms) {
  std::string t;
  for (size_t i = 0; i < ms.size(); ++i) t += (i ? " / " : "") + fmt(ms[i]);
  return t.empty() ? "not measured" : t;
}

// A calibration counts only if it draws the scene: the lean pairs' image
// against the twins' (both lavapipe's), or what is wrong with it.
std::string checkLeanImage(Row& r) {
  const conformance::Comparison c = conformance::compareRenders(r.lavapipeLean.image, r.lavapipe.image);
  r.leanVsTwins = c;
  if (c.coverageMismatches * 1000 > c.coveredBoth || c.overOneLsb * 100 > c.coveredBoth || c.maxDifference > 8) {
    return "the lean pairs draw another image than the twins: " + std::to_string(c.coverageMismatches) + " coverage mismatches, " +
           std::to_string(c.overOneLsb) + " of " + std::to_string(c.coveredBoth) + " pixels over 1 LSB apart, max " + fmt(c.maxDifference) +
           " LSB";
  }
  return {};
}

// lavapipe at its best: the faster of the specialized twins and the lean pairs.
double lavapipeBest(const Row& r) {
  const bool lean = r.leanNote.empty() && r.lavapipeLean.ok && r.lavapipeLean.median > 0;
  return lean && r.lavapipeLean.median < r.lavapipe.median ? r.lavapipeLean.median : r.lavapipe.median;
}
double ratio(const Row& r) { return lavapipeBest(r) > 0 ? r.softvk.median / lavapipeBest(r) : 0; }

std::string shortName(const std::string& scene) {
  std::string n = fs::path(scene).stem().string();
  return n.empty() ? scene : n;
}

// Speed (ms per frame) against error (mean absolute error against the
// oracle), log-log, one marker per driver and precision mode.
std::string speedVsErrorSvg(const std::vector<Row>& rows) {
  const double W = 760, H = 460, L = 70, R = 20, T = 30, B = 50;
  double emin = 1e-9, emax = 1e-1, tmin = 0.1, tmax = 10000;
  auto x = [&](double e) { return L + (std::log10(std::clamp(e, emin, emax)) - std::log10(emin)) / (std::log10(emax) - std::log10(emin)) * (W - L - R); };
  auto y = [&](double t) { return H - B - (std::log10(std::clamp(t, tmin, tmax)) - std::log10(tmin)) / (std::log10(tmax) - std::log10(tmin)) * (H - T - B); };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" font-family=\"sans-serif\" font-size=\"11\">"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>"
    << "<text x=\"" << W / 2 << "\" y=\"18\" text-anchor=\"middle\" font-size=\"13\">ms per frame against mean absolute error (vs the oracle)</text>";
  for (int e = -9; e <= -1; ++e) {
    s << "<line x1=\"" << x(std::pow(10, e)) << "\" y1=\"" << T << "\" x2=\"" << x(std::pow(10, e)) << "\" y2=\"" << H - B
      << "\" stroke=\"#eee\"/><text x=\"" << x(std::pow(10, e)) << "\" y=\"" << H - B + 15 << "\" text-anchor=\"middle\">1e" << e << "</text>";
  }
  for (int t = -1; t <= 4; ++t) {
    s << "<line x1=\"" << L << "\" y1=\"" << y(std::pow(10, t)) << "\" x2=\"" << W - R << "\" y2=\"" << y(std::pow(10, t))
      << "\" stroke=\"#eee\"/><text x=\"" << L - 5 << "\" y=\"" << y(std::pow(10, t)) + 4 << "\" text-anchor=\"end\">" << std::pow(10, t) << "</text>";
  }
  s << "<text x=\"" << W / 2 << "\" y=\"" << H - 12 << "\" text-anchor=\"middle\">mean |error| per channel, in [0,1]</text>"
    << "<text x=\"15\" y=\"" << H / 2 << "\" transform=\"rotate(-90 15 " << H / 2 << ")\" text-anchor=\"middle\">ms per frame (median)</text>";
  auto point = [&](double e, double t, const char* colour, const std::string& label) {
    s << "<circle cx=\"" << x(e) << "\" cy=\"" << y(t) << "\" r=\"4\" fill=\"" << colour << "\"/><text x=\"" << x(e) + 6 << "\" y=\""
      << y(t) - 4 << "\" fill=\"" << colour << "\">" << label << "</text>";
  };
  for (const Row& r : rows) {
    if (!r.error.empty()) continue;
    const std::string n = shortName(r.scene);
    if (r.errSoftvk.ok && r.errLavapipe.ok) {
      s << "<line x1=\"" << x(r.errSoftvk.stats.mean) << "\" y1=\"" << y(r.softvk.median) << "\" x2=\"" << x(r.errLavapipe.stats.mean)
        << "\" y2=\"" << y(r.lavapipe.median) << "\" stroke=\"#bbb\"/>";
      point(r.errLavapipe.stats.mean, r.lavapipe.median, "#c0392b", n);
      point(r.errSoftvk.stats.mean, r.softvk.median, "#2155a5", n);
    }
    if (r.hasFastLod && r.errFastLod.ok) point(r.errFastLod.stats.mean, r.fastLod.median, "#1e8449", n + " (fast LOD)");
  }
  s << "<circle cx=\"" << L + 10 << "\" cy=\"" << T + 10 << "\" r=\"4\" fill=\"#2155a5\"/><text x=\"" << L + 18 << "\" y=\"" << T + 14
    << "\">softvk (exact)</text><circle cx=\"" << L + 120 << "\" cy=\"" << T + 10 << "\" r=\"4\" fill=\"#1e8449\"/><text x=\"" << L + 128
    << "\" y=\"" << T + 14 << "\">softvk (LodPrecision::FastLog2)</text><circle cx=\"" << L + 320 << "\" cy=\"" << T + 10
    << "\" r=\"4\" fill=\"#c0392b\"/><text x=\"" << L + 328 << "\" y=\"" << T + 14 << "\">lavapipe</text></svg>\n";
  return s.str();
}

std::string table(const std::vector<Row>& rows, const Options& o, const Machine& m) {
  std::ostringstream t;
  t << "| scene | size | triangles | softvk ms (min–max) | lavapipe, specialized twins, ms (min–max) | lavapipe, lean pairs, ms (min–max) | ratio to the faster lavapipe | softvk 1→" << o.threads
    << " threads | peak RSS softvk / lavapipe MB | vs lavapipe: max diff LSB, within 1 LSB | mean error vs oracle softvk / lavapipe | softvk cycles/px | softvk Mtri/s |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::string unequal;
  for (const Row& r : rows) {
    if (!r.error.empty()) {
      t << "| " << shortName(r.scene) << " | | | FAILED: " << r.error << " | | | | | | | | | |\n";
      continue;
    }
    const bool flagged = cpusUnequal(r, m);
    if (flagged) {
      unequal += "\n† " + shortName(r.scene) + ": CPU speed probe (ms, first / second CPU) before " + cpuProbeText(r.cpuBefore) +
                 ", after " + cpuProbeText(r.cpuAfter) + ", at the start of the run " + cpuProbeText(m.cpuMs) +
                 ": a CPU ran over 15% slower than at the start or than the other, so this row's times (two-thread ones above all) "
                 "are not comparable with the others; measure the scene again.\n";
    }
    const double px = double(r.width) * r.height;
    const double clockHz = m.measuredGHz > 0 ? m.measuredGHz * 1e9 : m.mhz * 1e6;
    const double cyclesPerPx = r.softvk.median * 1e-3 * clockHz * o.threads / px;
    t << "| " << shortName(r.scene) << (flagged ? " †" : "") << " | " << r.width << "×" << r.height << " | " << r.triangles << " | " << fmt(r.softvk.median) << " ("
      << fmt(r.softvk.min) << "–" << fmt(r.softvk.max) << ") | " << fmt(r.lavapipe.median) << " (" << fmt(r.lavapipe.min) << "–"
      << fmt(r.lavapipe.max) << ") | "
      << (r.leanNote.empty() ? fmt(r.lavapipeLean.median) + " (" + fmt(r.lavapipeLean.min) + "–" + fmt(r.lavapipeLean.max) + ")" : "– (" + r.leanNote + ")")
      << " | **" << fmt(ratio(r)) << "** | "
      << (r.softvk1.ok ? fmt(r.softvk1.median / r.softvk.median) + "×" : std::string("–")) << " | " << fmt(double(r.softvk.peakRssKb) / 1024.0, 0)
      << " / " << fmt(double(r.lavapipe.peakRssKb) / 1024.0, 0) << " | " << r.vsLavapipe.maxDifference << ", "
      << fmt(100 * r.vsLavapipe.withinOneLsbShareOfCovered(), 3) << "% | "
      << (r.errSoftvk.ok ? sci(r.errSoftvk.stats.mean) + " / " + sci(r.errLavapipe.stats.mean) : r.referenceNote) << " | "
      << fmt(cyclesPerPx, 0) << " | " << fmt(double(r.triangles) / (r.softvk.median * 1e-3) / 1e6, 1) << " |\n";
    if (r.hasFastLod && r.fastLod.ok) {
      t << "| " << shortName(r.scene) << " (fast LOD) | | | " << fmt(r.fastLod.median) << " (" << fmt(r.fastLod.min) << "–" << fmt(r.fastLod.max)
        << ") | | | **" << fmt(lavapipeBest(r) > 0 ? r.fastLod.median / lavapipeBest(r) : 0) << "** | | " << fmt(double(r.fastLod.peakRssKb) / 1024.0, 0)
        << " | " << r.fastVsLavapipe.maxDifference << ", " << fmt(100 * r.fastVsLavapipe.withinOneLsbShareOfCovered(), 3) << "% | "
        << (r.errFastLod.ok ? sci(r.errFastLod.stats.mean) : r.referenceNote) << " | | |\n";
    }
  }
  t << unequal;
  return t.str();
}

nlohmann::json timingJson(const Timing& t) {
  return {{"ok", t.ok}, {"error", t.error}, {"frameMs", t.frameMs}, {"median", t.median}, {"min", t.min}, {"max", t.max}, {"peakRssKb", t.peakRssKb}};
}
nlohmann::json errorJson(const ErrorPair& e) {
  if (!e.ok) return nullptr;
  return {{"mean", e.stats.mean}, {"p99", e.stats.p99}, {"max", e.stats.max}, {"withinHalfLsb", e.stats.withinHalfLsb}};
}

}  // namespace

std::vector<std::string> defaultScenes() {
  std::vector<std::string> out;
  const fs::path dir = fs::path(SOFTVK_BENCH_SCENES);
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".json") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  out.push_back("demo");
  return out;
}

int runChild(const ChildOptions& c) {
  auto fail = [&](const std::string& msg) {
    (void)scene::writeTextFile(c.out + ".error", msg);  // the message is on stderr too
    std::fprintf(stderr, "softvk bench --child %s: %s\n", c.driver.c_str(), msg.c_str());
    return 1;
  };
  scene::SceneFileResult s = scene::loadSceneArgument(c.scene);
  if (!s.ok) return fail(s.error);
  scene::RenderOptions ro;
  ro.workers = c.threads;
  ro.lodPrecision = c.lod;
  scene::PlanResult plan = scene::buildPlan(s.scene, ro);
  if (!plan.ok) return fail(plan.error);
  scene::RenderOutput out;
  if (c.driver == "softvk") {
    scene::ExecuteOptions eo;
    eo.workers = c.threads;
    eo.warmupFrames = c.warmup;
    eo.frames = c.frames;
    eo.timedFramesStoreDepth = false;  // the timed frames' depth is never read (the output frame stores it)
    out = scene::executePlan(plan.plan, eo);
  } else if (c.driver == "lavapipe" || c.driver == "lavapipe-lean") {
    conformance::LavapipeOptions lo;
    if (c.driver == "lavapipe-lean") {
      if (const std::string why = leanUnavailable(plan.plan); !why.empty()) return fail("no lean pairs for this scene: " + why);
      lo.shaders = leanModules;
    }
    lo.threads = c.threads;
    lo.warmupFrames = c.warmup;
    lo.frames = c.frames;
    lo.timedFramesStoreDepth = false;
    conformance::LavapipeOutput lp = conformance::renderOnLavapipe(plan.plan, lo);
    out = std::move(lp.image);
  } else {
    return fail("unknown driver '" + c.driver + "' (softvk, lavapipe or lavapipe-lean)");
  }
  if (!out.ok) return fail(out.error);
  const nlohmann::json result{{"frameMs", out.frameMs}, {"triangles", plan.plan.triangles}, {"peakRssKb", peakRssKb()}};
  if (const std::string failed = scene::writeTextFile(c.out + ".json", result.dump() + "\n"); !failed.empty()) return fail(failed);
  if (const std::string failed = writeImage(c.out + ".bin", out); !failed.empty()) return fail(failed);
  return 0;
}

namespace {

// The run's settings and the machine, before the table.
void printHeader(const Options& o, const Machine& m, size_t sceneCount) {
  auto count = [](size_t n, const char* one, const char* many) { return std::to_string(n) + " " + (n == 1 ? one : many); };
  std::printf("softvk bench: %s, %s, %s of %s + %s per driver, the drivers taking turns (submit to fence wait)\n",
              count(sceneCount, "scene", "scenes").c_str(), count(o.threads, "thread", "threads").c_str(),
              count(std::max(1u, o.rounds), "round", "rounds").c_str(), count(o.warmup, "warm-up frame", "warm-up frames").c_str(),
              count(o.frames, "timed frame", "timed frames").c_str());
  if (o.smoke) {
    std::printf("SMOKE RUN: one cold frame per driver; it checks that the command works, and its times and ratios are not "
                "measurements (run softvk bench without --smoke for those)\n");
  }
  std::printf("machine: %s, %u logical CPUs at %.0f MHz nominal, %.2f GHz measured (dependent adds), AVX2 %s, AVX-512 %s, "
              "memcpy bandwidth %.1f GB/s (read + write); softvk's fragment stages run %s\n",
              m.cpu.c_str(), m.cores, m.mhz, m.measuredGHz, m.avx2 ? "yes" : "no", m.avx512 ? "yes" : "no", m.bandwidthGBs,
              cpuHasX86_64V4() ? "their x86-64-v4 (AVX-512) code" : "the build's own target code");
  std::printf("core-to-core cache-line round trip at the start: %s\n", placementNote(m.roundTripNs).c_str());
  std::printf("CPU speed probe (ms of vector multiply-adds pinned to each of the first two CPUs; again before and after each scene, "
              "† marks a scene where a CPU ran over 15%% slower): %s\n", cpuProbeText(m.cpuMs).c_str());
  if (o.mallocTunables) {
    std::printf("both drivers run with GLIBC_TUNABLES=%s, so that lavapipe's per-frame allocations reuse memory instead of page-faulting "
                "it in every frame (--no-malloc-tunables to measure without)\n", kMallocTunables);
  }
}

// One scene on every driver and configuration, the drivers taking turns,
// with the images compared and, unless o.reference is off, the error
// against the oracle.
Row measureScene(const Options& o, const std::string& scene, size_t index, size_t sceneCount) {
  Row r;
  r.scene = scene;
  std::fprintf(stderr, "[%zu/%zu] %s\n", index + 1, sceneCount, r.scene.c_str());
  scene::SceneFileResult s = scene::loadSceneArgument(r.scene);
  scene::PlanResult plan;
  if (!s.ok) r.error = s.error;
  else if (plan = scene::buildPlan(s.scene); !plan.ok) r.error = plan.error;
  if (r.error.empty()) {
    r.width = plan.plan.image.width;
    r.height = plan.plan.image.height;
    r.triangles = plan.plan.triangles;
    const std::string stem = (fs::path(o.outDir) / ("scene" + std::to_string(index))).string();
    const std::vector<std::string> features = conformance::planFeatures(plan.plan);
    r.hasFastLod = std::find(features.begin(), features.end(), "[mipmaps]") != features.end();
    r.leanNote = leanUnavailable(plan.plan);
    r.cpuBefore = cpuSpeedMs();
    for (uint32_t round = 0; round < std::max(1u, o.rounds); ++round) {
      pool(r.softvk, runConfig(o, r.scene, {"softvk", o.threads, LodPrecision::Exact}, stem));
      pool(r.lavapipe, runConfig(o, r.scene, {"lavapipe", o.threads, LodPrecision::Exact}, stem));
      if (r.leanNote.empty()) pool(r.lavapipeLean, runConfig(o, r.scene, {"lavapipe-lean", o.threads, LodPrecision::Exact}, stem));
      if (o.scaling && o.threads > 1) pool(r.softvk1, runConfig(o, r.scene, {"softvk", 1, LodPrecision::Exact}, stem));
      if (r.hasFastLod) pool(r.fastLod, runConfig(o, r.scene, {"softvk", o.threads, LodPrecision::FastLog2}, stem));
    }
    r.cpuAfter = cpuSpeedMs();
    for (const Timing* t : {&r.softvk, &r.lavapipe, &r.softvk1, &r.fastLod, &r.lavapipeLean}) {
      if (!t->error.empty() && r.error.empty()) r.error = t->error;
    }
    if (r.error.empty() && r.leanNote.empty()) r.error = checkLeanImage(r);
    if (r.error.empty()) {
      r.vsLavapipe = conformance::compareRenders(r.softvk.image, r.lavapipe.image);
      if (r.hasFastLod) r.fastVsLavapipe = conformance::compareRenders(r.fastLod.image, r.lavapipe.image);
      if (o.reference) {
        const conformance::ReferenceOutput ref = conformance::renderOracle(s.scene, plan.plan);
        if (ref.ok) {
          r.errSoftvk = {true, conformance::errorAgainstReference(r.softvk.image, ref)};
          r.errLavapipe = {true, conformance::errorAgainstReference(r.lavapipe.image, ref)};
          if (r.hasFastLod) r.errFastLod = {true, conformance::errorAgainstReference(r.fastLod.image, ref)};
          // No pixel compared (errorAgainstReference: none drawn): the
          // error would read as a perfect 0.
          if (r.errSoftvk.stats.samples == 0 || r.errLavapipe.stats.samples == 0) {
            r.errSoftvk.ok = r.errLavapipe.ok = r.errFastLod.ok = false;
            r.referenceNote = "not measured (no pixel to compare)";
          }
        } else {
          r.referenceNote = "no oracle (" + ref.error + ")";
        }
      } else {
        r.referenceNote = "not measured";
      }
    }
  }
  return r;
}

// results.json, table.md and speed-vs-error.svg.
std::string writeResults(const Options& o, const Machine& m, const std::vector<Row>& rows, double roundTripAtEnd, const std::string& md) {
  nlohmann::json j;
  j["machine"] = {{"cpu", m.cpu}, {"mhz", m.mhz}, {"measuredGHz", m.measuredGHz}, {"logicalCpus", m.cores}, {"avx2", m.avx2},
                  {"avx512", m.avx512}, {"memcpyGBs", m.bandwidthGBs},
                  {"coreRoundTripNs", {{"start", m.roundTripNs}, {"end", roundTripAtEnd}}}, {"cpuProbeMs", m.cpuMs}};
  j["settings"] = {{"threads", o.threads}, {"warmup", o.warmup}, {"frames", o.frames}, {"rounds", std::max(1u, o.rounds)}, {"mallocTunables", o.mallocTunables ? kMallocTunables : ""}};
  j["scenes"] = nlohmann::json::array();
  for (const Row& r : rows) {
    j["scenes"].push_back({{"scene", r.scene}, {"error", r.error}, {"width", r.width}, {"height", r.height}, {"triangles", r.triangles},
                           {"softvk", timingJson(r.softvk)}, {"lavapipe", timingJson(r.lavapipe)},
                           {"lavapipeLean", r.leanNote.empty() ? timingJson(r.lavapipeLean) : nlohmann::json(nullptr)}, {"leanNote", r.leanNote},
                           {"leanVsTwins", {{"maxDifference", r.leanVsTwins.maxDifference}, {"overOneLsb", r.leanVsTwins.overOneLsb},
                                            {"coverageMismatches", r.leanVsTwins.coverageMismatches}}},
                           {"lavapipeBest", lavapipeBest(r)}, {"softvk1Thread", timingJson(r.softvk1)},
                           {"softvkFastLod", r.hasFastLod ? timingJson(r.fastLod) : nlohmann::json(nullptr)}, {"ratio", ratio(r)},
                           {"vsLavapipe", {{"maxDifference", r.vsLavapipe.maxDifference},
                                           {"withinOneLsb", r.vsLavapipe.withinOneLsbShareOfCovered()},
                                           {"coverageMismatches", r.vsLavapipe.coverageMismatches}}},
                           {"errorSoftvk", errorJson(r.errSoftvk)}, {"errorLavapipe", errorJson(r.errLavapipe)},
                           {"errorSoftvkFastLod", errorJson(r.errFastLod)}, {"referenceNote", r.referenceNote},
                           {"cpuProbeMs", {{"before", r.cpuBefore}, {"after", r.cpuAfter}}}, {"cpusUnequal", cpusUnequal(r, m)}});
  }
  std::string failed = scene::writeTextFile(o.outDir + "/results.json", j.dump(2) + "\n");
  if (failed.empty()) failed = scene::writeTextFile(o.outDir + "/table.md", md);
  if (failed.empty()) failed = scene::writeTextFile(o.outDir + "/speed-vs-error.svg", speedVsErrorSvg(rows));
  return failed;
}

}  // namespace

int run(const Options& o) {
  std::error_code ec;
  fs::create_directories(o.outDir, ec);
  if (ec) {
    std::fprintf(stderr, "softvk bench: cannot create %s: %s\n", o.outDir.c_str(), ec.message().c_str());
    return 1;
  }
  const std::vector<std::string> scenes = o.scenes.empty() ? defaultScenes() : o.scenes;
  const Machine m = probeMachine();
  printHeader(o, m, scenes.size());
  std::vector<Row> rows;
  int failures = 0;
  for (size_t i = 0; i < scenes.size(); ++i) {
    Row r = measureScene(o, scenes[i], i, scenes.size());
    if (!r.error.empty()) {
      ++failures;
      std::fprintf(stderr, "  FAILED: %s\n", r.error.c_str());
    } else {
      std::fprintf(stderr, "  softvk %.2f ms, lavapipe %.2f ms (lean pairs: %s), ratio %.2f\n", r.softvk.median, r.lavapipe.median,
                   r.leanNote.empty() ? (fmt(r.lavapipeLean.median) + " ms").c_str() : r.leanNote.c_str(), ratio(r));
    }
    for (Timing* t : {&r.softvk, &r.lavapipe, &r.softvk1, &r.fastLod, &r.lavapipeLean}) t->image = {};  // keep memory flat
    rows.push_back(std::move(r));
  }
  const double roundTripAtEnd = coreRoundTripNs();  // the placement can change during the run
  std::printf("core-to-core cache-line round trip at the end: %s\n", placementNote(roundTripAtEnd).c_str());
  const std::string md = table(rows, o, m);
  std::printf("\n%s", md.c_str());
  if (const std::string failed = writeResults(o, m, rows, roundTripAtEnd, md); !failed.empty()) {
    std::fprintf(stderr, "softvk bench: %s\n", failed.c_str());
    return 1;
  }
  std::printf("\nsoftvk bench: results in %s/ (results.json, table.md, speed-vs-error.svg)%s\n", o.outDir.c_str(),
              failures ? "; SOME SCENES FAILED" : "");
  return failures ? 1 : 0;
}

}  // namespace softvk::bench
