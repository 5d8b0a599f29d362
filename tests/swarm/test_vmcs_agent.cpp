// The VMCS agent runs the tested equations: on random observations its potentials are
// bit-identical to the pure functions of potentials.hpp (eq. 2-8) with the project's
// rules (full UVs ignore targets, idle return) applied to their inputs, and its command is
// eq. 1 of that sum.
#include "vmcs/swarm/operation.hpp"
#include "vmcs/swarm/potentials.hpp"
#include "vmcs/swarm/scenario.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

using namespace vmcs::swarm;

namespace {
/// One random situation of a UV at the origin's neighbourhood, and what it observes.
struct Case {
  std::vector<NeighborBroadcast> neighbors;
  std::vector<TargetBroadcast> targets;
  std::vector<WeightedPoint> obstacles;
  Observation obs;
};

Vec3 randomPoint(std::mt19937_64& rng, double radius) {
  std::uniform_real_distribution<double> u(-radius, radius);
  return Vec3(u(rng), u(rng), u(rng));
}

Case randomCase(std::mt19937_64& rng, const VmcsOptions& o) {
  Case c;
  const PotentialOptions& p = o.potentials;
  std::uniform_int_distribution<int> nNb(0, 12), nTg(0, 10), nOb(0, 20);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Vec3 self = Vec3(50, 50, 25) + randomPoint(rng, 5.0);
  for (int k = nNb(rng); k > 0; --k) {  // heard UVs: within D_n, some within D_c
    Vec3 q;
    do q = self + randomPoint(rng, p.commRange);
    while ((q - self).norm() >= p.commRange);
    NeighborBroadcast b;
    b.id = static_cast<UvId>(c.neighbors.size() + 1);
    b.position = q;
    b.hopCount = 1 + static_cast<int>(u01(rng) * 3);
    c.neighbors.push_back(b);
  }
  for (int k = nTg(rng); k > 0; --k) {  // targets near and beyond D_m, some already empty
    TargetBroadcast t;
    t.id = static_cast<TargetId>(c.targets.size());
    t.position = self + randomPoint(rng, 1.3 * p.missionRange);
    t.remaining = u01(rng) < 0.2 ? 0.0 : 100.0 + 400.0 * u01(rng);
    c.targets.push_back(t);
  }
  for (int k = nOb(rng); k > 0; --k) c.obstacles.push_back({self + randomPoint(rng, 1.2 * p.collisionRange), u01(rng)});
  c.obs.self = 0;
  c.obs.position = self;
  c.obs.capacity = p.capacity;
  const double r = u01(rng);  // empty, light, above C_thresh, full
  c.obs.load = r < 0.25 ? 0.0 : r < 0.5 ? 0.5 * p.capacity : r < 0.75 ? 0.97 * p.capacity : p.capacity;
  c.obs.gateway = self + randomPoint(rng, 1.2 * p.commRange);
  c.obs.station = u01(rng) < 0.5 ? c.obs.gateway : self + randomPoint(rng, 40.0);
  c.obs.neighbors = c.neighbors;
  c.obs.targets = c.targets;
  c.obs.obstacles = c.obstacles;
  return c;
}
}  // namespace

