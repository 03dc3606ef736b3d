#include "sim/command_queue.hpp"

#include <algorithm>
#include <cmath>

namespace ibvs {

CommandQueue::CommandQueue(const CommandQueueParams& params) : params_(params) {
  if (params_.mode == DelayMode::kRate) {
    every_ = std::max(1L, std::lround(1.0 / (params_.loop_rate_hz * params_.outer_period_s)));
  }
  inner_per_outer_ = std::lround(params_.outer_period_s / params_.inner_period_s);
}

void CommandQueue::Push(long outer_step, double solve_time_s, const OuterCommand& u) {
  double delay_s = 0.0;
  switch (params_.mode) {
    case DelayMode::kNone:
      break;
    case DelayMode::kMeasured:
      delay_s = solve_time_s;
      break;
    case DelayMode::kFixed:
      delay_s = params_.fixed_delay_s;
      break;
    case DelayMode::kRate:
      delay_s = static_cast<double>(every_) * params_.outer_period_s;
      break;
  }
  // Rounded up to inner periods (the 1e-9 keeps an exact multiple from rounding up).
  const long due = outer_step * inner_per_outer_ +
                   static_cast<long>(std::ceil(delay_s / params_.inner_period_s - 1e-9));
  pending_.push_back({due, u});
}

bool CommandQueue::Activate(long inner_index) {
  bool changed = false;
  while (!pending_.empty() && pending_.front().due_inner_index <= inner_index) {
    active_ = pending_.front().command;
    pending_.pop_front();
    changed = true;
  }
  return changed;
}

}  // namespace ibvs
