// The computation-delay queue (sim/command_queue.hpp): due times rounded up to inner periods,
// the zero-order hold in between, and the controller instants of the rate mode.
#include <gtest/gtest.h>

#include "sim/command_queue.hpp"

namespace ibvs {
namespace {

OuterCommand Cmd(double f3) {
  OuterCommand u;
  u.f_V = Vec3(0, 0, f3);
  return u;
}

CommandQueueParams Params(DelayMode mode) {
  CommandQueueParams p;
  p.mode = mode;
  p.outer_period_s = 0.03;
  p.inner_period_s = 0.003;
  return p;
}

TEST(CommandQueue, HoverBeforeTheFirstCommandAndNoDelayByDefault) {
  CommandQueue q(Params(DelayMode::kNone));
  EXPECT_EQ(q.active().f_V, Vec3::Zero());
  EXPECT_EQ(q.active().psi_rate_d, 0.0);
  EXPECT_TRUE(q.ControllerRunsAt(0) && q.ControllerRunsAt(1) && q.ControllerRunsAt(7));
  q.Push(2, 0.5, Cmd(1.0));  // the solve time is ignored without measured delay
  EXPECT_FALSE(q.Activate(19));
  EXPECT_EQ(q.active().f_V.z(), 0.0);
  EXPECT_TRUE(q.Activate(20));  // outer step 2 = inner step 20
  EXPECT_EQ(q.active().f_V.z(), 1.0);
  EXPECT_FALSE(q.Activate(21));  // held
  EXPECT_EQ(q.active().f_V.z(), 1.0);
}

TEST(CommandQueue, FixedDelayRoundsUpToInnerPeriods) {
  CommandQueueParams p = Params(DelayMode::kFixed);
  p.fixed_delay_s = 0.01;  // 3.33 inner periods → 4
  CommandQueue q(p);
  q.Push(1, 0.0, Cmd(2.0));
  EXPECT_FALSE(q.Activate(13));
  EXPECT_TRUE(q.Activate(14));
  // An exact multiple does not round up (0.006 s = 2 inner periods despite rounding error).
  p.fixed_delay_s = 0.006;
  CommandQueue exact(p);
  exact.Push(0, 0.0, Cmd(3.0));
  EXPECT_FALSE(exact.Activate(1));
  EXPECT_TRUE(exact.Activate(2));
}

TEST(CommandQueue, MeasuredDelayUsesTheSolveTime) {
  CommandQueue q(Params(DelayMode::kMeasured));
  q.Push(0, 0.0045, Cmd(1.0));  // 1.5 inner periods → 2
  EXPECT_FALSE(q.Activate(1));
  EXPECT_TRUE(q.Activate(2));
}

TEST(CommandQueue, SeveralDueCommandsLeaveTheLastActive) {
  CommandQueueParams p = Params(DelayMode::kFixed);
  p.fixed_delay_s = 0.06;  // 20 inner periods = 2 outer periods
  CommandQueue q(p);
  q.Push(0, 0.0, Cmd(1.0));
  q.Push(1, 0.0, Cmd(2.0));
  EXPECT_FALSE(q.Activate(19));
  EXPECT_TRUE(q.Activate(35));  // both due (20 and 30)
  EXPECT_EQ(q.active().f_V.z(), 2.0);
}

TEST(CommandQueue, RateModeRunsEveryNthStepWithOneLoopPeriodOfDelay) {
  CommandQueueParams p = Params(DelayMode::kRate);
  p.loop_rate_hz = 5.0;  // n = round(1 / (5 · 0.03)) = round(6.67) = 7
  CommandQueue q(p);
  EXPECT_TRUE(q.ControllerRunsAt(0));
  for (long k = 1; k < 7; ++k) EXPECT_FALSE(q.ControllerRunsAt(k)) << k;
  EXPECT_TRUE(q.ControllerRunsAt(7));
  EXPECT_TRUE(q.ControllerRunsAt(14));
  q.Push(7, 0.0, Cmd(4.0));  // due 70 + 7 · 10 = 140
  EXPECT_FALSE(q.Activate(139));
  EXPECT_TRUE(q.Activate(140));
  // The thesis's 1.8 Hz at Ts = 0.03 s: n = round(18.52) = 19.
  p.loop_rate_hz = 1.8;
  CommandQueue slow(p);
  EXPECT_FALSE(slow.ControllerRunsAt(18));
  EXPECT_TRUE(slow.ControllerRunsAt(19));
}

}  // namespace
}  // namespace ibvs
