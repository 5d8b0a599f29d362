// Why a body cannot stand at a point (mapping::checkBody): each reason on a map with an
// obstacle block and an unknown region.
#include "map_fixtures.hpp"
#include "vmcs/mapping/body_check.hpp"
#include "vmcs/mapping/occupancy_world.hpp"

#include <gtest/gtest.h>

#include <limits>

using vmcs::mapping::Vec3;
using namespace vmcs::mapping;

namespace {
// 10 x 10 x 6 m at 0.5 m; occupied block x, y in (4, 6), z < 4; unknown beyond x = 8.
const OccupancyWorld& world(UnknownPolicy policy) {
  static const OccupancyWorld occupied(vmcs::testing::blockWorld(true), UnknownPolicy::Occupied, "block");
  static const OccupancyWorld free(vmcs::testing::blockWorld(true), UnknownPolicy::Free, "block");
  return policy == UnknownPolicy::Occupied ? occupied : free;
}
BodyProblem problemAt(const Vec3& p, double r, UnknownPolicy policy = UnknownPolicy::Occupied) {
  return checkBody(world(policy), p, r).problem;
}
}  // namespace

TEST(BodyCheck, EachReasonIsFoundWhereItApplies) {
  EXPECT_EQ(problemAt(Vec3(2, 2, 2), 0.5), BodyProblem::None);
  EXPECT_EQ(problemAt(Vec3(std::numeric_limits<double>::quiet_NaN(), 2, 2), 0.5), BodyProblem::NotFinite);
  EXPECT_EQ(problemAt(Vec3(-1, 2, 2), 0.5), BodyProblem::OutsideBox);
  EXPECT_EQ(problemAt(Vec3(2, 2, 0.2), 0.5), BodyProblem::CrossesBoxWall);
  EXPECT_EQ(problemAt(Vec3(5, 5, 1), 0.5), BodyProblem::CentreInObstacle);
  EXPECT_EQ(problemAt(Vec3(9, 5, 3), 0.5), BodyProblem::CentreInUnknown);
  EXPECT_NE(problemAt(Vec3(9, 5, 3), 0.5, UnknownPolicy::Free), BodyProblem::CentreInUnknown);
  const BodyCheck near = checkBody(world(UnknownPolicy::Occupied), Vec3(3.6, 5, 1), 1.0);
  EXPECT_EQ(near.problem, BodyProblem::TooClose);
  EXPECT_GT(near.clearance, 0.0);
  EXPECT_LT(near.clearance, 1.0);
}
