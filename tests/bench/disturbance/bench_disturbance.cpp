// One physics-rate step (dt = 1 ms) of the wind field, and the drag wrench.
#include <benchmark/benchmark.h>

#include "disturbance/drag.hpp"
#include "disturbance/wind.hpp"

namespace {

ibvs::WindFieldParams DrydenPlusGusts(int n_gusts) {
  ibvs::WindFieldParams p;
  p.constant.push_back(ibvs::ConstantWindParams{ibvs::Vec3(3.0, 1.0, 0.0)});
  p.dryden.push_back(ibvs::DrydenParams{});
  for (int i = 0; i < n_gusts; ++i) {
    ibvs::GustParams g;
    g.start_s = 1.0 + 2.0 * i;
    g.length_m = 5.0;
    p.gusts.push_back(g);
  }
  return p;
}

void BM_WindFieldStep_DrydenGusts(benchmark::State& state) {
  ibvs::WindField field(DrydenPlusGusts(static_cast<int>(state.range(0))), 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(field.Step());
  }
}
BENCHMARK(BM_WindFieldStep_DrydenGusts)->Arg(0)->Arg(3)->Arg(10);

void BM_WindStepPlusDrag(benchmark::State& state) {
  ibvs::WindField field(DrydenPlusGusts(3), 1);
  const ibvs::DragParams drag;
  const ibvs::Mat3 R_NB = ibvs::RotationFromEuler({0.05, -0.03, 0.4});
  const ibvs::Vec3 v_NB_N(0.3, -0.2, 0.05);
  for (auto _ : state) {
    const ibvs::AeroWrench w = ibvs::ComputeAeroDrag(drag, R_NB, v_NB_N, field.Step());
    benchmark::DoNotOptimize(w);
  }
}
BENCHMARK(BM_WindStepPlusDrag);

}  // namespace

BENCHMARK_MAIN();
