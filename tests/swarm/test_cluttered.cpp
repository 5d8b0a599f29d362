// Sensing and missions in OctoMap worlds.
#include "../mapping/map_fixtures.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/potentials.hpp"
#include "vmcs/swarm/ray_sensor.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/simulator.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

using namespace vmcs::swarm;
using vmcs::mapping::OccupancyWorld;
using vmcs::mapping::UnknownPolicy;

namespace {
Vec3 sensedRepulsion(const OccupancyWorld& w, const Vec3& p, int h, int v, const std::string& pattern) {
  RaySensorOptions o;
  o.pattern = pattern;
  o.horizontalRays = h;
  o.verticalRays = v;
  RaySensor s(w, o, 10.0, 1, 1);
  std::vector<WeightedPoint> pts;
  s.sense(0, p, 0.0, pts);
  PotentialOptions po;
  return collisionPotential(p, pts, po);
}
}  // namespace

TEST(RaySensor, WeightsSumToTheReferenceWhateverTheRayCount) {
  for (const char* pattern : {"sphere", "grid"}) {
    for (int h : {8, 16, 32}) {
      RaySensorOptions o;
      o.pattern = pattern;
      o.horizontalRays = h;
      o.verticalRays = 4;
      const RayPattern p = makeRayPattern(o);
      ASSERT_EQ(static_cast<int>(p.directions.size()), h * 4);
      double sum = 0.0;
      for (double w : p.weights) sum += w;
      EXPECT_NEAR(sum, o.referenceRays, 1e-9);
      for (const Vec3& d : p.directions) EXPECT_NEAR(d.norm(), 1.0, 1e-12);
    }
  }
}

TEST(RaySensor, DoublingTheRayCountLeavesTheRepulsionAboutTheSame) {
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  for (const Vec3& p : {Vec3(2.5, 5.0, 2.0), Vec3(3.0, 3.0, 3.0), Vec3(5.0, 2.2, 4.8)}) {
    for (const char* pattern : {"sphere", "grid"}) {
      const Vec3 f1 = sensedRepulsion(w, p, 32, 8, pattern);   // 256 rays
      const Vec3 f2 = sensedRepulsion(w, p, 64, 8, pattern);   // 512
      const Vec3 f4 = sensedRepulsion(w, p, 64, 16, pattern);  // 1024
      ASSERT_GT(f4.norm(), 0.0);
      EXPECT_NEAR(f2.norm() / f4.norm(), 1.0, 0.15) << pattern << " at " << p.transpose();
      EXPECT_NEAR(f1.norm() / f4.norm(), 1.0, 0.15) << pattern << " at " << p.transpose();
      EXPECT_GT(f1.normalized().dot(f4.normalized()), 0.95);
      // Without the weights the sum would grow with the ray count.
      EXPECT_LT(f4.norm(), 2.0 * f1.norm());
    }
  }
}

TEST(RaySensor, ScansAtItsRateAndKeepsHitsBetweenScans) {
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  RaySensorOptions o;
  o.rateHz = 20.0;
  RaySensor s(w, o, 10.0, 1, 1);
  std::vector<WeightedPoint> a, b;
  s.sense(0, Vec3(2.5, 5, 2), 0.0, a);
  const long long afterFirst = s.raysCast();
  EXPECT_EQ(afterFirst, o.rayCount());
  s.sense(0, Vec3(2.5, 5, 2), 0.02, b);
  EXPECT_EQ(s.raysCast(), afterFirst);  // 20 ms < 50 ms: the last scan is reused
  EXPECT_EQ(a.size(), b.size());
  b.clear();
  s.sense(0, Vec3(2.5, 5, 2), 0.05, b);
  EXPECT_EQ(s.raysCast(), 2 * afterFirst);
  for (const auto& h : a) EXPECT_LT((h.position - Vec3(2.5, 5, 2)).norm(), 10.0);
}

