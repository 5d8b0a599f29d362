// Whole missions: load conservation, determinism, completion, limits, decentralization.
#include "vmcs/swarm/simulator.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>

using namespace vmcs::swarm;
using vmcs::mapping::OpenSpace;

namespace {
Scenario defaults(std::uint64_t seed = 1) {
  Scenario s;
  s.seed = seed;
  return s;
}
}  // namespace

TEST(Simulator, LoadIsConservedAtEveryStep) {
  const Scenario s = defaults(3);
  const OpenSpace env(s.world.size);
  VmcsController c(vmcsOptionsFor(s));
  Simulator sim(s, env, c);
  long long steps = 0;
  double maxCarried = 0.0;
  while (!sim.done()) {
    sim.step();
    ++steps;
    const LoadLedger l = sim.ledger();
    ASSERT_NEAR(l.spawned, l.remaining + l.carried + l.delivered, 1e-9 * std::max(1.0, l.spawned)) << "step " << steps;
    for (const UvState& u : sim.uvs()) {
      ASSERT_GE(u.load, 0.0);
      ASSERT_LE(u.load, s.uvs.capacity + 1e-9);
      maxCarried = std::max(maxCarried, u.load);
    }
    for (const TargetState& t : sim.targets()) ASSERT_GE(t.remaining, 0.0);
  }
  EXPECT_GT(sim.ledger().spawned, 0.0);
  EXPECT_GT(maxCarried, 0.0);  // the mission actually moved load
}

TEST(Simulator, DefaultMissionCompletesWithAllLoadDelivered) {
  const Scenario s = defaults(1);  // the embedded default scenario
  const OpenSpace env(s.world.size);
  VmcsController c(vmcsOptionsFor(s));
  Simulator sim(s, env, c);
  sim.run();
  const RunSummary r = sim.summary();
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(r.endReason, "completed");
  ASSERT_TRUE(r.completionTime.has_value());
  EXPECT_GT(*r.completionTime, s.mission.spawnTime);
  EXPECT_LT(*r.completionTime, s.time.timeout);
  EXPECT_EQ(r.numTargets, s.mission.targetCount);
  EXPECT_NEAR(r.deliveredLoad, r.totalLoad, 1e-9 * r.totalLoad);
  EXPECT_EQ(r.remainingLoad, 0.0);
  EXPECT_EQ(r.carriedLoad, 0.0);
  ASSERT_TRUE(r.targetsEmptyTime.has_value());
  EXPECT_LE(*r.targetsEmptyTime, *r.completionTime);
  EXPECT_GE(r.totalLoad, s.mission.loadMin * s.mission.targetCount);
  EXPECT_LE(r.totalLoad, s.mission.loadMax * s.mission.targetCount);
  EXPECT_GT(r.connectivityFraction, 0.5);
  EXPECT_GT(r.jainFairness, 0.0);
  EXPECT_LE(r.jainFairness, 1.0);
}

TEST(Simulator, SameSeedSameRunDifferentSeedDifferentRun) {
  auto runOnce = [](std::uint64_t seed) {
    const Scenario s = defaults(seed);
    const OpenSpace env(s.world.size);
    VmcsController c(vmcsOptionsFor(s));
    Simulator sim(s, env, c);
    sim.run();
    std::vector<double> trace;
    for (const UvSample& u : sim.uvSeries())
      trace.insert(trace.end(), {u.position.x(), u.position.y(), u.position.z(), u.load});
    return std::make_pair(sim.summary(), trace);
  };
  const auto a = runOnce(5), b = runOnce(5), c = runOnce(6);
  EXPECT_EQ(a.second, b.second);  // bit-identical trajectories
  EXPECT_EQ(a.first.completionTime, b.first.completionTime);
  EXPECT_EQ(a.first.perUvCollected, b.first.perUvCollected);
  EXPECT_NE(a.second, c.second);
}

