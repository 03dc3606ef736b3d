#include "disturbance/air.hpp"

namespace ibvs {

AirDisturbance::AirDisturbance(const AirParams& params, std::uint64_t seed) : params_(params) {
  if (params_.wind_enabled) wind_ = std::make_unique<WindField>(params_.wind, seed);
}

AeroWrench AirDisturbance::Wrench(const Mat3& R_NB, const Vec3& v_NB_N) const {
  return ComputeAeroDrag(params_.drag, R_NB, v_NB_N, wind_N());
}

void AirDisturbance::Step() {
  if (wind_) wind_->Step();
}

std::vector<double> AirDisturbance::gust_end_times_s() const {
  std::vector<double> t;
  if (wind_) {
    for (const ResolvedGust& g : wind_->gusts()) t.push_back(g.end_s());
  }
  return t;
}

}  // namespace ibvs
