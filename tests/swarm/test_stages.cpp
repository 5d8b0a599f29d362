// The simulator's stages on their own, each against a brute-force oracle: the targets a
// UV hears and loads from (TargetField), the real radio graph (RadioGraph), the faults
// that filter it (FaultInjector) and the free space placement keeps to (ReachableSpace).
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/fault_injector.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/network.hpp"
#include "vmcs/swarm/radio_graph.hpp"
#include "vmcs/swarm/reachable_space.hpp"
#include "vmcs/swarm/target_field.hpp"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <set>

using namespace vmcs::swarm;
using vmcs::mapping::OpenSpace;

namespace {
std::vector<Vec3> randomPoints(std::size_t n, const Vec3& size, std::uint64_t seed) {
  Rng rng = makeStream(seed, 99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> p(n);
  for (Vec3& x : p) {
    const double a = u(rng);
    const double b = u(rng);
    const double c = u(rng);
    x = Vec3(a * size.x(), b * size.y(), c * size.z());
  }
  return p;
}
}  // namespace

// Few targets are scanned and many are found with a k-d tree; both must give each UV the
// targets strictly within the broadcast range, and every target when the range is infinite.
TEST(TargetField, EachUvHearsTheActiveTargetsWithinRangeWhetherScannedOrIndexed) {
  for (const int count : {10, 150}) {
    Scenario s;
    s.mission.targetCount = count;
    s.mission.targetBroadcastRange = 25.0;
    const OpenSpace env(s.world.size);
    TargetField field(s, env);
    field.spawnDue(s.mission.spawnTime);
    field.refreshActive();
    ASSERT_EQ(field.active().size(), static_cast<std::size_t>(count));
    const std::vector<Vec3> uvs = randomPoints(40, s.world.size, 7);
    field.gatherHeard(uvs);
    for (std::size_t i = 0; i < uvs.size(); ++i) {
      std::set<TargetId> want, got;
      for (const TargetBroadcast& t : field.active()) {
        if ((t.position - uvs[i]).squaredNorm() < 25.0 * 25.0) want.insert(t.id);
      }
      for (const TargetBroadcast& t : field.heardBy(i)) got.insert(t.id);
      EXPECT_EQ(got, want) << count << " targets, UV " << i;
    }
  }
  Scenario s;
  const OpenSpace env(s.world.size);
  TargetField everywhere(s, env);
  everywhere.spawnDue(s.mission.spawnTime);
  everywhere.refreshActive();
  everywhere.gatherHeard(randomPoints(3, s.world.size, 8));
  EXPECT_EQ(everywhere.heardBy(2).size(), everywhere.active().size());
}

// A UV loads nearest target first, only within the pickup distance, never beyond its
// budget; a target it empties is stamped with the step's end and leaves the active set.
TEST(TargetField, AUvLoadsNearestFirstWithinPickupDistanceAndEmptiedTargetsLeave) {
  for (const int count : {20, 120}) {
    Scenario s;
    s.mission.targetCount = count;
    const OpenSpace env(s.world.size);
    TargetField field(s, env);
    field.spawnDue(s.mission.spawnTime);
    field.refreshActive();
    const Vec3 at = field.all()[3].position;
    std::vector<std::pair<double, TargetId>> near;  // the oracle: distance, id
    for (const TargetState& t : field.all()) {
      const double d = (t.position - at).norm();
      if (d <= s.mission.pickupDistance) near.emplace_back(d, t.id);
    }
    std::sort(near.begin(), near.end());
    ASSERT_EQ(near.front().second, 3);
    const std::vector<TargetState> before = field.all();

    // A budget smaller than the nearest target's load: only that target gives.
    UvState u;
    u.position = at;
    field.collect(u, 10.0, 5.0);
    EXPECT_DOUBLE_EQ(u.load, 10.0);
    EXPECT_DOUBLE_EQ(field.all()[3].remaining, before[3].remaining - 10.0);
    for (std::size_t k = 0; k < before.size(); ++k) {
      if (k != 3) {
        EXPECT_EQ(field.all()[k].remaining, before[k].remaining);
      }
    }
    // An unbounded budget empties every target within reach and no other.
    field.collect(u, 1e9, 6.0);
    double reachable = 0.0;
    for (const auto& [d, id] : near) reachable += before[static_cast<std::size_t>(id)].remaining;
    EXPECT_NEAR(u.load, reachable, 1e-9 * reachable);
    EXPECT_DOUBLE_EQ(u.collected, u.load);
    for (const TargetState& t : field.all()) {
      const bool inReach = std::any_of(near.begin(), near.end(), [&](const auto& e) { return e.second == t.id; });
      EXPECT_EQ(t.remaining == 0.0, inReach) << "target " << t.id;
      if (inReach) {
        EXPECT_EQ(t.emptiedTime, 6.0);
      }
    }
    field.refreshActive();
    EXPECT_EQ(field.active().size(), before.size() - near.size());
  }
}

// The radio graph under the disk model is the unit-disk graph: hop counts as the index
// oracle computes them, nearest distances as a scan over every pair finds them.
TEST(RadioGraph, HopsAndNearestDistancesMatchTheUnitDiskOracle) {
  const Vec3 size(200.0, 200.0, 40.0);
  const OpenSpace env(size);
  for (const std::size_t n : {std::size_t{40}, std::size_t{300}}) {  // all pairs, and Verlet lists
    const std::vector<Vec3> p = randomPoints(n, size, 11 + n);
    LinkOptions links;
    RadioGraph graph(30.0, links, env, static_cast<int>(n));
    const FaultInjector none(FaultOptions{}, 1, static_cast<int>(n), 0.01);
    const Vec3 gateway(100.0, 100.0, 20.0);
    graph.connect(0.0, p);
    graph.route(p, gateway, none);
    SpatialIndex index;
    index.build(p);
    std::vector<int> hops;
    computeTrueHops(p, index, gateway, 30.0, hops);
    EXPECT_EQ(graph.trueHops(), hops);
    for (std::size_t i = 0; i < n; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < n; ++j) {
        if (j != i) best = std::min(best, (p[j] - p[i]).norm());
      }
      EXPECT_NEAR(graph.nearest()[i], best, 1e-9) << "UV " << i;
    }
  }
}

