#include "vmcs/mapping/environment.hpp"

#include <gtest/gtest.h>

using vmcs::mapping::OpenSpace;
using vmcs::mapping::Vec3;

TEST(OpenSpace, PaperWorldByDefault) {
  const OpenSpace env;
  EXPECT_EQ(env.bounds().min, Vec3::Zero());
  EXPECT_EQ(env.bounds().max, Vec3(100, 100, 50));
  EXPECT_EQ(env.bounds().center(), Vec3(50, 50, 25));
  EXPECT_EQ(env.describe(), "open space 100 x 100 x 50 m");
}

TEST(OpenSpace, FreeOnlyInsideTheBoxWithTheBody) {
  const OpenSpace env(Vec3(10, 10, 10));
  EXPECT_TRUE(env.isFree(Vec3(5, 5, 5), 1.0));
  EXPECT_TRUE(env.isFree(Vec3(1, 1, 1), 1.0));      // touching the wall
  EXPECT_FALSE(env.isFree(Vec3(0.5, 5, 5), 1.0));   // body crosses x = 0
  EXPECT_FALSE(env.isFree(Vec3(5, 5, 10.5), 0.0));  // outside
}

// A UV clamped to its body radius from a wall touches it: no collision, whatever the rounding of
// (max - r) + r. In a 3.6 m high box with a 0.28 m body that rounding counted 425 collisions
// in ten runs of open space.
TEST(OpenSpace, ABodyClampedAgainstAWallTouchesItWithoutColliding) {
  const OpenSpace env(Vec3(20.2, 15.2, 3.6));
  for (const double r : {0.28, 0.13, 0.5, 0.1}) {
    const Vec3 lo = env.bounds().min + Vec3::Constant(r);
    const Vec3 hi = env.bounds().max - Vec3::Constant(r);
    const auto checker = env.makeBodyChecker(r);
    for (const Vec3& p : {hi, lo, Vec3(lo.x(), hi.y(), hi.z()), Vec3(hi.x(), lo.y(), lo.z())}) {
      EXPECT_TRUE(env.isFree(p, r)) << r;
      EXPECT_FALSE(checker->collides(p)) << r;
      EXPECT_FALSE(checker->collidesAlong(env.bounds().center(), p)) << r;
    }
    EXPECT_FALSE(env.isFree(hi + Vec3(0, 0, 1e-6), r)) << r;  // a micrometre into the wall is not touching
  }
}

TEST(OpenSpace, RaysHitNothing) {
  const OpenSpace env;
  EXPECT_FALSE(env.castRay(Vec3(50, 50, 25), Vec3(1, 0, 0), 1000.0).has_value());
}

TEST(OpenSpace, RejectsDegenerateSize) {
  EXPECT_THROW(OpenSpace(Vec3(0, 10, 10)), std::invalid_argument);
  EXPECT_THROW(OpenSpace(Vec3(10, -1, 10)), std::invalid_argument);
  EXPECT_THROW(OpenSpace(Vec3(10, 10, std::nan(""))), std::invalid_argument);
}

TEST(Aabb, ClampAndContains) {
  vmcs::mapping::Aabb b{Vec3(0, 0, 0), Vec3(1, 2, 3)};
  EXPECT_TRUE(b.contains(Vec3(0.5, 1, 1)));
  EXPECT_FALSE(b.contains(Vec3(1.5, 1, 1)));
  EXPECT_EQ(b.clamp(Vec3(-1, 5, 1)), Vec3(0, 2, 1));
}
