// Fault injection and numerical health checks: each fault leaves the loop
// running with its documented safe behaviour and no NaN in the state columns or the actuators,
// and is counted in metrics.json; a NaN injected at any stage stops the run with a located
// error; unwritable outputs fail before simulating.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/output_dir.hpp"
#include "sim/run.hpp"

namespace ibvs {
namespace {

// 240×240 px with the thesis field of view (the smallest size at which the target is found
// reliably from 3 m), 4 s.
std::vector<std::string> Small(std::vector<std::string> extra) {
  std::vector<std::string> o{"camera.width=240", "camera.height=240",
                             "camera.pixel_size_m=1.63333e-5", "duration_s=4"};
  o.insert(o.end(), extra.begin(), extra.end());
  return o;
}

// In this build's tree, not in the shared /tmp: the same test of another build running at the
// same time would clear these folders (a run first removes an earlier run's outputs).
std::string OutDir(const std::string& name) {
  const std::filesystem::path work(IBVS_TEST_FAULTS_DIR);
  std::filesystem::create_directories(work);
  return (work / name).string();
}

nlohmann::json Metrics(const std::string& dir) {
  std::ifstream in(dir + "/metrics.json");
  return nlohmann::json::parse(in);
}

/// Every numeric cell of the state and actuator columns of log.csv is finite.
void ExpectFiniteStateAndActuators(const std::string& dir) {
  std::ifstream in(dir + "/log.csv");
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> names;
  std::stringstream hs(header);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  const std::vector<std::string> must{
      "x",    "y",    "z",     "roll",    "pitch",    "yaw",    "vn_x",   "v1",    "psi_rate_d",
      "f1_d", "f3_d", "phi_d", "theta_d", "thrust_d", "rotor1", "rotor4", "v1_hat"};
  int rows = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    for (size_t i = 0; i < names.size() && i < cells.size(); ++i) {
      if (std::find(must.begin(), must.end(), names[i]) == must.end()) continue;
      EXPECT_TRUE(std::isfinite(std::stod(cells[i]))) << names[i] << " row " << rows;
    }
    ++rows;
  }
  EXPECT_GT(rows, 0);
}

/// One numeric column of log.csv.
std::vector<double> Column(const std::string& dir, const std::string& name) {
  std::ifstream in(dir + "/log.csv");
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  int index = -1, i = 0;
  for (std::string c; std::getline(hs, c, ','); ++i) {
    if (c == name) index = i;
  }
  std::vector<double> v;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string c;
    for (int j = 0; j <= index; ++j) std::getline(ls, c, ',');
    v.push_back(std::stod(c));
  }
  return v;
}

RunResult RunCase(const std::string& name, const std::vector<std::string>& sets) {
  RunOptions o;
  o.out_dir = OutDir(name);
  return RunScenario(DefaultScenario(Small(sets)), o);
}

TEST(Faults, CameraBlackoutIsCountedAndServoingResumes) {
  for (const char* mode : {"black", "saturated", "garbage"}) {
    RunCase(mode, {std::string("faults.camera.mode=") + mode, "faults.camera.start_s=1",
                   "faults.camera.duration_s=0.3"});
    const nlohmann::json m = Metrics(OutDir(mode));
    // 0.3 s at 30 ms: 10 frames without a measurement, then measurements again.
    EXPECT_EQ(m["frames_target_lost"], 10) << mode;
    EXPECT_EQ(m["frames_target_lost_in_image"], 10) << mode;  // the discs were in view
    EXPECT_EQ(m["status"], "completed");
    ExpectFiniteStateAndActuators(OutDir(mode));
    const auto seq = m["controller_sequence"];
    EXPECT_NE(std::find(seq.begin(), seq.end(), "hold"), seq.end()) << mode;
    EXPECT_EQ(seq.back(), "nmpc") << mode;  // resumed
  }
}

