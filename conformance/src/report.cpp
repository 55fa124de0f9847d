#include "softvk/conformance/report.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <algorithm>
#include <cstdlib>
#include <sstream>

#include <nlohmann/json.hpp>

#include "softvk/scene/files.hpp"
#include "softvk/version.hpp"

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

namespace {
std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}
std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!trim(item).empty()) out.push_back(trim(item));
  }
  return out;
}
bool parseEffects(AcceptedDifference& d, std::string& error) {
  const std::vector<std::string> items = splitList(d.effects);
  if (items.empty()) {
    error = "no effects (expected colour<=N, depth, coverage or stencil)";
    return false;
  }
  for (const std::string& e : items) {
    if (e == "depth") {
      d.depth = true;
    } else if (e.rfind("share<=", 0) == 0 && e.size() > 8 && e.back() == '%') {
      char* end = nullptr;
      const std::string number = e.substr(7, e.size() - 8);
      const double v = std::strtod(number.c_str(), &end);
      if (end != number.c_str() + number.size() || !(v >= 0 && v <= 100)) {
        error = "share cap \"" + e + "\" is not a percentage in [0, 100]";
        return false;
      }
      d.maxShare = v / 100;
    }
    else if (e == "coverage") d.coverage = true;
    else if (e == "at-threshold") d.atThreshold = true;
    else if (e == "stencil") d.stencil = true;
    else if (e.rfind("colour<=", 0) == 0 && e.size() > 8 && e.size() <= 11 &&
             e.find_first_not_of("0123456789", 8) == std::string::npos) {
      d.colourLsb = uint32_t(std::stoul(e.substr(8)));
    } else {
      error = "unknown effect \"" + e + "\" (expected colour<=N, depth, coverage, stencil, at-threshold or share<=X%)";
      return false;
    }
  }
  return true;
}
}  // namespace

bool loadAcceptedDifferences(const std::string& path, std::vector<AcceptedDifference>& out, std::string& error) {
  out.clear();
  std::ifstream in(path);
  if (!in) {
    error = path + ": cannot open";
    return false;
  }
  std::string line;
  for (uint32_t number = 1; std::getline(in, line); ++number) {
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    AcceptedDifference d;
    std::string why;
    if (!parseAcceptedDifference(line, d, why)) {
      error = path + ":" + std::to_string(number) + ": " + why;
      return false;
    }
    d.line = number;
    out.push_back(std::move(d));
  }
  return true;
}

bool parseAcceptedDifference(const std::string& line, AcceptedDifference& d, std::string& error) {
  std::vector<std::string> columns;
  size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const size_t bar = line.find('|', start);
    if (bar == std::string::npos) break;
    columns.push_back(trim(line.substr(start, bar - start)));
    start = bar + 1;
  }
  columns.push_back(trim(line.substr(start)));
  if (columns.size() != 4) {
    error = "expected 4 columns \"scenes | rule | effects | reason\", found " + std::to_string(columns.size());
    return false;
  }
  d = {columns[0], columns[1], columns[2], columns[3]};
  const std::vector<std::string> keys = splitList(d.scenes);
  for (const std::string& key : keys) {
    if (key.front() != '[') continue;
    const auto named = std::find_if(std::begin(kFeatureNames), std::end(kFeatureNames), [&](const FeatureName& n) { return key == n.name; });
    if (named == std::end(kFeatureNames)) {
      error = "unknown feature " + key + " (expected [blend], [linear-filter], [mipmaps], [srgb-texture], [unorm8], [d24], [lighting], [cel] or [shadows])";
      return false;
    }
    d.features |= named->bit;
  }
  if (d.scenes.empty() || d.rule.empty() || d.reason.empty()) {
    error = "empty scenes, rule or reason column";
    return false;
  }
  return parseEffects(d, error);
}

std::vector<std::string> planFeatures(const scene::FramePlan& plan) {
  uint16_t bits = frameFeatures(plan);
  for (const scene::PlanPass& pass : plan.passes) {
    if (pass.shadowPass) continue;
    for (const scene::PlanDraw& d : pass.draws) bits |= drawFeatures(plan, d);
  }
  std::vector<std::string> f;
  for (const FeatureName& n : kFeatureNames) {
    if (bits & n.bit) f.push_back(n.name);
  }
  return f;
}

