// Escape from stalls (beyond the paper): the traps plain VMCS parks in, and the escape that
// gets out of them. Each test fails without its method.
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/geodesic.hpp"
#include "vmcs/swarm/operation.hpp"
#include "vmcs/swarm/ray_sensor.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include <memory>
#include <vector>

using namespace vmcs::swarm;
namespace mapping = vmcs::mapping;

namespace {
/// One UV alone between two targets of equal load, 20 m to either side along x, its gateway
/// (and station) where it starts: eq. 5 pulls equally both ways, so the plain sum is zero.
/// Flies the agent for @p seconds with its own commands; returns where it ends.
struct TwoTargets {
  explicit TwoTargets(const std::string& escape) {
    if (escape != "none") o.escape = {escape};
    mappings.push_back(makeMapping("move", o));
    agent = std::make_unique<VmcsAgent>(0, &o, &mappings, makeStream(1, streams::kUvDecision, 0));
    targets = {{0, start - Vec3(20, 0, 0), 100.0}, {1, start + Vec3(20, 0, 0), 100.0}};
  }
  /// Flies on for @p seconds from where and when it is.
  Vec3 fly(double seconds) {
    Observation obs;
    obs.self = 0;
    obs.capacity = o.potentials.capacity;
    obs.gateway = start;
    obs.station = start;
    obs.targets = targets;
    for (long long k = 0; static_cast<double>(k) * dt < seconds - 1e-9; ++k) {
      obs.time = static_cast<double>(steps++) * dt;
      obs.position = p;
      Operation op;
      agent->decide(obs, op);
      p += dt * op.velocity;
    }
    return p;
  }
  VmcsOptions o;
  std::vector<std::unique_ptr<OperationMapping>> mappings;
  std::unique_ptr<VmcsAgent> agent;
  std::vector<TargetBroadcast> targets;
  Vec3 start = Vec3(50, 50, 25);
  Vec3 p = start;
  long long steps = 0;
  double dt = 0.01;
};
}  // namespace

TEST(Escape, PlainVmcsParksBetweenTwoEqualTargets) {
  TwoTargets t("none");
  EXPECT_LT((t.fly(20.0) - t.start).norm(), 1e-6);
  EXPECT_EQ(t.agent->committedTarget(), -1);
}

TEST(Escape, CommitmentLeavesForTheFirstTargetOnceStalled) {
  TwoTargets t("commit");
  // Still for one stall window (5 s), then committed to target 0 (the tie goes to the first
  // heard) and at it well within the next 10 s.
  EXPECT_LT((t.fly(4.5) - t.start).norm(), 1e-6);
  const Vec3 end = t.fly(15.5);
  EXPECT_EQ(t.agent->committedTarget(), 0);
  EXPECT_LT((end - t.targets[0].position).norm(), 1.0) << end.transpose();
  // The commitment ends with the target. Emptied, the other one is the only pull left; the UV
  // is still within the stall it escaped (it has not moved since it arrived), so it commits to
  // that one at once, and gets there.
  t.targets[0].remaining = 0.0;
  (void)t.fly(0.02);
  EXPECT_EQ(t.agent->committedTarget(), 1);
  EXPECT_LT((t.fly(10.0) - t.targets[1].position).norm(), 1.0);
}