TEST(Faults, LongBlackoutHoldsThenHoversWithTheThesisPolicy) {
  // The blackout starts after the fast descent (at 1 s the vehicle still falls so fast that,
  // hovering level without a measurement, it may drift too low to see the whole board again).
  RunCase("long",
          {"faults.camera.mode=black", "faults.camera.start_s=3", "faults.camera.duration_s=2",
           "duration_s=6", "controller.lost_target.policy=thesis"});
  const nlohmann::json m = Metrics(OutDir("long"));
  const std::vector<std::string> seq = m["controller_sequence"];
  EXPECT_EQ(seq, (std::vector<std::string>{"nmpc", "hold", "hover", "nmpc"}));
  const std::vector<double> t = m["controller_switch_times_s"];
  // Hover from the first camera instant more than lost_hold_s = 0.5 s after the last valid
  // measurement (one period Ts = 0.03 s before the hold began): 0.51 s.
  EXPECT_NEAR(t[2] - (t[1] - 0.03), 0.51, 1e-9);
  EXPECT_NEAR(t[3], 5.01, 1e-9);  // the first camera instant after the blackout [3, 5) s
  ExpectFiniteStateAndActuators(OutDir("long"));
}

TEST(Faults, LongBlackoutHoldsThenBrakesAndClimbsWithTheRecoverLaw) {
  RunCase("long_recover", {"faults.camera.mode=black", "faults.camera.start_s=3",
                           "faults.camera.duration_s=2", "duration_s=6"});
  const nlohmann::json m = Metrics(OutDir("long_recover"));
  const std::vector<std::string> seq = m["controller_sequence"];
  ASSERT_GE(seq.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(seq.begin(), seq.begin() + 3),
            (std::vector<std::string>{"nmpc", "hold", "brake"}));
  EXPECT_EQ(seq.back(), "nmpc");
  const std::vector<double> t = m["controller_switch_times_s"];
  // Brake from the first camera instant more than hold_s = 0.1 s after the last valid
  // measurement (one period before the hold began): 0.12 s.
  EXPECT_NEAR(t[2] - (t[1] - 0.03), 0.12, 1e-9);
  EXPECT_EQ(m["impacts"], 0);
  EXPECT_EQ(m["reacquisitions"], 1);
  ExpectFiniteStateAndActuators(OutDir("long_recover"));
}

TEST(Faults, ImuNanAndStaleUseTheLastValidSample) {
  for (const char* mode : {"nan", "stale"}) {
    RunCase(std::string("imu_") + mode, {std::string("faults.imu.mode=") + mode,
                                         "faults.imu.start_s=1", "faults.imu.duration_s=0.06"});
    const nlohmann::json m = Metrics(OutDir(std::string("imu_") + mode));
    EXPECT_EQ(m["status"], "completed");
    EXPECT_GE(m["imu_fault_steps"].get<int>(), 19) << mode;  // 20 inner steps of 3 ms
    EXPECT_LE(m["imu_fault_steps"].get<int>(), 21) << mode;
    ExpectFiniteStateAndActuators(OutDir(std::string("imu_") + mode));
  }
}

TEST(Faults, SolverIterationLimitFallsBack) {
  RunCase("ipopt", {"controller.nmpc.max_iter=1"});
  const nlohmann::json m = Metrics(OutDir("ipopt"));
  EXPECT_GT(m["solver_failures"].get<int>(), 0);
  EXPECT_EQ(m["status"], "completed");
  ExpectFiniteStateAndActuators(OutDir("ipopt"));
}

TEST(Faults, TargetOutOfViewAtStart) {
  // Thesis policy: hover from the start (nothing to hold). Recover law: hold (hover) for
  // 0.1 s, brake (already at rest: no step), climb at 0.3 m/s to the 4-m ceiling (3.3 s), hold
  // there; the target 8.5 m away stays out of the view (footprint ±2.8 m at 4 m).
  for (const char* policy : {"thesis", "recover"}) {
    const std::string name = std::string("outofview_") + policy;
    RunCase(name, {"initial.position_ned=[6,6,-3]",
                   std::string("controller.lost_target.policy=") + policy});
    const nlohmann::json m = Metrics(OutDir(name));
    EXPECT_EQ(m["frames_target_lost"], m["outer_steps"]);
    EXPECT_EQ(m["frames_target_lost_outside_image"], m["outer_steps"]);
    EXPECT_EQ(m["controller_sequence"],
              std::string(policy) == "thesis"
                  ? nlohmann::json::array({"hover"})
                  : nlohmann::json::array({"hold", "search_climb", "search_hold"}));
    EXPECT_LT(m["min_fov_margin_px"].is_null() ? -1.0 : m["min_fov_margin_px"].get<double>(), 0.0);
    EXPECT_EQ(m["outcome"], "target_lost");
    ExpectFiniteStateAndActuators(OutDir(name));
  }
}

