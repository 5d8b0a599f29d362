// The centralized baseline: eq. 20 delays with Bianchi's model, assignment, relays.
#include "vmcs/baselines/centralized.hpp"
#include "vmcs/baselines/delay.hpp"
#include "vmcs/mapping/environment.hpp"
#include "vmcs/mapping/sensed_map.hpp"
#include "vmcs/swarm/network.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace vmcs;
using swarm::Vec3;

TEST(Bianchi, OneStationHandValue) {
  // n = 1: no collisions, tau = 2 / (W + 1); delay = sigma (1 - tau) / tau + T_s.
  const baselines::BianchiParams b;
  const auto r = baselines::solveBianchi(1, b);
  const double tau = 2.0 / 33.0;
  EXPECT_NEAR(r.tau, tau, 1e-12);
  EXPECT_NEAR(r.p, 0.0, 1e-12);
  // T_s = (272 + 128 + 8184) us + 28 + 1 + (112 + 128) + 128 + 1 us = 8982 us.
  EXPECT_NEAR(r.successTime, 8982e-6, 1e-12);
  EXPECT_NEAR(r.oneHopDelay, 50e-6 * (1 - tau) / tau + 8982e-6, 1e-12);
}

TEST(Bianchi, FixedPointHoldsAndDelayGrowsWithContention) {
  const baselines::BianchiParams b;
  double prev = 0.0;
  for (int n : {2, 5, 11, 21, 51}) {
    const auto r = baselines::solveBianchi(n, b);
    EXPECT_NEAR(r.p, 1.0 - std::pow(1.0 - r.tau, n - 1), 1e-9) << n;
    const double W = b.cwMin, m = b.maxBackoffStage, p = r.p;
    EXPECT_NEAR(r.tau, 2 * (1 - 2 * p) / ((1 - 2 * p) * (W + 1) + p * W * (1 - std::pow(2 * p, m))), 1e-12);
    EXPECT_GT(r.oneHopDelay, prev);
    EXPECT_GT(r.throughput, 0.5);  // Bianchi's Fig. 6 range for these parameters
    EXPECT_LT(r.throughput, 0.9);
    prev = r.oneHopDelay;
  }
  EXPECT_THROW((void)baselines::solveBianchi(0, b), std::invalid_argument);
}

TEST(Eq20, DelayIsOneHopTimesHops) {
  EXPECT_DOUBLE_EQ(baselines::commandDelay(0.02, 3), 0.06);
  EXPECT_DOUBLE_EQ(baselines::commandDelay(0.02, 1), 0.02);
  swarm::Scenario s;
  s.options<baselines::DelayOptions>().model = baselines::DelayModel::None;
  EXPECT_EQ(baselines::oneHopDelay(s), 0.0);
  s.options<baselines::DelayOptions>().model = baselines::DelayModel::Fixed;
  s.options<baselines::DelayOptions>().fixedOneHop = 0.03;
  EXPECT_EQ(baselines::oneHopDelay(s), 0.03);
  s.options<baselines::DelayOptions>().model = baselines::DelayModel::Bianchi;
  EXPECT_NEAR(baselines::oneHopDelay(s), baselines::solveBianchi(s.uvs.count + 1).oneHopDelay, 1e-15);
}

namespace {
/// A tiny hand-driven world: positions move by the commanded velocities, the real hop
/// counts come from the unit-disk graph, targets are fixed.
struct MiniWorld {
  std::vector<Vec3> pos;
  std::vector<double> load;
  std::vector<int> hops;
  std::vector<swarm::TargetBroadcast> targets;
  Vec3 station = Vec3::Zero();
  double range = 30.0, t = 0.0, dt = 0.01;
  const mapping::SensedMap* stationMap = nullptr;  // routes.map sensed
  std::vector<swarm::Observation> observations;    // empty: the scheme gets none
  swarm::WorldView view() {
    swarm::SpatialIndex idx;
    idx.build(pos);
    swarm::computeTrueHops(pos, idx, station, range, hops);
    swarm::WorldView w;
    w.time = t;
    w.uvPositions = pos;
    w.uvLoads = load;
    w.uvTrueHops = hops;
    w.targets = targets;
    w.station = station;
    w.capacity = 100;
    w.commRange = range;
    w.stationMap = stationMap;
    return w;
  }
  void step(baselines::CentralizedController& c) {
    const swarm::WorldView w = view();
    swarm::StepContext ctx;
    ctx.time = t;
    ctx.dt = dt;
    ctx.world = &w;
    ctx.observations = observations;
    std::vector<swarm::Operation> ops(pos.size());
    c.decide(ctx, ops);
    for (std::size_t i = 0; i < pos.size(); ++i) pos[i] += dt * ops[i].velocity;
    t += dt;
  }
};
swarm::Scenario fixedDelay(int n, double oneHop) {
  swarm::Scenario s;
  s.uvs.count = n;
  s.uvs.capacity = 100;  // the MiniWorld's C_max
  s.options<baselines::DelayOptions>().model = baselines::DelayModel::Fixed;
  s.options<baselines::DelayOptions>().fixedOneHop = oneHop;
  return s;
}
}  // namespace