TEST(Simulator, UvsStartNearTheGatewayAndTargetsAppearOnTime) {
  Scenario s = defaults(2);
  const OpenSpace env(s.world.size);
  VmcsController c(vmcsOptionsFor(s));
  Simulator sim(s, env, c);
  for (const UvState& u : sim.uvs()) EXPECT_LE((u.position - s.gatewayPosition()).norm(), s.uvs.startRadius + 1e-9);
  while (sim.time() < s.mission.spawnTime - 1e-9) {
    EXPECT_TRUE(sim.targets().empty());
    sim.step();
  }
  sim.step();
  ASSERT_EQ(static_cast<int>(sim.targets().size()), s.mission.targetCount);
  for (const TargetState& t : sim.targets()) {
    EXPECT_NEAR(t.spawnTime, s.mission.spawnTime, 1e-9);
    EXPECT_GE(t.initialLoad, s.mission.loadMin);
    EXPECT_LE(t.initialLoad, s.mission.loadMax);
  }
}

TEST(Simulator, ContinuousScheduleSpawnsEveryInterval) {
  Scenario s = defaults(4);
  s.mission.schedule = TargetSchedule::Continuous;
  s.mission.interval = 0.5;
  s.mission.spawnTime = 2.0;
  s.time.timeout = 10.0;
  const OpenSpace env(s.world.size);
  VmcsController c(vmcsOptionsFor(s));
  Simulator sim(s, env, c);
  sim.run();
  ASSERT_EQ(sim.targets().size(), 16u);  // t = 2.0, 2.5, ..., 9.5
  for (std::size_t k = 0; k < sim.targets().size(); ++k) {
    EXPECT_NEAR(sim.targets()[k].spawnTime, 2.0 + 0.5 * static_cast<double>(k), 1e-9);
  }
  EXPECT_FALSE(sim.summary().completed);
  EXPECT_EQ(sim.summary().endReason, "duration");
}

namespace {
/// A scheme that always commands an absurd velocity toward +x.
class Runaway final : public Controller {
 public:
  void decide(const StepContext& ctx, std::span<Operation> ops) override {
    for (std::size_t i = 0; i < ctx.observations.size(); ++i) ops[i].velocity = Vec3(1e6, 0, 0);
  }
  std::string name() const override { return "runaway"; }
};
}  // namespace

TEST(Simulator, EnforcesMaxSpeedAndTheWorldBox) {
  Scenario s = defaults(1);
  s.time.timeout = 5.0;
  const OpenSpace env(s.world.size);
  Runaway c;
  Simulator sim(s, env, c);
  Vec3 before = sim.uvs()[0].position;
  sim.step();
  EXPECT_NEAR((sim.uvs()[0].position - before).norm(), s.uvs.maxSpeed * s.time.dt, 1e-9);
  sim.run();
  for (const UvState& u : sim.uvs()) {
    EXPECT_NEAR(u.position.x(), s.world.size.x() - s.uvs.bodyRadius, 1e-9);  // stopped at the wall
    EXPECT_TRUE(env.isFree(u.position, s.uvs.bodyRadius));
  }
}

TEST(Simulator, RejectsAnUnplaceableSwarm) {
  Scenario s = defaults(1);
  s.uvs.count = 500;
  s.uvs.startRadius = 1.0;
  s.uvs.startSpacing = 1.0;  // 500 UVs 1 m apart do not fit in a 1 m ball
  const OpenSpace env(s.world.size);
  VmcsController c(vmcsOptionsFor(s));
  EXPECT_THROW(Simulator(s, env, c), std::invalid_argument);
}

