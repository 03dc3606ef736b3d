// Plug-ins from a scenario: `controller.type` names a registered controller, `controller.params`
// is validated by it, `controller.plugin` loads a library — and every mistake is an error that
// names the file and the key. An out-of-tree library of the classical law flies exactly the
// trajectory of the in-tree one, and the law converges from the thesis start. An estimator
// plug-in is wired like the built-in estimators.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "estimation/high_gain_observer.hpp"
#include "plugin/registry.hpp"
#include "sim/run.hpp"
#include "sim/scenario.hpp"

namespace ibvs {
namespace {

const std::string kPluginDir = IBVS_TEST_PLUGIN_DIR;

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseScenario(yaml, "test.yaml", {});
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

void ExpectMentions(const std::string& msg, const std::vector<std::string>& parts) {
  EXPECT_FALSE(msg.empty()) << "expected an error";
  for (const std::string& p : parts) {
    EXPECT_NE(msg.find(p), std::string::npos) << msg << "\n  lacks: " << p;
  }
}

TEST(PluginScenario, AnInTreePluginIsSelectedByNameWithItsParams) {
  const Scenario s = ParseScenario(
      "controller: {type: classical_ibvs, params: {gain_per_s: 0.8, reference: [0, 0, 1, 0]}}\n",
      "t.yaml", {"controller.params.tilt_max_rad=0.2"});
  EXPECT_EQ(s.controller_type, ControllerType::kPlugin);
  EXPECT_EQ(ControllerName(s), "classical_ibvs");
  ASSERT_EQ(s.controller_plugin.params.size(), 3u);
  EXPECT_DOUBLE_EQ(s.controller_plugin.params.at("tilt_max_rad").number, 0.2);
  // The resolved scenario reads back to the same selection
  const Scenario back = ParseScenario(ScenarioToYaml(s), "resolved.yaml", {});
  EXPECT_EQ(ControllerName(back), "classical_ibvs");
  EXPECT_EQ(back.controller_plugin.params.at("reference").numbers,
            (std::vector<double>{0, 0, 1, 0}));
  EXPECT_DOUBLE_EQ(back.controller_plugin.params.at("gain_per_s").number, 0.8);
}

TEST(PluginScenario, MistakesAreNamedWithTheKey) {
  ExpectMentions(ErrorOf("controller: {type: my_law}\n"),
                 {"test.yaml", "key 'controller.type'", "'my_law'", "nmpc", "classical_ibvs",
                  "controller.plugin names no library"});
  ExpectMentions(ErrorOf("controller: {type: classical_ibvs, params: {gian_per_s: 1}}\n"),
                 {"test.yaml", "key 'controller.params.gian_per_s'",
                  "not a parameter of the controller 'classical_ibvs'", "gain_per_s"});
  ExpectMentions(ErrorOf("controller: {type: classical_ibvs, params: {gain_per_s: -1}}\n"),
                 {"test.yaml", "key 'controller.params.gain_per_s'", "expected a number >="});
  ExpectMentions(ErrorOf("controller: {type: classical_ibvs, params: {reference: [0, 1]}}\n"),
                 {"key 'controller.params.reference'", "a list of 4 numbers"});
  ExpectMentions(ErrorOf("controller: {type: classical_ibvs, params: {gain_per_s: .nan}}\n"),
                 {"test.yaml:1", "key 'controller.params.gain_per_s'", "a finite number"});
  ExpectMentions(ErrorOf("controller: {type: classical_ibvs, params: {a: {b: 1}}}\n"),
                 {"key 'controller.params.a'", "a number, a list of numbers or a text"});
  ExpectMentions(ErrorOf("controller: {type: classical_ibvs, params: 3}\n"),
                 {"key 'controller.params'", "a mapping"});
  ExpectMentions(ErrorOf("controller: {type: nmpc, params: {gain_per_s: 1}}\n"),
                 {"key 'controller.params'", "only for a plug-in"});
  ExpectMentions(ErrorOf("observer: {type: my_observer}\n"),
                 {"key 'observer.type'", "'my_observer'", "high_gain"});
}

TEST(PluginScenario, BadLibrariesAreNamed) {
  ExpectMentions(
      ErrorOf("controller: {type: x, plugin: /nonexistent/libx.so}\n"),
      {"test.yaml", "key 'controller.plugin'", "/nonexistent/libx.so", "no such plug-in library"});
  const std::string wrong = kPluginDir + "/libwrong_abi_plugin.so";
  ExpectMentions(ErrorOf("controller: {type: x, plugin: " + wrong + "}\n"),
                 {"key 'controller.plugin'", wrong, "plug-in ABI version 999", "version 1"});
  const std::string none = kPluginDir + "/libnot_a_plugin.so";
  ExpectMentions(ErrorOf("controller: {type: x, plugin: " + none + "}\n"),
                 {"key 'controller.plugin'", none, "not an ibvs plug-in"});
  const std::string text = std::filesystem::temp_directory_path() / "ibvs_not_a_library.so";
  std::ofstream(text) << "not an ELF file\n";
  ExpectMentions(ErrorOf("controller: {type: x, plugin: " + text + "}\n"),
                 {"key 'controller.plugin'", text, "cannot load the plug-in library"});
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The thesis start (§3.8.1) with ideal features, 700 × 700 px, for `seconds`.
std::string ThesisStart(const std::string& controller, double seconds) {
  return "duration_s: " + std::to_string(seconds) +
         "\ncamera: {width: 700, height: 700, pixel_size_m: 5.6e-6}\n"
         "perception: {mode: ideal}\ncontroller: " +
         controller + "\n";
}

TEST(PluginScenario, AnOutOfTreeLibraryFliesTheInTreeTrajectory) {
  const std::string lib = kPluginDir + "/libexternal_classical_ibvs.so";
  const std::string dir = std::filesystem::temp_directory_path() / "ibvs_test_plugin_runs";
  RunOptions a, b;
  a.out_dir = dir + "/in_tree";
  b.out_dir = dir + "/library";
  std::filesystem::remove_all(dir);
  RunScenario(ParseScenario(ThesisStart("{type: classical_ibvs}", 3.0), "a.yaml", {}), a);
  RunScenario(
      ParseScenario(ThesisStart("{type: external_classical_ibvs, plugin: " + lib + "}", 3.0),
                    "b.yaml", {}),
      b);
  const std::string log_a = ReadFile(a.out_dir + "/log.csv"),
                    log_b = ReadFile(b.out_dir + "/log.csv");
  EXPECT_GT(log_a.size(), 10000u);
  EXPECT_EQ(log_a, log_b) << "the library's law differs from the in-tree one";
  std::filesystem::remove_all(dir);
}

TEST(PluginScenario, TheClassicalLawConvergesFromTheThesisStart) {
  const std::string dir = std::filesystem::temp_directory_path() / "ibvs_test_classical_ibvs";
  RunOptions o;
  o.out_dir = dir;
  std::filesystem::remove_all(dir);
  const RunResult r =
      RunScenario(ParseScenario(ThesisStart("{type: classical_ibvs}", 12.0), "c.yaml", {}), o);
  const std::string m = r.metrics_json;
  EXPECT_NE(m.find("\"outcome\": \"converged\""), std::string::npos) << m;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ibvs

namespace ibvs {
namespace {

/// An estimator plug-in registered in-process: the thesis's observer under another name, its
/// ε from observer.params (the other settings at their defaults).
void RegisterTestObserver() {
  static bool done = false;
  if (done) return;
  done = true;
  plugin::Registry::Global().AddEstimator("test_high_gain", [](const plugin::EstimatorContext& c) {
    HighGainObserverParams p;
    p.epsilon = c.params.Number("epsilon", p.epsilon, 1e-6);
    p.z_star_m = c.z_star_m;
    p.gap_reset_s = c.params.Number("gap_reset_s", p.gap_reset_s, 0.0);
    return std::make_unique<HighGainEstimator>(p);
  });
}

TEST(PluginScenario, AnEstimatorPluginRunsInTheLoopLikeTheBuiltInOne) {
  RegisterTestObserver();
  const std::string dir = std::filesystem::temp_directory_path() / "ibvs_test_estimator_plugin";
  std::filesystem::remove_all(dir);
  RunOptions a, b;
  a.out_dir = dir + "/built_in";
  b.out_dir = dir + "/plugin";
  const std::string start = "duration_s: 3\nperception: {mode: ideal}\n";
  RunScenario(ParseScenario(start + "observer: {epsilon: 0.02}\n", "a.yaml", {}), a);
  RunScenario(ParseScenario(start + "observer: {type: test_high_gain, params: {epsilon: 0.02}}\n",
                            "b.yaml", {}),
              b);
  const std::string log_a = ReadFile(a.out_dir + "/log.csv");
  EXPECT_GT(log_a.size(), 10000u);
  EXPECT_EQ(log_a, ReadFile(b.out_dir + "/log.csv"));
  ExpectMentions(ErrorOf("observer: {type: test_high_gain, params: {epsilonn: 0.02}}\n"),
                 {"key 'observer.params.epsilonn'", "not a parameter of the estimator",
                  "epsilon, gap_reset_s"});
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ibvs
