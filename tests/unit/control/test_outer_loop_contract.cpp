// One contract suite run over every OuterLoopController (Crocoddyl's pattern: the same tests
// for every implementation of an interface): NMPC with fixed bounds, NMPC with the adjustment
// law (3.27)–(3.29), EMPC + yaw law, hover, the classical IBVS plug-in, and the Supervisor over the
// NMPC (with the thesis lost-target policy, and with the recover law of control/lost_target.hpp).
//   1. never throws and returns finite commands, for valid inputs across the envelope and for
//      invalid ones (NaN features or velocity, a lost target);
//   2. bounded: the set-point (3.23) of every command respects the law's roll/pitch bounds
//      (NMPC), input box (EMPC) or is hover;
//   3. without a measurement: the last command is held for lost_hold_s, then hover (u = 0) —
//      or, with the recover law, held for its hold_s, then its brake/search phases (bounded);
//   4. recovery: when the measurement returns, the law runs again.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>

#include "control/empc/empc_outer_loop.hpp"
#include "control/input_transform.hpp"
#include "control/nmpc/nmpc_outer_loop.hpp"
#include "control/supervisor.hpp"
#include "plugins/classical_ibvs/classical_ibvs.hpp"

namespace ibvs {
namespace {

constexpr double kHoldS = 0.5;
constexpr double kMassKg = 1.2, kG = 9.8;

struct Implementation {
  std::string name;
  std::function<std::unique_ptr<OuterLoopController>()> make;
  double tilt_max_rad;    ///< bound on |φ_d|, |θ_d| of (3.23)
  double f_max_mps2;      ///< bound on |f_i|
  bool holds_and_hovers;  ///< has the thesis lost-target policy (every law except hover, recover)
  const char* law_mode;   ///< diagnostics().mode while servoing (one of them)
  bool recovers = false;  ///< has the recover law instead
};

NmpcOuterLoopParams Nmpc(bool adaptive) {
  NmpcOuterLoopParams p;
  p.nmpc = NmpcParams::ThesisSimulation();
  p.lost_hold_s = kHoldS;
  p.fov_adjustment = adaptive;
  return p;
}

std::shared_ptr<const empc::ExplicitController> Empc() {
  static const auto law = std::make_shared<empc::ExplicitController>(
      empc::BuildExplicitController(empc::EmpcSettings{}, empc::EmpcForm::kSeparated));
  return law;
}

std::vector<Implementation> Implementations() {
  EmpcOuterLoopParams ep;
  ep.lost_hold_s = kHoldS;
  return {
      {"nmpc", [] { return std::make_unique<NmpcOuterLoop>(Nmpc(false)); }, 0.1, 2 * kG, true,
       "nmpc"},
      {"nmpc_adaptive", [] { return std::make_unique<NmpcOuterLoop>(Nmpc(true)); }, 0.3, 2 * kG,
       true, "nmpc"},
      {"empc", [ep] { return std::make_unique<EmpcOuterLoop>(Empc(), ep); }, M_PI / 2, 2.0, true,
       "empc"},
      {"hover", [] { return std::make_unique<HoverHold>(); }, 0.0, 0.0, false, "hover"},
      {"classical_ibvs",
       [] {
         classical_ibvs::Params p;
         p.thrust_min_N = 0.5 * kMassKg * kG;
         p.thrust_max_N = 1.5 * kMassKg * kG;
         p.lost_hold_s = kHoldS;
         return std::make_unique<classical_ibvs::ClassicalIbvs>(p);
       },
       0.1, 2 * kG, true, "classical_ibvs"},
      {"supervisor(nmpc)",
       [] {
         SupervisorParams sp;
         sp.lost_target.policy = LostTargetPolicyKind::kThesis;
         return std::make_unique<Supervisor>(sp, std::make_unique<NmpcOuterLoop>(Nmpc(false)));
       },
       0.1, 2 * kG, true, "nmpc"},
      // The recover law's horizontal |f| ≤ 3 m/s² tilts up to atan(3 / 9.8) = 0.30 rad.
      {"supervisor(nmpc, recover)",
       [] {
         return std::make_unique<Supervisor>(SupervisorParams{},
                                             std::make_unique<NmpcOuterLoop>(Nmpc(false)));
       },
       0.2973, 2 * kG, false, "nmpc", true},
  };
}

OuterLoopInput Input(double t, const ImageMoments& s, const Vec3& v) {
  OuterLoopInput in;
  in.t_s = t;
  in.features.valid = true;
  in.features.t_s = t;
  in.features.s = s;
  in.velocity.v_V = v;
  in.height_above_ground_m = 2.0;
  in.points.status = ExtractionStatus::kFound;  // near the image centre (adjustment law)
  const double c = 1399.5;
  in.points.point_px = {Vec2(c + 100, c + 80), Vec2(c - 100, c + 80), Vec2(c - 100, c - 80),
                        Vec2(c + 100, c - 80)};
  return in;
}

OuterLoopInput Lost(double t) {
  OuterLoopInput in = Input(t, ImageMoments{}, Vec3::Zero());
  in.features.valid = false;
  in.points.status = ExtractionStatus::kNotFound;
  return in;
}

bool Finite(const OuterCommand& u) { return std::isfinite(u.psi_rate_d) && u.f_V.allFinite(); }

void ExpectBounded(const Implementation& impl, const OuterCommand& u, const std::string& where) {
  ASSERT_TRUE(Finite(u)) << impl.name << " " << where;
  EXPECT_LE(u.f_V.cwiseAbs().maxCoeff(), impl.f_max_mps2 + 1e-6) << impl.name << " " << where;
  const AttitudeSetpoint sp = SetpointFromOuterCommand(u, kMassKg, kG, 0.0, 0.03);
  EXPECT_LE(std::fabs(sp.euler_d.roll_rad), impl.tilt_max_rad + 1e-4) << impl.name << " " << where;
  EXPECT_LE(std::fabs(sp.euler_d.pitch_rad), impl.tilt_max_rad + 1e-4) << impl.name << " " << where;
}

TEST(OuterLoopContract, FiniteAndBoundedAcrossTheEnvelope) {
  for (const Implementation& impl : Implementations()) {
    auto c = impl.make();
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    auto in = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
    for (int k = 0; k < 60; ++k) {
      // s1, s2 within ±1.5, s3 (height ratio) 0.4–3.5, s4 within ±1.5 rad, |v| ≤ 1.5 m/s.
      const ImageMoments s{in(-1.5, 1.5), in(-1.5, 1.5), in(0.4, 3.5), in(-1.5, 1.5)};
      const Vec3 v(in(-1.5, 1.5), in(-1.5, 1.5), in(-1.5, 1.5));
      OuterCommand u;
      ASSERT_NO_THROW(u = c->Compute(Input(0.03 * k, s, v))) << impl.name;
      ExpectBounded(impl, u, "step " + std::to_string(k));
    }
  }
}

TEST(OuterLoopContract, InvalidInputsGiveFiniteCommandsAndNeverReachTheLaw) {
  for (const Implementation& impl : Implementations()) {
    auto c = impl.make();
    c->Compute(Input(0.0, ImageMoments{0.3, -0.2, 2.0, 0.1}, Vec3::Zero()));
    OuterLoopInput nan_s = Input(0.03, ImageMoments{kNaN, 0.0, 1.0, 0.0}, Vec3::Zero());
    OuterLoopInput nan_v = Input(0.06, ImageMoments{0.0, 0.0, 1.0, 0.0}, Vec3(kNaN, 0, 0));
    OuterLoopInput inf_s = Input(0.09, ImageMoments{0.0, INFINITY, 1.0, 0.0}, Vec3::Zero());
    for (const OuterLoopInput& bad : {nan_s, nan_v, inf_s, Lost(0.12)}) {
      OuterCommand u;
      ASSERT_NO_THROW(u = c->Compute(bad)) << impl.name;
      EXPECT_TRUE(Finite(u)) << impl.name;
      if (impl.holds_and_hovers) {
        EXPECT_STREQ(c->diagnostics().mode, "hold") << impl.name;
      }
      if (impl.recovers) {  // its hold is 0.1 s: the last input (at 0.12 s) is past it
        const std::string mode = c->diagnostics().mode;
        EXPECT_TRUE(mode == "hold" || mode == "brake" || mode == "search_climb") << mode;
      }
    }
  }
}

TEST(OuterLoopContract, HoldTheLastCommandThenHoverThenRecover) {
  for (const Implementation& impl : Implementations()) {
    auto c = impl.make();
    const ImageMoments s{0.4, -0.3, 2.5, 0.2};
    OuterCommand last;
    double t = 0.0, t_last_valid = 0.0;
    for (int k = 0; k < 5; ++k, t += 0.03) {
      last = c->Compute(Input(t, s, Vec3(0.1, 0, 0)));
      t_last_valid = t;
    }
    // Lost: the last command while t − t_last_valid ≤ hold, then hover (u = 0).
    for (; t < t_last_valid + kHoldS + 0.3; t += 0.03) {
      const OuterCommand u = c->Compute(Lost(t));
      const bool holding = t - t_last_valid <= kHoldS;
      if (impl.recovers) {  // hold for LostTargetParams::hold_s, then brake and search
        const bool hold = t - t_last_valid <= LostTargetParams{}.hold_s + 1e-9;
        const std::string mode = c->diagnostics().mode;
        EXPECT_TRUE(hold ? mode == "hold" : mode == "brake" || mode == "search_climb")
            << impl.name << " t " << t << " " << mode;
        if (hold) {
          EXPECT_EQ(u.f_V, last.f_V) << impl.name << " t " << t;
        }
        ExpectBounded(impl, u, "lost");
        continue;
      }
      if (!impl.holds_and_hovers) {
        EXPECT_EQ(u.f_V, Vec3::Zero()) << impl.name;
        continue;
      }
      EXPECT_STREQ(c->diagnostics().mode, holding ? "hold" : "hover") << impl.name << " t " << t;
      const OuterCommand expected = holding ? last : OuterCommand{};
      EXPECT_EQ(u.f_V, expected.f_V) << impl.name << " t " << t;
      EXPECT_EQ(u.psi_rate_d, expected.psi_rate_d) << impl.name << " t " << t;
    }
    // Recovery: the law runs again as soon as the measurement returns.
    const OuterCommand u = c->Compute(Input(t, s, Vec3::Zero()));
    ExpectBounded(impl, u, "recovery");
    if (impl.holds_and_hovers || impl.recovers) {
      EXPECT_STRNE(c->diagnostics().mode, "hold") << impl.name;
      EXPECT_STRNE(c->diagnostics().mode, "hover") << impl.name;
      EXPECT_GT(u.f_V.norm() + std::fabs(u.psi_rate_d), 0.0) << impl.name;  // not hover
    }
  }
}

TEST(OuterLoopContract, AtTheReferenceTheCommandIsNearHover) {
  for (const Implementation& impl : Implementations()) {
    auto c = impl.make();
    OuterCommand u;
    for (int k = 0; k < 10; ++k)
      u = c->Compute(Input(0.03 * k, ImageMoments{0, 0, 1, 0}, Vec3::Zero()));
    EXPECT_LT(u.f_V.norm(), 1e-3) << impl.name;
    EXPECT_LT(std::fabs(u.psi_rate_d), 1e-3) << impl.name;
  }
}

}  // namespace
}  // namespace ibvs
