// NMPC solve time (Google Benchmark). Along a 20-s closed-loop trajectory of the discrete
// model (3.16) from the §3.8.1 initial state, Ts = 0.03 s:
//   Warm  — one solver follows the trajectory, warm-started from the shifted previous plan
//           (the first solve of each pass through the trajectory is cold);
//   Cold  — Reset() before every solve (hover initial guess, no multipliers);
//   evict — between solves (outside the timed solve) 32 MiB are written, which empties the
//           caches: a proxy for the rendered closed loop, where a frame's image processing runs
//           between two solves and the median solve is 2–2.5× the cache-warm one.
// Per-solve times (NmpcResult::solve_time_s, steady_clock) are reported as counters:
// median_ms, p99_ms, max_ms, plus mean Ipopt iterations and failures.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "control/nmpc/nmpc_solver.hpp"

namespace {

using ibvs::NmpcParams;
using ibvs::NmpcResult;
using ibvs::NmpcSolver;
using ibvs::nmpc::State;

NmpcParams Params(int Nc, bool mumps, bool experiment) {
  NmpcParams p = experiment ? NmpcParams::ThesisExperiment() : NmpcParams::ThesisSimulation();
  if (!experiment) p.Nc = Nc;
  if (mumps) p.linear_solver = NmpcParams::LinearSolver::kMumps;
  return p;
}

// Closed-loop states x_k of the discrete model under this controller.
std::vector<State> Trajectory(const NmpcParams& p, double dt, int steps) {
  NmpcSolver solver(p);
  State x;
  if (p.T_pred_s > 0.5) {
    x << 0.8, -0.6, 2.2, 0.6, 0.0, 0.0, 0.0;
  } else {
    x << 0.881, 0.764, 3.0, 0.174, 0.0, 0.0, 0.0;
  }
  std::vector<State> xs;
  for (int k = 0; k < steps; ++k) {
    xs.push_back(x);
    x = ibvs::nmpc::DiscreteStep(x, solver.Solve(x).u0, dt, p.z_star_m);
  }
  return xs;
}

void Report(benchmark::State& st, std::vector<double>& t, double iters, int failures) {
  std::sort(t.begin(), t.end());
  const auto at = [&](double q) { return t[std::min(t.size() - 1, std::size_t(q * t.size()))]; };
  st.counters["median_ms"] = 1e3 * at(0.5);
  st.counters["p99_ms"] = 1e3 * at(0.99);
  st.counters["max_ms"] = 1e3 * t.back();
  st.counters["mean_iters"] = iters / t.size();
  st.counters["failures"] = failures;
}

// Writes every cache line of a buffer larger than the caches (L2 1 MiB, L3 share ≤ 32 MiB).
void EvictCaches() {
  static std::vector<std::uint8_t> buffer(std::size_t{32} << 20);
  static std::uint8_t value = 0;
  ++value;
  for (std::size_t i = 0; i < buffer.size(); i += 64) buffer[i] = value;
  benchmark::DoNotOptimize(buffer.data());
}

// range(0) = Nc, range(1) = warm (1) / cold (0), range(2) = MUMPS (1) / dense (0),
// range(3) = §4.4.1 settings (1), range(4) = evict the caches between solves (1).
void BM_NmpcSolve(benchmark::State& st) {
  const bool warm = st.range(1) != 0, experiment = st.range(3) != 0, evict = st.range(4) != 0;
  const NmpcParams p = Params(static_cast<int>(st.range(0)), st.range(2) != 0, experiment);
  const double dt = experiment ? 0.1 : p.T_pred_s;
  const std::vector<State> xs = Trajectory(p, dt, experiment ? 300 : 667);
  NmpcSolver solver(p);
  NmpcResult r;
  std::vector<double> times;
  double iters = 0.0;
  int failures = 0;
  std::size_t k = 0;
  for (auto _ : st) {
    if (!warm || k == 0) solver.Reset();
    if (evict) EvictCaches();
    solver.Solve(xs[k], &r);
    times.push_back(r.solve_time_s);
    iters += r.iterations;
    failures += r.success ? 0 : 1;
    k = (k + 1) % xs.size();
  }
  Report(st, times, iters, failures);
}

}  // namespace

BENCHMARK(BM_NmpcSolve)
    ->ArgNames({"Nc", "warm", "mumps", "exp441", "evict"})
    ->Args({1, 1, 0, 0, 0})
    ->Args({1, 1, 0, 0, 1})
    ->Args({1, 0, 0, 0, 0})
    ->Args({10, 1, 0, 0, 0})
    ->Args({10, 0, 0, 0, 0})
    ->Args({1, 1, 1, 0, 0})
    ->Args({10, 1, 1, 0, 0})
    ->Args({4, 1, 0, 1, 0})
    ->Iterations(2001)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