TEST(Centralized, AssignsEachUvItsNearestTargetAfterTheDelay) {
  MiniWorld m;
  m.pos = {Vec3(5, 0, 0), Vec3(-5, 0, 0), Vec3(0, 25, 0), Vec3(28, 0, 0)};
  m.load.assign(4, 0.0);
  m.targets = {{0, Vec3(20, 0, 0), 300}, {1, Vec3(-20, 0, 0), 300}, {2, Vec3(0, 28, 5), 300}};
  auto s = fixedDelay(4, 0.05);
  baselines::CentralizedController c(s);
  c.reset({4, 1, 0.01});
  m.step(c);                                                                       // commands issued at t = 0
  for (int i = 0; i < 4; ++i) EXPECT_EQ(c.task(i), baselines::CentralTask::Idle);  // still in flight
  while (m.t < 0.05 - 1e-9) m.step(c);
  m.step(c);  // t = 0.05: 1-hop commands have arrived
  EXPECT_EQ(c.targetOf(0), 0);
  EXPECT_EQ(c.targetOf(1), 1);
  EXPECT_EQ(c.targetOf(2), 2);
  EXPECT_EQ(c.targetOf(3), 0);  // nearest, even if another UV has it
  EXPECT_EQ(c.task(0), baselines::CentralTask::ToTarget);
  EXPECT_EQ(c.commandsSent(), 4);
}

TEST(Centralized, FullUvReturnsWithoutDelayAndIsReassignedAfterUnloading) {
  MiniWorld m;
  m.pos = {Vec3(10, 0, 0)};
  m.load = {100.0};  // full
  m.targets = {{0, Vec3(20, 0, 0), 300}};
  baselines::CentralizedController c(fixedDelay(1, 0.5));
  c.reset({1, 1, 0.01});
  m.step(c);
  EXPECT_EQ(c.task(0), baselines::CentralTask::Return);  // at once, no 0.5 s delay
  m.load = {0.0};                                        // unloaded at the station
  m.step(c);
  EXPECT_EQ(c.task(0), baselines::CentralTask::Idle);
  for (int k = 0; k < 60; ++k) m.step(c);
  EXPECT_EQ(c.task(0), baselines::CentralTask::ToTarget);
}

TEST(Centralized, ARelayRestoresALostRoute) {
  MiniWorld m;
  // UV 0 flies to a target 45 m out (beyond D_n = 30 m); UV 1 works at a target next to
  // the station. (Loads do not change in this harness, so UV 1 stays busy there.)
  m.pos = {Vec3(25, 0, 0), Vec3(-4, 0, 0)};
  m.load = {0.0, 0.0};
  m.targets = {{0, Vec3(45, 0, 0), 300}, {1, Vec3(-5, 0, 0), 300}};
  baselines::CentralizedController c(fixedDelay(2, 0.02));
  c.reset({2, 1, 0.01});
  bool held = false, relayed = false, restored = false;
  for (int k = 0; k < 600; ++k) {
    m.step(c);
    held = held || c.task(0) == baselines::CentralTask::Hold;
    relayed = relayed || c.task(1) == baselines::CentralTask::Relay;
    if (held && relayed && c.task(0) == baselines::CentralTask::ToTarget && m.hops[0] > 0) restored = true;
  }
  EXPECT_TRUE(held) << "UV 0 never lost its route";
  EXPECT_TRUE(relayed) << "no relay was sent";  // no idle UV: the random pick took UV 1
  EXPECT_TRUE(restored) << "the route was not restored";
  EXPECT_LT((m.pos[0] - Vec3(45, 0, 0)).norm(), 1e-6);  // UV 0 reached its target
  EXPECT_EQ(m.hops[0], 2);                              // through the relay
  EXPECT_EQ(c.relayFor(1), 0);
  EXPECT_LT((m.pos[1] - Vec3(15, 0, 0)).norm(), 0.5);  // midway between the station and the held UV
}

