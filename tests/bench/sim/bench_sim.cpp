// Benchmarks of the foundation (README "Benchmarks"): physics step rate and camera render +
// read-back at the resolutions of the issue, thesis field of view (λ = 2.8 mm on a 3.92 mm
// square sensor; 640×480 and 856×480 keep the same pixel size as 640 px across that sensor).
// Run: build/bench/bench_sim --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// llvmpipe threads are process-wide (RenderOptions::threads): under the default auto rule the
// first renderer (640×480) gives every render of this process one thread (the label says
// which); `LP_NUM_THREADS=2 build/bench/bench_sim --benchmark_filter=2800` for two threads.
#include <benchmark/benchmark.h>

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

}  // namespace
}  // namespace ibvs

BENCHMARK_MAIN();
