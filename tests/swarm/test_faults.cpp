// Fault injection (faults.hpp): failed UVs, lost broadcasts, position error, against the
// ledger, the real graph and what each UV hears.
#include "../mapping/map_fixtures.hpp"
#include "scenario_fixtures.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/simulator.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace vmcs::swarm;
using vmcs::mapping::OpenSpace;

namespace {
/// Records what the simulator exposes at each decision: observations are rebuilt per step.
struct Probe final : StepObserver {
  std::function<void(const StepView&, double)> decided;
  void onDecided(const StepView& sim, double t) override {
    if (decided) decided(sim, t);
  }
};
}  // namespace

TEST(Faults, AFailedUvStopsRelaysNothingAndItsLoadIsLostNotVanished) {
  Scenario s;
  s.seed = 4;
  s.mission.targetCount = 5;
  s.faults.failuresAt = {{"0", "6.5"}};
  const OpenSpace env(s.world.size);
  VmcsController c(vmcsOptionsFor(s));
  Simulator sim(s, env, c);
  Vec3 stoppedAt = Vec3::Zero();
  double loadAtFailure = -1.0;
  while (!sim.done()) {
    const double loadBefore = sim.uvs()[0].load;
    sim.step();
    const LoadLedger l = sim.ledger();
    ASSERT_NEAR(l.spawned, l.remaining + l.carried + l.delivered + l.lost, 1e-9 * std::max(1.0, l.spawned));
    if (sim.failed()[0] != 0) {
      if (loadAtFailure < 0.0) {
        loadAtFailure = loadBefore;
        stoppedAt = sim.uvs()[0].position;
      }
      EXPECT_EQ(sim.uvs()[0].position, stoppedAt);  // it never moves again
      EXPECT_EQ(sim.uvs()[0].load, 0.0);
      EXPECT_EQ(sim.trueHops()[0], -1);
    }
  }
  ASSERT_GE(loadAtFailure, 0.0) << "UV 0 never failed";
  const RunSummary r = sim.summary();
  EXPECT_EQ(r.failedUvs, 1);
  EXPECT_DOUBLE_EQ(r.lostLoad, loadAtFailure);
  EXPECT_NEAR(r.totalLoad, r.deliveredLoad + r.carriedLoad + r.remainingLoad + r.lostLoad, 1e-9 * r.totalLoad);
}

TEST(Faults, NobodyHearsAFailedUvAndEachBroadcastIsLostAtTheGivenRate) {
  Scenario s;
  s.seed = 9;
  s.uvs.count = 20;
  s.faults.failuresAt = {{"3", "0"}};
  s.faults.messageLoss = 0.3;
  s.time.timeout = 10.0;
  const OpenSpace env(s.world.size);
  long long heard = 0, inRange = 0;
  Probe probe;
  probe.decided = [&](const StepView& sm, double) {
    const auto& u = sm.uvs();
    for (std::size_t i = 0; i < u.size(); ++i) {
      if (i == 3) continue;
      for (std::size_t j = 0; j < u.size(); ++j) {
        if (j == i || j == 3) continue;
        if ((u[j].position - u[i].position).squaredNorm() < s.network.commRange * s.network.commRange) ++inRange;
      }
    }
  };
  // What each UV heard: through its controller's observation of the step.
  struct Counting final : Controller {
    VmcsController inner;
    long long* heard;
    Counting(const VmcsOptions& o, long long* h) : inner(o), heard(h) {}
    void decide(const StepContext& ctx, std::span<Operation> ops) override {
      for (std::size_t i = 0; i < ctx.observations.size(); ++i) {
        if (i == 3) continue;
        for (const NeighborBroadcast& b : ctx.observations[i].neighbors) {
          EXPECT_NE(b.id, 3) << "a failed UV was heard";
          ++*heard;
        }
        EXPECT_EQ(ctx.observations[i].neighbors.find(3), nullptr);
      }
      inner.decide(ctx, ops);
    }
    void reset(const MissionInfo& info) override { inner.reset(info); }
    [[nodiscard]] TopologyState broadcastState(UvId id) const override { return inner.broadcastState(id); }
  } counting(vmcsOptionsFor(s), &heard);
  Simulator sim2(s, env, counting);
  sim2.addObserver(probe);
  sim2.run();
  ASSERT_GT(inRange, 10000);
  const double lostFraction = 1.0 - static_cast<double>(heard) / static_cast<double>(inRange);
  EXPECT_NEAR(lostFraction, 0.3, 0.02);
  EXPECT_EQ(sim2.summary().broadcastsLost, inRange - heard);
}