namespace {
/// A 100 x 60 x 20 m world (1 m cells, all known) with a cup open toward -x: its bottom a wall
/// x in [50, 51], y in [15, 45], the full height, its arms walls y in [15, 16] and [44, 45]
/// from x = 30 to the bottom. That is the classic APF trap: a UV in front of the opening pulled
/// toward a target behind the bottom flies in and parks there.
std::shared_ptr<octomap::OcTree> cupWorld() {
  auto t = std::make_shared<octomap::OcTree>(1.0);
  for (double x = 0.5; x < 100.0; x += 1.0)
    for (double y = 0.5; y < 60.0; y += 1.0)
      for (double z = 0.5; z < 20.0; z += 1.0) {
        const bool bottom = x > 50.0 && x < 51.0 && y > 15.0 && y < 45.0;
        const bool arm = x > 30.0 && x < 51.0 && ((y > 15.0 && y < 16.0) || (y > 44.0 && y < 45.0));
        t->updateNode(octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
                      bottom || arm, true);
      }
  t->updateInnerOccupancy();
  return t;
}

/// One UV flown by its own agent in @p world with ray sensing (64 rays, D_c), toward one target
/// 55 m away. D_m is 150 m here, so the target attracts wherever the UV is (with the default
/// 60.3 m the way round the cup is longer than D_m and nothing would pull at the start).
struct CupRun {
  CupRun(const mapping::OccupancyWorld& world, std::vector<std::string> escape)
      : w(world), sensor(world, RaySensorOptions{}, 16.2, 1, 1) {
    o.escape = std::move(escape);
    o.potentials.capacity = 1720.0;
    o.potentials.missionRange = 150.0;
    mappings.push_back(makeMapping("move", o));
    if (o.escapes("geodesic")) geo = std::make_unique<GeodesicAttraction>(world, 1.0, 0.5, o.potentials.collisionRange);
    agent = std::make_unique<VmcsAgent>(0, &o, &mappings, makeStream(1, streams::kUvDecision, 0));
    agent->setGeodesic(geo.get());
    targets = {{0, Vec3(70, 30, 10), 100.0}};
  }
  /// Flies for @p seconds; returns the closest it came to the target (m) and counts collisions.
  double fly(double seconds) {
    Observation obs;
    obs.self = 0;
    obs.capacity = 1720.0;
    obs.station = Vec3(5, 30, 10);
    obs.targets = targets;
    double closest = (p - targets[0].position).norm();
    std::vector<WeightedPoint> pts;
    for (long long k = 0; static_cast<double>(k) * dt < seconds - 1e-9; ++k) {
      obs.time = static_cast<double>(k) * dt;
      obs.position = p;
      obs.gateway = p;  // linked wherever it is: eq. 8 plays no part here
      pts.clear();
      sensor.sense(0, p, obs.time, pts);
      obs.obstacles = pts;
      Operation op;
      agent->decide(obs, op);
      p += dt * op.velocity;
      p = p.cwiseMax(Vec3::Constant(0.5)).cwiseMin(Vec3(99.5, 59.5, 19.5));  // the box, as the simulator clamps
      collisions += w.isFree(p, 0.5) ? 0 : 1;
      closest = std::min(closest, (p - targets[0].position).norm());
    }
    return closest;
  }
  const mapping::OccupancyWorld& w;
  RaySensor sensor;
  VmcsOptions o;
  std::vector<std::unique_ptr<OperationMapping>> mappings;
  std::unique_ptr<GeodesicAttraction> geo;
  std::unique_ptr<VmcsAgent> agent;
  std::vector<TargetBroadcast> targets;
  Vec3 p = Vec3(15, 30, 10);
  double dt = 0.01;
  long long collisions = 0;
};
}  // namespace

// The cup: plain VMCS parks inside against the bottom; the geodesic attraction leads it out
// of the opening, around an arm and to the target, without touching a wall.
TEST(Escape, PlainVmcsParksInACupAndTheGeodesicAttractionLeadsOut) {
  const mapping::OccupancyWorld world(cupWorld(), mapping::UnknownPolicy::Occupied, "cup");
  CupRun plain(world, {});
  const double plainClosest = plain.fly(40.0);
  EXPECT_GT(plainClosest, 19.0) << "the bottom (x = 50..51) is 19 m from the target";
  EXPECT_GT(plain.p.x(), 30.0) << "it went in";
  EXPECT_LT(plain.p.x(), 50.0) << "and is still in the cup";
  EXPECT_GT(plain.p.y(), 16.0);
  EXPECT_LT(plain.p.y(), 44.0);
  CupRun geodesic(world, {"geodesic"});
  EXPECT_LT(geodesic.fly(40.0), 2.0);
  EXPECT_EQ(geodesic.collisions, 0);
  EXPECT_GT(geodesic.geo->fields(), 0u);
}

