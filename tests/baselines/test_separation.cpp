// Rule S (separation.hpp): the exact closest approach against dense sampling, and the
// rule's guarantee on random swarms, a head-on pair and a crossing.
#include "vmcs/baselines/separation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

using namespace vmcs::baselines;
using vmcs::swarm::Vec3;

TEST(Separation, ClosestApproachMatchesDenseSampling) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int c = 0; c < 2000; ++c) {
    const Vec3 pi(u(rng), u(rng), u(rng)), pj(u(rng), u(rng), u(rng));
    const Vec3 si = 0.5 * Vec3(u(rng), u(rng), u(rng)),
               sj = c % 7 == 0 ? Vec3(Vec3::Zero()) : Vec3(0.5 * Vec3(u(rng), u(rng), u(rng)));
    const double exact = closestApproach(pi, si, pj, sj);
    const int samples = 4000;
    double sampled = 1e300;
    for (int k = 0; k <= samples; ++k) {
      const double t = static_cast<double>(k) / samples;
      sampled = std::min(sampled, ((pi + t * si) - (pj + t * sj)).norm());
    }
    // Never above what sampling finds, and below it by at most the relative motion between samples.
    EXPECT_LE(exact, sampled + 1e-12);
    EXPECT_GE(exact, sampled - (si - sj).norm() / samples - 1e-12);
  }
  EXPECT_DOUBLE_EQ(closestApproach(Vec3(0, 0, 0), Vec3::Zero(), Vec3(3, 4, 0), Vec3::Zero()), 5.0);
  EXPECT_NEAR(closestApproach(Vec3(-1, 1, 0), Vec3(2, 0, 0), Vec3(0, 0, 0), Vec3::Zero()), 1.0, 1e-15);
}

TEST(Separation, NoPairComesCloserThanItWasOrThanTheSeparation) {
  // Random swarms packed into a small box with random steps: after the rule, every pair's
  // least distance over the step is at least min(its distance now, D_s).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double ds = 1.0;
  long long moving = 0, heldTotal = 0;
  for (int c = 0; c < 500; ++c) {
    const int n = 2 + c % 15;
    const double side = 1.5 + 0.5 * (c % 6);
    std::vector<Vec3> p(static_cast<std::size_t>(n)), s(p.size());
    for (auto& x : p) x = side * Vec3(u(rng), u(rng), u(rng));
    for (std::size_t i = 0; i < s.size(); ++i)
      s[i] = i % 5 == 4 ? Vec3(Vec3::Zero()) : Vec3(0.4 * (2.0 * Vec3(u(rng), u(rng), u(rng)) - Vec3::Ones()));
    const std::vector<Vec3> asked = s;
    const int held = holdForSeparation(p, s, ds);
    int counted = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      EXPECT_TRUE(s[i] == asked[i] || s[i].isZero(0.0)) << "a step is kept or held, never changed otherwise";
      counted += (s[i].isZero(0.0) && !asked[i].isZero(0.0)) ? 1 : 0;
      moving += asked[i].isZero(0.0) ? 0 : 1;
    }
    EXPECT_EQ(held, counted);
    heldTotal += held;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const double now = (p[i] - p[j]).norm();
        EXPECT_GE(closestApproach(p[i], s[i], p[j], s[j]), std::min(now, ds) * (1.0 - 1e-9))
            << "case " << c << ", UVs " << i << " and " << j;
      }
  }
  // The rule holds some UVs, not all (the boxes are packed: about half the steps are held).
  EXPECT_GT(heldTotal, 0);
  EXPECT_LT(heldTotal, moving);
}

TEST(Separation, AHeadOnPairStopsAtTheSeparationAndTheLowerPriorityHoldsFirst) {
  // 3.1 m apart closing at 0.4 m per step: at 1.5 m a joint step would end at 1.1 m, so UV 1
  // holds and UV 0 alone goes on to 1.3 m; then both hold.
  std::vector<Vec3> p{Vec3(0, 0, 0), Vec3(3.1, 0, 0)};
  const double ds = 1.25, step = 0.2;
  int firstHeld = -1;
  for (int k = 0; k < 40; ++k) {
    std::vector<Vec3> s{Vec3(step, 0, 0), Vec3(-step, 0, 0)};
    holdForSeparation(p, s, ds);
    if (firstHeld < 0 && (s[0].isZero(0.0) || s[1].isZero(0.0))) firstHeld = s[0].isZero(0.0) ? 0 : 1;
    for (std::size_t i = 0; i < 2; ++i) p[i] += s[i];
    EXPECT_GE((p[1] - p[0]).norm(), ds - 1e-12);
  }
  EXPECT_EQ(firstHeld, 1);
  // Both end held short of the separation: a stall, not a contact.
  EXPECT_NEAR((p[1] - p[0]).norm(), 1.3, 1e-9);
}

TEST(Separation, UvsMovingApartOrParkedAreNeverHeldByEachOther) {
  // Closer than D_s already (e.g. two UVs that were placed so): each may move away.
  std::vector<Vec3> p{Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(5, 5, 5)};
  std::vector<Vec3> s{Vec3(-0.1, 0, 0), Vec3(0.1, 0, 0), Vec3::Zero()};
  EXPECT_EQ(holdForSeparation(p, s, 1.25), 0);
  EXPECT_FALSE(s[0].isZero(0.0));
  EXPECT_FALSE(s[1].isZero(0.0));
  // Sliding past a parked UV at a constant distance is no approach either.
  std::vector<Vec3> q{Vec3(0, 0, 0), Vec3(0, 1, 0)};
  std::vector<Vec3> t{Vec3::Zero(), Vec3(0, 0, 0.0)};
  EXPECT_EQ(holdForSeparation(q, t, 1.25), 0);
}
