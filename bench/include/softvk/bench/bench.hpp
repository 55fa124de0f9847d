// softvk bench: the benchmark scenes on softvk and on lavapipe, side by side.
//
// Every (scene, driver, configuration) runs in its own child process (this
// same executable, `softvk bench --child …`), so each driver's peak resident
// memory is its own (the child's VmHWM, which includes loading the scene)
// and the allocator settings apply to both alike. A child builds the scene's frame plan, creates and records
// everything once, submits the frame `warmup` times untimed and `frames`
// times timed (submit to fence wait), and writes the frame times and the last
// image. The parent compares the images (softvk against lavapipe) and, when
// the oracle can render the scene, both against the oracle (oracle.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "softvk/pipeline/state.hpp"

namespace softvk::bench {

struct Options {
  std::vector<std::string> scenes;  // scene files, PLY files or "demo"
  uint32_t threads = 2;
  uint32_t warmup = 3, frames = 15;
  // Each driver runs this many times, the drivers taking turns (softvk,
  // lavapipe, softvk at 1 thread, ...), and the statistics pool every
  // round's frames: a machine whose speed drifts over minutes then slows
  // both drivers alike instead of whichever ran during the slow spell.
  uint32_t rounds = 3;
  bool reference = true;      // error against the oracle (slow on big scenes)
  bool scaling = true;        // softvk at 1 thread as well, for the 1 -> N speedup
  bool mallocTunables = true; // GLIBC_TUNABLES for both drivers' processes (see bench.cpp)
  std::string outDir = "bench-results";  // results.json, table.md, speed-vs-error.svg
  std::string self;           // this executable (for the children)
  bool smoke = false;         // one frame per driver: checks the command works, measures nothing
};

// Runs the benchmark; prints the table; returns the process exit status.
int run(const Options& options);

struct ChildOptions {
  std::string scene, driver;  // driver: "softvk" or "lavapipe"
  std::string out;            // writes out.json (times) and out.bin (image)
  uint32_t threads = 2, warmup = 3, frames = 15;
  LodPrecision lod = LodPrecision::Exact;
};
int runChild(const ChildOptions& options);

// The default benchmark scenes: bench/scenes/*.json (sorted) and the demo.
std::vector<std::string> defaultScenes();

}  // namespace softvk::bench
