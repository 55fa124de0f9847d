// Mutation testing switches (mutation.hpp).
#include "softvk/pipeline/mutation.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>

namespace softvk::mutation {

namespace {
constexpr const char* kNames[] = {"none",
                                  "top-left-rule",
                                  "snap-truncates",
                                  "front-face-flipped",
                                  "clip-other-endpoint",
                                  "specular-gated-by-nl",
                                  "cel-edge-threshold",
                                  "gouraud-clamp-late",
                                  "perspective-off",
                                  "shadow-texel-off",
                                  "lod-bias-up",
                                  "lod-bias-down",
                                  "srgb-encode-off",
                                  "blend-factor-swapped",
                                  "depth-compare-swapped",
                                  "d24-truncates"};
static_assert(std::size(kNames) == static_cast<size_t>(Mutant::Count));
}  // namespace

const char* name(Mutant m) {
  const auto i = static_cast<size_t>(m);
  return i < std::size(kNames) ? kNames[i] : "?";
}

#if defined(SOFTVK_MUTANTS)
namespace {
Mutant fromEnvironment() {
  const char* v = std::getenv("SOFTVK_MUTANT");
  if (v == nullptr || *v == '\0') return Mutant::None;
  for (size_t i = 0; i < std::size(kNames); ++i) {
    if (std::strcmp(v, kNames[i]) == 0) return static_cast<Mutant>(i);
  }
  std::fprintf(stderr, "softvk: SOFTVK_MUTANT=%s names no mutant\n", v);
  std::abort();
}
}  // namespace

Mutant active() {
  static const Mutant m = fromEnvironment();
  return m;
}
#endif

}  // namespace softvk::mutation
