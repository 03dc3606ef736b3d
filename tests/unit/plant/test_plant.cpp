// Plant: rigid-body dynamics (2.4)–(2.7) with rotor forces and torques (2.11)–(2.14).
#include <gtest/gtest.h>

#include "plant/plant.hpp"

namespace ibvs {
namespace {

PlantParams Params() { return PlantParams{}; }  // models/quadrotor_scene.xml, thesis vehicle

RotorCommand Uniform(double f) {
  RotorCommand c;
  c.thrust_N.fill(f);
  return c;
}

// (2.12) written out independently of the plant: rotor thrusts → (T, τ^c in B).
Vec3 TorqueFromRotors(const PlantParams& p, const RotorCommand& c) {
  const auto& f = c.thrust_N;
  const double a = std::sqrt(2.0) / 2.0 * p.arm_length_m, k = p.yaw_moment_per_thrust_m;
  return {a * (f[2] + f[3] - f[0] - f[1]), a * (f[0] + f[3] - f[1] - f[2]),
          k * (f[1] + f[3] - f[0] - f[2])};
}

TEST(Plant, ResetReproducesInitialState) {
  QuadrotorPlant plant(Params());
  InitialState x0;
  x0.p_NB_N = Vec3(0.3, -0.7, -2.5);
  x0.euler = {0.2, -0.15, 2.5};
  x0.v_NB_N = Vec3(0.1, 0.2, -0.3);
  x0.w_NB_B = Vec3(0.4, -0.5, 0.6);
  plant.Reset(x0);
  const PlantState s = plant.state();
  EXPECT_LT((s.p_NB_N - x0.p_NB_N).norm(), 1e-12);
  EXPECT_LT((s.R_NB - RotationFromEuler(x0.euler)).norm(), 1e-12);
  EXPECT_LT((s.v_NB_N - x0.v_NB_N).norm(), 1e-12);
  EXPECT_LT((s.w_NB_B - x0.w_NB_B).norm(), 1e-12);
}

// Issue requirement: the hover thrust m g / 4 per rotor holds altitude within 1 mm over 5 s.
TEST(Plant, HoverThrustHoldsAltitude) {
  const PlantParams p = Params();
  QuadrotorPlant plant(p);
  InitialState x0;
  x0.p_NB_N = Vec3(0.5, 0.2, -2.0);
  x0.euler = {0.0, 0.0, 0.7};
  plant.Reset(x0);
  const RotorCommand hover = Uniform(p.mass_kg * p.gravity_mps2 / 4.0);
  const int steps = static_cast<int>(std::lround(5.0 / p.physics_dt_s));
  double worst = 0.0;
  for (int i = 0; i < steps; ++i) {
    plant.Step(hover);
    worst = std::max(worst, (plant.state().p_NB_N - x0.p_NB_N).norm());
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_NEAR(plant.time_s(), 5.0, 1e-9);
}

// Thrust acts along −b3: with the vehicle level and T = 1.25 m g the vertical acceleration in
// NED is g − T/m = −0.25 g (2.5), (2.11).
TEST(Plant, ThrustAcceleratesAlongMinusB3) {
  const PlantParams p = Params();
  QuadrotorPlant plant(p);
  InitialState x0;
  x0.euler = {0.0, 0.0, 0.0};
  plant.Reset(x0);
  const double T = 1.25 * p.mass_kg * p.gravity_mps2;
  for (int i = 0; i < 100; ++i) plant.Step(Uniform(T / 4.0));
  const double t = plant.time_s();
  EXPECT_NEAR(plant.state().v_NB_N.z(), (p.gravity_mps2 - T / p.mass_kg) * t, 1e-9);
  EXPECT_NEAR(plant.state().v_NB_N.x(), 0.0, 1e-12);
}

// Issue requirement: a known body torque gives the angular acceleration of (2.7) within 1 %,
// including the gyroscopic term −I⁻¹ Ω × I Ω, for torques produced by the rotors.
TEST(Plant, RotorTorqueGivesEulerEquationAcceleration) {
  PlantParams p = Params();
  p.physics_dt_s = 1e-4;  // finite difference of Ω over one RK4 step
  QuadrotorPlant plant(p);
  const Mat3 I = p.inertia_diag_kgm2.asDiagonal();
  const double h = p.mass_kg * p.gravity_mps2 / 4.0;
  const std::array<RotorCommand, 4> cases{{{{h + 0.5, h + 0.5, h - 0.5, h - 0.5}},  // roll −
                                           {{h + 0.3, h - 0.3, h - 0.3, h + 0.3}},  // pitch +
                                           {{h - 1.0, h + 1.0, h - 1.0, h + 1.0}},  // yaw +
                                           {{h + 0.4, h - 0.2, h + 0.1, h - 0.6}}}};
  for (const RotorCommand& c : cases) {
    InitialState x0;
    x0.euler = {0.1, -0.2, 0.3};
    x0.w_NB_B = Vec3(1.5, -2.0, 1.0);  // large rates so Ω × IΩ matters
    plant.Reset(x0);
    // First step brings the rotors to the command (no lag); measure over the second.
    plant.Step(c);
    const Vec3 w0 = plant.state().w_NB_B;
    plant.Step(c);
    const Vec3 w1 = plant.state().w_NB_B;
    const Vec3 wm = 0.5 * (w0 + w1);
    const Vec3 expected = I.inverse() * (TorqueFromRotors(p, c) - wm.cross(I * wm));
    const Vec3 measured = (w1 - w0) / p.physics_dt_s;
    EXPECT_LT((measured - expected).norm(), 0.01 * expected.norm())
        << "measured " << measured.transpose() << " expected " << expected.transpose();
  }
}

// Motor lag: a step of the command reaches 1 − e⁻¹ of the step after one time constant.
TEST(Plant, MotorLagIsFirstOrder) {
  PlantParams p = Params();
  p.motor_time_constant_s = 0.02;
  QuadrotorPlant plant(p);
  plant.Reset(InitialState{});
  const double h = p.mass_kg * p.gravity_mps2 / 4.0;
  for (int i = 0; i < 20; ++i) plant.Step(Uniform(h + 1.0));
  EXPECT_NEAR(plant.state().rotor_thrust_N[0], h + (1.0 - std::exp(-1.0)), 1e-9);
}

TEST(Plant, CommandsAreClampedToTheRotorRange) {
  const PlantParams p = Params();
  QuadrotorPlant plant(p);
  plant.Reset(InitialState{});
  plant.Step(RotorCommand{{100.0, -5.0, std::nan(""), 3.0}});
  const auto f = plant.state().rotor_thrust_N;
  EXPECT_DOUBLE_EQ(f[0], p.rotor_thrust_max_N);
  EXPECT_DOUBLE_EQ(f[1], p.rotor_thrust_min_N);
  EXPECT_DOUBLE_EQ(f[2], p.rotor_thrust_min_N);  // NaN command → minimum thrust, never NaN
  EXPECT_DOUBLE_EQ(f[3], 3.0);
}

// External wrench (the wind input): force in N and torque in B.
TEST(Plant, ExternalWrench) {
  const PlantParams p = Params();
  QuadrotorPlant plant(p);
  InitialState x0;
  x0.euler = {0.0, 0.0, 1.0};
  plant.Reset(x0);
  plant.SetExternalWrench(Vec3(1.2, -2.4, 0.0), Vec3(0.0, 0.0, 0.023));
  const RotorCommand hover = Uniform(p.mass_kg * p.gravity_mps2 / 4.0);
  for (int i = 0; i < 10; ++i) plant.Step(hover);
  const double t = plant.time_s();
  const PlantState s = plant.state();
  EXPECT_NEAR(s.v_NB_N.x(), 1.0 * t, 1e-9);
  EXPECT_NEAR(s.v_NB_N.y(), -2.0 * t, 1e-9);
  EXPECT_NEAR(s.w_NB_B.z(), 1.0 * t, 1e-9);
}

TEST(Plant, MissingModelIsAClearError) {
  PlantParams p = Params();
  p.model_path = "/nonexistent/model.xml";
  try {
    QuadrotorPlant plant(p);
    FAIL() << "expected an error";
  } catch (const MujocoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/model.xml"), std::string::npos);
  }
}

}  // namespace
}  // namespace ibvs
