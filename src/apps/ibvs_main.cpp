// ibvs — command-line front end of the testbed (contract: src/README.md).
//
//   ibvs run [SCENARIO.yaml] [--out DIR] [--set key=value]... [--frames] [--video] [--overlay]
//   ibvs resolve [SCENARIO.yaml] [--set key=value]...
//   ibvs batch SWEEP.yaml --out DIR [--jobs N] [--shard i/n]
//   ibvs merge DIR... --out DIR
//   ibvs worker                      (internal: a batch's worker process, batch/worker.hpp)
//   ibvs regress GOLDEN.json... [--update] [--out DIR]
//   ibvs empc build CONFIG.yaml -o FILE [--set key=value]...
//   ibvs calibrate [SCENARIO.yaml] [--set key=value]... [--views N] [--seed S] [--json FILE]
//
// Exit codes: 0 the run completed (converged or not); 1 a regression check failed; 2 invalid
// input (scenario, key, value, output location, golden file); 3 a simulation error (MuJoCo,
// rendering).
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "batch/batch.hpp"
#include "batch/batch_cli.hpp"
#include "batch/worker.hpp"
#include "calibration/calibration.hpp"
#include "io/output_dir.hpp"
#include "plant/mujoco_support.hpp"
#include "regress/regression.hpp"
#include "sensing/renderer.hpp"
#include "sim/outer_loop_factory.hpp"
#include "sim/run.hpp"
#include "sim/scenario.hpp"