// Every broadcast lost: each UV hears nobody, the real graph (what relays) stays whole, and
// each lost broadcast is counted once per receiver and sender.
TEST(FaultInjector, LostBroadcastsLeaveTheRealGraphWholeAndAreCountedPerReceiver) {
  const Vec3 size(60.0, 60.0, 20.0);
  const OpenSpace env(size);
  const std::vector<Vec3> p = randomPoints(30, size, 5);
  RadioGraph graph(30.0, LinkOptions{}, env, 30);
  graph.connect(0.0, p);
  FaultOptions o;
  o.messageLoss = 1.0;
  FaultInjector faults(o, 1, 30, 0.01);
  ASSERT_TRUE(faults.on());
  faults.filter(graph.offsets(), graph.ids(), graph.squaredDistances());
  EXPECT_EQ(std::vector<int>(faults.graphIds().begin(), faults.graphIds().end()),
            std::vector<int>(graph.ids().begin(), graph.ids().end()));
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_TRUE(faults.heard(i).empty());
  EXPECT_EQ(faults.broadcastsLost(), static_cast<long long>(graph.ids().size()));
  EXPECT_FALSE(FaultInjector(FaultOptions{}, 1, 30, 0.01).on());
}

namespace {
/// A 12 x 12 x 4 m map, every cell known: free, except a sealed room (a hollow box of 0.25 m
/// walls over x, y in [6, 11], z in [0, 4]) whose inside is free but cut off.
std::shared_ptr<octomap::OcTree> sealedRoomWorld() {
  auto t = std::make_shared<octomap::OcTree>(0.25);
  for (double x = 0.125; x < 12.0; x += 0.25)
    for (double y = 0.125; y < 12.0; y += 0.25)
      for (double z = 0.125; z < 4.0; z += 0.25) {
        const bool inRoom = x > 6.0 && x < 11.0 && y > 6.0 && y < 11.0;
        const bool wall = inRoom && (x < 6.25 || x > 10.75 || y < 6.25 || y > 10.75 || z < 0.25 || z > 3.75);
        t->updateNode(octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)), wall,
                      true);
      }
  t->updateInnerOccupancy();
  return t;
}
bool insideRoom(const Vec3& p) { return p.x() > 6.0 && p.x() < 11.0 && p.y() > 6.0 && p.y() < 11.0; }
}  // namespace

// The oracle: the sealed room's inside is free but no body can fly there from outside, and
// every free point outside is reachable; open space reaches its whole box.
TEST(ReachableSpace, ASealedRoomIsNotReachedAndTheRestIs) {
  const vmcs::mapping::OccupancyWorld w(sealedRoomWorld(), vmcs::mapping::UnknownPolicy::Occupied, "sealed");
  const ReachableSpace reach(w, Vec3(3, 3, 2), 0.3);
  EXPECT_GT(reach.reached(), 0u);
  for (const Vec3& p : randomPoints(4000, Vec3(12, 12, 4), 7)) {
    if (!w.isFree(p, 0.3)) continue;
    EXPECT_EQ(reach.contains(p), !insideRoom(p)) << p.transpose();
  }
  const OpenSpace open(vmcs::mapping::Aabb{Vec3::Zero(), Vec3(10, 10, 5)});
  const ReachableSpace all(open, Vec3(5, 5, 2), 0.5);
  EXPECT_TRUE(all.contains(Vec3(0.1, 9.9, 4.9)));
  EXPECT_FALSE(all.contains(Vec3(-1, 5, 2)));
}

// Before, about a sixth of the targets and some starts landed in the sealed room; now none do,
// for several seeds, and the mission still places every target and UV.
TEST(ReachableSpace, NoTargetOrStartIsPlacedWhereTheSwarmCannotFly) {
  const auto w = std::make_shared<vmcs::mapping::OccupancyWorld>(sealedRoomWorld(),
                                                                 vmcs::mapping::UnknownPolicy::Occupied, "sealed");
  for (const std::uint64_t seed : {1, 2, 3, 4}) {
    Scenario s;
    s.seed = seed;
    s.world.map = "sealed.bt";
    s.uvs.count = 12;
    s.uvs.bodyRadius = 0.3;
    s.uvs.startRadius = 8.0;
    s.uvs.startSpacing = 0.8;
    s.world.placementClearance = 0.2;
    s.mission.targetCount = 60;
    s.mission.targetMargin = 0.5;
    s.mission.gateway = Vec3(3, 3, 2);
    s.mission.spawnTime = 0.0;
    s.time.timeout = 1.0;
    s.setBox(w->bounds());
    Mission m(s, w);
    m.simulator().step();
    ASSERT_EQ(m.simulator().targets().size(), 60u);
    for (const auto& t : m.simulator().targets()) EXPECT_FALSE(insideRoom(t.position)) << "seed " << seed;
    for (const auto& u : m.simulator().uvs()) EXPECT_FALSE(insideRoom(u.position)) << "seed " << seed;
  }
}