// Decentralization: an agent's decision is a function of the stream of its own
// Observations only. A real mission is recorded (every observation of one UV, deep-copied,
// and its operation); a fresh controller that is given only those observations, with
// every other UV's observation emptied and no ground truth, reproduces each of the UV's
// operations bit for bit. And the decision does depend on what the observation holds:
// moving one heard neighbour changes it.
namespace {
struct ObservationCopy {
  Observation obs;
  std::vector<NeighborBroadcast> neighbors;
  std::vector<TargetBroadcast> targets;
  std::vector<WeightedPoint> obstacles;
  void bind() {
    obs.neighbors = NeighborView(neighbors);
    obs.targets = targets;
    obs.obstacles = obstacles;
  }
};
ObservationCopy deepCopy(const Observation& o) {
  ObservationCopy c;
  c.obs = o;
  for (std::size_t k = 0; k < o.neighbors.size(); ++k) c.neighbors.push_back(o.neighbors[k]);
  c.targets.assign(o.targets.begin(), o.targets.end());
  c.obstacles.assign(o.obstacles.begin(), o.obstacles.end());
  c.bind();
  return c;
}
/// VMCS, recording what UV `watched` observed and decided at every step.
class Recorder final : public Controller {
 public:
  Recorder(VmcsOptions o, UvId watched) : inner_(std::move(o)), watched_(watched) {}
  void reset(const MissionInfo& info) override { inner_.reset(info); }
  void decide(const StepContext& ctx, std::span<Operation> ops) override {
    inner_.decide(ctx, ops);
    seen.push_back(deepCopy(ctx.observations[static_cast<std::size_t>(watched_)]));
    decided.push_back(ops[static_cast<std::size_t>(watched_)]);
    times.push_back(ctx.time);
  }
  [[nodiscard]] TopologyState broadcastState(UvId id) const override { return inner_.broadcastState(id); }
  std::vector<ObservationCopy> seen;
  std::vector<Operation> decided;
  std::vector<double> times;

 private:
  VmcsController inner_;
  UvId watched_;
};

/// 12 UVs in open space for @p timeout s, UV 5's observations and decisions recorded.
std::unique_ptr<Recorder> recordMission(Scenario& s, double timeout) {
  s.uvs.count = 12;
  s.time.timeout = timeout;
  const OpenSpace env(s.world.size);
  auto rec = std::make_unique<Recorder>(vmcsOptionsFor(s), 5);
  Simulator sim(s, env, *rec);
  sim.run();
  return rec;
}
}  // namespace

TEST(Decentralization, OwnObservationsAloneReproduceEveryDecision) {
  Scenario s = defaults(11);
  s.mission.targetCount = 6;
  const auto recorded = recordMission(s, 12.0);
  const Recorder& rec = *recorded;
  const UvId watched = 5;
  ASSERT_GT(rec.seen.size(), 1000u);
  std::size_t withNeighbors = 0, withTargets = 0;
  for (const auto& c : rec.seen) {
    withNeighbors += c.neighbors.empty() ? 0 : 1;
    withTargets += c.targets.empty() ? 0 : 1;
  }
  ASSERT_GT(withNeighbors, 100u);  // the watched UV heard others: there was something to leak
  ASSERT_GT(withTargets, 100u);

  VmcsController replay(vmcsOptionsFor(s));
  MissionInfo info;
  info.numUvs = s.uvs.count;
  info.seed = s.seed;
  info.dt = s.time.dt;
  replay.reset(info);
  std::vector<Observation> obs(static_cast<std::size_t>(s.uvs.count));  // the others: empty
  std::vector<Operation> ops(obs.size());
  for (std::size_t k = 0; k < rec.seen.size(); ++k) {
    obs[static_cast<std::size_t>(watched)] = rec.seen[k].obs;
    StepContext ctx;
    ctx.time = rec.times[k];
    ctx.dt = s.time.dt;
    ctx.observations = obs;
    ctx.world = nullptr;  // no ground truth
    replay.decide(ctx, ops);
    ASSERT_EQ(ops[static_cast<std::size_t>(watched)].velocity, rec.decided[k].velocity) << "step " << k;
  }
}

