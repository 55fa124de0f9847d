// libFuzzer target: whole scene files rendered with no size caps, under
// the memory and time limits (RenderOptions::memoryLimit, timeoutMs), so
// that an input which amplifies into gigabytes or runs for minutes is a
// finding (libFuzzer's -rss_limit_mb and -timeout, set above the limits in
// scripts/fuzz). Its mutator knows scene files: besides libFuzzer's byte
// mutations it replaces numbers with extreme ones, multiplies objects,
// nests values deeply and repeats keys.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "softvk/scene/plan.hpp"
#include "softvk/scene/scene_file.hpp"

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t maxSize);

namespace {

using nlohmann::json;

// Below libFuzzer's limits in scripts/fuzz (-rss_limit_mb=2048, -timeout=10),
// with room for ASan's shadow memory and its slower code: loading is checked
// against the time limit between objects, so one object may overrun it.
constexpr uint64_t kMemoryLimit = uint64_t{256} << 20;
constexpr uint64_t kTimeoutMs = 2000;

// Every number, array and object of the tree, for picking one at random.
void collect(json& j, std::vector<json*>& numbers, std::vector<json*>& containers) {
  if (j.is_number()) numbers.push_back(&j);
  if (j.is_array() || j.is_object()) {
    containers.push_back(&j);
    for (auto& v : j) collect(v, numbers, containers);
  }
}

void mutateTree(json& root, std::mt19937& rng) {
  std::vector<json*> numbers, containers;
  collect(root, numbers, containers);
  static const double kExtreme[] = {0, -1, 1e39, -3.4e38, 1e-45, 16384, 16385, 4096, 65536, 2147483648.0, 1e300, 0.5};
  switch (rng() % 4) {
    case 0:  // an extreme number
      if (!numbers.empty()) *numbers[rng() % numbers.size()] = kExtreme[rng() % std::size(kExtreme)];
      break;
    case 1:  // many copies of an object
      if (root.is_object() && root.contains("objects") && root["objects"].is_array() && !root["objects"].empty()) {
        json& objects = root["objects"];
        const json copy = objects[rng() % objects.size()];
        for (uint32_t k = 1 + rng() % 64; k > 0; --k) objects.push_back(copy);
      }
      break;
    case 2:  // a value nested deep
      if (!containers.empty()) {
        json& c = *containers[rng() % containers.size()];
        for (uint32_t k = 1 + rng() % 80; k > 0; --k) c = json::array({c});
      }
      break;
    default:  // a big mesh or image
      if (root.is_object()) {
        if (rng() % 2) root["image"] = {{"width", 1 + rng() % 16384}, {"height", 1 + rng() % 16384}};
        else root["objects"].push_back({{"mesh", {{"generator", rng() % 2 ? "torus" : "sphere"}, {"segments", 3 + rng() % 4094}, {"rings", 3 + rng() % 4094}}}});
      }
      break;
  }
}

}  // namespace

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t maxSize, unsigned int seed) {
  std::mt19937 rng(seed);
  json tree = json::parse(std::string(reinterpret_cast<const char*>(data), size), nullptr, false);
  if (tree.is_discarded() || rng() % 3 == 0) return LLVMFuzzerMutate(data, size, maxSize);
  mutateTree(tree, rng);
  std::string text = tree.dump();
  if (rng() % 8 == 0 && text.size() > 2 && text[0] == '{') text.insert(1, "\"ambient\": [1, 1, 1], ");  // a key twice, maybe
  if (text.size() > maxSize) return LLVMFuzzerMutate(data, size, maxSize);
  std::memcpy(data, text.data(), text.size());
  return text.size();
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const softvk::scene::SceneFileResult r = softvk::scene::parseSceneJson(text, "fuzz.json", "/nonexistent-softvk-fuzz");
  if (!r.ok) {
    if (r.error.empty()) __builtin_trap();
    return 0;
  }
  softvk::scene::RenderOptions options;
  options.workers = 1;
  options.memoryLimit = kMemoryLimit;
  options.timeoutMs = kTimeoutMs;
  const softvk::scene::RenderOutput out = softvk::scene::renderScene(r.scene, options);
  if (!out.ok && out.error.empty()) __builtin_trap();
  return 0;
}
