// Quadratic (+ linear) airframe drag against hand-computed values, tolerance 1e-12 N.
#include <gtest/gtest.h>

#include "disturbance/drag.hpp"

namespace ibvs {
namespace {

TEST(Drag, QuadraticPerAxisWithSign) {
  DragParams p;  // ρ = 1.225, C_d A = (0.025, 0.025, 0.12)
  const Mat3 I = Mat3::Identity();
  struct Case {
    Vec3 v_rel;
    Vec3 expected_B;
  };
  // F_i = −½ ρ (C_d A)_i |v_i| v_i.
  const Case cases[] = {
      {Vec3(5, 0, 0), Vec3(-0.5 * 1.225 * 0.025 * 25, 0, 0)},  // −0.3828125 N
      {Vec3(-5, 0, 0), Vec3(0.5 * 1.225 * 0.025 * 25, 0, 0)},  // sign follows v
      {Vec3(0, -2, 0), Vec3(0, 0.5 * 1.225 * 0.025 * 4, 0)},
      {Vec3(0, 0, 3), Vec3(0, 0, -0.5 * 1.225 * 0.12 * 9)},  // −0.6615 N (descending)
      {Vec3(1, -2, -0.5),
       Vec3(-0.5 * 1.225 * 0.025, 0.5 * 1.225 * 0.025 * 4, 0.5 * 1.225 * 0.12 * 0.25)},
      {Vec3::Zero(), Vec3::Zero()},
  };
  for (const Case& c : cases) {
    // Moving through still air and standing in the opposite wind give the same force.
    const AeroWrench a = ComputeAeroDrag(p, I, c.v_rel, Vec3::Zero());
    const AeroWrench b = ComputeAeroDrag(p, I, Vec3::Zero(), -c.v_rel);
    EXPECT_LT((a.force_B - c.expected_B).norm(), 1e-12) << c.v_rel.transpose();
    EXPECT_LT((b.force_B - c.expected_B).norm(), 1e-12);
    EXPECT_LT((a.force_N - a.force_B).norm(), 1e-15);
    EXPECT_EQ(a.torque_B, Vec3::Zero());
    EXPECT_LE(a.force_B.dot(c.v_rel), 0.0);  // drag never does positive work
  }
  // Vehicle moving with the wind: no drag.
  const AeroWrench z = ComputeAeroDrag(p, I, Vec3(1, 2, 3), Vec3(1, 2, 3));
  EXPECT_EQ(z.force_N, Vec3::Zero());
}

TEST(Drag, RotatedBodyFramesAndTorque) {
  DragParams p;
  p.linear_drag_B_Nspm = Vec3(0.2, 0.3, 0.0);
  p.center_of_pressure_B_m = Vec3(0.0, 0.0, -0.05);  // 5 cm above the COG
  // Yaw 90°: b1 = n2 (east), b2 = −n1. Hovering in a 4 m/s wind towards north:
  // v_rel_N = (−4, 0, 0) → v_rel_B = R_NBᵀ v_rel_N = (0, 4, 0).
  const Mat3 R_NB = RotationFromEuler({0.0, 0.0, M_PI / 2});
  const AeroWrench w = ComputeAeroDrag(p, R_NB, Vec3::Zero(), Vec3(4, 0, 0));
  EXPECT_LT((w.v_rel_B - Vec3(0, 4, 0)).norm(), 1e-12);
  const double fy = -0.5 * 1.225 * 0.025 * 16 - 0.3 * 4;  // −1.445 N along b2
  EXPECT_LT((w.force_B - Vec3(0, fy, 0)).norm(), 1e-12);
  // In N the force pushes the vehicle north, with the wind.
  EXPECT_LT((w.force_N - Vec3(-fy, 0, 0)).norm(), 1e-12);
  EXPECT_LT((w.force_N - R_NB * w.force_B).norm(), 1e-15);
  // τ = r_cp × F = (0, 0, −0.05) × (0, fy, 0) = (0.05 fy, 0, 0).
  EXPECT_LT((w.torque_B - Vec3(0.05 * fy, 0, 0)).norm(), 1e-12);
}

}  // namespace
}  // namespace ibvs
