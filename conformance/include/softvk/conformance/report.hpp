// Conformance reports: per scene, both images, the difference heatmap and
// the statistics, as JSON and as one self-contained HTML page.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "softvk/conformance/compare.hpp"
#include "softvk/conformance/reference.hpp"
#include "softvk/scene/plan.hpp"

namespace softvk::conformance {

struct Tolerance {
  double maxCoverageMismatchShare = 1e-3;  // of the pixels covered by both
  double minWithinOneLsbShare = 0.995;     // of the pixels covered by both
  bool requireExplained = true;            // fail on coverage/depth/stencil or >1 LSB mismatches no rule explains
};



// One accepted difference (a line of conformance/expected_diffs.txt):
// which scenes it covers, its rule name, the mismatches it can explain, the
// reason. Scenes are keywords matched against the scene name ("demo",
// "shadows-*") or plan features in brackets ("[blend]", see planFeatures).
struct AcceptedDifference {
  std::string scenes, rule, effects, reason;
  uint32_t colourLsb = 0;  // explains colour differences up to this many 8-bit steps
  bool depth = false;      // depth differences over 1 ULP
  bool coverage = false;   // pixels covered by one driver only
  bool stencil = false;    // stencil values
  double maxShare = 1.0;   // share<=X%: explains at most this share of the image's pixels
  uint16_t features = 0;   // its bracketed features: it explains only pixels with one of them, where Comparison::pixelFeatures is known
  bool atThreshold = false; // at-threshold: explains only pixels the oracle shows at a threshold (Comparison::pixelAtThreshold), none when unknown
  uint32_t line = 0;       // in the file
};
// Reads "scenes | rule | effects | reason" lines; effects is a comma list of
// "colour<=N", "depth", "coverage", "stencil", "share<=X%" (the cap on
// the pixels it explains, as a share of the image's pixels) and
// "at-threshold" (only pixels whose shading the oracle found at a
// threshold).
// scenes lists scene names, matched exactly, and plan features in brackets.
// A malformed line is an error naming the file and line.
bool loadAcceptedDifferences(const std::string& path, std::vector<AcceptedDifference>& out, std::string& error);
// One such line; false with `error` saying what is wrong.
bool parseAcceptedDifference(const std::string& line, AcceptedDifference& out, std::string& error);

// The features of a plan that accepted differences can key on: [blend]
// (blending on a UNORM target), [linear-filter], [mipmaps] (linear between
// levels), [srgb-texture], [unorm8] (8-bit UNORM colour target), [d24],
// [lighting] (shader pairs that light), [cel] (cel shading's thresholds),
// [shadows] (shadow-map lookups in the colour pass).
std::vector<std::string> planFeatures(const scene::FramePlan& plan);

// The rules that apply to `sceneName` with `features`.
std::vector<const AcceptedDifference*> rulesFor(const std::vector<AcceptedDifference>& all, const std::string& sceneName,
                                                const std::vector<std::string>& features = {});

// Each mismatching pixel attributed to the first applicable rule that can
// explain it (per kind: coverage, colour, depth, stencil). A rule explains a
// colour difference of d steps if d <= its colourLsb, and no more pixels
// than its share cap; past the cap the next rule, or none, takes them.
// Attribution is by kind and size, not a proof of cause: the rules are the
// measured behaviours of lavapipe listed in conformance/expected_diffs.txt, and what no rule covers is
// counted as unexplained.
struct RuleCount {
  std::string rule;
  uint64_t coverage = 0, colour = 0, depth = 0, stencil = 0;
  uint32_t maxColour = 0;  // the largest colour difference it explained, in 8-bit steps
  uint64_t total() const { return coverage + colour + depth + stencil; }
};
struct Attribution {
  std::vector<RuleCount> rules;  // one per applicable rule, in file order
  uint64_t pixels = 0;            // in the image (share caps and shares are of these)
  uint64_t unexplainedCoverage = 0, unexplainedDepth = 0, unexplainedStencil = 0;
  uint64_t unexplainedColourOneLsb = 0, unexplainedColourOverOneLsb = 0;
  uint32_t maxUnexplainedColour = 0;
  // Unexplained mismatches that the targets do not allow: coverage, depth,
  // stencil, and colour over 1 LSB.
  uint64_t unexplainedBeyondTolerance() const {
    return unexplainedCoverage + unexplainedDepth + unexplainedStencil + unexplainedColourOverOneLsb;
  }
};
Attribution attribute(const Comparison& c, const std::vector<const AcceptedDifference*>& rules);
std::string describe(const Attribution& a);  // one line: "rule: N px, …; unexplained: …"

struct SceneReport {
  std::string name;
  Comparison comparison;
  std::string softvkPng, lavapipePng, heatmapPng;  // file names inside the report folder
  double softvkMs = 0, lavapipeMs = 0;
  std::string lavapipeDevice;  // "device name / driver info" (the Mesa version)
  bool validationRan = false;  // lavapipe ran under VK_LAYER_KHRONOS_validation
  uint32_t validationErrors = 0;
  std::string error;      // set when a driver failed
  bool passed = false;
  std::string verdict;    // why it passed or failed
  std::vector<std::string> acceptedRules;  // "rule: reason" for the differences that are understood
  Attribution attribution;                 // which rule each mismatching pixel falls under
  // Both drivers' errors against a double check (softvk compare --reference):
  // the oracle (oracle.hpp) and the functor reference (reference.hpp), each
  // on the scene's 8-bit target and on RGBA32F.
  struct Accuracy {
    bool measured = false;
    std::string note;  // why not, when not measured
    ErrorStats softvk8, lavapipe8, softvkFloat, lavapipeFloat;
  };
  Accuracy oracle, functorReference;
  bool hasAccuracy() const { return oracle.measured || functorReference.measured; }
};

// The accuracy table (docs/accuracy.md) for the scenes measured against the double checks.
std::string accuracyMarkdown(const std::vector<SceneReport>& scenes);

// Applies the tolerance and fills passed/verdict.
void judge(SceneReport& r, const Tolerance& t);

// The docs the report cites (docs/lavapipe-rules.md, shading.md, accuracy.md),
// embedded at build time: writeReport puts them beside report.html.
struct ShippedDoc {
  std::string_view name, text;
};
std::vector<ShippedDoc> shippedDocs();

// Writes report.json and report.html into `dir` (the PNGs are already
// there), and the docs the report links to.
bool writeReport(const std::string& dir, const std::vector<SceneReport>& scenes, std::string& error);

}  // namespace softvk::conformance