// faults.message_loss: a command crossing h hops arrives with probability (1 - p)^h; a lost
// one changes nothing, and the station sends again once it sees no effect.
TEST(Centralized, LostCommandsChangeNothingAndAreSentAgain) {
  MiniWorld m;
  m.pos = {Vec3(5, 0, 0), Vec3(-5, 0, 0)};
  m.load.assign(2, 0.0);
  m.targets = {{0, Vec3(20, 0, 0), 300}};
  auto s = fixedDelay(2, 0.05);
  s.faults.messageLoss = 1.0;  // every command lost
  baselines::CentralizedController lossy(s);
  lossy.reset({2, 1, 0.01});
  for (int k = 0; k < 50; ++k) m.step(lossy);
  EXPECT_EQ(lossy.task(0), baselines::CentralTask::Idle);     // nothing ever arrived
  EXPECT_GT(lossy.commandsSent(), 2);                         // sent again after each loss
  EXPECT_EQ(lossy.commandsLost(), lossy.commandsSent() - 2);  // the last two are still in flight

  MiniWorld m2;
  m2.pos = {Vec3(5, 0, 0), Vec3(-5, 0, 0)};
  m2.load.assign(2, 0.0);
  m2.targets = m.targets;
  s.faults.messageLoss = 0.5;
  baselines::CentralizedController half(s);
  half.reset({2, 1, 0.01});
  for (int k = 0; k < 400 && half.task(0) != baselines::CentralTask::ToTarget; ++k) m2.step(half);
  EXPECT_EQ(half.task(0), baselines::CentralTask::ToTarget);  // it gets through in the end
}

TEST(Centralized, AFailedUvIsNeitherCommandedNorARelay) {
  MiniWorld m;
  m.pos = {Vec3(5, 0, 0), Vec3(-5, 0, 0)};
  m.load.assign(2, 0.0);
  m.targets = {{0, Vec3(20, 0, 0), 300}};
  auto s = fixedDelay(2, 0.0);
  baselines::CentralizedController c(s);
  c.reset({2, 1, 0.01});
  const std::vector<std::uint8_t> failed{1, 0};
  for (int k = 0; k < 5; ++k) {
    swarm::WorldView w = m.view();
    w.uvFailed = failed;
    swarm::StepContext ctx;
    ctx.time = m.t;
    ctx.dt = m.dt;
    ctx.world = &w;
    std::vector<swarm::Operation> ops(2);
    c.decide(ctx, ops);
    EXPECT_EQ(ops[0].velocity, Vec3::Zero());
    m.t += m.dt;
  }
  EXPECT_EQ(c.task(0), baselines::CentralTask::Idle);
  EXPECT_EQ(c.task(1), baselines::CentralTask::ToTarget);
}

namespace {
/// A wall the station learns: the face x = 10 of a slab over y in [0, 7] (a gap above y = 7),
/// z in [0, 6], as one scan of hits from (8, 3.5, 3) into @p m.
void revealWall(mapping::SensedMap& m) {
  std::vector<Vec3> hits;
  for (double y = 0.05; y < 7.0; y += 0.1)
    for (double z = 0.05; z < 6.0; z += 0.1) hits.emplace_back(10.0, y, z);
  m.insertScan(Vec3(8, 3.5, 3), hits, {}, 12.0);
}
/// Whether a body of radius @p r at @p p overlaps that slab.
bool inWall(const Vec3& p, double r) {
  const Vec3 lo(10.0, 0.0, 0.0), hi(10.5, 7.0, 6.0);
  return (p.cwiseMax(lo).cwiseMin(hi) - p).norm() < r;
}
/// One UV at (@p x, 3.5, 3) of a 20 x 10 x 6 m open world, its target at (18, 3.5, 3), the
/// OMPL scheme planning on the station's sensed map (empty until a test fills it; copies every
/// 0.5 s; 5 m/s; no command delay).
struct SensedRoutes {
  explicit SensedRoutes(double x) : c(scenario(), options(world)) {
    m.pos = {Vec3(x, 3.5, 3)};
    m.load = {0.0};
    m.station = Vec3(1, 3.5, 3);
    m.targets = {{0, Vec3(18, 3.5, 3), 50.0}};
    m.stationMap = &sensed;
  }
  static swarm::Scenario scenario() {
    swarm::Scenario s = fixedDelay(1, 0.0);
    s.uvs.maxSpeed = 5.0;
    return s;
  }
  static baselines::RouteOptions options(const mapping::Environment& env) {
    baselines::RouteOptions r;
    r.env = &env;
    r.planning.map = baselines::RouteMap::Sensed;
    r.planning.mapUpdateInterval = 0.5;
    r.bodyRadius = 0.5 + 0.125;
    r.uvRadius = 0.5;
    return r;
  }
  const mapping::OpenSpace world{mapping::Aabb{Vec3(0, 0, 0), Vec3(20, 10, 6)}};
  mapping::SensedMap sensed{0.5};
  baselines::CentralizedController c;
  MiniWorld m;
};
}  // namespace

