// Online evaluation of the explicit MPC (target: median ≤ 1 µs), against the online QP.
#include <benchmark/benchmark.h>

#include <random>

#include "control/empc/explicit_mpc.hpp"

namespace ibvs::empc {
namespace {

const std::vector<Vector6d>& States() {
  static const std::vector<Vector6d> states = [] {
    const EmpcSettings s;
    const OnlineMpc online(s);
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::vector<Vector6d> out;
    while (out.size() < 4096) {
      Vector6d x;
      for (int i = 0; i < 6; ++i) x(i) = s.x_min(i) + (s.x_max(i) - s.x_min(i)) * u01(rng);
      Eigen::Vector3d u;
      if (online.Solve(x, &u)) out.push_back(x);
    }
    return out;
  }();
  return states;
}

const ExplicitController& Controller(EmpcForm form) {
  static const ExplicitController sep =
      BuildExplicitController(EmpcSettings{}, EmpcForm::kSeparated);
  static const ExplicitController joint = BuildExplicitController(EmpcSettings{}, EmpcForm::kJoint);
  return form == EmpcForm::kJoint ? joint : sep;
}

void BM_EvaluateSeparated(benchmark::State& state) {
  const ExplicitController& c = Controller(EmpcForm::kSeparated);
  const auto& xs = States();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.Evaluate(xs[i++ & 4095]));
  }
}
BENCHMARK(BM_EvaluateSeparated)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_EvaluateJoint(benchmark::State& state) {
  const ExplicitController& c = Controller(EmpcForm::kJoint);
  const auto& xs = States();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.Evaluate(xs[i++ & 4095]));
  }
}
BENCHMARK(BM_EvaluateJoint)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_OnlineQp(benchmark::State& state) {
  const OnlineMpc online{EmpcSettings{}};
  const auto& xs = States();
  size_t i = 0;
  Eigen::Vector3d u;
  for (auto _ : state) {
    benchmark::DoNotOptimize(online.Solve(xs[i++ & 4095], &u));
  }
}
BENCHMARK(BM_OnlineQp)->Repetitions(3)->ReportAggregatesOnly(true);

void BM_BuildSeparated(benchmark::State& state) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(BuildExplicitController(EmpcSettings{}, EmpcForm::kSeparated));
  }
}
BENCHMARK(BM_BuildSeparated)->Unit(benchmark::kMillisecond);

void BM_BuildJoint(benchmark::State& state) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(BuildExplicitController(EmpcSettings{}, EmpcForm::kJoint));
  }
}
BENCHMARK(BM_BuildJoint)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace ibvs::empc

BENCHMARK_MAIN();