TEST(Faults, PositionErrorIsWhatTheUvBelievesNotWhereItIs) {
  Scenario s;
  s.seed = 2;
  s.time.timeout = 3.0;
  s.faults.positionErrorStd = 2.0;
  const OpenSpace env(s.world.size);
  struct Watch final : Controller {
    const Simulator* sim = nullptr;
    double sum2 = 0.0;
    long long n = 0;
    void decide(const StepContext& ctx, std::span<Operation> ops) override {
      for (std::size_t i = 0; i < ops.size(); ++i) {
        const Vec3 err = ctx.observations[i].position - sim->uvs()[i].position;
        sum2 += err.squaredNorm();
        n += 3;
        ops[i].velocity = Vec3::Zero();
      }
    }
  } watch;
  Simulator sim(s, env, watch);
  watch.sim = &sim;
  sim.run();
  EXPECT_NEAR(std::sqrt(watch.sum2 / static_cast<double>(watch.n)), 2.0, 0.1);
}

TEST(Faults, FailuresFollowTheRateAndRepeatWithTheSeed) {
  Scenario s;
  s.seed = 21;
  s.uvs.count = 200;
  s.mission.schedule = TargetSchedule::Continuous;  // runs to the timeout
  s.mission.interval = 2.0;
  s.time.timeout = 20.0;
  s.faults.failureRate = 0.02;  // 1 - exp(-0.4) = 33% of the UVs fail within 20 s
  s.uvs.startRadius = 40.0;
  auto failures = [&] {
    const OpenSpace env(s.world.size);
    VmcsController c(vmcsOptionsFor(s));
    Simulator sim(s, env, c);
    sim.run();
    EXPECT_DOUBLE_EQ(sim.summary().simTime, 20.0);
    return sim.summary().failedUvs;
  };
  const int a = failures();
  EXPECT_EQ(a, failures());
  const double expected = 200.0 * (1.0 - std::exp(-0.02 * 20.0));
  EXPECT_NEAR(a, expected, 3.0 * std::sqrt(expected));  // binomial, 3 sigma
}

TEST(Faults, BadFailureListsNameTheField) {
  auto err = [](const std::string& yaml) { return vmcs::testing::parseError(yaml, "f.yaml"); };
  EXPECT_NE(err("faults:\n  failures_at_s: {12: 3}\n").find("faults.failures_at_s.12: expected a UV id in [0, 9]"),
            std::string::npos);
  EXPECT_NE(err("faults:\n  failures_at_s: {2: soon}\n").find("faults.failures_at_s.2: expected a time >= 0 s"),
            std::string::npos);
  EXPECT_NE(err("faults:\n  message_loss: 1.5\n").find("faults.message_loss: expected a number in [0, 1]"),
            std::string::npos);
  EXPECT_EQ(err("faults:\n  failures_at_s: {2: 4.5}\n  uv_failure_rate_per_s: 0.01\n"), "");
}

namespace {
/// Flies every UV at a constant velocity (per UV), the same whatever it observes.
struct Straight final : Controller {
  std::vector<Vec3> velocity;
  void decide(const StepContext& /*ctx*/, std::span<Operation> ops) override {
    for (std::size_t i = 0; i < ops.size(); ++i) ops[i].velocity = i < velocity.size() ? velocity[i] : Vec3::Zero();
  }
};

/// Three UVs in the block world (block [4, 6] x [4, 6] x [0, 4]): UV 0 flies into the block,
/// UVs 1 and 2 fly into each other, clear of it.
Scenario crashCourse(CollisionResponse response) {
  Scenario s;
  s.world.size = Vec3(10, 10, 6);
  s.world.onCollision = response;
  s.world.placementClearance = 0.1;
  s.mission.gateway = Vec3(2, 2, 5);
  s.mission.targetCount = 1;
  s.uvs.count = 3;
  s.uvs.bodyRadius = 0.3;
  s.uvs.startRadius = 1.5;
  s.uvs.maxSpeed = 5;
  s.time.timeout = 4;
  s.seed = 3;
  return s;
}
}  // namespace

