// Square-wave attitude references of the inner-loop study §3.8.5 (Fig. 3.14): the same square
// wave on φ_d, θ_d and ψ_d (±amplitude, starting positive). The caller sets the thrust (the
// closed loop uses m g / (cos φ_d cos θ_d), which holds the altitude).
#pragma once

#include "common/signals.hpp"

namespace ibvs {

struct SquareWaveReferenceParams {
  double amplitude_rad = 0.1;  ///< ± amplitude of each Euler angle reference
  double period_s = 2.0;       ///< full period (half positive, half negative)
};

/// η_d(t) for t ≥ 0; η̇_d = η̈_d = 0 (the wave is piecewise constant).
AttitudeSetpoint SquareWaveSetpoint(const SquareWaveReferenceParams& p, double t_s);

}  // namespace ibvs