std::vector<const AcceptedDifference*> rulesFor(const std::vector<AcceptedDifference>& all, const std::string& sceneName,
                                                const std::vector<std::string>& features) {
  std::vector<const AcceptedDifference*> out;
  for (const AcceptedDifference& d : all) {
    bool match = false;
    for (const std::string& key : splitList(d.scenes)) {
      if (key.front() == '[') {
        match = match || std::find(features.begin(), features.end(), key) != features.end();
      } else {
        match = match || key == sceneName;
      }
    }
    if (match) out.push_back(&d);
  }
  return out;
}

Attribution attribute(const Comparison& c, const std::vector<const AcceptedDifference*>& rules) {
  Attribution a;
  for (const AcceptedDifference* d : rules) a.rules.push_back({d->rule});
  a.pixels = c.pixelFlags.size();
  const double pixels = double(a.pixels);
  size_t i = 0;  // the pixel being attributed
  auto first = [&](auto explains) -> RuleCount* {
    for (size_t k = 0; k < rules.size(); ++k) {
      const bool featureHere = rules[k]->features == 0 || c.pixelFeatures.size() != c.pixelFlags.size() ||
                               (c.pixelFeatures[i] & rules[k]->features) != 0;
      const bool thresholdHere = !rules[k]->atThreshold || (c.pixelAtThreshold.size() == c.pixelFlags.size() && c.pixelAtThreshold[i] != 0);
      const bool here = featureHere && thresholdHere;
      if (here && explains(*rules[k]) && double(a.rules[k].total() + 1) <= rules[k]->maxShare * pixels) return &a.rules[k];
    }
    return nullptr;
  };
  for (; i < c.pixelFlags.size(); ++i) {
    const uint8_t flags = c.pixelFlags[i];
    const uint32_t diff = c.pixelDifference[i];
    if (flags == 0 && diff == 0) continue;
    if (flags & Comparison::kCoverageMismatch) {
      if (RuleCount* r = first([](const AcceptedDifference& d) { return d.coverage; })) ++r->coverage;
      else ++a.unexplainedCoverage;
    } else if (diff > 0) {  // colour of a pixel both cover (or neither)
      if (RuleCount* r = first([&](const AcceptedDifference& d) { return d.colourLsb >= diff; })) {
        ++r->colour;
        r->maxColour = std::max(r->maxColour, diff);
      } else {
        ++(diff > 1 ? a.unexplainedColourOverOneLsb : a.unexplainedColourOneLsb);
        a.maxUnexplainedColour = std::max(a.maxUnexplainedColour, diff);
      }
    }
    if (flags & Comparison::kDepthOverOneUlp) {
      if (RuleCount* r = first([](const AcceptedDifference& d) { return d.depth; })) ++r->depth;
      else ++a.unexplainedDepth;
    }
    if (flags & Comparison::kStencilMismatch) {
      if (RuleCount* r = first([](const AcceptedDifference& d) { return d.stencil; })) ++r->stencil;
      else ++a.unexplainedStencil;
    }
  }
  return a;
}

