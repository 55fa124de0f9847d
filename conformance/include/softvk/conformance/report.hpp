// Conformance reports: per scene, both images, the difference heatmap and
// the statistics, as JSON and as one self-contained HTML page.
#pragma once

#include <string>
#include <vector>

#include "softvk/conformance/compare.hpp"
#include "softvk/conformance/reference.hpp"

namespace softvk::conformance {

struct Tolerance {
  double maxCoverageMismatchShare = 1e-3;  // of the pixels covered by both
  double minWithinOneLsbShare = 0.995;     // of the pixels covered by both
};

struct SceneReport {
  std::string name;
  Comparison comparison;
  std::string softvkPng, lavapipePng, heatmapPng;  // file names inside the report folder
  double softvkMs = 0, lavapipeMs = 0;
  std::string lavapipeDevice;
  uint32_t validationErrors = 0;
  std::string error;      // set when a driver failed
  bool passed = false;
  std::string verdict;    // why it passed or failed
  std::vector<std::string> acceptedRules;  // "rule: reason" for the differences that are understood
  bool hasReference = false;  // errors against the double reference (softvk compare --reference)
  ErrorStats softvk8, lavapipe8, softvkFloat, lavapipeFloat;
};

// The accuracy table (docs/accuracy.md) for scenes measured with a reference.
std::string accuracyMarkdown(const std::vector<SceneReport>& scenes);

// One accepted difference: which scenes it covers, its rule name, the reason.
struct AcceptedDifference {
  std::string scenes, rule, reason;
};
// Reads conformance/expected_diffs.txt ("scenes | rule | reason" lines).
std::vector<AcceptedDifference> loadAcceptedDifferences(const std::string& path);
// The rules that apply to `sceneName` (by keyword match on the scenes column).
std::vector<const AcceptedDifference*> rulesFor(const std::vector<AcceptedDifference>& all, const std::string& sceneName);

// Applies the tolerance and fills passed/verdict.
void judge(SceneReport& r, const Tolerance& t);

// Writes report.json and report.html into `dir` (the PNGs are already there).
bool writeReport(const std::string& dir, const std::vector<SceneReport>& scenes, std::string& error);

}  // namespace softvk::conformance