// The distance field against the analytic shortest path around a box (the block of the test
// worlds: x, y in [4, 6], z in [0, 4] in a 10 x 10 x 6 m world): from behind the block, round
// its side corners, 2 sqrt(5) + 2 m; where the goal is in sight, the straight line.
TEST(Geodesic, DistanceAroundABoxMatchesTheAnalyticPath) {
  auto tree = std::make_shared<octomap::OcTree>(0.5);
  for (double x = 0.25; x < 10.0; x += 0.5)
    for (double y = 0.25; y < 10.0; y += 0.5)
      for (double z = 0.25; z < 6.0; z += 0.5)
        tree->updateNode(octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
                         x > 4.0 && x < 6.0 && y > 4.0 && y < 6.0 && z < 4.0, true);
  tree->updateInnerOccupancy();
  const mapping::OccupancyWorld w(tree, mapping::UnknownPolicy::Occupied, "block");
  auto grid = std::make_shared<const FreeGrid>(w, 0.25, 0.01);
  const GeodesicField f(grid, Vec3(2, 5, 2));
  const double around = 2.0 * std::sqrt(5.0) + 2.0;  // (2,5) -> (4,4) -> (6,4) -> (8,5)
  const double d = f.distance(Vec3(8, 5, 2));
  EXPECT_GT(d, around - 0.05);
  EXPECT_LT(d, around * 1.09 + std::sqrt(3.0) * 0.25) << "26-neighbour paths are at most ~8 % longer";
  EXPECT_GT(std::abs(f.direction(Vec3(8, 5, 2)).y()), 0.3) << "it heads for a side, not into the block";
  const double open = f.distance(Vec3(2, 1, 2));  // in sight: 4 m
  EXPECT_GT(open, 4.0 - 0.05);
  EXPECT_LT(open, 4.0 * 1.09 + std::sqrt(3.0) * 0.25) << "plus up to a cell diagonal at either end";
  EXPECT_FALSE(std::isfinite(f.distance(Vec3(5, 5, 2)))) << "inside the block";
  // The attraction uses the straight line where the goal is in view, the field where it is not.
  GeodesicAttraction a(w, 0.25, 0.01);
  EXPECT_TRUE(a.toward(0, Vec3(2, 5, 2), Vec3(2, 1, 2)).straight);
  EXPECT_EQ(a.fields(), 0u);
  const auto behind = a.toward(0, Vec3(2, 5, 2), Vec3(8, 5, 2));
  EXPECT_FALSE(behind.straight);
  EXPECT_NEAR(behind.distance, d, 1e-9);
  EXPECT_EQ(a.fields(), 1u);
}

// A diagonal wall one cell thick: two free cells touch only at the corner between two wall
// cells. The wavefront must not step through that corner: across a wall that spans the whole
// (one cell high) world there is no path at all.
TEST(Geodesic, NoPathCutsTheCornerOfAThinDiagonalWall) {
  auto tree = std::make_shared<octomap::OcTree>(1.0);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      tree->updateNode(octomap::point3d(static_cast<float>(i) + 0.5F, static_cast<float>(j) + 0.5F, 0.5F), i == j,
                       true);
  tree->updateInnerOccupancy();
  const mapping::OccupancyWorld w(tree, mapping::UnknownPolicy::Occupied, "diagonal");
  auto grid = std::make_shared<const FreeGrid>(w, 1.0, 0.01);
  const GeodesicField f(grid, Vec3(0.5, 1.5, 0.5));  // above the diagonal
  EXPECT_FALSE(std::isfinite(f.distance(Vec3(1.5, 0.5, 0.5)))) << "below it, one corner away";
  EXPECT_TRUE(std::isfinite(f.distance(Vec3(0.5, 8.5, 0.5)))) << "on the same side";
}