std::string describe(const Attribution& a) {
  std::string s;
  auto add = [&](const char* what, uint64_t n) {
    if (n) s += std::string(s.empty() || s.back() == ':' ? " " : ", ") + what + " " + std::to_string(n);
  };
  for (const RuleCount& r : a.rules) {
    if (!(r.coverage || r.colour || r.depth || r.stencil)) continue;
    if (!s.empty()) s += "; ";
    s += r.rule;
    s += ":";
    add("coverage", r.coverage);
    add("colour", r.colour);
    if (r.colour) s += " (max " + std::to_string(r.maxColour) + " LSB)";
    add("depth", r.depth);
    add("stencil", r.stencil);
    if (a.pixels) s += " = " + fmt(100.0 * double(r.total()) / double(a.pixels), 3) + "%";
  }
  if (!s.empty()) s += "; ";
  s += "unexplained:";
  const size_t before = s.size();
  add("coverage", a.unexplainedCoverage);
  add("colour 1 LSB", a.unexplainedColourOneLsb);
  add("colour >1 LSB", a.unexplainedColourOverOneLsb);
  add("depth", a.unexplainedDepth);
  add("stencil", a.unexplainedStencil);
  if (s.size() == before) s += " none";
  else if (a.maxUnexplainedColour > 1) s += " (max " + std::to_string(a.maxUnexplainedColour) + " LSB)";
  return s;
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
  const uint64_t unexplained = r.attribution.unexplainedBeyondTolerance();
  r.passed = mismatch <= t.maxCoverageMismatchShare && within >= t.minWithinOneLsbShare && r.validationErrors == 0 &&
             (unexplained == 0 || !t.requireExplained);
  // Limits as given (0.99999 is 99.999%, not a rounded 100%).
  r.verdict = "coverage mismatches " + std::to_string(c.coverageMismatches) + " (" + fmt(mismatch * 100, 3) + "% of covered, limit " +
              fmt(t.maxCoverageMismatchShare * 100, 10) + "%), within 1 LSB " + fmt(within * 100, 5) + "% (limit " +
              fmt(t.minWithinOneLsbShare * 100, 10) + "%)" +
              (c.ulpsCompared ? ", float colour max " + std::to_string(c.maxColourUlps) + " ULPs (" + std::to_string(c.overOneUlp) +
                                    " px over 1)" : "") + "; " + describe(r.attribution) +
              (unexplained && t.requireExplained ? " (every mismatch beyond 1 LSB must fall under a rule)" : "") + (r.validationErrors ? ", validation errors " + std::to_string(r.validationErrors) : "");
}

namespace {
nlohmann::json errorJson(const ErrorStats& e) {
  return {{"mean", e.mean}, {"p99", e.p99}, {"max", e.max}, {"withinHalfLsb", e.withinHalfLsb},
          {"coverageDifferences", e.coverageDifferences}, {"samples", e.samples}};
}
nlohmann::json attributionJson(const Attribution& a) {
  nlohmann::json rules = nlohmann::json::array();
  for (const RuleCount& r : a.rules) {
    rules.push_back({{"rule", r.rule}, {"coverage", r.coverage}, {"colour", r.colour}, {"depth", r.depth}, {"stencil", r.stencil}});
  }
  return {{"rules", rules},
          {"unexplained",
           {{"coverage", a.unexplainedCoverage}, {"colourOneLsb", a.unexplainedColourOneLsb},
            {"colourOverOneLsb", a.unexplainedColourOverOneLsb}, {"maxColour", a.maxUnexplainedColour},
            {"depth", a.unexplainedDepth}, {"stencil", a.unexplainedStencil}}}};
}
nlohmann::json accuracyJson(const SceneReport::Accuracy& a) {
  if (!a.measured) return {{"note", a.note}};
  return {{"softvk", errorJson(a.softvk8)}, {"lavapipe", errorJson(a.lavapipe8)}, {"softvkFloat", errorJson(a.softvkFloat)},
          {"lavapipeFloat", errorJson(a.lavapipeFloat)}};
}
std::string cell(const ErrorStats& e) {
  return fmt(e.mean, 3) + " / " + fmt(e.p99, 3) + " / " + fmt(e.max, 3) + " / " + fmt(100 * e.withinHalfLsb, 5) + "% / " +
         std::to_string(e.coverageDifferences);
}
}  // namespace