TEST(VmcsAgent, PotentialsAreBitIdenticalToThePureFunctions) {
  std::mt19937_64 rng(2026);
  int checked = 0, withEvent = 0, full = 0, idleReturn = 0;
  for (int trial = 0; trial < 400; ++trial) {
    VmcsOptions o;
    o.fullIgnoresTargets = trial % 3 != 0;
    o.returnWhenIdle = trial % 5 != 0;
    std::vector<std::unique_ptr<OperationMapping>> mappings;
    mappings.push_back(makeMapping("move", o));
    const Case c = randomCase(rng, o);
    const Observation& obs = c.obs;
    const PotentialOptions& p = o.potentials;
    VmcsAgent agent(0, &o, &mappings, makeStream(7, streams::kUvDecision, static_cast<std::uint64_t>(trial)));
    Operation op;
    agent.decide(obs, op);

    // Eq. 3-4: sensed points, then every heard UV as a point of weight 1.
    std::vector<WeightedPoint> points = c.obstacles;
    for (const NeighborBroadcast& n : c.neighbors) points.push_back({n.position, 1.0});
    const Vec3 fc = collisionPotential(obs.position, points, p);
    // Eq. 5-7 over M_i (targets with load left; a full UV has none when it ignores them);
    // with idle return, a loaded UV that knows no target within D_m evaluates eq. 6 as full.
    const bool isFull = o.fullIgnoresTargets && obs.load >= obs.capacity * (1.0 - 1e-12);
    std::vector<Vec3> live;
    bool known = false;
    for (const TargetBroadcast& t : c.targets) {
      if (isFull || !(t.remaining > 0.0)) continue;
      live.push_back(t.position);
      known = known || (t.position - obs.position).squaredNorm() < p.missionRange * p.missionRange;
    }
    const double stationLoad = o.returnWhenIdle && !known && obs.load > 0.0 ? obs.capacity : obs.load;
    const Vec3 fm = missionPotential(obs.position, live, obs.station, stationLoad, p);
    // Eq. 8 toward the next hops the agent holds after Algorithm 1.
    std::vector<Vec3> hops;
    for (const std::int32_t h : agent.topology().nextHops.view()) {
      if (h == kGatewayNode) {
        hops.push_back(obs.gateway);
      } else {
        const NeighborBroadcast* n = obs.neighbors.find(h);
        ASSERT_NE(n, nullptr);
        hops.push_back(n->position);
      }
    }
    const Vec3 fn = networkPotential(obs.position, hops, p);

    const PotentialSet& got = agent.lastPotentials();
    ASSERT_EQ(got.collision, fc) << "trial " << trial;
    ASSERT_EQ(got.mission, fm) << "trial " << trial;
    ASSERT_EQ(got.network, fn) << "trial " << trial;
    const PotentialSet pure{fc, fm, fn};
    ASSERT_EQ(op.velocity, moveVelocity(totalPotential(pure, p), o.move)) << "trial " << trial;  // eq. 2, eq. 1
    ++checked;
    withEvent += agent.lastEvent() != TopologyEvent::None;
    full += isFull;
    idleReturn += stationLoad != obs.load;
  }
  EXPECT_EQ(checked, 400);
  // The random cases exercise every rule: topology changes, full UVs, idle return.
  EXPECT_GT(withEvent, 20);
  EXPECT_GT(full, 20);
  EXPECT_GT(idleReturn, 20);
}

// D_o (vmcsOptionsFor): the body radius plus t_o at V_max, never below
// vmcs.obstacle_range_min_radii body radii; t_o = 0 leaves it to D_c (obstacleRange()).
TEST(VmcsOptions, TheObstacleRangeFollowsTheSpeedDownToItsFloor) {
  Scenario s;
  s.uvs.bodyRadius = 0.5;
  s.uvs.maxSpeed = 20.0;
  EXPECT_DOUBLE_EQ(vmcsOptionsFor(s).potentials.obstacleRange, 0.5 + 0.3 * 20.0);  // 6.5 m: the horizon
  s.uvs.maxSpeed = 2.0;
  EXPECT_DOUBLE_EQ(vmcsOptionsFor(s).potentials.obstacleRange, 4.0 * 0.5);  // 1.1 m by the horizon: the floor
  s.options<VmcsOptions>().obstacleRangeMinRadii = 0.0;
  EXPECT_DOUBLE_EQ(vmcsOptionsFor(s).potentials.obstacleRange, 0.5 + 0.3 * 2.0);
  s.options<VmcsOptions>().obstacleRangeMinRadii = 4.0;
  s.options<VmcsOptions>().obstacleHorizon = 0.0;  // the paper's reading: D_c
  EXPECT_EQ(vmcsOptionsFor(s).potentials.obstacleRange, 0.0);
  EXPECT_EQ(obstacleRange(vmcsOptionsFor(s).potentials), s.options<VmcsOptions>().potentials.collisionRange);
}