TEST(Decentralization, DecisionChangesWithWhatTheObservationHolds) {
  Scenario s = defaults(11);
  const auto recorded = recordMission(s, 6.0);
  const Recorder& rec = *recorded;
  const UvId watched = 5;
  // At each step where the UV heard a neighbour inside D_c, moving that neighbour changes
  // the decision (eq. 3); at least one such step exists.
  const double dc = vmcsOptionsFor(s).potentials.collisionRange;
  std::size_t changed = 0, tried = 0;
  for (std::size_t k = 0; k < rec.seen.size() && tried < 50; ++k) {
    ObservationCopy c = rec.seen[k];
    auto near = std::find_if(c.neighbors.begin(), c.neighbors.end(), [&](const NeighborBroadcast& b) {
      return (b.position - c.obs.position).norm() < 0.5 * dc;
    });
    if (near == c.neighbors.end()) continue;
    ++tried;
    // Two agents with the same history: one sees the neighbour where it was, one 1 m away.
    std::vector<std::unique_ptr<OperationMapping>> maps;
    const VmcsOptions o = vmcsOptionsFor(s);
    maps.push_back(makeMapping("move", o));
    VmcsAgent a(watched, &o, &maps, makeStream(s.seed, streams::kUvDecision, static_cast<std::uint64_t>(watched)));
    VmcsAgent b(watched, &o, &maps, makeStream(s.seed, streams::kUvDecision, static_cast<std::uint64_t>(watched)));
    Operation opA, opB;
    c.bind();
    a.decide(c.obs, opA);
    near->position += Vec3(1.0, 0.0, 0.0);
    c.bind();
    b.decide(c.obs, opB);
    changed += opA.velocity != opB.velocity ? 1 : 0;
  }
  ASSERT_GT(tried, 0u);
  EXPECT_EQ(changed, tried);
}

TEST(Simulator, ObservationsHoldOnlyUvsInRadioRange) {
  // A controller that checks what each UV is given.
  class Checker final : public Controller {
   public:
    double range = 0;
    int checked = 0;
    void decide(const StepContext& ctx, std::span<Operation> ops) override {
      for (std::size_t i = 0; i < ctx.observations.size(); ++i) {
        const Observation& o = ctx.observations[i];
        EXPECT_EQ(o.self, static_cast<UvId>(i));
        std::size_t expected = 0;
        for (std::size_t j = 0; j < ctx.world->uvPositions.size(); ++j) {
          if (j != i && (ctx.world->uvPositions[j] - o.position).norm() < range) ++expected;
        }
        EXPECT_EQ(o.neighbors.size(), expected);
        for (const auto& n : o.neighbors) EXPECT_LT((n.position - o.position).norm(), range);
        ops[i].velocity = Vec3(std::sin(ctx.time + static_cast<double>(i)), std::cos(3 * ctx.time), 0.3) * 15.0;
        ++checked;
      }
    }
  };
  Scenario s = defaults(8);
  s.uvs.count = 40;
  s.uvs.startRadius = 30;
  s.time.timeout = 3.0;
  const OpenSpace env(s.world.size);
  Checker c;
  c.range = s.network.commRange;
  Simulator sim(s, env, c);
  sim.run();
  EXPECT_EQ(c.checked, 40 * 300);
}

TEST(Jain, Index) {
  EXPECT_DOUBLE_EQ(jainIndex(std::vector<double>{1, 1, 1, 1}), 1.0);
  EXPECT_DOUBLE_EQ(jainIndex(std::vector<double>{1, 0, 0, 0}), 0.25);
  EXPECT_DOUBLE_EQ(jainIndex(std::vector<double>{3, 1}), 16.0 / 20.0);
}

TEST(Rng, UnitDrawIsTheStandardUniformDrawAndStaysBelowOne) {
  // The agent's per-step U(0,1) draw: one engine word each, the same values as
  // std::uniform_real_distribution<double>(0, 1) on this engine, so seeded runs did not move.
  Rng a = makeStream(11, streams::kUvDecision, 3), b = a;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 100000; ++k) {
    const double x = unitDraw(a);
    ASSERT_EQ(x, u(b)) << "draw " << k;
    ASSERT_GE(x, 0.0);
    ASSERT_LT(x, 1.0);
  }
  EXPECT_EQ(a, b);  // same number of engine words consumed
}