std::string accuracyMarkdown(const std::vector<SceneReport>& scenes) {
  std::ostringstream m;
  m << "| scene | target | softvk vs oracle: mean / p99 / max / within ½ LSB / coverage diff | lavapipe vs oracle | "
       "mean vs functor reference: softvk / lavapipe |\n";
  m << "|---|---|---|---|---|\n";
  auto oracleCell = [](const SceneReport::Accuracy& a, const ErrorStats& e) { return a.measured ? cell(e) : "not measured: " + a.note; };
  auto functorCell = [](const SceneReport::Accuracy& a, const ErrorStats& s, const ErrorStats& l) {
    return a.measured ? fmt(s.mean, 3) + " / " + fmt(l.mean, 3) : "not measured: " + a.note;
  };
  for (const SceneReport& r : scenes) {
    if (!r.hasAccuracy()) continue;
    const SceneReport::Accuracy &o = r.oracle, &f = r.functorReference;
    m << "| " << r.name << " | UNORM8 | " << oracleCell(o, o.softvk8) << " | " << oracleCell(o, o.lavapipe8) << " | "
      << functorCell(f, f.softvk8, f.lavapipe8) << " |\n";
    m << "| " << r.name << " | RGBA32F | " << oracleCell(o, o.softvkFloat) << " | " << oracleCell(o, o.lavapipeFloat) << " | "
      << functorCell(f, f.softvkFloat, f.lavapipeFloat) << " |\n";
  }
  return m.str();
}