TEST(RaySensor, UvsSensedFromTwoThreadsCountEveryRay) {
  // sense() for different UVs may run concurrently (ObstacleSensor's rule): each UV's
  // scans and its ray count are its own, so two threads lose no count and change no hit.
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  RaySensorOptions o;
  o.rateHz = 100.0;
  const int n = 8;
  RaySensor serial(w, o, 10.0, n, 3), parallel(w, o, 10.0, n, 3);
  std::vector<std::vector<WeightedPoint>> a(n), b(n);
  auto sweep = [&](RaySensor& s, std::vector<std::vector<WeightedPoint>>& out, int first, int step) {
    for (int k = 0; k < 200; ++k) {
      for (int i = first; i < n; i += step) {
        out[static_cast<std::size_t>(i)].clear();
        s.sense(i, Vec3(2.5, 4.0 + 0.2 * i, 2), 0.01 * k, out[static_cast<std::size_t>(i)]);
      }
    }
  };
  sweep(serial, a, 0, 1);
  std::thread t1([&] { sweep(parallel, b, 0, 2); });
  std::thread t2([&] { sweep(parallel, b, 1, 2); });
  t1.join();
  t2.join();
  EXPECT_GT(serial.raysCast(), 0);
  EXPECT_EQ(parallel.raysCast(), serial.raysCast());
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(a[static_cast<std::size_t>(i)].size(), b[static_cast<std::size_t>(i)].size());
    for (std::size_t k = 0; k < a[static_cast<std::size_t>(i)].size(); ++k)
      EXPECT_EQ(a[static_cast<std::size_t>(i)][k].position, b[static_cast<std::size_t>(i)][k].position);
  }
  const ObstacleSensor& base = parallel;  // the count is part of the interface (no cast needed)
  EXPECT_EQ(base.raysCast(), serial.raysCast());
}

TEST(RaySensor, NoiseIsSeeded) {
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  RaySensorOptions o;
  o.noiseStd = 0.05;
  RaySensor s1(w, o, 10.0, 2, 7), s2(w, o, 10.0, 2, 7), s3(w, o, 10.0, 2, 8);
  std::vector<WeightedPoint> a, b, c;
  // UV 1 of 2 scans first at half a period (UVs are staggered).
  s1.sense(1, Vec3(2.5, 5, 2), 0.05, a);
  s2.sense(1, Vec3(2.5, 5, 2), 0.05, b);
  s3.sense(1, Vec3(2.5, 5, 2), 0.05, c);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].position, b[k].position);
  bool differs = a.size() != c.size();
  for (std::size_t k = 0; k < std::min(a.size(), c.size()); ++k) differs = differs || a[k].position != c[k].position;
  EXPECT_TRUE(differs);
}

TEST(ClutteredMission, GatewayInsideAnObstacleIsRejected) {
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  Scenario s;
  s.world.size = w.bounds().size();
  s.mission.gateway = Vec3(5, 5, 2);  // inside the block
  s.uvs.count = 3;
  s.uvs.startRadius = 2;
  VmcsController c(vmcsOptionsFor(s));
  try {
    Simulator sim(s, w, c);
    FAIL() << "accepted a gateway inside an obstacle";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mission.gateway_m"), std::string::npos) << e.what();
  }
}

// The shipped cluttered scenarios: no UV ever collides with an obstacle, over 20 seeds.
TEST(ClutteredMission, ShippedWorldsNoObstacleCollisionsOver20Seeds) {
  for (const char* name : {"forest", "urban", "boxes"}) {
    const std::string file = std::string(VMCS_SOURCE_DIR) + "/maps/" + name + ".yaml";
    int completed = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      Scenario s = loadScenario(file);
      s.seed = seed;
      const RunSummary r = runMission(s);
      EXPECT_EQ(r.collisions, 0) << name << " seed " << seed;
      ASSERT_TRUE(r.minObstacleClearance.has_value());
      EXPECT_GT(*r.minObstacleClearance, 0.0) << name << " seed " << seed;
      EXPECT_GT(r.raysCast, 0);
      completed += r.completed;
    }
    RecordProperty(std::string(name) + "_completed_of_20", completed);
  }
}

TEST(ClutteredMission, RealMapLoadsAndRuns) {
  const std::string file = std::string(VMCS_SOURCE_DIR) + "/maps/real-indoor.yaml";
  const std::string map = std::string(VMCS_SOURCE_DIR) + "/../shared/maps/ecmrv4_withfree.ot";
  if (!std::filesystem::exists(map)) GTEST_SKIP() << "real map not found at " << map << " (../shared/maps absent)";
  Scenario s = loadScenario(file);
  const auto env = makeEnvironment(s);
  EXPECT_NEAR(s.world.size.x(), 17.125, 1e-9);
  VmcsController c(vmcsOptionsFor(s));
  auto sensor = makeSensor(s, *env, true);
  Simulator sim(s, *env, c, sensor.get());
  sim.run();
  const RunSummary r = sim.summary();
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GT(r.raysCast, 0);
  EXPECT_GT(r.steps, 0);
}