TEST(Faults, TargetTooFarForTheExtractor) {
  // Level above the board: the discs' image radius is 0.05 m · f / (h · pixel) = 8.57 px / h
  // at 240 px. From 6 m (1.43 px) the extractor finds the board; from 7 m (1.22 px) it does
  // not, and every frame is put down to small discs (below metrics.small_disc_radius_px).
  // With the thesis policy the vehicle hovers (no servoing without a measurement).
  for (const double h : {6.0, 7.0}) {
    const std::string name = "far_" + std::to_string(static_cast<int>(h));
    RunCase(name, {"initial.position_ned=[0,0," + std::to_string(-h) + "]", "duration_s=0.3",
                   "initial.euler_rpy=[0,0,0]", "controller.lost_target.policy=thesis",
                   "metrics.small_disc_radius_px=1.4"});
    const nlohmann::json m = Metrics(OutDir(name));
    EXPECT_EQ(m["frames_target_lost"], h < 6.5 ? 0 : m["outer_steps"].get<long>()) << h;
    EXPECT_EQ(m["frames_target_lost_small_discs"], m["frames_target_lost"]) << h;
  }
}

TEST(HealthCheck, InjectedNanStopsTheRunWithALocatedError) {
  const std::vector<std::pair<std::string, std::string>> stages{
      {"state", "plant state"},           {"features", "features s"},
      {"estimate", "velocity estimate"},  {"command", "outer-loop command"},
      {"setpoint", "attitude set-point"}, {"rotors", "rotor command"}};
  for (const auto& [stage, signal] : stages) {
    try {
      RunCase("nan_" + stage, {"faults.inject_nan.stage=" + stage, "faults.inject_nan.at_s=1"});
      FAIL() << stage << ": expected the run to stop";
    } catch (const SimulationStopped& e) {
      EXPECT_NE(std::string(e.what()).find("non-finite " + signal + " at t = 1.02"),
                std::string::npos)
          << e.what();
    }
    const nlohmann::json m = Metrics(OutDir("nan_" + stage));
    EXPECT_EQ(m["status"], "numerical_error");
    EXPECT_NE(m["numerical_error"].get<std::string>().find(signal), std::string::npos);
  }
}

// Sensor realism options as wired into the loop (the effects themselves are unit-tested in
// tests/unit/camera_effects).
TEST(SensorRealism, DropBurstDeliversNoFrames) {
  RunCase("burst", {"camera.drop_bursts=[{start_s: 1, duration_s: 0.3}]"});
  const nlohmann::json m = Metrics(OutDir("burst"));
  EXPECT_EQ(m["frames_dropped"], 10);  // 0.3 s at 30 ms
  EXPECT_EQ(m["frames_target_lost"], 0);
  ExpectFiniteStateAndActuators(OutDir("burst"));
}

TEST(SensorRealism, LatencyDeliversTheFrameCapturedEarlier) {
  RunCase("base", {});
  RunCase("latency", {"camera.latency_frames=2"});
  EXPECT_EQ(Metrics(OutDir("latency"))["frames_dropped"], 2);  // warm-up
  // The vehicle hovers at rest until the first frame arrives, so the frame delivered at step 2
  // is the one captured at t = 0: the same s1 as the baseline's first step.
  const std::vector<double> base = Column(OutDir("base"), "s1");
  const std::vector<double> late = Column(OutDir("latency"), "s1");
  EXPECT_TRUE(std::isnan(late[0]) && std::isnan(late[1]));
  EXPECT_DOUBLE_EQ(late[2], base[0]);
}

TEST(SensorRealism, PixelNoiseChangesTheImageNotTheFeaturesMuch) {
  RunCase("base_noise", {});
  RunCase("noise", {"camera.noise.read_std=8"});
  const double a = Column(OutDir("base_noise"), "s1")[0], b = Column(OutDir("noise"), "s1")[0];
  EXPECT_NE(a, b);
  EXPECT_NEAR(a, b, 5e-3);  // 0.6 % of s1 at 240 px
}

TEST(Outputs, UnwritableLocationFailsBeforeSimulating) {
  RunOptions o;
  o.out_dir = "/proc/ibvs_cannot_write_here";
  EXPECT_THROW(RunScenario(DefaultScenario(Small({})), o), OutputError);
  // A regular file where the output folder should be.
  const std::string file = OutDir("is_a_file");
  std::filesystem::remove_all(file);
  std::ofstream(file) << "x";
  o.out_dir = file;
  EXPECT_THROW(RunScenario(DefaultScenario(Small({})), o), OutputError);
}

}  // namespace
}  // namespace ibvs
