// The air around the vehicle as one disturbance stage: the wind field (constant wind, 1-cosine
// gusts, Dryden turbulence; wind.hpp) and the airframe drag on the velocity relative to the air
// (drag.hpp). The scheduler calls it once per physics step, in this order:
//   1. Wrench(R_NB, v_NB_N)  drag of the current wind on the current state (applied to the
//                            plant as an external wrench for this step),
//   2. the plant steps,
//   3. Step()                the wind advances to the new time.
// With drag off there is no wrench (the plant's external wrench stays zero); with no wind
// configured the air is calm.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "disturbance/drag.hpp"
#include "disturbance/wind.hpp"

namespace ibvs {

struct AirParams {
  bool drag_enabled = false;  ///< off by default (the thesis model has no drag)
  DragParams drag;
  bool wind_enabled = false;  ///< false: calm air (the `wind` entries are ignored)
  WindFieldParams wind;       ///< dt_s = the physics step
};

class AirDisturbance {
 public:
  /// Throws std::invalid_argument for invalid wind entries (WindField).
  AirDisturbance(const AirParams& params, std::uint64_t seed);

  bool drag_enabled() const { return params_.drag_enabled; }
  /// Drag wrench of the current wind on a body with orientation R_NB moving at v_NB_N.
  AeroWrench Wrench(const Mat3& R_NB, const Vec3& v_NB_N) const;
  /// Advances the wind by one physics step.
  void Step();
  /// Air velocity at the vehicle now, m/s in N (zero in calm air).
  Vec3 wind_N() const { return wind_ ? wind_->current_N() : Vec3::Zero(); }
  /// End times of the configured 1-cosine gusts, s (for the gust-recovery metric).
  std::vector<double> gust_end_times_s() const;

 private:
  AirParams params_;
  std::unique_ptr<WindField> wind_;  ///< null in calm air
};

}  // namespace ibvs
