// Frame latency, random drops, drop bursts and determinism of FrameDelayLine.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "camera_effects/frame_delay_line.hpp"

namespace ibvs {
namespace {

constexpr double kTs = 0.02;  // camera period, s

cv::Mat Tagged(long i) { return cv::Mat(3, 4, CV_8UC1, cv::Scalar(static_cast<int>(i % 256))); }
int TagOf(const cv::Mat& m) { return m.at<uchar>(2, 3); }

// Frame i is delivered at push i + k, carrying its capture index and time; nothing before.
TEST(FrameDelayLine, DeliversTheFrameCapturedLatencyPeriodsAgo) {
  for (int k : {0, 1, 3, 10}) {
    FrameDelayLine line(k, 0.0, {}, 1);
    for (long i = 0; i < 600; ++i) {
      const DelayedFrame out = line.Push(Tagged(i), i * kTs);
      if (i < k) {
        EXPECT_EQ(out.status, DeliveryStatus::kWarmingUp) << "k " << k << " i " << i;
        EXPECT_TRUE(out.gray.empty());
        continue;
      }
      ASSERT_TRUE(out.delivered()) << "k " << k << " i " << i;
      EXPECT_EQ(out.capture_index, i - k);
      EXPECT_DOUBLE_EQ(out.t_capture_s, (i - k) * kTs);
      EXPECT_EQ(TagOf(out.gray), (i - k) % 256);
    }
    EXPECT_EQ(line.frames_pushed(), 600);
  }
}

// The line keeps its own copy: the caller may reuse its buffer (the renderer does).
TEST(FrameDelayLine, StoresACopyOfEachFrame) {
  FrameDelayLine line(2, 0.0, {}, 1);
  cv::Mat buffer = Tagged(0);
  line.Push(buffer, 0.0);
  buffer.setTo(99);
  line.Push(buffer, kTs);
  buffer.setTo(98);
  const DelayedFrame out = line.Push(buffer, 2 * kTs);
  ASSERT_TRUE(out.delivered());
  EXPECT_EQ(TagOf(out.gray), 0);
}

// Empirical drop rate over N = 40 000 frames within 4 binomial standard errors
// √(p(1−p)/N); the frames lost are exactly those RandomlyDropped names.
TEST(FrameDelayLine, DropRateMatchesProbability) {
  const long n = 40000;
  for (double p : {0.02, 0.2, 0.5}) {
    FrameDelayLine line(2, p, {}, 77);
    long dropped = 0, due = 0;
    for (long i = 0; i < n + 2; ++i) {
      const DelayedFrame out = line.Push(Tagged(i), i * kTs);
      if (out.status == DeliveryStatus::kWarmingUp) continue;
      ++due;
      const bool lost = out.status == DeliveryStatus::kDropped;
      dropped += lost;
      EXPECT_EQ(lost, line.RandomlyDropped(out.capture_index));
      EXPECT_EQ(lost, out.gray.empty());
    }
    ASSERT_EQ(due, n);
    const double rate = static_cast<double>(dropped) / n;
    const double tol = 4.0 * std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR(rate, p, tol) << "p " << p;
    std::printf("[ measured ] drop p %.2f: rate %.5f over %ld frames (tolerance %.5f)\n", p, rate,
                n, tol);
  }
  FrameDelayLine never(0, 0.0, {}, 1), always(0, 1.0, {}, 1);
  for (long i = 0; i < 1000; ++i) {
    EXPECT_TRUE(never.Push(Tagged(i), i * kTs).delivered());
    EXPECT_EQ(always.Push(Tagged(i), i * kTs).status, DeliveryStatus::kDropped);
  }
}

// No frame while a burst is active (delivery time in [start, start + duration)); every frame
// otherwise (p = 0), including frames captured during a burst and due after it.
TEST(FrameDelayLine, NoFramesDuringBursts) {
  const std::vector<DropBurst> bursts = {{1.01, 0.3}, {2.05, 0.1}};
  auto in_burst = [&](double t) {
    for (const DropBurst& b : bursts)
      if (t >= b.start_s && t < b.start_s + b.duration_s) return true;
    return false;
  };
  FrameDelayLine line(3, 0.0, bursts, 4);
  int burst_frames = 0;
  for (long i = 0; i < 200; ++i) {
    const double t = i * kTs;
    const DelayedFrame out = line.Push(Tagged(i), t);
    if (i < 3) continue;
    if (in_burst(t)) {
      ++burst_frames;
      EXPECT_EQ(out.status, DeliveryStatus::kBurst) << "t " << t;
      EXPECT_TRUE(out.gray.empty());
    } else {
      EXPECT_TRUE(out.delivered()) << "t " << t;
      EXPECT_EQ(out.capture_index, i - 3);
    }
  }
  EXPECT_EQ(burst_frames, 15 + 5);  // 0.3 s and 0.1 s at 50 Hz
}

std::vector<DeliveryStatus> Statuses(std::uint64_t seed, long n, long first = 0) {
  FrameDelayLine line(1, 0.3, {{0.5, 0.2}}, seed);
  std::vector<DeliveryStatus> s;
  for (long i = 0; i < n; ++i) s.push_back(line.Push(Tagged(i), (first + i) * kTs).status);
  return s;
}

// Same seed: the same frames are lost; another seed: a different pattern. Drop decisions are a
// function of (seed, capture index) only.
TEST(FrameDelayLine, DeterministicForASeed) {
  EXPECT_EQ(Statuses(5, 500), Statuses(5, 500));
  const std::vector<DeliveryStatus> a = Statuses(5, 500), b = Statuses(6, 500);
  int differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += a[i] != b[i];
  EXPECT_GT(differ, 100);  // expected 2·0.3·0.7·500 = 210

  FrameDelayLine fresh(0, 0.3, {}, 5), used(4, 0.3, {}, 5);
  for (long i = 0; i < 50; ++i) used.Push(Tagged(i), i * kTs);
  for (long i = 0; i < 1000; ++i) EXPECT_EQ(fresh.RandomlyDropped(i), used.RandomlyDropped(i));
}

TEST(FrameDelayLine, FromParamsAndValidation) {
  CameraEffectsParams p;
  p.latency_frames = 2;
  p.drop_probability = 0.1;
  p.bursts = {{1.0, 0.5}};
  FrameDelayLine line(p, 3);
  EXPECT_EQ(line.latency_frames(), 2);
  EXPECT_TRUE(line.InBurst(1.2));
  EXPECT_FALSE(line.InBurst(1.5));
  EXPECT_THROW(FrameDelayLine(-1, 0.0, {}, 0), std::invalid_argument);
  EXPECT_THROW(FrameDelayLine(0, -0.1, {}, 0), std::invalid_argument);
  EXPECT_THROW(FrameDelayLine(0, 0.0, {{1.0, -1.0}}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace ibvs
