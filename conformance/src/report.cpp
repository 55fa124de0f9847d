#include "softvk/conformance/report.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <algorithm>
#include <sstream>

#include <nlohmann/json.hpp>

namespace softvk::conformance {
namespace {

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8) | uint8_t(bytes[i + 2]);
    out += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], k[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    const uint32_t v = uint8_t(bytes[i]) << 16;
    out += {k[v >> 18], k[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const uint32_t v = (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8);
    out += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], '='};
  }
  return out;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string fmt(double v, int digits = 4) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

}  // namespace

std::vector<AcceptedDifference> loadAcceptedDifferences(const std::string& path) {
  std::vector<AcceptedDifference> out;
  std::ifstream in(path);
  std::string line;
  auto trim = [](std::string s) {
    const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t p1 = line.find('|'), p2 = line.find('|', p1 + 1);
    if (p1 == std::string::npos || p2 == std::string::npos) continue;
    out.push_back({trim(line.substr(0, p1)), trim(line.substr(p1 + 1, p2 - p1 - 1)), trim(line.substr(p2 + 1))});
  }
  return out;
}

std::vector<const AcceptedDifference*> rulesFor(const std::vector<AcceptedDifference>& all, const std::string& sceneName) {
  std::vector<const AcceptedDifference*> out;
  for (const AcceptedDifference& d : all) {
    std::istringstream keys(d.scenes);
    std::string key;
    bool match = false;
    while (std::getline(keys, key, ',')) {
      key.erase(0, key.find_first_not_of(' '));
      const std::string word = key.substr(0, key.find_first_of(" *("));
      match = match || (!word.empty() && sceneName.find(word) != std::string::npos);
    }
    if (match) out.push_back(&d);
  }
  return out;
}

void judge(SceneReport& r, const Tolerance& t) {
  if (!r.error.empty()) {
    r.passed = false;
    r.verdict = r.error;
    return;
  }
  const Comparison& c = r.comparison;
  const double covered = double(std::max<uint64_t>(c.coveredBoth, 1));
  const double mismatch = double(c.coverageMismatches) / covered;
  const double within = c.withinOneLsbShareOfCovered();
  r.passed = mismatch <= t.maxCoverageMismatchShare && within >= t.minWithinOneLsbShare && r.validationErrors == 0;
  r.verdict = "coverage mismatches " + std::to_string(c.coverageMismatches) + " (" + fmt(mismatch * 100, 3) + "% of covered, limit " +
              fmt(t.maxCoverageMismatchShare * 100, 3) + "%), within 1 LSB " + fmt(within * 100, 5) + "% (limit " +
              fmt(t.minWithinOneLsbShare * 100, 4) + "%)" + (r.validationErrors ? ", validation errors " + std::to_string(r.validationErrors) : "");
}

namespace {
nlohmann::json errorJson(const ErrorStats& e) {
  return {{"mean", e.mean}, {"p99", e.p99}, {"max", e.max}, {"withinHalfLsb", e.withinHalfLsb},
          {"coverageDifferences", e.coverageDifferences}, {"samples", e.samples}};
}
std::string cell(const ErrorStats& e) {
  return fmt(e.mean, 3) + " / " + fmt(e.p99, 3) + " / " + fmt(e.max, 3) + " / " + fmt(100 * e.withinHalfLsb, 5) + "% / " +
         std::to_string(e.coverageDifferences);
}
}  // namespace

std::string accuracyMarkdown(const std::vector<SceneReport>& scenes) {
  std::ostringstream m;
  m << "| scene | target | softvk mean / p99 / max / within ½ LSB / coverage diff | lavapipe mean / p99 / max / within ½ LSB / coverage diff |\n";
  m << "|---|---|---|---|\n";
  for (const SceneReport& r : scenes) {
    if (!r.hasReference) continue;
    m << "| " << r.name << " | UNORM8 | " << cell(r.softvk8) << " | " << cell(r.lavapipe8) << " |\n";
    m << "| " << r.name << " | RGBA32F | " << cell(r.softvkFloat) << " | " << cell(r.lavapipeFloat) << " |\n";
  }
  return m.str();
}

