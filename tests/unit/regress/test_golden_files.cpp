// The golden files of tests/regression/golden under the gate's rules (tests/regression/
// README.md): they all parse and share the one tolerance file, every tolerance in it is used,
// and every `near`-checked golden value passes as recorded while twice and half of it fail
// (for a golden of 0, one unit off fails). Plus the errors for malformed golden files, raised
// before anything is simulated.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "regress/regression.hpp"

namespace ibvs::regress {
namespace {
namespace fs = std::filesystem;

const fs::path kRegressionDir = fs::path(IBVS_SOURCE_DIR) / "tests/regression";

std::vector<fs::path> GoldenPaths() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(kRegressionDir / "golden")) {
    if (e.path().extension() == ".json") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// Every recorded value a `near` rule of `f` compares with: (where, golden) — the whole
/// recorded metric (list or scalar) for scenario goldens, every run's cell for sweeps.
std::vector<std::pair<std::string, Json>> NearGoldens(const GoldenFile& f, const std::string& key) {
  std::vector<std::pair<std::string, Json>> out;
  if (f.sweep.empty()) {
    out.emplace_back(key, f.golden.value(key, Json()));
  } else {
    for (const auto& [id, row] : f.golden.items())
      out.emplace_back(id + "." + key, row.value(key, Json()));
  }
  return out;
}

TEST(GoldenFiles, AllParseAndShareTheOneToleranceFile) {
  const std::vector<fs::path> paths = GoldenPaths();
  ASSERT_GE(paths.size(), 17u);  // the thesis, experiment, wind and sweep goldens
  const fs::path shared = fs::canonical(kRegressionDir / "tolerances.json");
  for (const fs::path& p : paths) {
    SCOPED_TRACE(p.string());
    const GoldenFile f = LoadGoldenFile(p.string());
    ASSERT_FALSE(f.tolerance_file.empty());
    EXPECT_EQ(fs::canonical(f.tolerance_file), shared);
    EXPECT_FALSE(f.checks.empty());
    EXPECT_NE(f.scenario.empty(), f.sweep.empty());
    // Checking needs every compared value recorded.
    for (const auto& [key, rule] : f.checks) {
      if (!rule.UsesGolden()) continue;
      if (f.sweep.empty()) {
        EXPECT_TRUE(f.golden.contains(key)) << key;
      } else {
        for (const auto& [id, row] : f.golden.items())
          EXPECT_TRUE(row.contains(key)) << id << "." << key;
      }
    }
  }
}

// The 2x rule: a regression that doubles or halves a near-checked metric fails the gate.
TEST(GoldenFiles, TwiceAndHalfOfEveryNearCheckedGoldenFail) {
  const ToleranceTable table = LoadTolerances((kRegressionDir / "tolerances.json").string());
  std::map<std::string, int> values_per_tolerance;  // numbers checked under each name
  int nulls = 0;
  for (const fs::path& p : GoldenPaths()) {
    const GoldenFile f = LoadGoldenFile(p.string());
    for (const auto& [key, rule] : f.checks) {
      if (rule.kind != Rule::Kind::kNear) continue;
      for (const auto& [where, golden] : NearGoldens(f, key)) {
        SCOPED_TRACE(p.filename().string() + ": " + where + " = " + golden.dump() + ", tol " +
                     rule.tol.name);
        EXPECT_EQ(CheckMetric(rule, golden, golden), "");
        if (golden.is_null()) {  // e.g. the convergence time of a run that does not converge
          ++nulls;
          continue;
        }
        // Vary one element at a time (a scalar is a list of one).
        const bool list = golden.is_array();
        for (size_t i = 0; i < (list ? golden.size() : 1); ++i) {
          Json varied = golden;
          Json& g = list ? varied[i] : varied;
          if (g.is_null()) continue;
          const double v = g.get<double>();
          const std::vector<double> wrong =
              v != 0.0 ? std::vector<double>{2.0 * v, 0.5 * v} : std::vector<double>{1.0, -1.0};
          for (const double w : wrong) {
            g = w;
            EXPECT_NE(CheckMetric(rule, varied, golden), "")
                << "element " << i << " = " << w << " passes: " << rule.tol.name << " = max("
                << rule.tol.abs << ", " << rule.tol.rel << " |g|) is too loose";
          }
          ++values_per_tolerance[rule.tol.name];
        }
      }
    }
  }
  // Not vacuous, and no unused entries in the tolerance file.
  for (const auto& [name, tol] : table) {
    EXPECT_GT(values_per_tolerance[name], 0) << "tolerance '" << name << "' is used by no golden";
  }
  int total = 0;
  for (const auto& [name, n] : values_per_tolerance) total += n;
  EXPECT_GE(total, 50);
  std::printf("2x rule checked on %d golden values (%d null)\n", total, nulls);
}

// Malformed golden files: GoldenError naming the file, the key and the expectation.
class BadGoldenFile : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs the tests of this fixture in parallel processes.
    dir_ = fs::path(IBVS_TEST_REGRESS_DIR) /
           (std::string("bad_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "golden");
    std::ofstream(dir_ / "tolerances.json") << R"({"time_s": {"abs": 0.5}})";
  }
  /// The GoldenError message of loading `text` as golden/x.json ("" when it loads).
  std::string LoadError(const std::string& text) {
    path_ = (dir_ / "golden/x.json").string();
    std::ofstream(path_) << text;
    try {
      LoadGoldenFile(path_);
    } catch (const GoldenError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
  std::string path_;
};

const char* const kGood = R"({"scenario": "scenarios/thesis/nmpc.yaml",
  "tolerances": "../tolerances.json",
  "checks": {"convergence_time_s": {"near": "golden", "tol": "time_s"}},
  "golden": {"convergence_time_s": 5.49}})";

TEST_F(BadGoldenFile, GoodOneLoads) {
  EXPECT_EQ(LoadError(kGood), "");
  const GoldenFile f = LoadGoldenFile(path_);
  ASSERT_EQ(f.checks.size(), 1u);
  EXPECT_EQ(f.checks[0].first, "convergence_time_s");
  EXPECT_DOUBLE_EQ(f.checks[0].second.tol.abs, 0.5);
  EXPECT_EQ(f.scenario, "scenarios/thesis/nmpc.yaml");
}

TEST_F(BadGoldenFile, InlineTolerancesAreRejected) {
  const std::string e = LoadError(R"({"scenario": "s.yaml", "tolerances": {"time_s": 0.5},
    "checks": {"convergence_time_s": {"near": "golden", "tol": "time_s"}}})");
  EXPECT_NE(e.find(path_ + ": 'tolerances' must be the path of the shared tolerance file"),
            std::string::npos)
      << e;
}

TEST_F(BadGoldenFile, ErrorsNameTheFileAndTheKey) {
  const std::vector<std::pair<const char*, const char*>> cases = {
      {"[1]", "expected a JSON object"},
      {R"({"scenario": "s.yaml", "checks": {"a": {"min": 0}}, "tolerance": "x"})",
       "unknown key 'tolerance'"},
      {R"({"checks": {"a": {"min": 0}}})", "exactly one of 'scenario' and 'sweep'"},
      {R"({"scenario": "s", "sweep": "w", "checks": {"a": {"min": 0}}})", "exactly one of"},
      {R"({"scenario": 3, "checks": {"a": {"min": 0}}})", "'scenario' must be a string"},
      {R"({"sweep": "w.yaml", "overrides": ["a=1"], "checks": {"a": {"min": 0}}})",
       "'overrides' apply to a scenario"},
      {R"({"scenario": "s.yaml", "overrides": [1], "checks": {"a": {"min": 0}}})",
       "'overrides' must be a list"},
      {R"({"scenario": "s.yaml"})", "'checks' must be a non-empty object"},
      {R"({"scenario": "s.yaml", "checks": {"t": {"near": "golden", "tol": "time_s"}}})",
       "check 't' uses a tolerance but the file names no 'tolerances' file"},
      {R"({"scenario": "s.yaml", "tolerances": "../tolerances.json",
           "checks": {"t": {"near": "golden", "tol": "frames"}}})",
       "check 't': unknown tolerance 'frames' (known: time_s)"},
      {R"({"scenario": "s.yaml", "tolerances": "missing.json", "checks": {"t": {"min": 0}}})",
       "x.json: 'tolerances': "},
      {R"({"scenario": "s.yaml", "tolerances": "../tolerances.json",
           "checks": {"status": {"near": "golden", "tol": "time_s"}},
           "golden": {"status": "completed"}})",
       "golden 'status' = \"completed\": a 'near' check needs a number"},
      {R"({"sweep": "w.yaml", "tolerances": "../tolerances.json",
           "checks": {"t": {"near": "golden", "tol": "time_s"}},
           "golden": {"r0000": {"t": [1, "x"]}}})",
       "golden 'r0000.t' = [1,\"x\"]: a 'near' check needs a number"},
      {R"({"sweep": "w.yaml", "checks": {"t": {"min": 0}}, "golden": {"r0000": 3}})",
       "golden run 'r0000' must be an object"},
  };
  for (const auto& [text, want] : cases) {
    SCOPED_TRACE(text);
    const std::string e = LoadError(text);
    EXPECT_EQ(e.rfind(path_ + ": ", 0), 0u) << e;  // starts with the file
    EXPECT_NE(e.find(want), std::string::npos) << e;
  }
  // Not JSON at all.
  EXPECT_NE(LoadError("{\"scenario\": ").find(path_ + ": invalid JSON"), std::string::npos);
}

