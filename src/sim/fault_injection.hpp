// The numerical health check of the closed loop, and the one fault-injection hook that tests it.
//
// At every stage boundary the scheduler checks that the signal it passes on is finite
// (RequireFinite); a non-finite value stops the run with NumericalHealthError naming the signal
// and the simulated time (metrics.json "status": "numerical_error", exit code 3). To test that
// path, faults.inject_nan puts one NaN into one signal at the first check at or after its time
// (NanInjector::Fire, called just before the check of that stage).
#pragma once

#include <stdexcept>
#include <string>

namespace ibvs {

/// Where a NaN can be injected (faults.inject_nan.stage), in data-flow order.
enum class NanInjectionStage { kNone, kState, kFeatures, kEstimate, kCommand, kSetpoint, kRotors };

struct NanInjectionParams {
  NanInjectionStage stage = NanInjectionStage::kNone;
  double at_s = 0.0;  ///< earliest injection time, s
};

/// A non-finite value found by the per-step health check (which signal, at which time).
struct NumericalHealthError : std::runtime_error {
  NumericalHealthError(const std::string& sig, double t)
      : std::runtime_error("numerical health check: non-finite " + sig +
                           " at t = " + std::to_string(t) + " s"),
        signal(sig),
        t_s(t) {}
  std::string signal;
  double t_s;
};

/// Throws NumericalHealthError naming `signal` and the time when `ok` is false.
inline void RequireFinite(bool ok, const char* signal, double t_s) {
  if (!ok) throw NumericalHealthError(signal, t_s);
}

class NanInjector {
 public:
  explicit NanInjector(const NanInjectionParams& params) : params_(params) {}
  /// True exactly once: at the first call for the configured stage at or after its time.
  bool Fire(NanInjectionStage stage, double t_s) {
    if (fired_ || stage != params_.stage || t_s < params_.at_s) return false;
    fired_ = true;
    return true;
  }

 private:
  NanInjectionParams params_;
  bool fired_ = false;
};

}  // namespace ibvs