namespace {
// The oracle's figures as an HTML table, when any scene was measured.
template <class Out>
void accuracyHtml(Out& h, const std::vector<SceneReport>& scenes) {
  if (!std::any_of(scenes.begin(), scenes.end(), [](const SceneReport& r) { return r.hasAccuracy(); })) return;
  h << "<h2>Error against the oracle</h2><p>Absolute error per channel against <a href=\"shading.md\">shading.md</a> computed in double "
       "(mean / p99 / max / share within 0.5/255 / pixels whose coverage differs from the oracle's).</p>"
       "<table><tr><th>scene</th><th>target</th><th>softvk</th><th>lavapipe</th></tr>";
  for (const SceneReport& r : scenes) {
    if (!r.hasAccuracy()) continue;
    const SceneReport::Accuracy& o = r.oracle;
    if (!o.measured) {
      h << "<tr><td>" << r.name << "</td><td colspan=\"3\">not measured: " << o.note << "</td></tr>";
      continue;
    }
    h << "<tr><td>" << r.name << "</td><td>UNORM8</td><td>" << cell(o.softvk8) << "</td><td>" << cell(o.lavapipe8) << "</td></tr>";
    h << "<tr><td>" << r.name << "</td><td>RGBA32F</td><td>" << cell(o.softvkFloat) << "</td><td>" << cell(o.lavapipeFloat) << "</td></tr>";
  }
  h << "</table>";
}
// What was compared with what: the drivers' versions and whether the
// validation layer watched lavapipe.
template <class Out>
void runInfoHtml(Out& h, const std::vector<SceneReport>& scenes) {
  std::string device = "not run";
  bool validation = !scenes.empty();
  uint64_t errors = 0;
  for (const SceneReport& r : scenes) {
    if (!r.lavapipeDevice.empty() && device == "not run") device = r.lavapipeDevice;
    validation = validation && r.validationRan;
    errors += r.validationErrors;
  }
  h << "<p>softvk " << kVersion << " against lavapipe: " << device << ". Validation: "
    << (validation ? "VK_LAYER_KHRONOS_validation on for every scene, " + std::to_string(errors) + " error(s)"
                   : std::string("off (softvk compare --validation turns it on)"))
    << ".</p><p>Coverage from the depth buffers; colours compared as 8-bit RGBA. Heatmap: black equal, blue 1 LSB to red 16+ "
       "LSB, magenta covered by only one driver. The rules that explain differences cite sections of "
       "<a href=\"lavapipe-rules.md\">lavapipe-rules.md</a>; the shading formulas are in <a href=\"shading.md\">shading.md</a> "
       "and the accuracy figures in <a href=\"accuracy.md\">accuracy.md</a> (all beside this report).</p>";
}

struct Column {
  const char* name;
  const char* help;
};
constexpr Column kColumns[] = {
    {"scene", "the scene file or built-in scene compared"},
    {"result", "pass: within the tolerance and every mismatch beyond 1 LSB explained by a rule"},
    {"coverage mismatches", "pixels one driver covers and the other does not (from the depth buffers)"},
    {"identical", "share of all pixels whose RGBA8 colours are equal"},
    {"within 1 LSB (covered)", "share of the pixels both drivers cover whose channels differ by at most 1 in 255"},
    {"max diff", "largest channel difference in 8-bit steps"},
    {"mean diff", "mean channel difference in 8-bit steps over all pixels"},
    {"PSNR dB", "peak signal-to-noise ratio of lavapipe's image against softvk's"},
    {"max depth diff", "largest depth difference where both cover"},
    {"softvk ms", "wall time of softvk rendering the scene once, from its plan to the read-back images, set-up included (not a "
                  "benchmark: softvk bench measures speed)"},
    {"lavapipe ms", "the same for lavapipe, including creating its Vulkan instance and device and compiling the scene's "
                    "shaders, which dominate (not a benchmark)"},
};

template <class Out>
void summaryHtml(Out& h, const std::vector<SceneReport>& scenes) {
  h << "<table id=\"summary\"><tr>";
  for (const Column& c : kColumns) h << "<th title=\"" << c.help << "\">" << c.name << "</th>";
  h << "</tr>";
  for (const SceneReport& r : scenes) {
    const Comparison& c = r.comparison;
    h << "<tr><td>" << r.name << "</td><td class=\"" << (r.passed ? "pass\">pass" : "fail\">FAIL") << "</td><td>" << c.coverageMismatches
      << "</td><td>" << fmt(c.identicalShare() * 100, 5) << "%</td><td>" << fmt(c.withinOneLsbShareOfCovered() * 100, 5)
      << "%</td><td>" << c.maxDifference << "</td><td>" << fmt(c.meanDifference) << "</td><td>" << fmt(c.psnr) << "</td><td>"
      << fmt(c.maxDepthDifference) << "</td><td>" << fmt(r.softvkMs) << "</td><td>" << fmt(r.lavapipeMs) << "</td></tr>";
  }
  h << "</table><dl>";
  for (const Column& c : kColumns) h << "<dt>" << c.name << "</dt><dd>" << c.help << "</dd>";
  h << "</dl>";
}

// The rules that explained pixels of this scene, with their counts and
// reasons; the rules that could apply but explained none are only counted.
template <class Out>
void firedRulesHtml(Out& h, const SceneReport& r) {
  const Attribution& a = r.attribution;
  auto reasonOf = [&](const std::string& rule) {
    for (const std::string& entry : r.acceptedRules) {
      if (entry.rfind(rule + ": ", 0) == 0) return entry.substr(rule.size() + 2);
    }
    return std::string();
  };
  size_t idle = 0;
  h << "<p>Mismatching pixels by rule (each pixel counted under the first listed rule that explains its kind and size):</p>"
       "<table class=\"rules\"><tr><th>rule</th><th>coverage</th><th>colour</th><th>depth &gt;1 ULP</th><th>stencil</th>"
       "<th>share of the image</th><th>why</th></tr>";
  for (const RuleCount& rc : a.rules) {
    if (rc.total() == 0) {
      ++idle;
      continue;
    }
    h << "<tr><td>" << rc.rule << "</td><td>" << rc.coverage << "</td><td>" << rc.colour;
    if (rc.colour) h << " (max " << rc.maxColour << " LSB)";
    h << "</td><td>" << rc.depth << "</td><td>" << rc.stencil << "</td><td>"
      << (a.pixels ? fmt(100.0 * double(rc.total()) / double(a.pixels), 3) + "%" : std::string("-")) << "</td><td>"
      << reasonOf(rc.rule) << "</td></tr>";
  }
  h << "<tr><td><b>unexplained</b></td><td>" << a.unexplainedCoverage << "</td><td>" << a.unexplainedColourOneLsb << " at 1 LSB, "
    << a.unexplainedColourOverOneLsb << " over</td><td>" << a.unexplainedDepth << "</td><td>" << a.unexplainedStencil
    << "</td><td></td><td></td></tr></table>";
  if (idle > 0) h << "<p>" << idle << " other rule(s) could apply to this scene and explained no pixel.</p>";
}

template <class Out>
void sceneHtml(Out& h, const std::string& dir, const SceneReport& r) {
  h << "<h2>" << r.name << "</h2><p>" << r.verdict << "</p>";
  if (!r.error.empty()) return;
  firedRulesHtml(h, r);
  h << "<table><tr><th>softvk</th><th>lavapipe</th><th>difference</th></tr><tr>";
  for (const std::string& f : {r.softvkPng, r.lavapipePng, r.heatmapPng}) {
    h << "<td><img alt=\"" << f << "\" src=\"data:image/png;base64," << base64(readFile(dir + "/" + f)) << "\"></td>";
  }
  h << "</tr></table><p>Histogram of the per-pixel max channel difference (0..16 LSB): ";
  for (int k = 0; k <= 16; ++k) h << r.comparison.histogram[size_t(k)] << (k < 16 ? " " : "");
  h << "</p>";
}
}  // namespace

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
                 {"colourMaxUlps", c.ulpsCompared ? nlohmann::json(c.maxColourUlps) : nlohmann::json(nullptr)},
                 {"colourOverOneUlp", c.ulpsCompared ? nlohmann::json(c.overOneUlp) : nlohmann::json(nullptr)},
                 {"stencilMismatches", c.stencilCompared ? nlohmann::json(c.stencilMismatches) : nlohmann::json(nullptr)},
                 {"histogram", std::vector<uint64_t>(c.histogram.begin(), c.histogram.begin() + 17)},
                 {"softvkMs", r.softvkMs},
                 {"lavapipeMs", r.lavapipeMs},
                 {"lavapipeDevice", r.lavapipeDevice},
                 {"validationErrors", r.validationErrors},
                 {"acceptedDifferences", r.acceptedRules},
                 {"attribution", attributionJson(r.attribution)},
                 {"oracle", accuracyJson(r.oracle)},
                 {"functorReference", accuracyJson(r.functorReference)},
                 {"images", {{"softvk", r.softvkPng}, {"lavapipe", r.lavapipePng}, {"difference", r.heatmapPng}}}});
  }
  if (std::string failed = scene::writeTextFile(dir + "/report.json", j.dump(2) + "\n"); !failed.empty()) {
    error = "cannot write the report: " + failed;
    return false;
  }
  std::ostringstream h;
  h << "<!doctype html><html><head><meta charset=\"utf-8\"><title>softvk conformance report</title><style>"
       "body{font-family:sans-serif;margin:1em}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 6px;"
       "font-size:13px}th[title]{text-decoration:underline dotted}img{max-width:320px;image-rendering:pixelated}"
       ".pass{color:#080}.fail{color:#c00}dt{font-weight:bold}#broken{color:#c00}</style></head><body>"
       "<h1>softvk vs lavapipe</h1>";
  runInfoHtml(h, scenes);
  summaryHtml(h, scenes);
  accuracyHtml(h, scenes);
  for (const SceneReport& r : scenes) sceneHtml(h, dir, r);
  // Says so on the page when an image fails to load, and records the count
  // (what the browser test reads).
  h << "<script>window.addEventListener('load',function(){var im=document.images,ok=0;for(var i=0;i<im.length;i++)"
       "if(im[i].complete&&im[i].naturalWidth>0)ok++;document.body.setAttribute('data-images-loaded',ok+' of '+im.length);"
       "if(ok<im.length){var p=document.createElement('p');p.id='broken';p.textContent=(im.length-ok)+' image(s) failed to load';"
       "document.body.insertBefore(p,document.body.firstChild);}});</script>";
  h << "</body></html>\n";
  if (std::string failed = scene::writeTextFile(dir + "/report.html", h.str()); !failed.empty()) {
    error = "cannot write the report: " + failed;
    return false;
  }
  for (const ShippedDoc& d : shippedDocs()) {
    if (std::string failed = scene::writeTextFile(dir + "/" + std::string(d.name), std::string(d.text)); !failed.empty()) {
      error = "cannot write the report: " + failed;
      return false;
    }
  }
  return true;
}

}  // namespace softvk::conformance