bool writeReport(const std::string& dir, const std::vector<SceneReport>& scenes, std::string& error) {
  nlohmann::json j = nlohmann::json::array();
  for (const SceneReport& r : scenes) {
    const Comparison& c = r.comparison;
    j.push_back({{"scene", r.name},
                 {"passed", r.passed},
                 {"verdict", r.verdict},
                 {"error", r.error},
                 {"pixels", c.pixels},
                 {"coveredBoth", c.coveredBoth},
                 {"coverageMismatches", c.coverageMismatches},
                 {"identicalShare", c.identicalShare()},
                 {"withinOneLsbShareOfCovered", c.withinOneLsbShareOfCovered()},
                 {"maxDifference", c.maxDifference},
                 {"meanDifference", c.meanDifference},
                 {"psnr", c.psnr},
                 {"maxDepthDifference", c.maxDepthDifference},
                 {"depthOverOneUlp", c.depthUlpsOverOne},
                 {"stencilMismatches", c.stencilCompared ? nlohmann::json(c.stencilMismatches) : nlohmann::json(nullptr)},
                 {"histogram", std::vector<uint64_t>(c.histogram.begin(), c.histogram.begin() + 17)},
                 {"softvkMs", r.softvkMs},
                 {"lavapipeMs", r.lavapipeMs},
                 {"lavapipeDevice", r.lavapipeDevice},
                 {"validationErrors", r.validationErrors},
                 {"acceptedDifferences", r.acceptedRules},
                 {"reference", r.hasReference ? nlohmann::json{{"softvk", errorJson(r.softvk8)}, {"lavapipe", errorJson(r.lavapipe8)},
                                                               {"softvkFloat", errorJson(r.softvkFloat)},
                                                               {"lavapipeFloat", errorJson(r.lavapipeFloat)}}
                                              : nlohmann::json()},
                 {"images", {{"softvk", r.softvkPng}, {"lavapipe", r.lavapipePng}, {"difference", r.heatmapPng}}}});
  }
  std::ofstream js(dir + "/report.json");
  js << j.dump(2) << "\n";
  std::ostringstream h;
  h << "<!doctype html><html><head><meta charset=\"utf-8\"><title>softvk conformance report</title><style>"
       "body{font-family:sans-serif;margin:1em}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 6px;"
       "font-size:13px}img{max-width:320px;image-rendering:pixelated}.pass{color:#080}.fail{color:#c00}</style></head><body>"
       "<h1>softvk vs lavapipe</h1><p>Coverage from the depth buffers; colours compared as 8-bit RGBA. Heatmap: black equal, "
       "blue 1 LSB to red 16+ LSB, magenta covered by only one driver.</p><table><tr><th>scene</th><th>result</th>"
       "<th>coverage mismatches</th><th>identical</th><th>within 1 LSB (covered)</th><th>max diff</th><th>mean diff</th>"
       "<th>PSNR dB</th><th>max depth diff</th><th>softvk ms</th><th>lavapipe ms</th></tr>";
  for (const SceneReport& r : scenes) {
    const Comparison& c = r.comparison;
    h << "<tr><td>" << r.name << "</td><td class=\"" << (r.passed ? "pass\">pass" : "fail\">FAIL") << "</td><td>" << c.coverageMismatches
      << "</td><td>" << fmt(c.identicalShare() * 100, 5) << "%</td><td>" << fmt(c.withinOneLsbShareOfCovered() * 100, 5)
      << "%</td><td>" << c.maxDifference << "</td><td>" << fmt(c.meanDifference) << "</td><td>" << fmt(c.psnr) << "</td><td>"
      << fmt(c.maxDepthDifference) << "</td><td>" << fmt(r.softvkMs) << "</td><td>" << fmt(r.lavapipeMs) << "</td></tr>";
  }
  h << "</table>";
  if (std::any_of(scenes.begin(), scenes.end(), [](const SceneReport& r) { return r.hasReference; })) {
    h << "<h2>Error against the double-precision reference</h2><p>Absolute error per channel (mean / p99 / max / share within "
         "0.5/255 / pixels whose coverage differs from the exact one).</p><table><tr><th>scene</th><th>target</th><th>softvk</th>"
         "<th>lavapipe</th></tr>";
    for (const SceneReport& r : scenes) {
      if (!r.hasReference) continue;
      h << "<tr><td>" << r.name << "</td><td>UNORM8</td><td>" << cell(r.softvk8) << "</td><td>" << cell(r.lavapipe8) << "</td></tr>";
      h << "<tr><td>" << r.name << "</td><td>RGBA32F</td><td>" << cell(r.softvkFloat) << "</td><td>" << cell(r.lavapipeFloat) << "</td></tr>";
    }
    h << "</table>";
  }
  for (const SceneReport& r : scenes) {
    h << "<h2>" << r.name << "</h2><p>" << r.verdict << "</p>";
    if (!r.acceptedRules.empty()) {
      h << "<p>Accepted differences that can apply:</p><ul>";
      for (const std::string& rule : r.acceptedRules) h << "<li>" << rule << "</li>";
      h << "</ul>";
    }
    if (!r.error.empty()) continue;
    h << "<table><tr><th>softvk</th><th>lavapipe</th><th>difference</th></tr><tr>";
    for (const std::string& f : {r.softvkPng, r.lavapipePng, r.heatmapPng}) {
      h << "<td><img src=\"data:image/png;base64," << base64(readFile(dir + "/" + f)) << "\"></td>";
    }
    h << "</tr></table><p>Histogram of the per-pixel max channel difference (0..16 LSB): ";
    for (int k = 0; k <= 16; ++k) h << r.comparison.histogram[size_t(k)] << (k < 16 ? " " : "");
    h << "</p>";
  }
  h << "</body></html>\n";
  std::ofstream html(dir + "/report.html");
  html << h.str();
  if (!js || !html) {
    error = "cannot write the report into " + dir;
    return false;
  }
  return true;
}

}  // namespace softvk::conformance
