// Sweep expansion: grid product order, cases (named override groups), random sampling
// determinism, run ids, and located errors for invalid sweeps (file, line, section, key).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "batch/summary.hpp"
#include "batch/sweep.hpp"
#include "sim/scenario.hpp"

namespace ibvs::batch {
namespace {
namespace fs = std::filesystem;

const std::string kBase = std::string(IBVS_SOURCE_DIR) + "/scenarios/thesis/nmpc.yaml";

Sweep Parse(const std::string& body) {
  return ParseSweep("base: " + kBase + "\n" + body, "test.yaml", "");
}

/// The SweepError message of parsing (and, with validate, loading every run), or "".
std::string ErrorOf(const std::string& body, bool validate = false) {
  try {
    const Sweep s = Parse(body);
    if (validate) ValidateSweep(s);
  } catch (const SweepError& e) {
    return e.what();
  }
  return "";
}

std::string ParseSweepError(const std::string& text) {
  try {
    ParseSweep(text, "x/test.yaml", "/nonexistent");
  } catch (const SweepError& e) {
    return e.what();
  }
  return "";
}

void ExpectMentions(const std::string& msg, const std::vector<std::string>& parts) {
  EXPECT_FALSE(msg.empty()) << "expected an error";
  for (const std::string& p : parts)
    EXPECT_NE(msg.find(p), std::string::npos) << msg << " lacks " << p;
}

std::string Override(const SweepRun& r, const std::string& key) {
  for (const std::string& o : r.overrides) {
    if (o.rfind(key + "=", 0) == 0) return o.substr(key.size() + 1);
  }
  return "<absent>";
}

TEST(SweepIds, ZeroPaddedToAtLeastFourDigits) {
  EXPECT_EQ(RunId(0, 8), "r0000");
  EXPECT_EQ(RunId(7, 8), "r0007");
  EXPECT_EQ(RunId(9999, 10000), "r9999");
  EXPECT_EQ(RunId(5, 10001), "r00005");
  EXPECT_EQ(RunId(10000, 10001), "r10000");
}

TEST(SweepGrid, CartesianProductFirstKeySlowest) {
  const Sweep s = Parse(
      "grid:\n"
      "  controller.type: [nmpc, empc]\n"
      "  initial.position_ned: [[-1, -0.6, -3], [0.5, 0.5, -2]]\n"
      "  duration_s: [1, 2, 3]\n");
  ASSERT_EQ(s.runs.size(), 12u);
  EXPECT_EQ(s.varying_keys,
            (std::vector<std::string>{"controller.type", "initial.position_ned", "duration_s"}));
  for (size_t i = 0; i < s.runs.size(); ++i) {
    EXPECT_EQ(s.runs[i].index, static_cast<int>(i));
    EXPECT_EQ(s.runs[i].id, RunId(static_cast<int>(i), 12));
  }
  EXPECT_EQ(s.runs[0].overrides,
            (std::vector<std::string>{"controller.type=nmpc", "initial.position_ned=[-1, -0.6, -3]",
                                      "duration_s=1"}));
  EXPECT_EQ(Override(s.runs[1], "duration_s"), "2");
  EXPECT_EQ(Override(s.runs[3], "initial.position_ned"), "[0.5, 0.5, -2]");
  EXPECT_EQ(Override(s.runs[3], "duration_s"), "1");
  EXPECT_EQ(Override(s.runs[5], "controller.type"), "nmpc");
  EXPECT_EQ(Override(s.runs[6], "controller.type"), "empc");
  EXPECT_EQ(Override(s.runs[11], "duration_s"), "3");
  // Every combination exactly once.
  std::set<std::vector<std::string>> distinct;
  for (const SweepRun& r : s.runs) distinct.insert(r.overrides);
  EXPECT_EQ(distinct.size(), 12u);
  // The varying values, as the summary shows them.
  EXPECT_EQ(s.runs[6].varying[0], (std::pair<std::string, std::string>{"controller.type", "empc"}));
}

TEST(SweepSet, FixedOverridesFirstAndNestedMapsFlattened) {
  const Sweep s = Parse(
      "set:\n"
      "  duration_s: 2\n"
      "  camera: {width: 240, height: 240}\n"
      "  camera.pixel_size_m: 1.633e-5\n"
      "grid: {controller.type: [nmpc]}\n");
  ASSERT_EQ(s.runs.size(), 1u);
  EXPECT_EQ(s.runs[0].overrides,
            (std::vector<std::string>{"duration_s=2", "camera.width=240", "camera.height=240",
                                      "camera.pixel_size_m=1.633e-5", "controller.type=nmpc"}));
  EXPECT_EQ(s.varying_keys, std::vector<std::string>{"controller.type"});
  // No grid or random: one run with the fixed overrides.
  EXPECT_EQ(Parse("set: {duration_s: 2}\n").runs.size(), 1u);
}

const char* const kRandom =
    "grid: {controller.type: [nmpc, empc]}\n"
    "random:\n"
    "  initial.position_ned: [{uniform: [-1.2, 1.2]}, {uniform: [-0.8, 0.8]}, -3]\n"
    "  initial.euler_rpy: [0, 0, {uniform: [-0.3, 0.3]}]\n"
    "  observer.init: {choice: [zero, first_measurement]}\n"
    "  duration_s: {uniform: [1, 2]}\n"
    "count: 5\n";

std::vector<double> Numbers(const std::string& flow) {
  std::vector<double> v;
  std::string s = flow;
  for (char& c : s) {
    if (c == '[' || c == ']' || c == ',') c = ' ';
  }
  std::istringstream in(s);
  double x;
  while (in >> x) v.push_back(x);
  return v;
}

TEST(SweepRandom, SeedDeterminesTheSamplesAndRangesHold) {
  const Sweep a = Parse(std::string(kRandom) + "seed: 7\n");
  const Sweep b = Parse(std::string(kRandom) + "seed: 7\n");
  const Sweep c = Parse(std::string(kRandom) + "seed: 8\n");
  ASSERT_EQ(a.runs.size(), 10u);
  bool any_differs = false;
  for (size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(a.runs[i].overrides, b.runs[i].overrides);
    any_differs = any_differs || a.runs[i].overrides != c.runs[i].overrides;
    const std::vector<double> p = Numbers(Override(a.runs[i], "initial.position_ned"));
    ASSERT_EQ(p.size(), 3u);
    EXPECT_GE(p[0], -1.2);
    EXPECT_LE(p[0], 1.2);
    EXPECT_GE(p[1], -0.8);
    EXPECT_LE(p[1], 0.8);
    EXPECT_EQ(p[2], -3);
    const std::vector<double> e = Numbers(Override(a.runs[i], "initial.euler_rpy"));
    ASSERT_EQ(e.size(), 3u);
    EXPECT_EQ(e[0], 0);
    EXPECT_LE(std::abs(e[2]), 0.3);
    const std::string init = Override(a.runs[i], "observer.init");
    EXPECT_TRUE(init == "zero" || init == "first_measurement") << init;
    const double d = std::stod(Override(a.runs[i], "duration_s"));
    EXPECT_GE(d, 1);
    EXPECT_LT(d, 2);
  }
  EXPECT_TRUE(any_differs) << "another seed should give other samples";
  // Samples differ from each other, and sample k is shared by every grid combination
  // (run = g * count + k), so controllers are compared on the same initial conditions.
  EXPECT_NE(Override(a.runs[0], "initial.position_ned"),
            Override(a.runs[1], "initial.position_ned"));
  for (size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(Override(a.runs[k], "controller.type"), "nmpc");
    EXPECT_EQ(Override(a.runs[5 + k], "controller.type"), "empc");
    EXPECT_EQ(Override(a.runs[k], "initial.position_ned"),
              Override(a.runs[5 + k], "initial.position_ned"));
  }
  // Both choices appear over enough samples.
  const Sweep many =
      Parse("random: {observer.init: {choice: [zero, first_measurement]}}\ncount: 40\n");
  std::set<std::string> seen;
  for (const SweepRun& r : many.runs) seen.insert(Override(r, "observer.init"));
  EXPECT_EQ(seen.size(), 2u);
}

TEST(SweepRandom, GeneratorIsPinned) {
  // splitmix64 is defined by its arithmetic: these texts must never change (old sweeps must
  // expand to the same runs). Numbers are rounded to `digits` significant digits.
  const Sweep s = Parse("random: {duration_s: {uniform: [0, 1]}}\ncount: 2\nseed: 1\n");
  const Sweep d3 = Parse("random: {duration_s: {uniform: [0, 1]}}\ncount: 2\nseed: 1\ndigits: 3\n");
  ASSERT_EQ(s.runs.size(), 2u);
  const std::string v0 = Override(s.runs[0], "duration_s");
  EXPECT_EQ(v0, "0.36819");
  EXPECT_EQ(Override(s.runs[1], "duration_s"), "0.139282");
  EXPECT_LE(Override(d3.runs[0], "duration_s").size(), 5u);
}

TEST(SweepErrors, UnknownTopLevelKeyNamesFileLineAndKey) {
  ExpectMentions(ErrorOf("gird: {duration_s: [1, 2]}\n"),
                 {"test.yaml:2", "unknown sweep key 'gird'", "grid"});
}

TEST(SweepErrors, StructureErrorsAreLocated) {
  ExpectMentions(ErrorOf("grid: {duration_s: 3}\n"),
                 {"test.yaml:2", "grid key 'duration_s'", "list of values"});
  ExpectMentions(ErrorOf("grid: {duration_s: []}\n"), {"grid key 'duration_s'", "non-empty"});
  ExpectMentions(ErrorOf("random: {duration_s: {uniform: [1, 2]}}\n"), {"key 'count'", "required"});
  ExpectMentions(ErrorOf("random: {duration_s: {uniform: [2, 1]}}\ncount: 2\n"),
                 {"random key 'duration_s'", "lo <= hi"});
  ExpectMentions(ErrorOf("random: {duration_s: {normal: [0, 1]}}\ncount: 2\n"),
                 {"random key 'duration_s'", "uniform", "choice"});
  ExpectMentions(ErrorOf("random: {duration_s: {uniform: [0, 1]}}\ncount: 0\n"),
                 {"key 'count'", ">= 1"});
  ExpectMentions(ErrorOf("count: 3\n"), {"key 'count'", "random"});
  ExpectMentions(ErrorOf("set: {duration_s: 2}\ngrid: {duration_s: [1, 2]}\n"),
                 {"key 'duration_s'", "more than once"});
  ExpectMentions(ParseSweepError("base: no/such.yaml\n"),
                 {"x/test.yaml:1", "key 'base'", "no/such.yaml"});
}

TEST(SweepErrors, InvalidScenarioKeysAndValuesNameTheSweepFileAndKey) {
  // Keys and values are checked by the scenario loader, run by run.
  ExpectMentions(
      ErrorOf("set: {duration_s: 2}\ngrid:\n  camera.widht: [240, 320]\n", true),
      {"test.yaml:4", "grid key 'camera.widht'", "run r0000", "unknown key 'camera.widht'"});
  ExpectMentions(ErrorOf("grid:\n  camera.width: [240, wide]\n", true),
                 {"test.yaml:3", "grid key 'camera.width'", "run r0001", "expected an integer"});
  ExpectMentions(ErrorOf("set:\n  controller: {type: fuzzy}\n", true),
                 {"test.yaml:3", "set key 'controller.type'", "expected one of"});
  ExpectMentions(ErrorOf("random: {vehicle.mass_kg: {uniform: [-2, -1]}}\ncount: 1\n", true),
                 {"random key 'vehicle.mass_kg'", "expected a number > 0"});
  EXPECT_EQ(ErrorOf("grid: {camera.width: [240, 320]}\n", true), "");
}

// ---- cases: named override groups, one more grid dimension per factor ----

const char* const kCases =
    "set:\n"
    "  duration_s: 2\n"
    "  observer: {init: zero}\n"
    "grid:\n"
    "  controller.type: [nmpc, empc]\n"
    "  camera.latency_frames: [0, 3]\n"
    "cases:\n"
    "  estimator:\n"
    "    - {name: high_gain, set: {observer.velocity_source: high_gain}}\n"
    "    - {name: true_velocity, set: {observer: {velocity_source: \"true\", init: "
    "first_measurement}}}\n"
    "    - {name: baseline}\n"
    "random: {initial.position_ned: [{uniform: [-1, 1]}, 0, -3]}\n"
    "count: 2\n"
    "seed: 3\n";

std::string Varying(const SweepRun& r, const std::string& key) {
  for (const auto& kv : r.varying) {
    if (kv.first == key) return kv.second;
  }
  return "<absent>";
}

TEST(SweepCases, EachFactorIsOneMoreGridDimensionAfterTheGridKeys) {
  const Sweep s = Parse(kCases);
  // 2 controllers x 2 latencies x 3 levels x 2 samples.
  ASSERT_EQ(s.runs.size(), 24u);
  EXPECT_EQ(s.varying_keys, (std::vector<std::string>{"controller.type", "camera.latency_frames",
                                                      "estimator", "initial.position_ned"}));
  const std::vector<std::string> levels{"high_gain", "true_velocity", "baseline"};
  for (size_t i = 0; i < s.runs.size(); ++i) {
    const SweepRun& r = s.runs[i];
    // index = ((controller * 2 + latency) * 3 + level) * count + k.
    const size_t k = i % 2, level = (i / 2) % 3, latency = (i / 6) % 2, controller = i / 12;
    EXPECT_EQ(r.id, RunId(static_cast<int>(i), 24));
    EXPECT_EQ(Varying(r, "controller.type"), controller ? "empc" : "nmpc") << r.id;
    EXPECT_EQ(Varying(r, "camera.latency_frames"), latency ? "3" : "0") << r.id;
    EXPECT_EQ(Varying(r, "estimator"), levels[level]) << r.id;
    // Every combination and level gets the same sample k (paired).
    EXPECT_EQ(Override(r, "initial.position_ned"), Override(s.runs[k], "initial.position_ned"));
    ASSERT_EQ(r.varying.size(), 4u);
    EXPECT_EQ(r.varying[2].first, "estimator");
  }
  EXPECT_NE(Override(s.runs[0], "initial.position_ned"),
            Override(s.runs[1], "initial.position_ned"));
  std::set<std::vector<std::string>> distinct;
  for (const SweepRun& r : s.runs) distinct.insert(r.overrides);
  EXPECT_EQ(distinct.size(), 24u);
}

TEST(SweepCases, LevelOverridesComeAfterSetAndBeforeGridAndRandom) {
  const Sweep s = Parse(kCases);
  // r0002: nmpc, latency 0, true_velocity, sample 0.
  const SweepRun& r = s.runs[2];
  ASSERT_EQ(Varying(r, "estimator"), "true_velocity");
  EXPECT_EQ(
      r.overrides,
      (std::vector<std::string>{
          "duration_s=2", "observer.init=zero", "observer.velocity_source=true",
          "observer.init=first_measurement", "controller.type=nmpc", "camera.latency_frames=0",
          "initial.position_ned=" + Override(s.runs[0], "initial.position_ned")}));
  // The level refines set: (the last value wins in the loader); a level without set: keeps the
  // sweep's set-up.
  const Scenario tv = LoadScenarioFile(kBase, r.overrides);
  EXPECT_EQ(tv.velocity_source, VelocitySource::kTrue);
  EXPECT_EQ(tv.observer.init, HighGainObserverParams::Init::kFirstMeasurement);
  const SweepRun& hg = s.runs[0];
  EXPECT_EQ(hg.overrides[2], "observer.velocity_source=high_gain");
  EXPECT_EQ(LoadScenarioFile(kBase, hg.overrides).observer.init,
            HighGainObserverParams::Init::kZero);
  const SweepRun& base = s.runs[4];
  ASSERT_EQ(Varying(base, "estimator"), "baseline");
  EXPECT_EQ(base.overrides.size(), 5u);
  EXPECT_EQ(base.overrides[2], "controller.type=nmpc");
  EXPECT_EQ(LoadScenarioFile(kBase, base.overrides).velocity_source, VelocitySource::kHighGain);
  // Two factors: the first slowest, overrides in factor order.
  const Sweep two = Parse(
      "cases:\n"
      "  a: [{name: a1, set: {duration_s: 1}}, {name: a2, set: {duration_s: 2}}]\n"
      "  b: [{name: b1, set: {seed: 5}}, {name: b2, set: {seed: 6}}, {name: b3, set: {seed: "
      "7}}]\n");
  ASSERT_EQ(two.runs.size(), 6u);
  EXPECT_EQ(two.varying_keys, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(two.runs[4].overrides, (std::vector<std::string>{"duration_s=2", "seed=6"}));
  EXPECT_EQ(Varying(two.runs[4], "a"), "a2");
  EXPECT_EQ(Varying(two.runs[4], "b"), "b2");
  EXPECT_EQ(ErrorOf(kCases, true), "");  // every run loads
}

TEST(SweepCases, SummaryHasAColumnNamedAfterTheFactorWithTheLevelName) {
  const Sweep s = Parse(kCases);
  const CsvRow header = SummaryHeader(s);
  ASSERT_GE(header.size(), 6u);
  EXPECT_EQ((CsvRow{header.begin(), header.begin() + 6}),
            (CsvRow{"id", "controller.type", "camera.latency_frames", "estimator",
                    "initial.position_ned", "status"}));
  const CsvRow row = SummaryRow(s.runs[15], R"({"status": "completed", "converged": true})");
  ASSERT_EQ(row.size(), header.size());
  EXPECT_EQ(row[0], "r0015");
  EXPECT_EQ(row[1], "empc");  // 15 = ((1 * 2 + 0) * 3 + 1) * 2 + 1
  EXPECT_EQ(row[2], "0");
  EXPECT_EQ(row[3], "true_velocity");
  EXPECT_EQ(row[5], "completed");
  EXPECT_EQ(SummaryRow(s.runs[4], "")[3], "baseline");  // a failed run keeps its level
  EXPECT_NE(ManifestJson(s, 0, 1).find("\"estimator\""), std::string::npos);
}

TEST(SweepCases, WithoutCasesTheExpansionIsUnchanged) {
  // A single factor with one empty level adds a column and nothing else: the grid, random and
  // override order of the sweep without cases: are kept (and the pinned tests above hold).
  const Sweep plain = Parse(kRandom);
  const Sweep with = Parse(std::string(kRandom) + "cases: {none: [{name: only}]}\n");
  ASSERT_EQ(plain.runs.size(), 10u);
  ASSERT_EQ(with.runs.size(), plain.runs.size());
  for (size_t i = 0; i < plain.runs.size(); ++i) {
    EXPECT_EQ(with.runs[i].overrides, plain.runs[i].overrides);
    EXPECT_EQ(with.runs[i].id, plain.runs[i].id);
    EXPECT_EQ(with.runs[i].varying.size(), plain.runs[i].varying.size() + 1);
  }
  EXPECT_EQ(plain.varying_keys,
            (std::vector<std::string>{"controller.type", "initial.position_ned",
                                      "initial.euler_rpy", "observer.init", "duration_s"}));
  for (const SweepKey& k : plain.keys) EXPECT_TRUE(k.value.empty()) << k.key;
}

TEST(SweepCases, StructureErrorsAreLocated) {
  ExpectMentions(ErrorOf("cases:\n  estimator:\n    - {set: {observer.init: zero}}\n"),
                 {"test.yaml:4", "cases factor 'estimator'", "lacks its name"});
  ExpectMentions(ErrorOf("cases:\n  estimator:\n    - {name: a, set: {observer.init: zero}}\n"
                         "    - {name: a, set: {observer.init: first_measurement}}\n"),
                 {"test.yaml:5", "cases factor 'estimator'", "level name 'a'", "more than once"});
  ExpectMentions(ErrorOf("cases:\n  estimator: []\n"),
                 {"test.yaml:3", "cases factor 'estimator'", "non-empty list"});
  ExpectMentions(ErrorOf("cases:\n  estimator: {name: a}\n"),
                 {"test.yaml:3", "cases factor 'estimator'", "non-empty list"});
  ExpectMentions(ErrorOf("cases:\n  estimator:\n    - {name: a, set: [observer.init, zero]}\n"),
                 {"test.yaml:4", "cases 'estimator' level 'a'", "key 'set'", "mapping"});
  ExpectMentions(ErrorOf("cases:\n  estimator:\n    - {name: a, set: zero}\n"),
                 {"test.yaml:4", "cases 'estimator' level 'a'", "key 'set'", "mapping"});
  ExpectMentions(ErrorOf("grid: {controller.type: [nmpc]}\n"
                         "cases:\n  controller.type: [{name: a}]\n"),
                 {"test.yaml:4", "cases factor 'controller.type'", "grid"});
  ExpectMentions(ErrorOf("random: {duration_s: {uniform: [1, 2]}}\ncount: 1\n"
                         "cases:\n  duration_s: [{name: a}]\n"),
                 {"test.yaml:5", "cases factor 'duration_s'", "random key"});
  ExpectMentions(ErrorOf("cases:\n  success: [{name: a}]\n"),
                 {"test.yaml:3", "cases factor 'success'", "column of summary.csv"});
  ExpectMentions(ErrorOf("cases: []\n"), {"test.yaml:2", "key 'cases'", "FACTOR"});
  ExpectMentions(ErrorOf("cases:\n  estimator: [high_gain]\n"),
                 {"test.yaml:3", "cases factor 'estimator'", "expected a level"});
  ExpectMentions(ErrorOf("cases:\n  estimator: [{name: a, sett: {seed: 2}}]\n"),
                 {"test.yaml:3", "unknown level key 'sett'"});
  // A level's key that grid or random also sets, or that another factor sets.
  ExpectMentions(ErrorOf("grid: {controller.type: [nmpc, empc]}\n"
                         "cases:\n  c:\n    - {name: a, set: {controller.type: nmpc}}\n"),
                 {"test.yaml:5", "cases 'c' level 'a' key 'controller.type'", "grid or random"});
  ExpectMentions(ErrorOf("cases:\n  a: [{name: x, set: {seed: 2}}]\n"
                         "  b: [{name: y, set: {seed: 3}}]\n"),
                 {"test.yaml:4", "cases 'b' level 'y' key 'seed'", "also set by cases factor 'a'"});
}

TEST(SweepCases, InvalidLevelValuesNameTheLevel) {
  // The loader's error is located at the level whose value failed (not at set:, nor at another
  // level setting the same key).
  ExpectMentions(ErrorOf("set: {observer.velocity_source: high_gain}\n"
                         "cases:\n  estimator:\n"
                         "    - {name: ok, set: {observer.velocity_source: \"true\"}}\n"
                         "    - {name: bad, set: {observer.velocity_source: truth}}\n",
                         true),
                 {"test.yaml:6", "cases 'estimator' level 'bad' key 'observer.velocity_source'",
                  "run r0001", "expected one of"});
  ExpectMentions(ErrorOf("cases:\n  e:\n    - {name: a, set: {observer.widht: 2}}\n", true),
                 {"test.yaml:4", "cases 'e' level 'a' key 'observer.widht'", "unknown key"});
}

// ---- require: rejection sampling ----

// The study's envelope at a reduced count, with a camera offset so that it is exercised.
const char* const kRequireRandom =
    "set:\n"
    "  camera: {width: 700, height: 700, pixel_size_m: 5.6e-6, offset_body_m: [0.04, -0.03, "
    "0.02]}\n"
    "grid: {controller.type: [nmpc, empc]}\n"
    "random:\n"
    "  initial.position_ned: [{uniform: [-2.7, 2.7]}, {uniform: [-2.7, 2.7]}, "
    "{uniform: [-3.5, -1.5]}]\n"
    "  initial.euler_rpy: [{uniform: [-0.15, 0.15]}, {uniform: [-0.15, 0.15]}, "
    "{uniform: [-1.2, 1.2]}]\n"
    "  initial.velocity_ned: [{uniform: [-1, 1]}, {uniform: [-1, 1]}, {uniform: [-1, 1]}]\n"
    "count: 40\n"
    "seed: 11\n";
const char* const kRequire =
    "require:\n"
    "  target_in_image: {margin: 0.02}\n"
    "  max_norm: {initial.velocity_ned: 1.0}\n";

/// The sampled start of a run: position, Euler angles and velocity (three numbers each).
void StartOf(const SweepRun& r, std::vector<double>* p, std::vector<double>* e,
             std::vector<double>* v) {
  *p = Numbers(Override(r, "initial.position_ned"));
  *e = Numbers(Override(r, "initial.euler_rpy"));
  *v = Numbers(Override(r, "initial.velocity_ned"));
  ASSERT_EQ(p->size(), 3u);
  ASSERT_EQ(e->size(), 3u);
  ASSERT_EQ(v->size(), 3u);
}

/// The smallest border distance of the board corners, computed here independently of the
/// library (ZYX Euler written out, centred pinhole λ = 2.8 mm, 700 px of 5.6 µm, camera offset d
/// in B — that of kRequireRandom by default —, board 0.8 x 0.6 m centred at the origin).
double IndependentMarginPx(const std::vector<double>& p, const std::vector<double>& e,
                           const std::array<double, 3>& d = {0.04, -0.03, 0.02}) {
  const double cr = std::cos(e[0]), sr = std::sin(e[0]), cp = std::cos(e[1]), sp = std::sin(e[1]),
               cy = std::cos(e[2]), sy = std::sin(e[2]);
  // R_NB = Rz(yaw) Ry(pitch) Rx(roll), rows.
  const double R[3][3] = {{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
                          {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
                          {-sp, cp * sr, cp * cr}};
  double o[3];
  for (int i = 0; i < 3; ++i) o[i] = p[i] + R[i][0] * d[0] + R[i][1] * d[1] + R[i][2] * d[2];
  const double f_px = 2.8e-3 / 5.6e-6, c = 0.5 * (700 - 1);
  double margin = 1e300;
  for (const double cx : {0.4, -0.4}) {
    for (const double cyy : {0.3, -0.3}) {
      const double w[3] = {cx - o[0], cyy - o[1], 0 - o[2]};
      double q[3];  // R^T w
      for (int i = 0; i < 3; ++i) q[i] = R[0][i] * w[0] + R[1][i] * w[1] + R[2][i] * w[2];
      if (q[2] <= 0) return -1e300;
      const double col = c + f_px * q[0] / q[2], row = c + f_px * q[1] / q[2];
      margin = std::min({margin, col, 699 - col, row, 699 - row});
    }
  }
  return margin;
}

TEST(SweepRequire, AcceptedSamplesSatisfyTheConstraintsByAnIndependentProjection) {
  const Sweep s = Parse(std::string(kRequireRandom) + kRequire);
  ASSERT_EQ(s.runs.size(), 80u);
  ASSERT_EQ(s.sample_attempts.size(), 40u);
  int rejected_some = 0;
  for (size_t k = 0; k < 40; ++k) {
    const SweepRun& r = s.runs[k];
    std::vector<double> p, e, v;
    ASSERT_NO_FATAL_FAILURE(StartOf(r, &p, &e, &v));
    EXPECT_GE(IndependentMarginPx(p, e), 10.0 - 1e-6) << r.id;
    EXPECT_LE(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), 1.0) << r.id;
    // The library's margin agrees with the independent one on the loaded scenario.
    const Scenario sc = LoadScenarioFile(kBase, r.overrides);
    EXPECT_NEAR(TargetImageMarginPx(sc), IndependentMarginPx(p, e), 1e-6) << r.id;
    rejected_some += s.sample_attempts[k] > 1;
    // Both grid combinations get the same sample.
    EXPECT_EQ(Override(r, "initial.position_ned"),
              Override(s.runs[40 + k], "initial.position_ned"));
    EXPECT_EQ(Override(r, "initial.velocity_ned"),
              Override(s.runs[40 + k], "initial.velocity_ned"));
  }
  // The box is wider than the accepted set: rejection happened (and not for every sample).
  EXPECT_GT(rejected_some, 0);
  EXPECT_LT(rejected_some, 40);
}

// `level: true`: the corners are inside the start image and inside that of a level camera at
// the start position (roll and pitch 0, the sampled yaw); the starts that only see the board
// thanks to their tilt are drawn again.
TEST(SweepRequire, LevelTargetInImageAlsoNeedsTheLevelCamerasView) {
  const Sweep tilted = Parse(std::string(kRequireRandom) + kRequire);
  const Sweep s = Parse(std::string(kRequireRandom) +
                        "require:\n  target_in_image: {margin: 0.02, level: true}\n"
                        "  max_norm: {initial.velocity_ned: 1.0}\n");
  int differ = 0;
  for (size_t k = 0; k < 40; ++k) {
    std::vector<double> p, e, v;
    ASSERT_NO_FATAL_FAILURE(StartOf(s.runs[k], &p, &e, &v));
    EXPECT_GE(IndependentMarginPx(p, {0.0, 0.0, e[2]}), 10.0 - 1e-6) << s.runs[k].id;
    EXPECT_GE(IndependentMarginPx(p, e), 10.0 - 1e-6) << s.runs[k].id;
    const Scenario sc = LoadScenarioFile(kBase, s.runs[k].overrides);
    EXPECT_NEAR(TargetImageMarginPx(sc, true), IndependentMarginPx(p, {0.0, 0.0, e[2]}), 1e-6);
    differ += s.runs[k].overrides != tilted.runs[k].overrides;
  }
  EXPECT_GT(differ, 0);  // the two requirements accept different draws for some samples
  const std::string r = std::string(kRequireRandom);
  ExpectMentions(ErrorOf(r + "require: {target_in_image: {margin: 0.01, level: yes please}}\n"),
                 {"test.yaml:", "require 'target_in_image'", "level: expected true or false"});
  ExpectMentions(ErrorOf(r + "require: {target_in_image: {margin: 0.01, tilt: 0}}\n"),
                 {"test.yaml:", "require 'target_in_image'", "level: true|false"});
}

// `board_cut_by_border`: a board corner outside the start image (the independent margin < 0)
// and every disc centre at least disc_margin inside it (the library's DiscImageMarginPx).
TEST(SweepRequire, BoardCutByBorderDrawsStartsWithTheOutlineCutAndTheDiscsInView) {
  const Sweep s =
      Parse(std::string(kRequireRandom) + "require:\n  board_cut_by_border: {disc_margin: 0.04}\n");
  ASSERT_EQ(s.sample_attempts.size(), 40u);
  for (size_t k = 0; k < 40; ++k) {
    std::vector<double> p, e, v;
    ASSERT_NO_FATAL_FAILURE(StartOf(s.runs[k], &p, &e, &v));
    EXPECT_LT(IndependentMarginPx(p, e), 0.0) << s.runs[k].id;
    const Scenario sc = LoadScenarioFile(kBase, s.runs[k].overrides);
    EXPECT_LT(TargetImageMarginPx(sc), 0.0) << s.runs[k].id;
    EXPECT_GE(DiscImageMarginPx(sc), 20.0) << s.runs[k].id;
  }
  const std::string r = std::string(kRequireRandom);
  ExpectMentions(ErrorOf(r + "require: {board_cut_by_border: {margin_px: 1}}\n"),
                 {"test.yaml:", "require 'board_cut_by_border'", "disc_margin"});
  ExpectMentions(ErrorOf(r + "require: {board_cut_by_border: {disc_margin: -1}}\n"),
                 {"test.yaml:", "require 'board_cut_by_border'", ">= 0"});
}

TEST(SweepRequire, AttemptZeroIsTheDrawWithoutRequireAndResultsAreDeterministic) {
  const Sweep plain = Parse(kRequireRandom);
  const Sweep a = Parse(std::string(kRequireRandom) + kRequire);
  const Sweep b = Parse(std::string(kRequireRandom) + kRequire);
  ASSERT_EQ(plain.runs.size(), a.runs.size());
  for (size_t i = 0; i < a.runs.size(); ++i) EXPECT_EQ(a.runs[i].overrides, b.runs[i].overrides);
  EXPECT_EQ(a.sample_attempts, b.sample_attempts);
  for (size_t k = 0; k < 40; ++k) {
    const SweepRun& r0 = plain.runs[k];
    const std::vector<double> p = Numbers(Override(r0, "initial.position_ned"));
    const std::vector<double> e = Numbers(Override(r0, "initial.euler_rpy"));
    const std::vector<double> v = Numbers(Override(r0, "initial.velocity_ned"));
    const bool ok = IndependentMarginPx(p, e) >= 10 &&
                    std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) <= 1.0;
    // Attempt 0 accepted exactly when the unconstrained draw meets the requirements, and then
    // the run is the unconstrained sweep's run.
    EXPECT_EQ(a.sample_attempts[k] == 1, ok) << "sample " << k;
    if (ok) {
      EXPECT_EQ(a.runs[k].overrides, r0.overrides);
    } else {
      EXPECT_NE(a.runs[k].overrides, r0.overrides);
    }
  }
  // A requirement every draw meets changes nothing; without require: every attempt count is 1.
  const Sweep loose =
      Parse(std::string(kRequireRandom) + "require: {max_norm: {initial.velocity_ned: 2}}\n");
  for (size_t i = 0; i < plain.runs.size(); ++i)
    EXPECT_EQ(loose.runs[i].overrides, plain.runs[i].overrides);
  EXPECT_EQ(plain.sample_attempts, std::vector<int>(40, 1));
  // Pinned: the accepted texts of the first samples never change (old sweeps stay valid).
  const Sweep pinned = Parse(
      "random: {duration_s: {uniform: [0, 1]}}\ncount: 2\nseed: 1\n"
      "require: {max_norm: {duration_s: 0.2}}\n");
  EXPECT_EQ(pinned.sample_attempts[1], 1);
  EXPECT_EQ(Override(pinned.runs[1], "duration_s"), "0.139282");
  EXPECT_GT(pinned.sample_attempts[0], 1);  // 0.36819 > 0.2: redrawn
  EXPECT_LE(std::stod(Override(pinned.runs[0], "duration_s")), 0.2);
}

TEST(SweepRequire, BadRequirementsAreLocated) {
  const std::string r = "random: {initial.velocity_ned: [{uniform: [-1, 1]}, 0, 0]}\ncount: 2\n";
  ExpectMentions(ErrorOf(r + "require: {in_image: {margin: 0.01}}\n"),
                 {"test.yaml:4", "unknown require key 'in_image'", "target_in_image", "max_norm"});
  ExpectMentions(ErrorOf(r + "require: {target_in_image: {margin: -1}}\n"),
                 {"test.yaml:4", "require 'target_in_image'", "margin", ">= 0"});
  ExpectMentions(ErrorOf(r + "require: {target_in_image: {border: 1}}\n"),
                 {"test.yaml:4", "require 'target_in_image'", "{margin: M}"});
  ExpectMentions(ErrorOf(r + "require: {target_in_image: {margin_px: 10}}\n"),
                 {"test.yaml:4", "margin_px was replaced by margin", "normalised image units"});
  ExpectMentions(ErrorOf(r + "require:\n  max_norm: {initial.position_ned: 1}\n"),
                 {"test.yaml:5", "require 'max_norm' key 'initial.position_ned'", "random"});
  ExpectMentions(ErrorOf(r + "require: {max_norm: {initial.velocity_ned: big}}\n"),
                 {"test.yaml:4", "key 'initial.velocity_ned'", "a number >= 0"});
  ExpectMentions(ErrorOf(r + "require: []\n"), {"test.yaml:4", "key 'require'", "mapping"});
  ExpectMentions(ErrorOf("require: {target_in_image: {margin: 0.01}}\n"),
                 {"key 'require'", "random"});
  ExpectMentions(ErrorOf("random: {observer.init: {choice: [zero, first_measurement]}}\ncount: 1\n"
                         "require: {max_norm: {observer.init: 1}}\n"),
                 {"test.yaml:4", "key 'observer.init'", "not a number"});
  // A requirement that no draw meets: the file, the line and the requirement after the limit.
  ExpectMentions(ErrorOf("random: {initial.position_ned: [{uniform: [40, 50]}, 0, -3]}\ncount: 1\n"
                         "require:\n  target_in_image: {margin: 0.02}\n"),
                 {"test.yaml:5", "require 'target_in_image'", "random sample 0", "10000 attempts"});
  // A scenario error while evaluating a requirement names the sweep key.
  ExpectMentions(ErrorOf("set: {camera.widht: 240}\n"
                         "random: {initial.position_ned: [{uniform: [-0.1, 0.1]}, 0, -3]}\n"
                         "count: 1\nrequire: {target_in_image: {margin: 0.02}}\n"),
                 {"test.yaml:2", "set key 'camera.widht'", "random sample 0", "unknown key"});
}

TEST(SweepFiles, SmokeSweepExpandsToEightValidShortRuns) {
  const Sweep s = LoadSweepFile(std::string(IBVS_SOURCE_DIR) + "/scenarios/sweeps/smoke.yaml");
  ASSERT_EQ(s.runs.size(), 8u);
  EXPECT_EQ(s.runs.front().id, "r0000");
  EXPECT_EQ(s.runs.back().id, "r0007");
  std::set<std::string> controllers;
  for (const SweepRun& r : s.runs) {
    controllers.insert(Override(r, "controller.type"));
    EXPECT_LE(std::stod(Override(r, "duration_s")), 3.0);
  }
  EXPECT_EQ(controllers, (std::set<std::string>{"nmpc", "empc"}));
  EXPECT_TRUE(fs::path(s.base_scenario).is_absolute());
}

TEST(SweepFiles, RobustnessSweepsArePairedAndMeetTheirRequirements) {
  // The three robustness sweeps differ only in name, base, duration and the controller's
  // settings (a one-line `controller:` of set:; so run rNNNN has the
  // same sample for every controller), and their 1000 samples lie inside the envelope with the
  // whole board in the image (10 px) and |v0| <= 1 m/s.
  const std::string dir = std::string(IBVS_SOURCE_DIR) + "/scenarios/sweeps/";
  std::vector<std::string> bodies, texts;
  for (const char* name : {"robustness_nmpc", "robustness_nmpc_adaptive", "robustness_empc"}) {
    std::ifstream in(dir + name + ".yaml");
    std::string line, body;
    std::stringstream all;
    while (std::getline(in, line)) {
      all << line << "\n";
      if (line.empty() || line[0] == '#' || line.rfind("name:", 0) == 0 ||
          line.rfind("base:", 0) == 0 || line.rfind("  duration_s:", 0) == 0 ||
          line.rfind("  controller:", 0) == 0) {
        continue;
      }
      body += line + "\n";
    }
    bodies.push_back(body);
    texts.push_back(all.str());
  }
  EXPECT_EQ(bodies[0], bodies[1]);
  EXPECT_EQ(bodies[0], bodies[2]);
  EXPECT_NE(bodies[0].find("count: 1000\n"), std::string::npos);
  const Sweep s = ParseSweep(texts[2], "robustness_empc.yaml", dir);
  ASSERT_EQ(s.runs.size(), 1000u);
  long draws = 0;
  for (size_t i = 0; i < s.runs.size(); ++i) {
    const SweepRun& r = s.runs[i];
    std::vector<double> p, e, v;
    ASSERT_NO_FATAL_FAILURE(StartOf(r, &p, &e, &v));
    EXPECT_LE(std::max(std::abs(p[0]), std::abs(p[1])), 4.0);
    EXPECT_GE(-p[2], 1.5);
    EXPECT_LE(-p[2], 3.5);
    EXPECT_LE(std::max(std::abs(e[0]), std::abs(e[1])), 0.15);
    EXPECT_LE(std::abs(e[2]), 1.2);
    EXPECT_LE(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), 1.0);
    // The thesis scenarios have no camera offset.
    EXPECT_GE(IndependentMarginPx(p, e, {0, 0, 0}), 10.0 - 1e-6) << r.id;
    draws += s.sample_attempts[i];
  }
  RecordProperty("draws", static_cast<int>(draws));
  // About 17 draws per sample (the sweep files' comments): a change of envelope shows here.
  EXPECT_GT(draws, 12000) << draws;
  EXPECT_LT(draws, 22000) << draws;
}

TEST(SweepFiles, LatencyStudySweepsArePairedAndValid) {
  // scenarios/sweeps/latency/: three factors x controller (grid) x estimator (cases) x the same
  // 20 starts and turbulence seeds; every run loads (LoadSweepFile validates each one).
  const std::string dir = std::string(IBVS_SOURCE_DIR) + "/scenarios/sweeps/latency/";
  struct File {
    const char* name;
    const char* factor;
    size_t levels;
  };
  const File files[] = {{"latency", "camera.latency_frames", 7},
                        {"drops", "camera.drop_probability", 4},
                        {"rate", "controller.delay.loop_rate_hz", 4}};
  std::vector<std::string> first_sample;  // sample k's start and seed, from latency.yaml
  for (const File& f : files) {
    const Sweep s = LoadSweepFile(dir + f.name + ".yaml");
    ASSERT_EQ(s.runs.size(), f.levels * 2 * 4 * 20) << f.name;
    EXPECT_EQ(s.varying_keys,
              (std::vector<std::string>{f.factor, "controller.type", "estimator",
                                        "initial.position_ned", "initial.euler_rpy", "seed"}));
    EXPECT_EQ(s.base_scenario,
              fs::path(std::string(IBVS_SOURCE_DIR) + "/scenarios/thesis/nmpc.yaml")
                  .lexically_normal()
                  .string());
    // r0000..r0019: the first factor level, nmpc, high_gain; then delay_compensated, ...
    EXPECT_EQ(Varying(s.runs[20], "estimator"), "delay_compensated");
    EXPECT_EQ(Varying(s.runs[60], "estimator"), "true_velocity");
    EXPECT_EQ(Override(s.runs[60], "observer.velocity_source"), "true");
    EXPECT_EQ(Override(s.runs[60], "observer.type"), "high_gain");
    EXPECT_EQ(Varying(s.runs[80], "controller.type"), "empc");
    EXPECT_EQ(Varying(s.runs[160], "controller.type"), "nmpc");
    EXPECT_NE(Varying(s.runs[160], f.factor), Varying(s.runs[0], f.factor));
    for (size_t i = 0; i < s.runs.size(); ++i) {
      const SweepRun& r = s.runs[i];
      const std::string sample = Override(r, "initial.position_ned") + " " +
                                 Override(r, "initial.euler_rpy") + " " + Override(r, "seed");
      if (first_sample.size() < 20) {
        first_sample.push_back(sample);
        std::vector<double> p = Numbers(Override(r, "initial.position_ned"));
        std::vector<double> e = Numbers(Override(r, "initial.euler_rpy"));
        ASSERT_EQ(p.size(), 3u);
        ASSERT_EQ(e.size(), 3u);
        EXPECT_LE(std::max(std::abs(p[0]), std::abs(p[1])), 1.0);
        EXPECT_GE(-p[2], 2.0);
        EXPECT_LE(-p[2], 3.0);
        EXPECT_LE(std::max(std::abs(e[0]), std::abs(e[1])), 0.05);
        EXPECT_LE(std::abs(e[2]), 0.5);
        EXPECT_GE(IndependentMarginPx(p, e, {0, 0, 0}), 20.0 - 1e-6) << r.id;
      }
      EXPECT_EQ(sample, first_sample[i % 20]) << f.name << " " << r.id;  // paired
      EXPECT_EQ(Override(r, "duration_s"), "20");
      EXPECT_EQ(Override(r, "camera.width"), "700");
      EXPECT_EQ(Override(r, "initial.velocity_ned"), "[0, 0, 0]");
      EXPECT_EQ(Override(r, "wind.dryden.enabled"), "true");
    }
    if (std::string(f.name) != "latency") {
      EXPECT_EQ(Override(s.runs[0], "camera.latency_frames"), "2") << f.name;
    }
  }
  const Sweep rate = ParseSweep(
      [&] {
        std::ifstream in(dir + "rate.yaml");
        std::stringstream t;
        t << in.rdbuf();
        return t.str();
      }(),
      "rate.yaml", dir);
  EXPECT_EQ(Override(rate.runs[0], "controller.delay.mode"), "rate");
  const Scenario fastest = LoadScenarioFile(rate.base_scenario, rate.runs[0].overrides);
  EXPECT_EQ(fastest.delay_mode, DelayMode::kRate);
  EXPECT_EQ(fastest.loop_rate_hz, 33.0);
  EXPECT_EQ(fastest.camera_effects.latency_frames, 2);
  // latency_long.yaml carries the NMPC cells on to 16 frames with the same starts.
  const Sweep longer = LoadSweepFile(dir + "latency_long.yaml");
  ASSERT_EQ(longer.runs.size(), 4u * 1 * 4 * 20);
  for (size_t i = 0; i < longer.runs.size(); ++i) {
    const SweepRun& r = longer.runs[i];
    EXPECT_EQ(Override(r, "initial.position_ned") + " " + Override(r, "initial.euler_rpy") + " " +
                  Override(r, "seed"),
              first_sample[i % 20])
        << r.id;
    EXPECT_EQ(Varying(r, "controller.type"), "nmpc");
  }
  EXPECT_EQ(Varying(longer.runs.back(), "camera.latency_frames"), "16");
}

TEST(SweepFiles, MissingFileIsNamed) {
  try {
    LoadSweepFile("/no/such/sweep.yaml");
    FAIL() << "expected an error";
  } catch (const SweepError& e) {
    ExpectMentions(e.what(), {"/no/such/sweep.yaml", "cannot read"});
  }
}

}  // namespace
}  // namespace ibvs::batch
