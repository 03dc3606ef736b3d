// Scenario loading and validation: every bad input is rejected with the source, the key and
// the expectation in the message, before anything runs.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/scenario.hpp"

namespace ibvs {
namespace {

/// The error message of parsing `yaml` (with overrides), or "" when it loads.
std::string ErrorOf(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    ParseScenario(yaml, "test.yaml", sets);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

void ExpectMentions(const std::string& msg, const std::vector<std::string>& parts) {
  EXPECT_FALSE(msg.empty()) << "expected an error";
  for (const std::string& p : parts)
    EXPECT_NE(msg.find(p), std::string::npos) << msg << " lacks " << p;
}

TEST(Scenario, DefaultsAreTheThesisSetup) {
  const Scenario s = DefaultScenario();
  EXPECT_DOUBLE_EQ(s.mass_kg, 1.2);
  EXPECT_DOUBLE_EQ(s.outer_period_s, 0.03);
  EXPECT_DOUBLE_EQ(s.inner_period_s, 0.003);
  EXPECT_EQ(s.camera.width_px, 2800);
  EXPECT_DOUBLE_EQ(s.camera.focal_length_m, 2.8e-3);
  EXPECT_EQ(s.initial_position_ned, Vec3(-1.0, -0.6, -3.0));
  EXPECT_EQ(s.initial_euler_rpy, Vec3(0.0, 0.0, -0.174));
}

TEST(Scenario, ValuesAndOverridesAreApplied) {
  const Scenario s =
      ParseScenario("duration_s: 2.5\ncamera: {width: 640, height: 480, pixel_size_m: 6e-6}\n",
                    "t.yaml", {"initial.position_ned=[1,-0.6,-3]", "seed=42"});
  EXPECT_DOUBLE_EQ(s.duration_s, 2.5);
  EXPECT_EQ(s.camera.width_px, 640);
  EXPECT_EQ(s.camera.height_px, 480);
  EXPECT_EQ(s.initial_position_ned, Vec3(1.0, -0.6, -3.0));
  EXPECT_EQ(s.seed, 42u);
}

TEST(Scenario, ResolvedYamlRoundTrips) {
  const Scenario s = ParseScenario("duration_s: 0.1\n", "t.yaml",
                                   {"camera.distortion.k1=-0.1", "rates.outer_period_s=0.06",
                                    "scene.preset=outdoor", "scene.sun.azimuth_deg=30"});
  const std::string yaml = ScenarioToYaml(s);
  const Scenario back = ParseScenario(yaml, "resolved.yaml");
  EXPECT_EQ(ScenarioToYaml(back), yaml);
  EXPECT_DOUBLE_EQ(back.camera.k1, -0.1);
  EXPECT_DOUBLE_EQ(back.outer_period_s, 0.06);
  // An unset NaN default (the model's sun elevation) is left out and stays unset
  EXPECT_DOUBLE_EQ(back.render.sun_azimuth_deg, 30.0);
  EXPECT_TRUE(std::isnan(back.render.sun_elevation_deg));
  EXPECT_EQ(yaml.find("elevation_deg"), std::string::npos);
}

TEST(Scenario, UnknownKeysAreRejected) {
  ExpectMentions(ErrorOf("camera:\n  widht: 640\n"), {"test.yaml", "unknown key", "camera.widht"});
  ExpectMentions(ErrorOf("", {"vehicle.mas_kg=1"}), {"--set vehicle.mas_kg=1", "unknown key"});
  ExpectMentions(ErrorOf("camera: 3\n"), {"test.yaml", "unknown key 'camera'"});
}

TEST(Scenario, WrongTypesAreRejected) {
  ExpectMentions(ErrorOf("camera:\n  width: wide\n"),
                 {"test.yaml:2", "camera.width", "an integer", "wide"});
  ExpectMentions(ErrorOf("camera:\n  width: 640.5\n"), {"camera.width", "an integer"});
  ExpectMentions(ErrorOf("initial:\n  position_ned: [1, 2]\n"),
                 {"initial.position_ned", "a list of 3 numbers"});
  ExpectMentions(ErrorOf("camera: {shadows: maybe}\n"), {"camera.shadows", "true or false"});
  ExpectMentions(ErrorOf("controller: {type: pid}\n"), {"controller.type", "one of", "hover"});
  ExpectMentions(ErrorOf("seed: -3\n"), {"seed", "non-negative integer"});
  ExpectMentions(ErrorOf("duration_s: .nan\n"), {"duration_s", "a number"});
  ExpectMentions(ErrorOf("camera: {width: {a: 1}}\n"), {"camera.width"});
}

TEST(Scenario, ImpossibleValuesAreRejected) {
  ExpectMentions(ErrorOf("vehicle: {mass_kg: 0}\n"), {"vehicle.mass_kg", "> 0"});
  ExpectMentions(ErrorOf("vehicle: {mass_kg: -1.2}\n"), {"vehicle.mass_kg", "> 0", "-1.2"});
  ExpectMentions(ErrorOf("camera: {focal_length_m: 0}\n"), {"camera.focal_length_m", "> 0"});
  ExpectMentions(ErrorOf("camera: {width: 0}\n"), {"camera.width", ">= 1"});
  ExpectMentions(ErrorOf("camera: {height: -5}\n"), {"camera.height", ">= 1"});
  ExpectMentions(ErrorOf("camera: {render_threads: -2}\n"),
                 {"camera.render_threads", "-1 for auto", "-2"});
  ExpectMentions(ErrorOf("camera: {render_threads: 1.5}\n"), {"camera.render_threads", "integer"});
  ExpectMentions(ErrorOf("rates: {inner_period_s: 0.0025}\n"),
                 {"rates.inner_period_s", "multiple of rates.physics_dt_s"});
  ExpectMentions(ErrorOf("rates: {outer_period_s: 0.031}\n"),
                 {"rates.outer_period_s", "multiple of rates.inner_period_s"});
  ExpectMentions(ErrorOf("duration_s: 0.01\n"), {"duration_s", "at least one outer period"});
  ExpectMentions(ErrorOf("vehicle: {rotor_thrust_max_N: 2}\n"), {"cannot hover"});
  ExpectMentions(ErrorOf("target: {disc_radius_m: 0.2}\n"),
                 {"target.disc_centres_ned", "inside the board"});
  ExpectMentions(ErrorOf("initial: {position_ned: [0, 0, 1]}\n"),
                 {"initial.position_ned", "above the ground"});
  ExpectMentions(ErrorOf("model: /no/such/model.xml\n"),
                 {"model", "existing MJCF file", "/no/such/model.xml"});
  // Renderer limits, before anything runs (a 100000-px side used to end in std::bad_alloc,
  // a 20000-px one in "Offscreen framebuffer is not complete", after the run had started).
  ExpectMentions(ErrorOf("camera: {width: 100000}\n"), {"camera.width", "at most 16384", "100000"});
  ExpectMentions(ErrorOf("camera: {height: 16385}\n"), {"camera.height", "at most 16384"});
  EXPECT_EQ(ErrorOf("camera: {enabled: false, width: 100000}\nperception: {mode: ideal}\n"), "");
  ExpectMentions(ErrorOf("controller: {type: lqr}\n"),
                 {"controller.type", "one of: nmpc, empc, hover, attitude_square_wave", "lqr"});
  ExpectMentions(ErrorOf("controller: {nmpc: {max_solve_time_s: -1}}\n"),
                 {"controller.nmpc.max_solve_time_s", ">= 0"});
  ExpectMentions(ErrorOf("controller: {nmpc: {Np: 20, Nc: 3, move_block_stages: 10}}\n"),
                 {"controller.nmpc.move_block_stages", "every input acts on a stage"});
  ExpectMentions(ErrorOf("controller: {nmpc: {Np: 20, Nc: 2, move_block_stages: 10}}\n"),
                 {"controller.nmpc.move_block_stages", "warm_start_shift: 0"});
  EXPECT_EQ(ErrorOf("controller: {nmpc: {Np: 20, Nc: 2, move_block_stages: 10, "
                    "warm_start_shift: 0}}\n"),
            "");
  ExpectMentions(ErrorOf("controller: {nmpc: {move_block_stages: 0}}\n"),
                 {"controller.nmpc.move_block_stages", ">= 1"});
  // Target motion (issue 17): the key at fault, what was expected and the motion type
  ExpectMentions(ErrorOf("target: {motion: {type: spiral}}\n"),
                 {"target.motion.type",
                  "static, constant_velocity, waypoints, circle, "
                  "random_walk, ship_deck",
                  "spiral"});
  ExpectMentions(ErrorOf("target: {motion: {type: waypoints}}\n"),
                 {"target.motion.waypoints_ne_m", "at least one waypoint", "waypoints"});
  ExpectMentions(ErrorOf("target: {motion: {waypoints_ne_m: [[1, 2, 3]]}}\n"),
                 {"target.motion.waypoints_ne_m", "[n, e] pairs"});
  ExpectMentions(ErrorOf("target: {motion: {type: circle, circle_centre_ne_m: [0, 0]}}\n"),
                 {"target.motion.circle_centre_ne_m", "away from the start", "circle"});
  ExpectMentions(ErrorOf("target: {motion: {type: ship_deck, roll_rad: [[1, 0.1, 0], [0.6, 0.2, "
                         "0]]}}\n"),
                 {"target.motion.roll_rad", "below pi/2", "ship_deck"});
  ExpectMentions(ErrorOf("target: {motion: {type: random_walk, correlation_time_s: 0}}\n"),
                 {"target.motion.correlation_time_s", "> 0"});
  EXPECT_EQ(ErrorOf("target: {motion: {type: ship_deck, heave_m: [[0.2, 0.2, 0]], roll_rad: "
                    "[[0.087, 0.1, 0]]}}\n"),
            "");
  ExpectMentions(
      ErrorOf("observer: {type: kalman}\n"),
      {"observer.type", "one of: high_gain, high_gain_delay_compensated, ekf", "kalman"});
  ExpectMentions(ErrorOf("observer: {ekf: {feature_noise_std: -0.001}}\n"),
                 {"observer.ekf.feature_noise_std", "> 0"});
  ExpectMentions(ErrorOf("observer: {ekf: {history: 1}}\n"), {"observer.ekf.history"});
  ExpectMentions(ErrorOf("observer: {type: ekf}\ncamera: {latency_frames: 20}\n"),
                 {"observer.ekf.history_s", "camera.latency_frames", "0.6 s"});
  EXPECT_EQ(ErrorOf("observer: {type: ekf, ekf: {history_s: 1}}\ncamera: {latency_frames: 20}\n"),
            "");
}

// Every string choice is parsed once into its enum, and written back with the same name.
TEST(Scenario, EnumChoicesRoundTrip) {
  const Scenario s = ParseScenario(
      "controller: {type: empc, delay: {mode: rate}, empc: {form: joint}}\n"
      "perception: {mode: ideal, offset_compensation: approx}\ncamera: {enabled: false}\n"
      "observer: {init: zero, velocity_source: 'true'}\n"
      "faults: {camera: {mode: garbage}, imu: {mode: stale}, inject_nan: {stage: rotors}}\n",
      "t.yaml");
  EXPECT_EQ(s.controller_type, ControllerType::kEmpc);
  EXPECT_EQ(s.delay_mode, DelayMode::kRate);
  EXPECT_EQ(s.empc_form, empc::EmpcForm::kJoint);
  EXPECT_EQ(s.perception_mode, PerceptionMode::kIdeal);
  EXPECT_EQ(s.offset_compensation, OffsetCompensation::kApprox);
  EXPECT_EQ(s.observer.init, HighGainObserverParams::Init::kZero);
  EXPECT_EQ(s.velocity_source, VelocitySource::kTrue);
  EXPECT_EQ(s.camera_fault.mode, CameraFaultMode::kGarbage);
  EXPECT_EQ(s.imu_fault.mode, ImuFaultMode::kStale);
  EXPECT_EQ(s.inject_nan.stage, NanInjectionStage::kRotors);
  const std::string yaml = ScenarioToYaml(s);
  for (const char* line :
       {"type: empc", "mode: rate", "form: joint", "mode: ideal", "offset_compensation: approx",
        "init: zero", "mode: garbage", "mode: stale", "stage: rotors"}) {
    EXPECT_NE(yaml.find(line), std::string::npos) << line;
  }
  const Scenario back = ParseScenario(yaml, "resolved.yaml");
  EXPECT_EQ(back.velocity_source, VelocitySource::kTrue);  // "true" stays a name, not a bool
  EXPECT_EQ(ScenarioToYaml(back), yaml);
}

// Shared values are declared once and copied into the modules' params.
TEST(Scenario, SharedValuesReachTheModuleParams) {
  const Scenario s = ParseScenario(
      "controller: {z_star_m: 1.35}\nvehicle: {inertia_diag_kgm2: [0.01, 0.02, 0.03]}\n", "t.yaml");
  EXPECT_DOUBLE_EQ(s.observer.z_star_m, 1.35);
  EXPECT_DOUBLE_EQ(s.empc.z_star_m, 1.35);
  EXPECT_DOUBLE_EQ(s.inner_loop.inertia_B(1, 1), 0.02);
  EXPECT_DOUBLE_EQ(s.inner_loop.inertia_B(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(s.ekf.z_star_m, 1.35);
  EXPECT_DOUBLE_EQ(s.ekf.gap_reset_s, s.observer.gap_reset_s);
}

// The Kalman filter's accelerometer density defaults to the IMU keys: per-sample white noise
// σ_a and g σ_η at the inner rate, as a density, plus 0.2 m/s²/√Hz; a set value stays.
TEST(Scenario, EkfAccelerometerNoiseIsDerivedFromTheImuKeys) {
  const Scenario ideal = ParseScenario("observer: {type: ekf}\n", "t.yaml");
  EXPECT_EQ(ideal.observer_type, ObserverType::kEkf);
  EXPECT_DOUBLE_EQ(ideal.ekf.accel_noise_std_mps2, 0.2);
  const Scenario noisy =
      ParseScenario("imu: {accel_noise_std_mps2: 0.3, attitude_noise_std_rad: 0.001}\n", "t.yaml");
  const double white2 = 0.3 * 0.3 + (9.8 * 0.001) * (9.8 * 0.001);
  EXPECT_NEAR(noisy.ekf.accel_noise_std_mps2, std::sqrt(white2 * 0.003 + 0.04), 1e-12);
  const Scenario set = ParseScenario(
      "imu: {accel_noise_std_mps2: 0.3}\nobserver: {ekf: {accel_noise_std_mps2: 0.05}}\n",
      "t.yaml");
  EXPECT_DOUBLE_EQ(set.ekf.accel_noise_std_mps2, 0.05);
  // The resolved YAML carries the derived value and loads to the same scenario.
  EXPECT_EQ(ScenarioToYaml(ParseScenario(ScenarioToYaml(noisy), "r.yaml")), ScenarioToYaml(noisy));
}

// The resolved YAML is not tied to one machine: the default model is written as "" and
// another model relative to the folder the YAML is written for.
TEST(Scenario, ResolvedPathsArePortable) {
  const Scenario s = DefaultScenario();
  const std::string yaml = ScenarioToYaml(s, "/some/output/folder");
  EXPECT_NE(yaml.find("model: \"\"\n"), std::string::npos) << yaml.substr(0, 300);
  Scenario other = s;
  other.model = "/data/models/scene.xml";
  const std::string y2 = ScenarioToYaml(other, "/data/runs/r1");
  EXPECT_NE(y2.find("model: ../../models/scene.xml\n"), std::string::npos);
  EXPECT_NE(ScenarioToYaml(other).find("model: /data/models/scene.xml\n"), std::string::npos);
}

TEST(Scenario, BadOverridesAndYamlAreRejected) {
  ExpectMentions(ErrorOf("", {"camera.width"}), {"--set camera.width", "key=value"});
  ExpectMentions(ErrorOf("", {"camera.width=[1,"}), {"--set camera.width=[1,", "invalid YAML"});
  ExpectMentions(ErrorOf("", {"duration_s.x=1"}), {"--set duration_s.x=1", "not a mapping"});
  ExpectMentions(ErrorOf("duration_s: 3\n", {"duration_s.x=1"}), {"duration_s", "not a section"});
  ExpectMentions(ErrorOf("camera: [1, 2\n"), {"test.yaml", "invalid YAML"});
  ExpectMentions(ErrorOf("- 1\n- 2\n"), {"test.yaml", "mapping"});
}

TEST(Scenario, MissingFileIsAClearError) {
  try {
    LoadScenarioFile("/no/such/scenario.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/scenario.yaml"), std::string::npos);
  }
}

// Issue 13 keys: the recover law needs the velocity sensor; the search ceiling stays below the
// fly-away ceiling; the hand-over margin is a fraction below one half; enums by name.
// Image lengths are normalised (pixels / fx): a value the image cannot hold is an error naming
// the key, and the pixel keys of earlier versions name their replacement.
TEST(Scenario, ImageLengthsAreNormalisedAndMustFitTheImage) {
  const std::vector<std::string> vis = {"controller.nmpc.visibility.enabled=true"};
  auto with = [&](std::vector<std::string> sets) {
    sets.insert(sets.begin(), vis.begin(), vis.end());
    return sets;
  };
  // The thesis camera at 2800 px (fx = 2000) and at 700 px (fx = 500): half-side 0.7 in both
  for (const char* px : {"camera.pixel_size_m=1.4e-6", "camera.pixel_size_m=5.6e-6"}) {
    const bool small = std::string(px).find("5.6") != std::string::npos;
    std::vector<std::string> cam = {small ? "camera.width=700" : "camera.width=2800",
                                    small ? "camera.height=700" : "camera.height=2800", px};
    auto and_cam = [&](std::vector<std::string> sets) {
      sets.insert(sets.end(), cam.begin(), cam.end());
      return with(sets);
    };
    EXPECT_NO_THROW(DefaultScenario(and_cam({"controller.nmpc.visibility.margin=0.69"})));
    ExpectMentions(
        ErrorOf("", and_cam({"controller.nmpc.visibility.margin=0.7"})),
        {"controller.nmpc.visibility.margin", "half the shorter image side", "= 0.7", "got 0.7"});
  }
  ExpectMentions(ErrorOf("", with({"controller.nmpc.visibility.terminal_level_view=true",
                                   "controller.nmpc.visibility.terminal_margin=0.8"})),
                 {"controller.nmpc.visibility.terminal_margin", "half the shorter image side"});
  // Without the rows the margin is not used, so it is not checked
  EXPECT_NO_THROW(DefaultScenario({"controller.nmpc.visibility.margin=0.8"}));
  // The adjustment law's boundary: 0 = the border; at most the border
  const std::vector<std::string> fov = {"controller.fov_adjustment.enabled=true"};
  EXPECT_NO_THROW(DefaultScenario({fov[0], "controller.fov_adjustment.boundary=0.7"}));
  ExpectMentions(ErrorOf("", {fov[0], "controller.fov_adjustment.boundary=0.71"}),
                 {"controller.fov_adjustment.boundary", "at most", "got 0.71"});
  // Bebop-like non-square image: the shorter side (480 px) with fx = 535.32 px
  ExpectMentions(ErrorOf("", {fov[0], "camera.width=856", "camera.height=480",
                              "camera.pixel_size_m=5.230516326e-6",
                              "controller.fov_adjustment.boundary=0.45"}),
                 {"controller.fov_adjustment.boundary", "240 / 535.32"});
  // Renamed pixel keys
  for (const auto& [old_key, new_key] : std::vector<std::pair<std::string, std::string>>{
           {"controller.nmpc.visibility.margin_px", "controller.nmpc.visibility.margin"},
           {"controller.nmpc.visibility.softness_px", "controller.nmpc.visibility.softness"},
           {"controller.nmpc.visibility.terminal_margin_px",
            "controller.nmpc.visibility.terminal_margin"},
           {"controller.nmpc.visibility.penalty_px", "controller.nmpc.visibility.penalty"},
           {"controller.nmpc.visibility.penalty_sq_px2", "controller.nmpc.visibility.penalty_sq"},
           {"controller.fov_adjustment.boundary_px", "controller.fov_adjustment.boundary"}}) {
    ExpectMentions(ErrorOf("", {old_key + "=60"}),
                   {"--set " + old_key, "'" + old_key + "' was replaced by '" + new_key + "'",
                    "normalised image units"});
  }
  ExpectMentions(ErrorOf("controller:\n  fov_adjustment: {boundary_px: 0}\n"),
                 {"test.yaml:2", "controller.fov_adjustment.boundary_px", "replaced by"});
}

TEST(Scenario, SafetyAndLostTargetKeysAreValidated) {
  ExpectMentions(ErrorOf("", {"velocity_sensor.enabled=false"}),
                 {"controller.lost_target.policy", "expected 'thesis'", "velocity_sensor"});
  EXPECT_NO_THROW(
      DefaultScenario({"velocity_sensor.enabled=false", "controller.lost_target.policy=thesis"}));
  ExpectMentions(ErrorOf("", {"controller.lost_target.search_ceiling_m=12"}),
                 {"controller.lost_target.search_ceiling_m", "safety.altitude_ceiling_m", "12"});
  // Normalised image units: the thesis camera's half-side is 1400 / 2000 = 0.7
  EXPECT_NO_THROW(DefaultScenario({"controller.lost_target.handover_margin=0.69"}));
  ExpectMentions(ErrorOf("", {"controller.lost_target.handover_margin=0.7"}),
                 {"controller.lost_target.handover_margin", "half the shorter image side",
                  "1400 / 2000 = 0.7", "got 0.7"});
  ExpectMentions(ErrorOf("", {"safety.on_crash=halt"}), {"safety.on_crash", "stop", "continue"});
  ExpectMentions(ErrorOf("", {"metrics.settle_window_s=0"}), {"metrics.settle_window_s", "> 0"});
  const Scenario s = DefaultScenario({"safety.on_crash=continue", "safety.altitude_floor_m=0.2"});
  EXPECT_EQ(s.safety.on_crash, OnCrash::kContinue);
  EXPECT_DOUBLE_EQ(s.safety.altitude_floor_m, 0.2);
  EXPECT_EQ(s.lost_target.policy, LostTargetPolicyKind::kRecover);  // the default
}

}  // namespace
}  // namespace ibvs
