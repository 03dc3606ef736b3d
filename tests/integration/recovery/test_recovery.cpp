// Failure outcomes and recovery in the closed loop (issue 13), on rendered 700 × 700 images
// with the thesis field of view: the start pose that used to end on the ground, a gust that
// pushes the target out of the image, a 2-s camera blackout during the descent, braking on the
// real plant, the thesis behaviour's crash (reported as one), and a commanded landing (a
// touchdown, not a crash).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sim/run.hpp"

namespace ibvs {
namespace {

const std::vector<std::string> kCamera{"camera.width=700", "camera.height=700",
                                       "camera.pixel_size_m=5.6e-6"};

nlohmann::json RunCase(const std::string& name, const std::string& scenario,
                       std::vector<std::string> overrides) {
  // The recovery scenarios are 700 × 700 px already; the others get it here.
  if (scenario.rfind("recovery/", 0) != 0)
    overrides.insert(overrides.begin(), kCamera.begin(), kCamera.end());
  const Scenario s = LoadScenarioFile(IBVS_SOURCE_DIR "/scenarios/" + scenario, overrides);
  RunOptions o;
  o.out_dir = std::string(IBVS_TEST_RECOVERY_DIR) + "/" + name;
  std::filesystem::create_directories(IBVS_TEST_RECOVERY_DIR);
  return nlohmann::json::parse(RunScenario(s, o).metrics_json);
}

/// log.csv of a run as rows of column → text.
std::vector<std::map<std::string, std::string>> Log(const std::string& name) {
  std::ifstream in(std::string(IBVS_TEST_RECOVERY_DIR) + "/" + name + "/log.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) header.push_back(c);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && std::getline(ls, row[header[i]], ','); ++i) {
    }
    rows.push_back(row);
  }
  return rows;
}

bool Sequence(const nlohmann::json& m, const std::string& mode) {
  for (const auto& s : m["controller_sequence"])
    if (s == mode) return true;
  return false;
}

/// Success without an impact and with the target re-acquired after a loss.
void ExpectRecovered(const nlohmann::json& m) {
  EXPECT_TRUE(m["success"].get<bool>()) << m["outcome"];
  EXPECT_EQ(m["impacts"], 0);
  EXPECT_GE(m["reacquisitions"].get<int>(), 1);
  EXPECT_GT(m["time_target_lost_s"].get<double>(), 0.0);
  EXPECT_TRUE(Sequence(m, "brake")) << m["controller_sequence"];
}

// The issue's start (scenarios/recovery/nmpc_adaptive_edge_start.yaml): the whole board in
// view, but the first NMPC steps dive and tilt the target out of the image. Before: lost at
// 0.45 s, fell to the ground at 2.47 m/s.
TEST(Recovery, TheIssueStartPoseIsRecoveredAndSettlesWithoutImpact) {
  const nlohmann::json m = RunCase("issue_start", "recovery/nmpc_adaptive_edge_start.yaml", {});
  ExpectRecovered(m);
  EXPECT_GT(m["min_altitude_m"].get<double>(), 0.9);  // never below the goal height
  EXPECT_LT(m["final_position_error_m"].get<double>(), 0.02);
}

TEST(Recovery, TheThesisBehaviourCrashesThereAndTheRunSaysSo) {
  const nlohmann::json m = RunCase("issue_start_thesis", "recovery/thesis_policy_crash.yaml", {});
  EXPECT_EQ(m["outcome"], "crashed");
  EXPECT_FALSE(m["success"].get<bool>());
  ASSERT_EQ(m["impacts"], 1);  // on_crash stop: the run ends at the first impact
  const auto& e = m["impact_events"][0];
  EXPECT_EQ(e["kind"], "crash");
  EXPECT_NEAR(e["normal_speed_mps"].get<double>(), 2.47, 0.1);  // the issue's 2.47 m/s
  ASSERT_TRUE(m["stop_reason"].is_string());
  EXPECT_EQ(m["stop_reason"].get<std::string>().rfind("crash: ", 0), 0u);
  // The log ends one outer step after the impact with the controller "stopped".
  const auto rows = Log("issue_start_thesis");
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.back().at("controller"), "stopped");
  const double t_end = std::stod(rows.back().at("t")), t_hit = e["t_s"].get<double>();
  EXPECT_GT(t_end, t_hit);
  EXPECT_LE(t_end, t_hit + 0.06 + 1e-9);
  EXPECT_EQ(m["sim_time_s"].get<double>(), t_end + 0.03);
}