namespace {
/// Two UVs on either side of one target, D_c = 2 m: near the target eq. 5 pulls each with
/// about G_m D_m = 96 and eq. 3 between them pushes with G_c log(2 / d), so they settle about
/// 1.1 m apart, each about 0.55 m from the target (outside a 0.5 m pickup distance). Each agent
/// hears the other's broadcast; the gateway (and station) are 5 m away, linked.
struct CrowdAtTarget {
  explicit CrowdAtTarget(std::vector<std::string> escape) {
    o.escape = std::move(escape);
    o.potentials.collisionRange = 2.0;
    mappings.push_back(makeMapping("move", o));
    for (UvId i = 0; i < 2; ++i)
      agents.push_back(std::make_unique<VmcsAgent>(i, &o, &mappings, makeStream(1, streams::kUvDecision, i)));
    targets = {{0, target, 500.0}};
  }
  /// Flies both for @p seconds; returns the smallest distance (m) either reached to the target.
  double fly(double seconds) {
    double closest = std::min((p[0] - target).norm(), (p[1] - target).norm());
    for (long long k = 0; static_cast<double>(k) * dt < seconds - 1e-9; ++k) {
      const double t = static_cast<double>(steps++) * dt;
      std::array<Vec3, 2> next = p;
      for (std::size_t i = 0; i < 2; ++i) {
        std::vector<NeighborBroadcast> heard(1);
        heard[0].id = static_cast<UvId>(1 - i);
        heard[0].position = p[1 - i];
        Observation obs;
        obs.self = static_cast<UvId>(i);
        obs.time = t;
        obs.position = p[i];
        obs.capacity = o.potentials.capacity;
        obs.gateway = target + Vec3(0, 5, 0);
        obs.gatewayLinked = true;
        obs.station = obs.gateway;
        obs.targets = targets;
        obs.neighbors = heard;
        Operation op;
        agents[i]->decide(obs, op);
        next[i] = p[i] + dt * op.velocity;
      }
      p = next;
      closest = std::min({closest, (p[0] - target).norm(), (p[1] - target).norm()});
    }
    return closest;
  }
  VmcsOptions o;
  std::vector<std::unique_ptr<OperationMapping>> mappings;
  std::vector<std::unique_ptr<VmcsAgent>> agents;
  std::vector<TargetBroadcast> targets;
  Vec3 target = Vec3(50, 50, 25);
  std::array<Vec3, 2> p{Vec3(49, 50, 25), Vec3(51, 50, 25)};  // symmetric about the target
  long long steps = 0;
  double dt = 0.01;
};
}  // namespace

// The crowd at a target (the trap of the real indoor map): plain VMCS holds both UVs outside
// a 0.5 m pickup distance for good; with yield the farther one leaves the target to the other
// once stalled, and the other reaches it.
TEST(Escape, PlainVmcsHoldsTwoUvsOffOneTargetAndYieldingLetsOneIn) {
  CrowdAtTarget plain({});
  EXPECT_GT(plain.fly(30.0), 0.4);
  for (const Vec3& q : plain.p) EXPECT_LT((q - plain.target).norm(), 0.75);  // parked next to it, not driven off

  CrowdAtTarget yield({"yield"});
  EXPECT_GT(yield.fly(4.5), 0.4);  // the same trap until one stall window has passed
  EXPECT_EQ(yield.agents[0]->yieldedTarget(), -1);
  EXPECT_EQ(yield.agents[1]->yieldedTarget(), -1);
  EXPECT_LT(yield.fly(25.5), 0.1);  // and the yield renewed while the other is nearer
  // Exactly one yields (at equal distances the lower id keeps the target) and stays off.
  EXPECT_NE(yield.agents[0]->yieldedTarget() == 0, yield.agents[1]->yieldedTarget() == 0);
  const std::size_t keeper = yield.agents[0]->yieldedTarget() == 0 ? 1 : 0;
  EXPECT_LT((yield.p[keeper] - yield.target).norm(), 0.3);  // at it (steps of up to 0.2 m at V_max)
  EXPECT_GT((yield.p[1 - keeper] - yield.target).norm(), 1.0);
}