// routes.map sensed: the first route goes straight through space nobody has seen; once the
// station's map shows a wall across it, the next copy of the map blocks the route and the UV
// is sent around the wall, through the gap, to its target.
TEST(CentralizedOmpl, ReplansWhenTheSensedMapShowsAnObstacleOnTheRoute) {
  SensedRoutes f(2.0);
  baselines::CentralizedController& c = f.c;
  MiniWorld& m = f.m;
  mapping::SensedMap& sensed = f.sensed;
  c.reset({1, 7, m.dt});
  m.step(c);
  m.step(c);  // the command has arrived (no delay): a straight route
  EXPECT_EQ(c.task(0), baselines::CentralTask::ToTarget);
  EXPECT_EQ(c.routesPlanned(), 1);
  EXPECT_EQ(c.mapUpdates(), 1);
  // What recordings read (Controller::route): the route, its plan count and why it was made.
  swarm::RouteView v = c.route(0);
  ASSERT_NE(v.waypoints, nullptr);
  EXPECT_EQ(v.plans, 1U);
  EXPECT_STREQ(v.reason, "new goal");
  ASSERT_GE(v.waypoints->size(), 2U);
  EXPECT_LT((v.waypoints->back() - Vec3(18, 3.5, 3)).norm(), 1e-9);
  EXPECT_EQ(c.route(1).waypoints, nullptr);  // no such UV: no route
  for (int k = 0; k < 50; ++k) m.step(c);    // 0.5 s at 5 m/s: 2.5 m on, toward the wall
  EXPECT_NEAR(m.pos[0].y(), 3.5, 1e-6);
  revealWall(sensed);
  bool wentAround = false;
  for (int k = 0; k < 1000 && (m.pos[0] - Vec3(18, 3.5, 3)).norm() > 1e-6; ++k) {
    m.step(c);
    ASSERT_FALSE(inWall(m.pos[0], 0.5)) << "t " << m.t << " at " << m.pos[0].transpose();
    wentAround = wentAround || (m.pos[0].x() > 9.0 && m.pos[0].x() < 11.5 && m.pos[0].y() > 7.0);
  }
  EXPECT_TRUE(wentAround);
  EXPECT_LT((m.pos[0] - Vec3(18, 3.5, 3)).norm(), 1e-6) << "reached the target";
  EXPECT_EQ(c.mapUpdates(), 2);     // one more copy: only the wall's scan changed the map
  EXPECT_EQ(c.routesPlanned(), 2);  // and one replan
  EXPECT_EQ(c.sensorStops(), 0);
  v = c.route(0);
  EXPECT_EQ(v.plans, 2U);
  EXPECT_STREQ(v.reason, "blocked");
}

// A UV's own sensor stops it short of an obstacle the station has not mapped (its route runs
// through it); one the station's copy holds does not stop it (the route is planned around it).
TEST(CentralizedOmpl, AUvStopsShortOfWhatOnlyItsOwnSensorSees) {
  SensedRoutes f(8.96);
  baselines::CentralizedController& c = f.c;
  MiniWorld& m = f.m;
  mapping::SensedMap& sensed = f.sensed;
  // The wall's face point the UV's sensor hit, 1.04 m ahead: the body (0.5 m) plus one cell
  // (0.5 m) reach it within the next step's move (5 cm).
  const std::vector<swarm::WeightedPoint> hit{{Vec3(10.0, 3.5, 3.0), 1.0}};
  m.observations.resize(1);
  m.observations[0].position = m.pos[0];
  m.observations[0].obstacles = hit;
  c.reset({1, 7, m.dt});
  for (int k = 0; k < 5; ++k) {
    m.observations[0].position = m.pos[0];
    m.step(c);
  }
  EXPECT_EQ(m.pos[0], Vec3(8.96, 3.5, 3)) << "stopped where it was";
  EXPECT_EQ(c.sensorStops(), 4);  // every step after the first (which sends the command)
  // Once the station's map holds that cell (the next copy, within 0.5 s), the UV is replanned
  // around the wall and no longer stopped by the point.
  revealWall(sensed);
  while (c.mapUpdates() < 2 && m.t < 1.0) {
    m.observations[0].position = m.pos[0];
    m.step(c);
  }
  ASSERT_EQ(c.mapUpdates(), 2);
  const long long stops = c.sensorStops();
  for (int k = 0; k < 100; ++k) {
    m.observations[0].position = m.pos[0];
    m.step(c);
  }
  EXPECT_EQ(c.sensorStops(), stops);
  EXPECT_GT((m.pos[0] - Vec3(8.96, 3.5, 3)).norm(), 1.0) << "moving again";
  EXPECT_FALSE(inWall(m.pos[0], 0.5));
}
