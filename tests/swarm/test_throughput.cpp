// The throughput bound (throughput.hpp) and the run diagnostics (stalls, full UVs).
#include "vmcs/swarm/simulator.hpp"
#include "vmcs/swarm/throughput.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace vmcs::swarm;
using vmcs::mapping::Aabb;
using vmcs::mapping::Environment;
using vmcs::mapping::OpenSpace;

namespace {
Scenario defaults() {
  Scenario s;
  return s;
}

/// Open space whose half x < 50 m is blocked: targets can only be placed in the other half.
class HalfBlocked final : public Environment {
 public:
  explicit HalfBlocked(const Vec3& size) : box_{Vec3::Zero(), size} {}
  [[nodiscard]] Aabb bounds() const override { return box_; }
  [[nodiscard]] bool isFree(const Vec3& p, double radius) const override {
    return p.x() - radius >= 50.0 && (p - box_.min).minCoeff() >= radius && (box_.max - p).minCoeff() >= radius;
  }
  [[nodiscard]] std::string describe() const override { return "half blocked"; }

 private:
  Aabb box_;
};

/// Brute force: the mean station-target distance over uniform draws, as the simulator
/// places targets (rejecting points that are not free).
double monteCarloMean(const Scenario& s, const Environment& env, int draws) {
  std::mt19937_64 rng(7);
  const Vec3 lo = env.bounds().min + Vec3::Constant(s.mission.targetMargin);
  const Vec3 hi = env.bounds().max - Vec3::Constant(s.mission.targetMargin);
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y()), uz(lo.z(), hi.z());
  const Vec3 station = env.bounds().min + s.stationPosition();
  double sum = 0.0;
  int n = 0;
  while (n < draws) {
    const Vec3 p(ux(rng), uy(rng), uz(rng));
    if (!env.isFree(p, s.uvs.bodyRadius + s.world.placementClearance)) continue;
    sum += (p - station).norm();
    ++n;
  }
  return sum / n;
}
}  // namespace