TEST(Collisions, ACrashedUvStopsWhereItHitAndTheLedgerHolds) {
  const vmcs::mapping::OccupancyWorld w(vmcs::testing::blockWorld(false), vmcs::mapping::UnknownPolicy::Occupied,
                                        "block");
  for (const CollisionResponse response : {CollisionResponse::Count, CollisionResponse::Crash}) {
    const Scenario s = crashCourse(response);
    Straight c;
    Simulator sim(s, w, c);
    const auto& u = sim.uvs();
    // UV 0 straight at the block's centre; UVs 1 and 2 toward their midpoint, at 1 m/s each.
    c.velocity = {3.0 * (Vec3(5, 5, 2) - u[0].position).normalized(), (u[2].position - u[1].position).normalized(),
                  (u[1].position - u[2].position).normalized()};
    std::vector<Vec3> stoppedAt(3, Vec3::Constant(-1));
    while (!sim.done()) {
      sim.step();
      for (std::size_t i = 0; i < 3; ++i) {
        if (sim.failed().empty() || sim.failed()[i] == 0) continue;
        if (stoppedAt[i].x() < 0) stoppedAt[i] = u[i].position;
        EXPECT_EQ(u[i].position, stoppedAt[i]) << "UV " << i << " moved after it crashed";
      }
    }
    const RunSummary r = sim.summary();
    EXPECT_EQ(r.failedUvs, 0);  // no fault configured
    if (response == CollisionResponse::Count) {
      EXPECT_EQ(r.crashedUvs, 0);
      EXPECT_GE(r.collisionUvSteps, 10);  // UV 0 flies on inside the block
      EXPECT_GE(r.uvContacts, 1);
      for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(sim.failed().empty() || sim.failed()[i] == 0);
      continue;
    }
    EXPECT_EQ(r.crashedUvs, 3);
    EXPECT_EQ(r.collisions, 1);
    EXPECT_EQ(r.collisionUvSteps, 1);  // counted in the step it hit, then it has stopped
    EXPECT_GE(r.uvContacts, 1);
    // UV 0 stopped on the block's face, UVs 1 and 2 where their bodies met.
    EXPECT_LT(w.clearance(stoppedAt[0]), s.uvs.bodyRadius + 0.05 * 3.0);
    EXPECT_NEAR((stoppedAt[1] - stoppedAt[2]).norm(), 2.0 * s.uvs.bodyRadius, 2.0 * 0.01 + 1e-9);
    EXPECT_NEAR(r.totalLoad, r.deliveredLoad + r.carriedLoad + r.remainingLoad + r.lostLoad, 1e-9 * r.totalLoad);
  }
}

TEST(Collisions, CrashingChangesNothingInARunWithoutCollisions) {
  // The crash path turns the fault machinery on; with nothing to crash every output is the same.
  for (const char* name : {"forest", "urban"}) {
    Scenario counted = loadScenario(std::string(VMCS_SOURCE_DIR) + "/maps/" + name + ".yaml");
    counted.seed = 2;
    counted.time.timeout = 15;
    Scenario crashed = counted;
    crashed.world.onCollision = CollisionResponse::Crash;
    const RunSummary a = runMission(counted), b = runMission(crashed);
    ASSERT_EQ(a.collisions, 0) << name;
    ASSERT_EQ(a.uvContacts, 0) << name;
    EXPECT_EQ(b.crashedUvs, 0);
    EXPECT_EQ(a.deliveredLoad, b.deliveredLoad) << name;
    EXPECT_EQ(a.meanDistanceFlown, b.meanDistanceFlown) << name;
    EXPECT_EQ(a.topologyChanges, b.topologyChanges) << name;
    EXPECT_EQ(a.minUvDistance, b.minUvDistance) << name;
  }
}
