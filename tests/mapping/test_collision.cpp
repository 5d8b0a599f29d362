// FCL sphere-vs-octree collisions against analytic distances to a known block.
#include "map_fixtures.hpp"
#include "vmcs/mapping/collision_checker.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace vmcs::mapping;

TEST(Collision, MatchesTheAnalyticDistanceToTheBlock) {
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  CollisionChecker c(w, 0.5);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(1.0, 9.0);
  int near = 0;
  for (int k = 0; k < 3000; ++k) {
    const Vec3 p(u(rng), u(rng), 0.6 + 4.0 * (u(rng) - 1.0) / 8.0);
    const Vec3 nearest = p.cwiseMax(Vec3(4, 4, 0)).cwiseMin(Vec3(6, 6, 4));
    const double d = (nearest - p).norm();  // to the block [4,6]x[4,6]x[0,4]
    if (d < 0.5 - 1e-6) {
      EXPECT_TRUE(c.collides(p)) << p.transpose() << " d " << d;
    } else if (d > 0.5 + 1e-6) {
      EXPECT_FALSE(c.collides(p)) << p.transpose() << " d " << d;
    }
    near += d < 1.0;
  }
  EXPECT_GT(near, 50);
  EXPECT_GT(c.fclQueries(), 0);
}

TEST(Collision, UnknownCellsCollideOnlyWhenTheyCountAsOccupied) {
  const OccupancyWorld occ(vmcs::testing::blockWorld(true), UnknownPolicy::Occupied, "block");
  const OccupancyWorld fre(vmcs::testing::blockWorld(true), UnknownPolicy::Free, "block");
  CollisionChecker a(occ, 0.5), b(fre, 0.5);
  const Vec3 p(8.2, 2.0, 2.0);  // overlaps the unknown slab x >= 8
  EXPECT_TRUE(a.collides(p));
  EXPECT_FALSE(b.collides(p));  // FCL itself counts unknown as free
}
