#include "control/attitude_reference.hpp"

#include <cmath>

namespace ibvs {

AttitudeSetpoint SquareWaveSetpoint(const SquareWaveReferenceParams& p, double t_s) {
  const double phase = std::fmod(t_s, p.period_s) / p.period_s;
  const double a = phase < 0.5 ? p.amplitude_rad : -p.amplitude_rad;
  AttitudeSetpoint sp;
  sp.euler_d = {a, a, a};
  return sp;
}

}  // namespace ibvs
