// The k-d tree and the neighbour lists (candidate lists and all pairs) against brute force.
#include "vmcs/swarm/spatial_index.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <set>

using namespace vmcs::swarm;

namespace {
std::vector<Vec3> randomPoints(std::size_t n, double side, std::uint64_t seed) {
  Rng rng = makeStream(seed, 99);
  std::uniform_real_distribution<double> u(0.0, side);
  std::vector<Vec3> p(n);
  for (auto& x : p) x = Vec3(u(rng), u(rng), 0.5 * u(rng));
  return p;
}
std::set<int> bruteRadius(const std::vector<Vec3>& pts, const Vec3& q, double r) {
  std::set<int> out;
  for (std::size_t j = 0; j < pts.size(); ++j) {
    if ((pts[j] - q).norm() < r) out.insert(static_cast<int>(j));
  }
  return out;
}
}  // namespace

TEST(SpatialIndex, RadiusSearchMatchesBruteForce) {
  const auto pts = randomPoints(800, 100.0, 1);
  SpatialIndex idx;
  idx.build(pts);
  std::vector<std::pair<int, double>> res;
  for (std::size_t i = 0; i < pts.size(); i += 7) {
    for (double r : {0.5, 5.0, 17.0, 30.0}) {
      idx.radiusSearch(pts[i], r, res);
      std::set<int> got;
      for (std::size_t k = 0; k < res.size(); ++k) {
        got.insert(res[k].first);
        EXPECT_NEAR(res[k].second, (pts[static_cast<std::size_t>(res[k].first)] - pts[i]).norm(), 1e-9);
        if (k > 0) {
          EXPECT_LE(res[k - 1].second, res[k].second);  // sorted
        }
      }
      EXPECT_EQ(got, bruteRadius(pts, pts[i], r)) << "point " << i << " radius " << r;
    }
  }
}

TEST(SpatialIndex, NearestMatchesBruteForce) {
  const auto pts = randomPoints(500, 100.0, 2);
  SpatialIndex idx;
  idx.build(pts);
  for (std::size_t i = 0; i < pts.size(); i += 3) {
    double best = 1e300;
    for (std::size_t j = 0; j < pts.size(); ++j) {
      if (j != i) best = std::min(best, (pts[j] - pts[i]).norm());
    }
    EXPECT_NEAR(idx.nearest(pts[i], static_cast<int>(i)).second, best, 1e-9);
  }
  SpatialIndex one;
  one.build(std::vector<Vec3>{Vec3(1, 2, 3)});
  EXPECT_EQ(one.nearest(Vec3(1, 2, 3), 0).first, -1);
}

namespace {
// Lists against brute force at every step of a random walk: the same sets, exactly
// squaredNorm()'s bits (the VMCS agent evaluates eq. 3 from them) and the nearest distance.
void checkRandomWalk(NeighborList& nl, std::vector<Vec3> pts, std::size_t every, bool idOrder) {
  Rng rng = makeStream(4, 1);
  std::normal_distribution<double> step(0.0, 0.1);  // forces a rebuild every few steps
  for (int t = 0; t < 60; ++t) {
    nl.update(pts);
    ASSERT_EQ(nl.offsets().size(), pts.size() + 1);
    for (std::size_t i = 0; i < pts.size(); i += every) {
      std::set<int> got;
      for (std::size_t k = nl.offsets()[i]; k < nl.offsets()[i + 1]; ++k) {
        got.insert(nl.ids()[k]);
        EXPECT_EQ(nl.squaredDistances()[k], (pts[static_cast<std::size_t>(nl.ids()[k])] - pts[i]).squaredNorm());
        if (idOrder && k > nl.offsets()[i]) {
          EXPECT_LT(nl.ids()[k - 1], nl.ids()[k]);
        }
      }
      auto want = bruteRadius(pts, pts[i], 30.0);
      want.erase(static_cast<int>(i));
      ASSERT_EQ(got, want) << "step " << t << " point " << i;
      ASSERT_EQ(nl.offsets()[i + 1] - nl.offsets()[i], want.size());
      double nearest = std::numeric_limits<double>::infinity();
      for (int j : want) nearest = std::min(nearest, (pts[static_cast<std::size_t>(j)] - pts[i]).norm());
      EXPECT_EQ(nl.nearestDistances()[i], nearest) << "step " << t << " point " << i;
    }
    for (auto& p : pts) p += Vec3(step(rng), step(rng), step(rng));
  }
}
}  // namespace

TEST(NeighborList, CandidateListsExactAtEveryStepOfARandomWalk) {
  NeighborList nl(30.0, 1.5);
  ASSERT_GT(300u, NeighborList::kDenseUpTo);
  checkRandomWalk(nl, randomPoints(300, 80.0, 3), 11, false);
  EXPECT_GT(nl.rebuilds(), 1);
  EXPECT_LT(nl.rebuilds(), 60);
}

TEST(NeighborList, AllPairsExactAtEveryStepOfARandomWalk) {
  NeighborList nl(30.0, 1.5);
  ASSERT_LE(100u, NeighborList::kDenseUpTo);
  checkRandomWalk(nl, randomPoints(100, 60.0, 5), 1, true);
  EXPECT_EQ(nl.rebuilds(), 0);  // all pairs: no candidate lists to rebuild
}

TEST(NeighborList, BothModesAgreeAndSwitchWithTheSize) {
  // The same points through both modes: equal lists as sets with equal bits; then one list
  // object fed sizes on both sides of its dense limit, as a swarm that grows and shrinks.
  for (std::size_t n : {0u, 1u, 2u, 40u, 127u}) {
    auto pts = randomPoints(n, 50.0, 7 + n);
    if (n > 2) pts[1] = pts[0];  // coincident points are neighbours at distance 0
    NeighborList dense(30.0, 1.5), lists(30.0, 1.5, 0);
    dense.update(pts);
    lists.update(pts);
    ASSERT_EQ(dense.ids().size(), lists.ids().size()) << n;
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<std::pair<int, double>> a, b;
      for (std::size_t k = dense.offsets()[i]; k < dense.offsets()[i + 1]; ++k)
        a.emplace_back(dense.ids()[k], dense.squaredDistances()[k]);
      for (std::size_t k = lists.offsets()[i]; k < lists.offsets()[i + 1]; ++k)
        b.emplace_back(lists.ids()[k], lists.squaredDistances()[k]);
      std::sort(b.begin(), b.end());
      EXPECT_EQ(a, b) << "n " << n << " point " << i;
      EXPECT_EQ(dense.nearestDistances()[i], lists.nearestDistances()[i]);
    }
  }
  NeighborList nl(30.0, 1.5, 50);
  for (std::size_t n : {40u, 80u, 30u, 90u}) {
    const auto pts = randomPoints(n, 70.0, 20 + n);
    nl.update(pts);
    for (std::size_t i = 0; i < n; ++i) {
      auto want = bruteRadius(pts, pts[i], 30.0);
      want.erase(static_cast<int>(i));
      const std::set<int> got(nl.ids().begin() + static_cast<std::ptrdiff_t>(nl.offsets()[i]),
                              nl.ids().begin() + static_cast<std::ptrdiff_t>(nl.offsets()[i + 1]));
      ASSERT_EQ(got, want) << "n " << n << " point " << i;
    }
  }
}
