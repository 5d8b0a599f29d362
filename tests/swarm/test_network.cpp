// Hop counts over the real unit-disk graph, against a brute-force BFS.
#include "vmcs/swarm/network.hpp"

#include <gtest/gtest.h>

#include <queue>
#include <random>

using namespace vmcs::swarm;

namespace {
std::vector<int> bruteHops(const std::vector<Vec3>& p, const Vec3& g, double r) {
  std::vector<int> h(p.size(), -1);
  std::queue<std::size_t> q;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if ((p[i] - g).norm() < r) {
      h[i] = 1;
      q.push(i);
    }
  }
  while (!q.empty()) {
    const std::size_t u = q.front();
    q.pop();
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (h[j] < 0 && (p[j] - p[u]).norm() < r) {
        h[j] = h[u] + 1;
        q.push(j);
      }
    }
  }
  return h;
}
}  // namespace

TEST(TrueHops, Chain) {
  const std::vector<Vec3> p{Vec3(10, 0, 0), Vec3(35, 0, 0), Vec3(60, 0, 0), Vec3(200, 0, 0)};
  SpatialIndex idx;
  idx.build(p);
  std::vector<int> h;
  computeTrueHops(p, idx, Vec3::Zero(), 30.0, h);
  EXPECT_EQ(h, (std::vector<int>{1, 2, 3, -1}));
}

TEST(TrueHops, LinkIsStrictlyInsideRange) {
  const std::vector<Vec3> p{Vec3(30, 0, 0)};
  SpatialIndex idx;
  idx.build(p);
  std::vector<int> h;
  computeTrueHops(p, idx, Vec3::Zero(), 30.0, h);
  EXPECT_EQ(h[0], -1);
}

TEST(TrueHops, MatchesBruteForceOnRandomSwarms) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Rng rng = makeStream(seed, 7);
    std::uniform_real_distribution<double> u(0.0, 150.0);
    std::vector<Vec3> p(200);
    for (auto& x : p) x = Vec3(u(rng), u(rng), 0.3 * u(rng));
    SpatialIndex idx;
    idx.build(p);
    std::vector<int> h;
    const Vec3 g(75, 75, 20);
    computeTrueHops(p, idx, g, 20.0, h);
    EXPECT_EQ(h, bruteHops(p, g, 20.0)) << "seed " << seed;
  }
}