namespace {

constexpr int kExitInvalidInput = 2;
constexpr int kExitSimulationError = 3;

// `ibvs run` simulates one scenario in one thread (batches run one process per run): OpenCV's
// worker threads only add hand-offs on these image windows and take CPU from parallel runs,
// and under glibc's default 128-KB trim threshold every frame returns to the kernel the memory
// that findContours allocates again on the next one. Measured together with the ground-last
// draw order: 3.5 % less wall time and 6.5 % less CPU per 700×700 run.
void ConfigureProcessForOneRun() {
  cv::setNumThreads(1);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

/// Prints the exception being handled as `ibvs` reports it and returns the exit code.
int ExitCodeOfCurrentException() {
  try {
    throw;
  } catch (const ibvs::ScenarioError& e) {
    std::fprintf(stderr, "ibvs: invalid scenario: %s\n", e.what());
    return kExitInvalidInput;
  } catch (const ibvs::regress::GoldenError& e) {
    std::fprintf(stderr, "ibvs: invalid golden file: %s\n", e.what());
    return kExitInvalidInput;
  } catch (const ibvs::OutputError& e) {
    std::fprintf(stderr, "ibvs: output error: %s\n", e.what());
    return kExitInvalidInput;
  } catch (const ibvs::MujocoError& e) {
    std::fprintf(stderr, "ibvs: simulation error: %s\n", e.what());
    return kExitSimulationError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ibvs: error: %s\n", e.what());
    return kExitSimulationError;
  }
}

/// The repeatable `--set key=value` option of every subcommand that loads a scenario.
void AddSetOption(CLI::App* sub, std::vector<std::string>& sets) {
  sub->add_option("--set", sets,
                  "Override a scenario key with a YAML value, e.g. --set camera.width=640 "
                  "--set initial.position_ned=[1,-0.6,-3]; repeatable")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

int RunCommand(const std::string& scenario_path, const std::string& out_dir,
               const std::vector<std::string>& sets, bool frames, bool video, bool overlay) {
  using namespace ibvs;
  ConfigureProcessForOneRun();
  const Scenario s =
      scenario_path.empty() ? DefaultScenario(sets) : LoadScenarioFile(scenario_path, sets);
  RunOptions opt;
  opt.out_dir = out_dir.empty() ? "out/" + s.name : out_dir;
  opt.write_frames = frames;
  opt.write_video = video;
  opt.overlay = overlay;
  std::printf("ibvs run: scenario '%s' (%s), %.3g s simulated, camera %dx%d, controller %s\n",
              s.name.c_str(), scenario_path.empty() ? "embedded default" : scenario_path.c_str(),
              s.duration_s, s.camera.width_px, s.camera.height_px, ControllerName(s).c_str());
  const RunResult r = RunScenario(s, opt);
  std::printf("ibvs run: %ld outer steps in %.2f s wall (%.2fx real time)\n", r.summary.outer_steps,
              r.summary.wall_time_s, r.summary.sim_time_s / std::max(r.summary.wall_time_s, 1e-9));
  const nlohmann::json m = nlohmann::json::parse(r.metrics_json);
  std::printf("ibvs run: outcome %s%s%s\n", m["outcome"].get<std::string>().c_str(),
              m["stop_reason"].is_string() ? " — " : "",
              m["stop_reason"].is_string() ? m["stop_reason"].get<std::string>().c_str() : "");
  std::printf("ibvs run: results in %s (scenario.yaml, log.csv, metrics.json%s%s)\n",
              std::filesystem::absolute(r.out_dir).string().c_str(), frames ? ", frames/" : "",
              video ? ", video.mp4" : "");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ibvs: simulation testbed for image-based visual servoing of a quadrotor with MPC.\n"
      "Scenario keys, outputs and metrics are documented in README.md and scenarios/README.md."};
  app.require_subcommand(1);

  std::string scenario, out;
  std::vector<std::string> sets;
  bool frames = false;
  CLI::App* run = app.add_subcommand("run", "Run one scenario and write its results");
  run->add_option("scenario", scenario,
                  "Scenario YAML file (default: the embedded thesis §3.8.2 set-up)");
  run->add_option("--out", out, "Output folder (default: out/<scenario name>)");
  AddSetOption(run, sets);
  run->add_flag("--frames", frames,
                "Write the camera frames to DIR/frames/NNNNNN.png (every output.frames_every-th)");
  bool video = false, overlay = false;
  run->add_flag("--video", video, "Write the camera frames as DIR/video.mp4 (mp4v)");
  run->add_flag(
      "--overlay", overlay,
      "Draw detected points, virtual-plane points, status and FOV margin on frames/video");

  std::string resolve_path;
  std::vector<std::string> resolve_sets;
  CLI::App* resolve = app.add_subcommand(
      "resolve", "Validate a scenario and print it fully resolved (every key, defaults applied)");
  resolve->add_option("scenario", resolve_path, "Scenario YAML file (default: the embedded one)");
  AddSetOption(resolve, resolve_sets);

  std::string calib_path, calib_json, calib_views_dir;
  std::vector<std::string> calib_sets;
  int calib_views = 20;
  std::uint64_t calib_seed = 1;
  CLI::App* calibrate = app.add_subcommand(
      "calibrate",
      "Render checkerboard views with a scenario's camera, run cv::calibrateCamera and report "
      "the reprojection error and the recovered intrinsics against the ground truth (§4.3.1)");
  calibrate->add_option("scenario", calib_path,
                        "Scenario whose camera is calibrated (default: embedded)");
  AddSetOption(calibrate, calib_sets);
  calibrate->add_option("--views", calib_views, "Number of rendered views (default 20)")
      ->check(CLI::Range(5, 500));
  calibrate->add_option("--seed", calib_seed, "Pose sampler seed (default 1)");
  calibrate->add_option("--save-views", calib_views_dir, "Write the rendered views as PNGs here");
  calibrate->add_option("--json", calib_json, "Also write the report as JSON to this file");

  std::vector<std::string> golden_files;
  std::string regress_out = "out/regress";
  bool regress_update = false;
  CLI::App* regress = app.add_subcommand(
      "regress", "Run golden-file regression cases and check their metrics (exit 1 on failure)");
  regress->add_option("golden", golden_files, "Golden files (tests/regression/golden/*.json)")
      ->required();
  regress->add_option("--out", regress_out, "Folder for the runs (default out/regress)");
  regress->add_flag("--update", regress_update,
                    "Record new golden values from fresh runs and print what changed");

  std::string empc_config, empc_out;
  std::vector<std::string> empc_sets;
  CLI::App* empc_cmd = app.add_subcommand("empc", "Explicit MPC tools");
  CLI::App* empc_build = empc_cmd->add_subcommand(
      "build",
      "Build the explicit controller of a scenario's controller.empc settings and write it");
  empc_cmd->require_subcommand(1);
  empc_build->add_option("config", empc_config, "Scenario YAML with controller.empc settings")
      ->required();
  empc_build->add_option("-o,--output", empc_out, "Controller file to write")->required();
  AddSetOption(empc_build, empc_sets);

  ibvs::batch::BatchOptions batch_opts;
  ibvs::batch::MergeOptions merge_opts;
  CLI::App* batch_cmd = ibvs::batch::AddBatchSubcommand(app, batch_opts);
  CLI::App* merge_cmd = ibvs::batch::AddMergeSubcommand(app, merge_opts);

  // Internal: the batch's worker process (batch/worker.hpp); not listed in --help.
  CLI::App* worker = app.add_subcommand("worker", "Serve batch runs from stdin (internal)");
  worker->group("");

  CLI11_PARSE(app, argc, argv);

  if (*worker) {
    // A run whose camera needs other render threads than this process has goes to a new one.
    ibvs::OffscreenRenderer::SetStrictRenderThreads(true);
    return ibvs::batch::ServeRuns([](const ibvs::batch::RunRequest& r) {
      try {
        return RunCommand(r.scenario, r.out_dir, r.sets, false, false, false);
      } catch (const ibvs::RenderThreadsFixedError&) {
        return ibvs::batch::kRespawnWorker;
      } catch (...) {
        return ExitCodeOfCurrentException();
      }
    });
  }

  try {
    if (*run) return RunCommand(scenario, out, sets, frames, video, overlay);
    if (*batch_cmd) return ibvs::batch::RunBatchCommand(batch_opts);
    if (*merge_cmd) return ibvs::batch::MergeCommand(merge_opts.dirs, merge_opts.out);
    if (*empc_build) {
      ibvs::Scenario s = ibvs::LoadScenarioFile(empc_config, empc_sets);
      s.empc_file.clear();  // always build
      const ibvs::EmpcProvision e = ibvs::ProvideEmpcController(s);
      ibvs::empc::SaveExplicitController(*e.controller, empc_out);
      std::printf("ibvs empc build: %s form, %lld regions", ibvs::NameOf(s.empc_form),
                  e.controller->region_count());
      if (e.report.region_counts.size() == 3) {
        std::printf(" (s1: %d, s2: %d, s3: %d)", e.report.region_counts[0],
                    e.report.region_counts[1], e.report.region_counts[2]);
      }
      std::printf(", built in %.3f s, written to %s\n", e.build_seconds, empc_out.c_str());
      return 0;
    }
    if (*calibrate) {
      const ibvs::Scenario s = calib_path.empty() ? ibvs::DefaultScenario(calib_sets)
                                                  : ibvs::LoadScenarioFile(calib_path, calib_sets);
      ibvs::CalibrationOptions o;
      o.camera = s.camera;
      o.views = calib_views;
      o.seed = calib_seed;
      o.save_views_dir = calib_views_dir;
      const ibvs::CalibrationReport r = ibvs::RunCalibration(o);
      std::fputs(r.ToText().c_str(), stdout);
      if (!calib_json.empty()) {
        std::ofstream j(calib_json);
        j << r.ToJson();
        if (!j) throw ibvs::OutputError("cannot write '" + calib_json + "'");
      }
      return 0;
    }
    if (*regress) {
      // Every file is validated before the first one runs (a bad one exits 2 at once).
      for (const std::string& f : golden_files) (void)ibvs::regress::LoadGoldenFile(f);
      bool all = true;
      for (const std::string& f : golden_files) {
        const std::string stem = std::filesystem::path(f).stem().string();
        const ibvs::regress::RegressionOutcome r =
            ibvs::regress::RunRegression(f, regress_out + "/" + stem, regress_update);
        std::printf("%s %s\n%s", r.passed ? (regress_update ? "UPDATED" : "PASS") : "FAIL",
                    f.c_str(), r.report.c_str());
        all = all && r.passed;
      }
      return all ? 0 : 1;
    }
    if (*resolve) {
      const ibvs::Scenario s = resolve_path.empty()
                                   ? ibvs::DefaultScenario(resolve_sets)
                                   : ibvs::LoadScenarioFile(resolve_path, resolve_sets);
      // Paths relative to the scenario file (the embedded default: the working folder).
      const std::string dir = resolve_path.empty()
                                  ? std::string(".")
                                  : std::filesystem::absolute(resolve_path).parent_path().string();
      std::fputs(ibvs::ScenarioToYaml(s, dir).c_str(), stdout);
      return 0;
    }
  } catch (...) {
    return ExitCodeOfCurrentException();
  }
  return 0;
}
