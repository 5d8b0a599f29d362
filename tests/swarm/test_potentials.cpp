// Each potential against hand-computed values (paper eq. 2-8).
#include "vmcs/swarm/potentials.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace vmcs::swarm;

namespace {
PotentialOptions opts() {
  PotentialOptions o;
  o.collisionRange = 10.0;
  o.missionRange = 70.0;
  o.commRange = 30.0;
  o.gainCollision = 2.0;
  o.gainMission = 3.0;
  o.gainNetwork = 5.0;
  o.capacity = 100.0;
  o.thresholdFraction = 0.9;
  o.stationExponentCap = 5.0;  // hand values below; the calibrated default differs
  return o;
}
void expectNear(const Vec3& a, const Vec3& b, double tol = 1e-9) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(a.z(), b.z(), tol);
}
}  // namespace

TEST(Eq3Collision, HandValue) {
  // d = 2, D_c = 10: -log(0.2) = 1.6094379, pointing from the obstacle to the UV (-x).
  expectNear(collisionTerm(Vec3(0, 0, 0), Vec3(2, 0, 0), opts()), Vec3(-1.6094379124341003, 0, 0));
  // d = 5 along a diagonal: -log(0.5) = ln 2 along (1,1,0)/sqrt2 away from the obstacle.
  const Vec3 f = collisionTerm(Vec3(5 / std::sqrt(2.0), 5 / std::sqrt(2.0), 0), Vec3::Zero(), opts());
  expectNear(f, std::log(2.0) * Vec3(1, 1, 0).normalized());
}

TEST(Eq3Collision, ZeroOutsideRangeAndAtZeroDistance) {
  expectNear(collisionTerm(Vec3::Zero(), Vec3(10, 0, 0), opts()), Vec3::Zero());
  expectNear(collisionTerm(Vec3::Zero(), Vec3(12, 0, 0), opts()), Vec3::Zero());
  expectNear(collisionTerm(Vec3::Zero(), Vec3::Zero(), opts()), Vec3::Zero());
}

TEST(Eq3Collision, FloorKeepsTinyDistancesFinite) {
  const PotentialOptions o = opts();
  const Vec3 f = collisionTerm(Vec3::Zero(), Vec3(1e-9, 0, 0), o);
  EXPECT_TRUE(f.allFinite());
  EXPECT_NEAR(f.norm(), -std::log(o.collisionMinDistance / o.collisionRange), 1e-9);
}

TEST(Eq4Collision, WeightedSum) {
  const std::vector<WeightedPoint> pts{{Vec3(2, 0, 0), 1.0}, {Vec3(-2, 0, 0), 1.0}, {Vec3(0, 5, 0), 0.5}};
  // The two x obstacles cancel; the y one gives 0.5 * ln 2 along -y.
  expectNear(collisionPotential(Vec3::Zero(), pts, opts()), Vec3(0, -0.5 * std::log(2.0), 0));
}

TEST(Eq5Mission, HandValue) {
  // D_m = 70, d = 30: 40 toward the target.
  expectNear(missionTerm(Vec3::Zero(), Vec3(0, 30, 0), opts()), Vec3(0, 40, 0));
  expectNear(missionTerm(Vec3(1, 1, 1), Vec3(1, 1, 11), opts()), Vec3(0, 0, 60));
}

TEST(Eq5Mission, ZeroOutsideRangeAndAtTheTarget) {
  expectNear(missionTerm(Vec3::Zero(), Vec3(70, 0, 0), opts()), Vec3::Zero());
  expectNear(missionTerm(Vec3::Zero(), Vec3(0, 0, 80), opts()), Vec3::Zero());
  expectNear(missionTerm(Vec3(3, 3, 3), Vec3(3, 3, 3), opts()), Vec3::Zero());
}

