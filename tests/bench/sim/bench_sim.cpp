// Benchmarks of the foundation (README "Benchmarks"): physics step rate and camera render +
// read-back at the resolutions of the issue, thesis field of view (λ = 2.8 mm on a 3.92 mm
// square sensor; 640×480 and 856×480 keep the same pixel size as 640 px across that sensor).
// Run: build/bench/bench_sim --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// llvmpipe threads are process-wide (RenderOptions::threads): under the default auto rule the
// first renderer (640×480) gives every render of this process one thread (the label says
// which); `LP_NUM_THREADS=2 build/bench/bench_sim --benchmark_filter=2800` for two threads.
// BM_Render holds one pose, so its window keeps its size; BM_RenderDescent renders what the
// closed loop renders (a window that changes size every frame), BM_RendererConstruction what a
// process running several scenarios pays per renderer, with and without context reuse.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "plant/plant.hpp"
#include "sensing/renderer.hpp"

namespace ibvs {
namespace {

PlantParams Params() { return PlantParams{}; }  // models/quadrotor_scene.xml, thesis vehicle

// One physics step (RK4, free body, four rotor actuators) with hover thrust.
void BM_PhysicsStep(benchmark::State& state) {
  const PlantParams p = Params();
  QuadrotorPlant plant(p);
  plant.Reset(InitialState{});
  RotorCommand hover;
  hover.thrust_N.fill(p.mass_kg * p.gravity_mps2 / 4.0);
  for (auto _ : state) plant.Step(hover);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PhysicsStep);

// Render + grayscale conversion of one frame. Args: width, height, height above the target
// (3 m = the thesis start pose, 1 m = the desired pose, where the board fills most of the
// image), content cropping on/off.
void BM_Render(benchmark::State& state) {
  const int W = static_cast<int>(state.range(0)), H = static_cast<int>(state.range(1));
  QuadrotorPlant plant(Params());
  InitialState x0;
  if (state.range(2) == 1) {
    x0.p_NB_N = Vec3(0.0, 0.0, -1.0);
    x0.euler = {0.0, 0.0, 0.0};
  }
  plant.Reset(x0);
  const CameraIntrinsics K = ThesisFieldOfView(W, H);
  RenderOptions opt;
  opt.crop_to_content = state.range(3) != 0;
  OffscreenRenderer renderer(plant.model(), plant.camera_id(), K, opt);
  for (auto _ : state) benchmark::DoNotOptimize(renderer.Render(plant.data()).gray.data);
  state.SetItemsProcessed(state.iterations());
  const std::string threads = OffscreenRenderer::threads_in_effect();
  state.SetLabel("LP_NUM_THREADS=" + (threads.empty() ? std::string("default") : threads));
}
BENCHMARK(BM_Render)
    ->ArgNames({"w", "h", "height_m", "crop"})
    ->ArgsProduct({{640}, {480}, {3, 1}, {0, 1}})
    ->ArgsProduct({{700}, {700}, {3, 1}, {0, 1}})
    ->ArgsProduct({{856}, {480}, {3, 1}, {0, 1}})
    ->ArgsProduct({{2800}, {2800}, {3, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Render of the scene presets (issue 19; full frame: cropping is off for them) at 700 × 700
// from the thesis start (3 m) and the desired pose (1 m, where the airframe's shadow falls on
// the board). Args: preset (0 plain with cropping off, 1 lab, 2 outdoor), shadows, height.
void BM_RenderPreset(benchmark::State& state) {
  constexpr int W = 700, H = 700;
  static const char* const kModel[] = {"quadrotor_scene.xml", "scene_lab.xml", "scene_outdoor.xml"};
  PlantParams p = Params();
  p.model_path = std::string(IBVS_SOURCE_DIR "/models/") + kModel[state.range(0)];
  QuadrotorPlant plant(p);
  InitialState x0;
  if (state.range(2) == 1) {
    x0.p_NB_N = Vec3(0.0, 0.0, -1.0);
    x0.euler = {0.0, 0.0, 0.0};
  }
  plant.Reset(x0);
  RenderOptions opt;
  opt.crop_to_content = false;
  opt.shadows = state.range(1) != 0;  // 1: planar, 2: MuJoCo's shadow maps
  opt.shadow_method = state.range(1) == 2 ? ShadowMethod::kShadowMap : ShadowMethod::kPlanar;
  opt.draw_airframe = state.range(0) != 0;
  OffscreenRenderer renderer(plant.model(), plant.camera_id(), ThesisFieldOfView(W, H), opt);
  for (auto _ : state) benchmark::DoNotOptimize(renderer.Render(plant.data()).gray.data);
  const std::string threads = OffscreenRenderer::threads_in_effect();
  state.SetLabel("LP_NUM_THREADS=" + (threads.empty() ? std::string("default") : threads));
}
BENCHMARK(BM_RenderPreset)
    ->ArgNames({"preset", "shadows", "height_m"})
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2}, {3, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A descent from the thesis start (3 m) to the desired pose (1 m) in kDescentFrames frames, with
// a small attitude wobble, then kHoverFrames of hover with a jitter of a few milliradians: the
// window grows almost every frame, then flickers by a pixel. Each iteration is one run: a new
// renderer (made outside the timing; it takes the previous one's cached context), one descent.
constexpr int kDescentFrames = 60, kHoverFrames = 20;

std::vector<InitialState> DescentPoses() {
  std::vector<InitialState> poses;
  const InitialState start;  // (−1, −0.6, −3), yaw −0.174
  for (int i = 0; i < kDescentFrames + kHoverFrames; ++i) {
    const double s = std::min(1.0, static_cast<double>(i) / (kDescentFrames - 1));
    const double wobble = i < kDescentFrames ? 0.05 : 0.003;
    InitialState x;
    x.p_NB_N = (1.0 - s) * start.p_NB_N + s * Vec3(0.0, 0.0, -1.0);
    x.euler = {wobble * std::sin(0.7 * i), wobble * std::cos(0.9 * i), (1.0 - s) * -0.174};
    poses.push_back(x);
  }
  return poses;
}

void BM_RenderDescent(benchmark::State& state) {
  const int W = static_cast<int>(state.range(0)), H = static_cast<int>(state.range(1));
  QuadrotorPlant plant(Params());
  const CameraIntrinsics K = ThesisFieldOfView(W, H);
  const std::vector<InitialState> poses = DescentPoses();
  for (auto _ : state) {
    state.PauseTiming();
    auto renderer = std::make_unique<OffscreenRenderer>(plant.model(), plant.camera_id(), K);
    plant.Reset(poses.front());
    renderer->Render(plant.data());  // the shaders of a new context, not timed
    state.ResumeTiming();
    for (const InitialState& x : poses) {
      plant.Reset(x);
      benchmark::DoNotOptimize(renderer->Render(plant.data()).gray.data);
    }
    state.PauseTiming();
    renderer.reset();
    state.ResumeTiming();
  }
  // Time per frame (the rate of frames, inverted).
  state.counters["frame"] = benchmark::Counter(
      static_cast<double>(poses.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RenderDescent)
    ->ArgNames({"w", "h"})
    ->Args({700, 700})
    ->Args({2800, 2800})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Construction of a renderer and its first frame (llvmpipe compiles the shaders of a new
// context then). reuse = 0: the cache is emptied first (a new OSMesa context, mjrContext and
// buffers in a process that already made one: the very first renderer of a process also pays
// Mesa's and LLVM's start-up); 1: the previous iteration's context and mjrContext are taken.
void BM_RendererConstruction(benchmark::State& state) {
  const int W = static_cast<int>(state.range(0)), H = static_cast<int>(state.range(1));
  const bool reuse = state.range(2) != 0;
  QuadrotorPlant plant(Params());
  plant.Reset(InitialState{});
  const CameraIntrinsics K = ThesisFieldOfView(W, H);
  bool reused = false;
  for (auto _ : state) {
    if (!reuse) {
      state.PauseTiming();
      OffscreenRenderer::ReleaseCachedContexts();
      state.ResumeTiming();
    }
    auto renderer = std::make_unique<OffscreenRenderer>(plant.model(), plant.camera_id(), K);
    benchmark::DoNotOptimize(renderer->Render(plant.data()).gray.data);
    reused = renderer->reused_mujoco_context();
    state.PauseTiming();
    renderer.reset();
    state.ResumeTiming();
  }
  state.SetLabel(reused ? "context and mjrContext reused" : "new context");
}
BENCHMARK(BM_RendererConstruction)
    ->ArgNames({"w", "h", "reuse"})
    ->ArgsProduct({{700}, {700}, {0, 1}})
    ->ArgsProduct({{2800}, {2800}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace ibvs

BENCHMARK_MAIN();
