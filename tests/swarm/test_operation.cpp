// Eq. 1 (the move mapping) and a non-movement mapping over the same A.
#include "vmcs/swarm/operation_mapping.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <gtest/gtest.h>

using namespace vmcs::swarm;

TEST(Eq1Move, SpeedIsMinOfMagnitudeAndVmax) {
  const MoveOptions o{20.0, 1e-9};
  EXPECT_TRUE(moveVelocity(Vec3(3, 4, 0), o).isApprox(Vec3(3, 4, 0)));      // |A| = 5 < 20
  EXPECT_TRUE(moveVelocity(Vec3(30, 40, 0), o).isApprox(Vec3(12, 16, 0)));  // capped to 20 m/s
  EXPECT_NEAR(moveVelocity(Vec3(1e9, -1e9, 5), o).norm(), 20.0, 1e-9);
  EXPECT_EQ(moveVelocity(Vec3::Zero(), o), Vec3::Zero());  // no direction: hold
}

TEST(Eq1Move, MappingWritesVelocityOnly) {
  MoveMapping m(MoveOptions{5.0, 1e-9});
  Operation op;
  m.apply(Vec3(0, 0, 10), op);
  EXPECT_TRUE(op.velocity.isApprox(Vec3(0, 0, 5)));
  EXPECT_TRUE(op.levels.empty());
  EXPECT_TRUE(m.movesVehicle());
}

TEST(TxPowerMapping, LevelFollowsMagnitude) {
  const TxPowerOptions o{0.0, 20.0, 20.0};
  EXPECT_DOUBLE_EQ(txPowerLevel(Vec3::Zero(), o), 0.0);
  EXPECT_DOUBLE_EQ(txPowerLevel(Vec3(6, 8, 0), o), 10.0);    // |A| = 10: half way
  EXPECT_DOUBLE_EQ(txPowerLevel(Vec3(0, 0, 300), o), 20.0);  // saturated
  TxPowerMapping m(o);
  Operation op;
  m.apply(Vec3(6, 8, 0), op);
  ASSERT_EQ(op.levels.size(), 1u);
  EXPECT_DOUBLE_EQ(op.levels[0], 10.0);
  EXPECT_EQ(op.velocity, Vec3::Zero());  // does not move the vehicle
  EXPECT_FALSE(m.movesVehicle());
  EXPECT_EQ(m.unit(), "dBm");
}

TEST(Mappings, ControllerChainsMoveAndTxPower) {
  VmcsOptions o;
  o.extraMappings = {"tx_power"};
  VmcsController c(o);
  ASSERT_EQ(c.levelChannels().size(), 1u);
  EXPECT_EQ(c.levelChannels()[0].first, "tx_power");
  EXPECT_THROW((void)makeMapping("fan", o), std::invalid_argument);
}

TEST(Eq1Move, AHugeButFiniteAttractionStillMovesAtFullSpeed) {
  // Eq. 8 for a hop ~400 m beyond range gives |A| ~ 1e173: the plain norm overflows to
  // infinity, and the UV used to stop (a / inf = 0).
  const MoveOptions o{20.0, 1e-9};
  const Vec3 v = moveVelocity(Vec3(3e173, 4e173, 0.0), o);
  EXPECT_NEAR(v.norm(), 20.0, 1e-12);
  EXPECT_NEAR(v.x(), 12.0, 1e-12);
  EXPECT_NEAR(v.y(), 16.0, 1e-12);
}