TEST(Eq6Station, OnlyAboveThreshold) {
  const PotentialOptions o = opts();
  // C_thresh = 90: below or at it, nothing (the text's "applies when the load reaches above").
  expectNear(stationPotential(Vec3::Zero(), Vec3(10, 0, 0), 0.0, o), Vec3::Zero());
  expectNear(stationPotential(Vec3::Zero(), Vec3(10, 0, 0), 90.0, o), Vec3::Zero());
  // C = 95: e^5 - 1 = 147.4131591 toward the station.
  expectNear(stationPotential(Vec3::Zero(), Vec3(10, 0, 0), 95.0, o), Vec3(147.4131591025766, 0, 0), 1e-9);
  // Full with an exponent cap of 5: e^5 - 1; with a cap of 50, the paper's e^10 - 1.
  expectNear(stationPotential(Vec3::Zero(), Vec3(0, -3, 0), 100.0, o), Vec3(0, -std::expm1(5.0), 0), 1e-9);
  PotentialOptions wide = o;
  wide.stationExponentCap = 50.0;
  expectNear(stationPotential(Vec3::Zero(), Vec3(0, -3, 0), 100.0, wide), Vec3(0, -(std::exp(10.0) - 1.0), 0), 1e-6);
}

TEST(Eq6Station, CapacityArgumentIsTheOptionsCapacity) {
  // The agent passes C_max per call instead of copying the options: same vectors, bit for bit.
  PotentialOptions o = opts();
  for (double cap : {50.0, 100.0, 250.0}) {
    PotentialOptions withCap = o;
    withCap.capacity = cap;
    for (double load : {0.0, 0.5 * cap, 0.9 * cap, 0.95 * cap, cap}) {
      const Vec3 self(1.5, -2.0, 3.25), station(10.0, 4.0, -1.0);
      EXPECT_EQ(stationPotential(self, station, load, cap, o), stationPotential(self, station, load, withCap));
    }
  }
  expectNear(stationPotential(Vec3::Zero(), Vec3(10, 0, 0), 95.0, 100.0, o), Vec3(147.4131591025766, 0, 0), 1e-9);
}

TEST(Eq3Collision, OffsetFormIsBitIdentical) {
  // The agent feeds eq. 3 the squared distances the neighbour list already holds; the
  // offset form must give exactly collisionTerm(), whichever way the difference was taken.
  Rng rng = makeStream(8, 1);
  std::uniform_real_distribution<double> u(-12.0, 12.0);
  const PotentialOptions o = opts();
  for (int k = 0; k < 2000; ++k) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    const Vec3 away = a - b;
    EXPECT_EQ(collisionTermFromOffset(away, away.squaredNorm(), o), collisionTerm(a, b, o));
    EXPECT_EQ(collisionTermFromOffset(away, (b - a).squaredNorm(), o), collisionTerm(a, b, o));
  }
  EXPECT_EQ(collisionTermFromOffset(Vec3::Zero(), 0.0, o), Vec3::Zero());
}

TEST(Eq6Station, ExponentCapPreventsOverflow) {
  PotentialOptions o = opts();
  o.capacity = 1e6;  // C - C_thresh up to 1e5: exp would overflow to inf
  const Vec3 f = stationPotential(Vec3::Zero(), Vec3(1, 0, 0), 1e6, o);
  EXPECT_TRUE(f.allFinite());
  EXPECT_NEAR(f.x(), std::expm1(o.stationExponentCap), 1e-6 * std::expm1(o.stationExponentCap));
}

TEST(Eq7Mission, SumOfTargetsAndStation) {
  const PotentialOptions o = opts();
  const std::vector<Vec3> targets{Vec3(0, 30, 0), Vec3(0, -60, 0), Vec3(100, 0, 0)};
  // +40 y, -10 y, (100 m is beyond D_m) and station e^5 - 1 along +x.
  expectNear(missionPotential(Vec3::Zero(), targets, Vec3(5, 0, 0), 95.0, o), Vec3(std::expm1(5.0), 30, 0), 1e-9);
}

TEST(Eq8Network, HandValue) {
  const PotentialOptions o = opts();
  const std::vector<Vec3> hops{Vec3(25, 0, 0), Vec3(0, 0, -35)};
  // e^(25-30) along +x, e^(35-30) along -z.
  expectNear(networkPotential(Vec3::Zero(), hops, o), Vec3(std::exp(-5.0), 0, -std::exp(5.0)), 1e-9);
}

TEST(Eq8Network, CoincidentHopGivesNothingAndFarHopStaysFinite) {
  const PotentialOptions o = opts();
  const std::vector<Vec3> hops{Vec3::Zero(), Vec3(1e6, 0, 0)};
  const Vec3 f = networkPotential(Vec3::Zero(), hops, o);
  EXPECT_TRUE(f.allFinite());
  EXPECT_GT(f.x(), 1e300);
}