TEST(Recovery, AGustThatPushesTheTargetOutOfTheImage) {
  // 20 m/s for 1.5 s across n2 after the NMPC has converged at 1 m (footprint ±0.7 m).
  const nlohmann::json m = RunCase("gust", "recovery/nmpc_gust_out_of_view.yaml", {});
  ExpectRecovered(m);
  EXPECT_TRUE(Sequence(m, "reacquire")) << m["controller_sequence"];
  EXPECT_LT(m["final_position_error_m"].get<double>(), 0.05);
}

TEST(Recovery, ACameraBlackoutOfTwoSecondsDuringTheDescent) {
  for (const char* c : {"nmpc", "empc"}) {
    SCOPED_TRACE(c);
    const std::string name = std::string(c) + "_blackout";
    const nlohmann::json m = RunCase(name, "recovery/" + name + ".yaml", {});
    ExpectRecovered(m);
    EXPECT_NEAR(m["time_target_lost_s"].get<double>(), 2.0, 0.1);
    // The observer stops predicting after 0.2 s, the velocity sensor stands in, and the
    // observer restarts from it: measured 0.15 (NMPC) and 0.16 m/s (EMPC).
    EXPECT_LT(m["observer_error_max_mps"].get<double>(), 0.3);
  }
}

TEST(Recovery, BrakingFromTwoMetresPerSecondOnThePlant) {
  // Camera black from the start at 2 m with 2 m/s along n1: hold 0.1 s, brake.
  const nlohmann::json m = RunCase(
      "brake", "thesis/nmpc.yaml",
      {"faults.camera.mode=black", "faults.camera.start_s=0", "faults.camera.duration_s=100",
       "initial.position_ned=[0,0,-2]", "initial.velocity_ned=[2,0,0]", "duration_s=4"});
  EXPECT_EQ(m["outcome"], "target_lost");  // never seen: nothing to servo on
  EXPECT_EQ(m["impacts"], 0);
  double stopped_at = -1, min_height = 1e9;
  for (const auto& r : Log("brake")) {
    const double v =
        std::hypot(std::stod(r.at("vn_x")), std::stod(r.at("vn_y")), std::stod(r.at("vn_z")));
    if (r.at("controller") == "hold" || r.at("controller") == "brake")
      min_height = std::min(min_height, -std::stod(r.at("z")));
    if (stopped_at < 0 && v < 0.1 && r.at("controller") != "hold")
      stopped_at = std::stod(r.at("t"));
  }
  // Point-mass bound 1.64 s (unit test); measured 1.56 s on the plant. Height: measured 2 mm.
  EXPECT_GT(stopped_at, 1.0);
  EXPECT_LT(stopped_at, 2.0);
  EXPECT_GT(min_height, 2.0 - 0.02);
}

TEST(Recovery, ACommandedLandingIsATouchdownNotACrash) {
  const nlohmann::json m =
      RunCase("landing", "thesis/nmpc.yaml", {"controller.termination_weighted_error=0.8"});
  EXPECT_EQ(m["outcome"], "landed");
  EXPECT_TRUE(m["success"].get<bool>());
  EXPECT_EQ(m["impacts"], 0);
  ASSERT_GE(m["impact_events"].size(), 1u);
  EXPECT_EQ(m["impact_events"][0]["kind"], "touchdown");
  // Motors cut at 5 cm while descending at 0.3 m/s: sqrt(0.3² + 2 g 0.03) ≈ 0.82 m/s.
  EXPECT_NEAR(m["impact_events"][0]["normal_speed_mps"].get<double>(), 0.82, 0.08);
}

TEST(Recovery, ThrownDownAtEightMetresPerSecondFromThreeMetresIsACrash) {
  // Stopping needs v² / (2 (T_max/m − g)) = 64 / (2 · 9.8) = 3.3 m at thrust-to-weight 2: the
  // impact cannot be avoided, and the run says so (before: it "hovered" upwards for ever).
  const nlohmann::json m = RunCase("thrown", "thesis/nmpc.yaml", {"initial.velocity_ned=[0,0,8]"});
  EXPECT_EQ(m["outcome"], "crashed");
  EXPECT_GT(m["impact_events"][0]["normal_speed_mps"].get<double>(), 3.0);
}

}  // namespace
}  // namespace ibvs