TEST_F(BadGoldenFile, MissingGoldenValueStopsBeforeRunning) {
  ASSERT_EQ(LoadError(R"({"scenario": "scenarios/thesis/nmpc.yaml",
    "tolerances": "../tolerances.json",
    "checks": {"convergence_time_s": {"near": "golden", "tol": "time_s"}}, "golden": {}})"),
            "");
  try {
    RunRegression(path_, (dir_ / "run").string(), /*update=*/false);
    FAIL() << "expected a GoldenError";
  } catch (const GoldenError& e) {
    EXPECT_NE(std::string(e.what()).find("'golden' has no 'convergence_time_s'"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "run"));  // nothing ran
}

// "scenario" (and "sweep") relative to the repository root, or absolute: an absolute path is
// used as it is, not joined to the root.
TEST_F(BadGoldenFile, AnAbsoluteScenarioPathIsUsedAsItIs) {
  EXPECT_EQ(RepositoryPath("/data/s.yaml"), "/data/s.yaml");
  EXPECT_EQ(RepositoryPath("scenarios/thesis/nmpc.yaml"),
            std::string(IBVS_SOURCE_DIR) + "/scenarios/thesis/nmpc.yaml");
  // A scenario outside the repository, named by its absolute path, runs (0.1 s at 240 px).
  const fs::path scenario = fs::absolute(dir_ / "tiny.yaml");
  ASSERT_TRUE(scenario.is_absolute());
  std::ofstream(scenario) << "name: tiny\nduration_s: 0.1\n"
                             "camera: {width: 240, height: 240, pixel_size_m: 1.63333e-5}\n";
  ASSERT_EQ(LoadError(R"({"scenario": ")" + scenario.string() + R"(",
    "checks": {"status": {"equals": "completed"}}})"),
            "");
  const RegressionOutcome r = RunRegression(path_, (dir_ / "run").string(), /*update=*/false);
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_TRUE(fs::exists(dir_ / "run/metrics.json"));
}

}  // namespace
}  // namespace ibvs::regress