TEST(Eq2Total, GainsWeightEachPotential) {
  PotentialSet f;
  f.collision = Vec3(1, 0, 0);
  f.mission = Vec3(0, 1, 0);
  f.network = Vec3(0, 0, 1);
  expectNear(totalPotential(f, opts()), Vec3(2, 3, 5));
}

// The bound validation uses (limits.hpp) holds for every state: random UVs, obstacles at any
// distance (inside d_min too), targets, a full load and next hops far beyond range.
TEST(PotentialBound, BoundsTheTotalInEveryState) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-200.0, 200.0), w(0.0, 2.0);
  PotentialOptions o = opts();
  o.collisionMinDistance = 1e-3;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 self(u(rng), u(rng), u(rng));
    std::vector<WeightedPoint> obstacles;
    double weight = 0.0;
    for (int k = 0; k < 20; ++k) {
      const double scale = (k % 3 == 0) ? 1e-4 : 0.05;  // some inside d_min
      obstacles.push_back({self + scale * Vec3(u(rng), u(rng), u(rng)), w(rng)});
      weight += obstacles.back().weight;
    }
    std::vector<Vec3> targets;
    for (int k = 0; k < 8; ++k) targets.push_back(self + 0.3 * Vec3(u(rng), u(rng), u(rng)));
    const std::vector<Vec3> hops{self + 10.0 * Vec3(u(rng), u(rng), u(rng)), self + Vec3(1, 0, 0)};
    PotentialSet f;
    f.collision = collisionPotential(self, obstacles, o);
    f.mission = missionPotential(self, targets, Vec3::Zero(), o.capacity, o);
    f.network = networkPotential(self, hops, o);
    const Vec3 a = totalPotential(f, o);
    ASSERT_TRUE(a.allFinite());
    // stableNorm: |A| near the bound overflows the plain squared norm.
    EXPECT_LE(a.stableNorm(), potentialBound(o, weight, static_cast<double>(targets.size()), 2) * (1 + 1e-12));
  }
}

TEST(PotentialBound, AtTheLimitTheSumStaysFinite) {
  // The largest G_n validation accepts with two hops, and both hops as far as eq. 8's cap reaches.
  PotentialOptions o = opts();
  o.gainNetwork = 1e308 / (2.0 * std::exp(700.0)) * 0.999;
  ASSERT_LE(potentialBound(o, 0.0, 0.0, 2), 1e308);
  const Vec3 self = Vec3::Zero();
  const std::vector<Vec3> hops{Vec3(1e6, 0, 0), Vec3(1e6, 1.0, 0)};
  PotentialSet f;
  f.network = networkPotential(self, hops, o);
  EXPECT_TRUE(totalPotential(f, o).allFinite());
}

// Sensed obstacle points repel within min(D_o, D_c); UVs (the agent's own sum) keep D_c.
// D_o = 0 is the paper's reading, bit for bit the eq. 3 terms at D_c.
TEST(Potentials, ObstaclePointsRepelWithinTheObstacleRange) {
  PotentialOptions o;
  o.collisionRange = 10.0;
  const std::vector<WeightedPoint> pts{{Vec3(3, 0, 0), 1.0}, {Vec3(0, 1, 0), 0.5}};
  const Vec3 atDc = collisionPotential(Vec3::Zero(), pts, o);
  const Vec3 sum =
      collisionTerm(Vec3::Zero(), pts[0].position, o) + 0.5 * collisionTerm(Vec3::Zero(), pts[1].position, o);
  EXPECT_EQ(atDc, sum);   // the same bits
  o.obstacleRange = 2.0;  // the point 3 m away no longer repels; the one 1 m away with range 2
  EXPECT_EQ(collisionPotential(Vec3::Zero(), pts, o), Vec3(0, -0.5 * -std::log(1.0 / 2.0), 0));
  o.obstacleRange = 50.0;  // never beyond D_c
  EXPECT_EQ(obstacleRange(o), 10.0);
  EXPECT_EQ(collisionPotential(Vec3::Zero(), pts, o), atDc);
}
