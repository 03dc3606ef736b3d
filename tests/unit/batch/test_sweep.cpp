// Sweep expansion: grid product order, random sampling determinism, run ids, and located
// errors for invalid sweeps (file, line, section, key).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "batch/sweep.hpp"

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