// The methods combine (vmcs.escape: [geodesic, yield], the scheme vmcs-geodesic-yield): each
// still gets out of its own trap with the other listed. In the cup the geodesic attraction
// leads out (a lone UV: yield never acts there); at the crowd (no walls and no attraction set:
// the geodesic part is the paper's straight line) yielding still lets one UV in. Commit and
// yield interact: commit alone keeps both UVs on the one target; with yield the farther one
// leaves it and the other, committed, reaches it.
TEST(Escape, MethodsCombineAndEachStillEscapesItsTrap) {
  const mapping::OccupancyWorld world(cupWorld(), mapping::UnknownPolicy::Occupied, "cup");
  CupRun cup(world, {"geodesic", "yield"});
  EXPECT_LT(cup.fly(40.0), 2.0);
  EXPECT_EQ(cup.collisions, 0);
  CrowdAtTarget both({"geodesic", "yield"});
  EXPECT_LT(both.fly(30.0), 0.1);
  CrowdAtTarget commit({"commit"});
  EXPECT_GT(commit.fly(30.0), 0.4);
  CrowdAtTarget commitYield({"commit", "yield"});
  EXPECT_LT(commitYield.fly(30.0), 0.1);
}

// With world.sensing_map the field is made on what the UV has sensed: nothing sensed, every
// goal is in view (unknown cells count as free); once a scan has marked a block, the grid made
// from the map's occupied cells is the analytic one (blocked exactly where a body of radius r
// at the cell centre would touch the block) and the attraction goes round; a changed map is
// made anew only once the refresh interval has passed.
TEST(Geodesic, OnASensedMapTheGridIsTheSensedBlockAndUnknownCellsAreFree) {
  mapping::SensedMap map(0.5);
  const mapping::Aabb box{Vec3(0, 0, 0), Vec3(10, 10, 6)};
  const double r = 0.3;
  GeodesicAttraction a(map, box, 0.5, r, 0.0, 1.0);
  const Vec3 from(2, 5, 2), goal(8, 5, 2);
  EXPECT_TRUE(a.toward(0, goal, from, 0.0).straight);
  EXPECT_EQ(a.gridsMade(), 0);
  std::vector<Vec3> hits;  // every voxel of the block x, y in [4, 6], z in [0, 4]
  for (double x = 4.25; x < 6.0; x += 0.5)
    for (double y = 4.25; y < 6.0; y += 0.5)
      for (double z = 0.25; z < 4.0; z += 0.5) hits.emplace_back(x, y, z);
  map.insertScan(Vec3(1, 5, 2), hits, {}, 20.0, 0.0);
  const std::vector<mapping::Aabb> occupied = map.occupiedBoxes();
  const FreeGrid g(box, occupied, 0.5, r);
  const mapping::Aabb block{Vec3(4, 4, 0), Vec3(6, 6, 4)};
  long long blocked = 0, wrong = 0;
  for (int k = 0; k < g.dims()[2]; ++k)
    for (int j = 0; j < g.dims()[1]; ++j)
      for (int i = 0; i < g.dims()[0]; ++i) {
        const Vec3 c = g.centre({i, j, k});
        const bool touches = (c - c.cwiseMax(block.min).cwiseMin(block.max)).norm() < r;
        blocked += touches ? 1 : 0;
        wrong += (g.free(g.index({i, j, k})) == touches) ? 1 : 0;
      }
  EXPECT_GT(blocked, 0);
  EXPECT_EQ(wrong, 0);
  const GeodesicAttraction::Pull p = a.toward(0, goal, from, 0.5);
  EXPECT_FALSE(p.straight);
  EXPECT_GT(p.distance, 2.0 * std::sqrt(5.0) + 2.0 - 0.05) << "round the block, not through it";
  EXPECT_GT(std::abs(p.direction.y()) + std::abs(p.direction.z()), 0.3) << "toward a side or over the top";
  EXPECT_EQ(a.gridsMade(), 1);
  map.insertScan(Vec3(1, 5, 2), std::vector<Vec3>{Vec3(1.25, 8.25, 2.25)}, {}, 20.0, 0.6);  // off the way
  (void)a.toward(0, goal, from, 0.9);
  EXPECT_EQ(a.gridsMade(), 1) << "within the refresh interval";
  (void)a.toward(0, goal, from, 1.6);
  EXPECT_EQ(a.gridsMade(), 2);
  EXPECT_EQ(a.fieldsMade(), 2);
}
