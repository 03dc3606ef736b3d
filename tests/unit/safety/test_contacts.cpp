// The plant's vehicle contacts (plant/plant.hpp VehicleContacts) feeding the safety monitor,
// on the real MuJoCo model: a vehicle dropped from 2 m with the rotors off hits the ground with
// the free-fall speed, and a hovering vehicle has no contact.
#include <gtest/gtest.h>

#include <cmath>

#include "plant/plant.hpp"
#include "safety/safety_monitor.hpp"

namespace ibvs {
namespace {

TEST(VehicleContacts, DropFromTwoMetresHitsTheGroundAtTheFreeFallSpeed) {
  QuadrotorPlant plant(PlantParams{});
  InitialState x0;
  x0.p_NB_N = Vec3(2.0, 2.0, -2.0);  // beside the board: the ground
  x0.euler = EulerRPY{};
  plant.Reset(x0);
  SafetyMonitor monitor(SafetyParams{});
  RotorCommand off;
  off.thrust_N.fill(0.0);
  std::vector<VehicleContact> contacts;
  for (int k = 0; k < 1000 && !monitor.stop_requested(); ++k) {
    const PlantState x = plant.state();
    plant.Step(off);
    plant.VehicleContacts(&contacts);
    monitor.Step(x, contacts, false);
  }
  ASSERT_EQ(monitor.report().events.size(), 1u);
  const ImpactEvent& e = monitor.report().events[0];
  EXPECT_EQ(e.surface, "ground");
  // The airframe's lowest point (the hull, 2 cm below the COG) meets the ground plane 2 mm
  // below z_N = 0: a fall of h = 2 − 0.02 − 0.002 m; the motors start at the hover thrust
  // and are cut at once (no lag), so v = sqrt(2 g h) up to one 1-ms step of gravity.
  const double h = 2.0 - 0.02 - 0.002, v = std::sqrt(2 * 9.8 * h);
  EXPECT_NEAR(e.normal_speed_mps, v, 9.8e-3 + 1e-3);
  EXPECT_NEAR(e.tangential_speed_mps, 0.0, 1e-9);
  EXPECT_NEAR(e.t_s, std::sqrt(2 * h / 9.8), 2e-3);
  EXPECT_EQ(e.kind, ImpactEvent::Kind::kCrash);
}

TEST(VehicleContacts, OnTheBoardTheSurfaceIsTheBoard) {
  QuadrotorPlant plant(PlantParams{});
  InitialState x0;
  x0.p_NB_N = Vec3(0.0, 0.0, -0.5);
  x0.euler = EulerRPY{};
  plant.Reset(x0);
  RotorCommand off;
  off.thrust_N.fill(0.0);
  std::vector<VehicleContact> contacts;
  for (int k = 0; k < 1000 && contacts.empty(); ++k) {
    plant.Step(off);
    plant.VehicleContacts(&contacts);
  }
  ASSERT_FALSE(contacts.empty());
  EXPECT_EQ(contacts.front().surface, "board");
  EXPECT_NEAR(contacts.front().p_N.z(), -0.0005, 2e-3);  // the board's top face
}

TEST(VehicleContacts, NoneWhileHovering) {
  QuadrotorPlant plant(PlantParams{});
  plant.Reset(InitialState{});
  RotorCommand hover;
  hover.thrust_N.fill(1.2 * 9.8 / 4);
  std::vector<VehicleContact> contacts;
  for (int k = 0; k < 500; ++k) {
    plant.Step(hover);
    plant.VehicleContacts(&contacts);
    ASSERT_TRUE(contacts.empty()) << "step " << k;
  }
}

}  // namespace
}  // namespace ibvs