TEST(ThroughputBound, TheIssuesArithmetic) {
  // 20 UVs, C_max 100, 20 m/s, 100 units/s, targets 39 m away on average (no pickup or
  // station distance): a trip takes 2 * 39 / 20 + 100 / 100 = 4.9 s, the swarm delivers
  // 20 * 100 / 4.9 = 408.2 units/s -- less than the 600 units/s of Fig. 11's schedule.
  const ThroughputBound b = throughputBound(20, 100.0, 20.0, 100.0, 39.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(b.tripTime, 4.9);
  EXPECT_NEAR(b.perUv, 100.0 / 4.9, 1e-12);
  EXPECT_NEAR(b.swarm, 2000.0 / 4.9, 1e-9);
  // Pickup and station distances shorten the flight; never below the loading time.
  EXPECT_DOUBLE_EQ(throughputBound(1, 100.0, 20.0, 100.0, 39.0, 10.0, 9.0).tripTime, 2.0 * 20.0 / 20.0 + 1.0);
  EXPECT_DOUBLE_EQ(throughputBound(1, 100.0, 20.0, 100.0, 5.0, 10.0, 9.0).tripTime, 1.0);
}

TEST(ThroughputBound, MeanDistanceMatchesMonteCarloInOpenSpace) {
  const Scenario s = defaults();
  const OpenSpace env(s.world.size);
  const double grid = meanStationTargetDistance(s, env);
  const double mc = monteCarloMean(s, env, 200000);
  EXPECT_NEAR(grid, mc, 0.01 * mc);
  EXPECT_NEAR(grid, 39.0, 1.0);  // the issue's "about 39 m" in the paper's 100 x 100 x 50 m box
}

TEST(ThroughputBound, MeanDistanceCountsOnlyWhereTargetsFit) {
  Scenario s = defaults();
  s.mission.station = Vec3(10.0, 50.0, 25.0);  // in the blocked half: only its distance matters
  const HalfBlocked env(s.world.size);
  const double grid = meanStationTargetDistance(s, env);
  const double mc = monteCarloMean(s, env, 200000);
  EXPECT_NEAR(grid, mc, 0.01 * mc);
  EXPECT_GT(grid, 50.0);  // every target is beyond x = 50 m
}

TEST(ThroughputBound, ArrivalRateOfTheRobustnessSchedule) {
  Scenario s = defaults();
  EXPECT_EQ(arrivalRate(s), 0.0);  // batch
  s.mission.schedule = TargetSchedule::Continuous;
  EXPECT_DOUBLE_EQ(arrivalRate(s), 600.0);  // mean load 300 every 0.5 s
}

namespace {
/// Holds every UV still: with targets live, every UV-step after the spawn is a stall.
class Hold final : public Controller {
 public:
  void decide(const StepContext& ctx, std::span<Operation> ops) override {
    for (std::size_t i = 0; i < ctx.observations.size(); ++i) ops[i].velocity = Vec3::Zero();
  }
  std::string name() const override { return "hold"; }
};

/// Flies UV 0 to the first target it hears and parks it there; the others hold.
class ParkOnTarget final : public Controller {
 public:
  void decide(const StepContext& ctx, std::span<Operation> ops) override {
    for (std::size_t i = 0; i < ctx.observations.size(); ++i) ops[i].velocity = Vec3::Zero();
    const Observation& o = ctx.observations[0];
    if (!o.targets.empty()) {
      const Vec3 to = o.targets[0].position - o.position;
      const double d = to.norm();
      ops[0].velocity = d > 1e-9 ? Vec3(to * std::min(20.0, d / ctx.dt) / d) : Vec3::Zero();
    }
  }
  std::string name() const override { return "park"; }
};

/// Runs @p s in open space under @p c to its end.
RunSummary runToEnd(const Scenario& s, Controller& c) {
  const OpenSpace env(s.world.size);
  Simulator sim(s, env, c);
  sim.run();
  return sim.summary();
}
}  // namespace

TEST(Diagnostics, HeldUvsStallWhileTargetsAreLive) {
  Scenario s = defaults();
  s.uvs.count = 4;
  s.mission.pickupDistance = 0.5;  // no target spawns within reach of the held UVs
  s.time.timeout = 5.0;
  Hold c;
  const RunSummary r = runToEnd(s, c);
  // Targets appear at 2 s: the 300 steps from t = 2 s to 5 s, for each of the 4 UVs.
  EXPECT_EQ(r.stalledUvSteps, 4 * 300);
  EXPECT_EQ(r.fullNotUnloadingUvSeconds, 0.0);
  EXPECT_FALSE(r.arrivalRate.has_value());
  EXPECT_FALSE(r.throughputBound.has_value());
}

TEST(Diagnostics, AFullUvParkedAwayFromTheStationCountsAsFullNotUnloading) {
  Scenario s = defaults();
  s.uvs.count = 1;
  s.uvs.capacity = 100.0;
  s.mission.pickupDistance = 2.0;
  s.mission.targetCount = 1;
  s.mission.loadMin = s.mission.loadMax = 400.0;  // more than C_max = 100: the UV fills up
  s.time.timeout = 20.0;
  ParkOnTarget c;
  const RunSummary r = runToEnd(s, c);
  ASSERT_NEAR(r.carriedLoad, s.uvs.capacity, 1e-9);
  // Loading 100 units at 100 units/s takes 1 s; the UV is full from then on (it never
  // reaches the target before ~4 s, so the full time is at least 20 - 6 = 14 s) and,
  // parked, it stalls every step it is not loading.
  EXPECT_GT(r.fullNotUnloadingUvSeconds, 10.0);
  EXPECT_LT(r.fullNotUnloadingUvSeconds, 17.0);
  const double parked = r.fullNotUnloadingUvSeconds / s.time.dt;
  EXPECT_GE(static_cast<double>(r.stalledUvSteps), parked - 1.0);
}

TEST(Diagnostics, ContinuousRunsReportTheBound) {
  Scenario s = defaults();
  s.mission.schedule = TargetSchedule::Continuous;
  s.time.timeout = 3.0;
  Hold c;
  const RunSummary r = runToEnd(s, c);
  ASSERT_TRUE(r.arrivalRate.has_value());
  ASSERT_TRUE(r.throughputBound.has_value());
  EXPECT_DOUBLE_EQ(*r.arrivalRate, 600.0);
  EXPECT_DOUBLE_EQ(*r.throughputBound, throughputBound(s, OpenSpace(s.world.size)).swarm);
}
