// FCL sphere-vs-octree collisions against analytic distances to a known block.
#include "map_fixtures.hpp"
#include "vmcs/mapping/collision_checker.hpp"

#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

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

namespace {
/// A 12 x 12 x 6 m world at 0.5 m with 400 random occupied cells (some in clusters), the
/// rest free: obstacles of every shape near which the broad phase must hand over to FCL.
std::shared_ptr<octomap::OcTree> clutterWorld() {
  auto t = std::make_shared<octomap::OcTree>(0.5);
  for (double x = 0.25; x < 12.0; x += 0.5)
    for (double y = 0.25; y < 12.0; y += 0.5)
      for (double z = 0.25; z < 6.0; z += 0.5)
        t->updateNode(octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)), false,
                      true);
  std::mt19937_64 rng(17);
  std::uniform_int_distribution<int> ix(0, 23), iz(0, 11), grow(0, 2);
  for (int k = 0; k < 400; ++k) {
    const int i = ix(rng), j = ix(rng), l = iz(rng), n = grow(rng);
    for (int a = 0; a <= n; ++a)
      t->updateNode(octomap::point3d(static_cast<float>(0.25 + 0.5 * std::min(23, i + a)),
                                     static_cast<float>(0.25 + 0.5 * j), static_cast<float>(0.25 + 0.5 * l)),
                    true, true);
  }
  t->updateInnerOccupancy();
  return t;
}
}  // namespace

TEST(Collision, TheBroadPhaseBoundNeverExceedsTheDistanceToAnyBlockingCell) {
  const OccupancyWorld w(clutterWorld(), UnknownPolicy::Occupied, "clutter");
  // Brute force: every blocking cell's box of the grid.
  std::vector<Aabb> boxes;
  const auto& t = w.tree();
  for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end; ++it) {
    if (!t.isNodeOccupied(*it)) continue;
    const double h = 0.5 * it.getSize();
    const Vec3 c(it.getX(), it.getY(), it.getZ());
    boxes.push_back({c - Vec3::Constant(h), c + Vec3::Constant(h)});
  }
  ASSERT_GT(boxes.size(), 300U);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 12.0), uz(0.0, 6.0);
  double worstSlack = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3 p(u(rng), u(rng), uz(rng));
    double d = std::numeric_limits<double>::infinity();
    for (const Aabb& b : boxes) d = std::min(d, (p.cwiseMax(b.min).cwiseMin(b.max) - p).norm());
    const double lb = w.clearanceLowerBound(p);
    EXPECT_LE(lb, d) << p.transpose();
    worstSlack = std::max(worstSlack, d - lb);
  }
  // Not loose either: at most the centre-to-surface slack (0.37 cells) plus twice p's
  // distance to its cell centre (<= 1.74 cells) and the float margin.
  EXPECT_LT(worstSlack, 2.11 * w.resolution());
  EXPECT_GT(worstSlack, 0.5 * w.resolution());  // the brute force saw cells near the points
}

TEST(Collision, AnswersExactlyAsFclAloneNearClutter) {
  const OccupancyWorld w(clutterWorld(), UnknownPolicy::Free, "clutter");  // FCL's own unknown rule
  long long fcl = 0;
  for (const double radius : {0.3, 0.5, 1.1}) {
    CollisionChecker c(w, radius);
    const fcl::CollisionObject<double> treeObject(
        std::shared_ptr<fcl::CollisionGeometry<double>>(std::make_shared<fcl::OcTree<double>>(w.sharedTree())));
    fcl::CollisionObject<double> sphere(std::make_shared<fcl::Sphere<double>>(radius));
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 12.0), uz(0.0, 6.0);
    int hits = 0;
    for (int k = 0; k < 3000; ++k) {
      const Vec3 p(u(rng), u(rng), uz(rng));
      sphere.setTranslation(p);
      sphere.computeAABB();
      fcl::CollisionRequest<double> request;
      fcl::CollisionResult<double> result;
      fcl::collide(&sphere, &treeObject, request, result);
      EXPECT_EQ(c.collides(p), result.isCollision()) << "radius " << radius << " at " << p.transpose();
      hits += result.isCollision() ? 1 : 0;
    }
    EXPECT_GT(hits, 100) << radius;
    fcl += c.fclQueries();
  }
  EXPECT_LT(fcl, 3 * 3000);  // the broad phase decided some
}

// A body that crosses an obstacle between two step ends collides (issue 34: at 20 m/s a 0.2 m
// step passes a thin wall that neither end touches); the oracle is collides() at points 1 mm
// apart along the move.
TEST(Collision, AMoveThroughAnObstacleCollidesEvenWhenNeitherEndDoes) {
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  const double r = 0.2;
  CollisionChecker c(w, r);
  CollisionChecker oracle(w, r);
  // Straight through the block's 2 m: both ends are free, the move is not.
  EXPECT_FALSE(c.collides(Vec3(3.5, 5, 2)));
  EXPECT_FALSE(c.collides(Vec3(6.5, 5, 2)));
  EXPECT_TRUE(c.collidesAlong(Vec3(3.5, 5, 2), Vec3(6.5, 5, 2)));
  // Random moves near the block agree with the dense oracle to within the walk's sampling: a
  // move that touches the block at all (dense at r) may be reported, one that overlaps it by
  // more than 2 mm (dense at r - 2 mm) must be.
  CollisionChecker inner(w, r - 0.002);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(2.5, 7.5), step(-1.5, 1.5);
  int crossings = 0;
  auto dense = [](CollisionChecker& o, const Vec3& a, const Vec3& b) {
    const int samples = static_cast<int>(std::ceil((b - a).norm() / 0.001));
    for (int s = 0; s <= samples; ++s)
      if (o.collides(a + (b - a) * (static_cast<double>(s) / samples))) return true;
    return false;
  };
  for (int k = 0; k < 400; ++k) {
    const Vec3 a(u(rng), u(rng), 1.0 + 0.5 * (u(rng) - 2.5));
    const Vec3 b = a + Vec3(step(rng), step(rng), 0.2 * step(rng));
    const bool touches = dense(oracle, a, b), overlaps = dense(inner, a, b);
    const bool swept = c.collidesAlong(a, b);
    crossings += overlaps && !oracle.collides(b);
    if (overlaps) {
      EXPECT_TRUE(swept) << a.transpose() << " -> " << b.transpose();
    }
    if (!touches) {
      EXPECT_FALSE(swept) << a.transpose() << " -> " << b.transpose();
    }
  }
  EXPECT_GT(crossings, 5);  // the case the end-point check missed is exercised
  // A move that stays put, or stays in free space, costs no narrow phase.
  CollisionChecker quiet(w, r);
  EXPECT_FALSE(quiet.collidesAlong(Vec3(1, 1, 1), Vec3(1.1, 1, 1)));
  EXPECT_EQ(quiet.fclQueries(), 0);
}
