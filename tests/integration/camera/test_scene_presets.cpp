// Scene presets through the loop (issue 19): the occluder crosses the view at the time the
// scenario sets and hides the discs, and the scene keys' mistakes are named.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "sim/run.hpp"
#include "sim/scenario.hpp"

namespace ibvs {
namespace {

/// Hovering 1.5 m above the board in the lab preset (240 px, the thesis field of view), 2 s.
nlohmann::json Hover(const std::vector<std::string>& sets) {
  std::vector<std::string> all{"controller.type=hover",
                               "initial.position_ned=[0, 0, -1.5]",
                               "initial.euler_rpy=[0, 0, 0]",
                               "duration_s=2",
                               "camera.width=240",
                               "camera.height=240",
                               "camera.pixel_size_m=1.63333e-5",
                               "scene.preset=lab"};
  all.insert(all.end(), sets.begin(), sets.end());
  RunOptions o;
  o.out_dir = (std::filesystem::temp_directory_path() / "ibvs_test_scene_presets").string();
  std::filesystem::remove_all(o.out_dir);
  const RunResult r =
      RunScenario(LoadScenarioFile(IBVS_SOURCE_DIR "/scenarios/thesis/nmpc.yaml", all), o);
  std::filesystem::remove_all(o.out_dir);
  return nlohmann::json::parse(r.metrics_json);
}

TEST(ScenePresets, TheOccluderHidesTheDiscsWhileItCrosses) {
  EXPECT_EQ(Hover({})["frames_target_lost"].get<long>(), 0);
  // 0.5 m/s along +n2 over the board's centre at t = 1 s, 0.5 m up: it crosses the discs'
  // ±0.2 m (their image from 1 m below the camera is wider: ±0.3 m at the bar) within ≈ 1 s
  const nlohmann::json m = Hover({"scene.occluder.enabled=true", "scene.occluder.pass_s=1"});
  EXPECT_GT(m["frames_target_lost"].get<long>(), 5);
  EXPECT_LT(m["frames_target_lost"].get<long>(), 45);
  // Parked far away (passing at t = 100 s), it is not in view
  EXPECT_EQ(
      Hover({"scene.occluder.enabled=true", "scene.occluder.pass_s=100"})["frames_target_lost"]
          .get<long>(),
      0);
}

std::string ErrorOf(const std::vector<std::string>& sets) {
  try {
    DefaultScenario(sets);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenePresets, MistakesAreNamed) {
  EXPECT_NE(ErrorOf({"scene.distractors=2"}).find("key 'scene.distractors': expected scene.preset"),
            std::string::npos);
  EXPECT_NE(ErrorOf({"scene.preset=lab", "scene.distractors=5"}).find("expected at most 4"),
            std::string::npos);
  EXPECT_NE(ErrorOf({"scene.occluder.enabled=true"}).find("key 'scene.occluder.enabled'"),
            std::string::npos);
  EXPECT_NE(ErrorOf({"scene.preset=lab", "model=" IBVS_SOURCE_DIR "/models/quadrotor_scene.xml"})
                .find("key 'scene.preset': a scene preset needs the default model"),
            std::string::npos);
  EXPECT_NE(ErrorOf({"camera.rolling_shutter.readout_s=0.01", "camera.blur.exposure_time_s=0.005"})
                .find("key 'camera.rolling_shutter.readout_s'"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf({"camera.rolling_shutter.readout_s=0.05"}).find("less than rates.outer_period_s"),
      std::string::npos);
  EXPECT_NE(ErrorOf({"scene.preset=studio"}).find("one of: plain, lab, outdoor"),
            std::string::npos);
  EXPECT_NE(ErrorOf({"camera.shadow_method=soft"}).find("one of: planar, shadow_map"),
            std::string::npos);
  EXPECT_NE(ErrorOf({"camera.shadows=true", "camera.multisamples=4"})
                .find("key 'camera.shadow_method': expected shadow_map with camera.multisamples"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf({"scene.preset=lab", "scene.distractors=1", "scene.distractor_distance_m=-0.31"})
          .find("key 'scene.distractor_distance_m': expected at least minus half"),
      std::string::npos);
  EXPECT_EQ(
      ErrorOf({"scene.preset=lab", "scene.distractors=1", "scene.distractor_distance_m=-0.15"}),
      "");
  EXPECT_NE(
      ErrorOf({"scene.light.scale=0.5"}).find("key 'scene.light.scale': expected scene.preset"),
      std::string::npos);
  EXPECT_NE(ErrorOf({"scene.preset=lab", "scene.light.change_amplitude=1"})
                .find("key 'scene.light.change_amplitude': expected a value in [0, 1)"),
            std::string::npos);
  EXPECT_NE(ErrorOf({"scene.preset=lab", "scene.sun.azimuth_deg=10"})
                .find("key 'scene.sun.azimuth_deg': expected scene.preset outdoor"),
            std::string::npos);
  EXPECT_NE(ErrorOf({"scene.preset=outdoor", "scene.sun.elevation_deg=0"})
                .find("key 'scene.sun.elevation_deg': expected an elevation in (0, 90]"),
            std::string::npos);
  EXPECT_EQ(ErrorOf({"scene.preset=outdoor", "scene.sun.elevation_deg=30",
                     "scene.light.change_amplitude=0.5"}),
            "");
  EXPECT_EQ(
      ErrorOf({"camera.shadows=true", "camera.multisamples=4", "camera.shadow_method=shadow_map"}),
      "");
}

}  // namespace
}  // namespace ibvs
