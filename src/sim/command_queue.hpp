// Computation delay between the outer loop and the inner loop (controller.delay.*).
//
// The outer loop computes a command at a camera instant (outer step k); it takes effect at the
// first inner step at or after k·(Ts/Ti) + ⌈delay / Ti⌉, where the delay is
//   none      0 (the thesis's simulation: the command acts from the instant it is computed),
//   measured  the controller's wall-clock solve time (breaks byte-identical reruns),
//   fixed     controller.delay.fixed_s,
//   rate      one loop period: the controller runs only every n = round(1 / (rate·Ts)) camera
//             periods and processes its frame for the whole period (the thesis's 1.8 Hz NMPC
//             and 5.4 Hz EMPC experiments).
// Until a queued command is due the previous one stays active (zero-order hold); before the
// first command the active command is hover (u = 0).
#pragma once

#include <deque>

#include "common/signals.hpp"

namespace ibvs {

enum class DelayMode { kNone, kMeasured, kFixed, kRate };

struct CommandQueueParams {
  DelayMode mode = DelayMode::kNone;
  double fixed_delay_s = 0.0;     ///< mode fixed
  double loop_rate_hz = 1.8;      ///< mode rate: controller rate (at most 1 / outer_period_s)
  double outer_period_s = 0.03;   ///< Ts (camera period)
  double inner_period_s = 0.003;  ///< Ti (attitude loop period); Ts is a multiple of it
};

class CommandQueue {
 public:
  explicit CommandQueue(const CommandQueueParams& params);

  /// True when the controller runs at outer step k (always, except in rate mode).
  bool ControllerRunsAt(long outer_step) const { return outer_step % every_ == 0; }
  /// Queues the command computed at outer step k; `solve_time_s` is used in measured mode.
  void Push(long outer_step, double solve_time_s, const OuterCommand& u);
  /// Makes the commands due at this inner step (counted from 0) active; true if one was.
  bool Activate(long inner_index);
  /// The command in effect.
  const OuterCommand& active() const { return active_; }

 private:
  struct Pending {
    long due_inner_index;
    OuterCommand command;
  };
  CommandQueueParams params_;
  long every_ = 1;            ///< controller runs every n-th outer step
  long inner_per_outer_ = 1;  ///< Ts / Ti
  std::deque<Pending> pending_;
  OuterCommand active_;
};

}  // namespace ibvs
