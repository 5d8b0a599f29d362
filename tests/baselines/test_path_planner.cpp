// OMPL single queries: every planner by name, unreachable goals, paths re-checked finely.
#include "../mapping/map_fixtures.hpp"
#include "vmcs/baselines/path_planner.hpp"
#include "vmcs/mapping/occupancy_world.hpp"

#include <octomap/OcTree.h>
#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <thread>
#include <utility>

using namespace vmcs;
using baselines::Vec3;

namespace {
std::unique_ptr<mapping::OccupancyWorld> forest() {
  return mapping::OccupancyWorld::load(std::string(VMCS_SOURCE_DIR) + "/maps/forest.bt");
}
/// Checks a path every @p step metres with a fresh checker: 0 contacts expected.
int collisionsAlong(const mapping::Environment& env, const std::vector<Vec3>& wps, double radius, double step) {
  auto checker = env.makeBodyChecker(radius);
  int hits = 0;
  for (std::size_t k = 1; k < wps.size(); ++k) {
    const double len = (wps[k] - wps[k - 1]).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int j = 0; j <= n; ++j)
      hits += checker->collides(wps[k - 1] + (wps[k] - wps[k - 1]) * (static_cast<double>(j) / n));
  }
  return hits;
}

/// What a path validated at points at most @p step apart guarantees between them: every point
/// of a segment lies within step / 2 of a checked point, so a body of @p radius clear at the
/// checked points is clear at radius sqrt(radius^2 - (step / 2)^2) everywhere along it (0.484 m
/// for 0.5 m every 0.25 m). Re-checking finer at the full radius can find clips shallower than
/// the difference: true, and not what the planner promises; PRM's roadmaps vary with its two
/// threads' timing, so such a test failed now and then under load.
double guaranteedRadius(double radius, double step) { return std::sqrt(radius * radius - 0.25 * step * step); }
}  // namespace

TEST(PathPlanner, EveryPlannerByNameSolvesAnEasyQuery) {
  const auto w = forest();
  baselines::PathPlanner p(*w, w->resolution(), 1);
  for (const auto& name : baselines::plannerNames()) {
    baselines::PlanRequest q;
    q.from = Vec3(50, 50, 25);
    q.to = Vec3(55, 52, 27);
    q.planner = name;
    q.timeBudget = 0.2;
    const auto r = p.plan(q);
    EXPECT_TRUE(r.solved) << name << ": " << r.status;
    ASSERT_GE(r.waypoints.size(), 2u) << name;
    EXPECT_LT((r.waypoints.front() - q.from).norm(), 1e-9);
    EXPECT_LT((r.waypoints.back() - q.to).norm(), 1e-9);
    EXPECT_GE(r.length, (q.to - q.from).norm() - 1e-9);
    EXPECT_LE(r.planningTime, q.timeBudget + 0.2) << name;
  }
  baselines::PlanRequest bad;
  bad.planner = "Dijkstra";
  bad.from = Vec3(50, 50, 25);
  bad.to = Vec3(55, 52, 27);
  EXPECT_THROW((void)p.plan(bad), std::invalid_argument);
  bad.planner = "RRTConnect";
  bad.params["no_such_param"] = "1";
  EXPECT_THROW((void)p.plan(bad), std::invalid_argument);
  // Issue 17: a value OMPL cannot read made it throw its own exception (exit 1, "Failed
  // converting string to real number"); now it is an input error naming the parameter.
  bad.params.clear();
  bad.params["range"] = "abc";
  try {
    (void)p.plan(bad);
    ADD_FAILURE() << "a bad planner parameter value was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("planner parameter 'range': expected a value"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("got 'abc'"), std::string::npos) << e.what();
  }
}

TEST(PathPlanner, InvalidStartAndGoalAreReportedAtOnce) {
  const auto w = forest();
  baselines::PathPlanner p(*w, w->resolution(), 1);
  baselines::PlanRequest q;
  q.from = Vec3(50, 50, -5);  // outside the map
  q.to = Vec3(55, 52, 27);
  EXPECT_EQ(p.plan(q).outcome, baselines::PlanStatus::InvalidStart);
  q.from = Vec3(50, 50, 25);
  q.to = Vec3(500, 52, 27);
  const auto r = p.plan(q);
  EXPECT_FALSE(r.solved);
  EXPECT_EQ(r.outcome, baselines::PlanStatus::InvalidGoal);
  EXPECT_EQ(r.status.rfind("invalid goal", 0), 0u);  // the text the answers carry
  EXPECT_EQ(r.planningTime, 0.0);
}

TEST(PathPlanner, UnreachableGoalEndsWithinTheBudget) {
  // A free cell sealed inside a box of occupied cells (built in a block world below).
  auto tree = std::make_shared<octomap::OcTree>(0.5);
  for (double x = 0.25; x < 10; x += 0.5)
    for (double y = 0.25; y < 10; y += 0.5)
      for (double z = 0.25; z < 6; z += 0.5) {
        const bool shell = x > 6 && x < 9.5 && y > 6 && y < 9.5 && z > 1 && z < 4.5;
        const bool pocket = x > 6.5 && x < 9 && y > 6.5 && y < 9 && z > 1.5 && z < 4;
        tree->updateNode(octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
                         shell && !pocket, true);
      }
  tree->updateInnerOccupancy();
  const mapping::OccupancyWorld w(tree, mapping::UnknownPolicy::Occupied, "sealed");
  baselines::PathPlanner p(w, 0.5, 1);
  baselines::PlanRequest q;
  q.from = Vec3(2, 2, 2);
  q.to = Vec3(7.75, 7.75, 2.75);  // inside the pocket: valid, unreachable
  q.bodyRadius = 0.3;
  q.timeBudget = 0.3;
  const auto r = p.plan(q);
  EXPECT_FALSE(r.solved);
  EXPECT_EQ(r.status, "no solution within the time budget");
  EXPECT_LE(r.planningTime, 0.3 + 0.2);
  EXPECT_FALSE(r.clockCut);  // without an iteration budget the clock is the budget, not a cap
  // With an iteration budget the count ends the query, whatever the machine's speed: the same
  // number of iterations every time, and the clock (a 60 s cap here) never decides.
  q.iterationBudget = 300;
  q.timeBudget = 60;
  const auto a = p.plan(q);
  EXPECT_FALSE(a.solved);
  EXPECT_EQ(a.status, "no solution within the iteration budget");
  EXPECT_FALSE(a.clockCut);
  EXPECT_EQ(a.iterations, 300u);
  EXPECT_LT(a.planningTime, 30.0);
  // The cap still ends a query whose count is out of reach, and says so.
  q.iterationBudget = baselines::kMaxIterationBudget;
  q.timeBudget = 0.05;
  const auto c = p.plan(q);
  EXPECT_FALSE(c.solved);
  EXPECT_TRUE(c.clockCut);
  EXPECT_EQ(c.status, "no solution within the time budget");
  EXPECT_LT(c.iterations, baselines::kMaxIterationBudget);
}

TEST(PathPlanner, AnIterationBudgetGivesTheSameRouteHoweverSlowTheMachine) {
  // The TSan job once saw a centralized-ompl sweep differ between 1 and 2 threads: a query
  // slowed down by the instrumentation was cut by its 0.2 s clock budget. With an iteration
  // budget, a query planned while another thread keeps the cores busy gives the same path.
  const auto w = forest();
  baselines::PlanRequest q;
  q.from = Vec3(10, 10, 5);
  q.to = Vec3(90, 85, 20);
  q.iterationBudget = 2000;
  q.timeBudget = 60;
  baselines::PathPlanner quiet(*w, w->resolution(), 9);
  const auto a = quiet.plan(q);
  ASSERT_TRUE(a.solved) << a.status;
  EXPECT_FALSE(a.clockCut);
  EXPECT_GT(a.iterations, 0u);
  std::atomic<bool> stop{false};
  std::thread busy([&] {
    baselines::PathPlanner other(*w, w->resolution(), 3);
    baselines::PlanRequest o = q;
    o.to = Vec3(20, 80, 30);
    while (!stop) (void)other.plan(o);
  });
  baselines::PathPlanner loaded(*w, w->resolution(), 9);
  const auto b = loaded.plan(q);
  stop = true;
  busy.join();
  ASSERT_TRUE(b.solved) << b.status;
  EXPECT_EQ(a.iterations, b.iterations);
  ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
  for (std::size_t i = 0; i < a.waypoints.size(); ++i) EXPECT_EQ(a.waypoints[i], b.waypoints[i]) << i;
}

TEST(PathPlanner, ShippedMapPathsHaveNoCollisionAtFourTimesFinerResolution) {
  for (const char* name : {"forest", "urban", "boxes"}) {
    const auto w = mapping::OccupancyWorld::load(std::string(VMCS_SOURCE_DIR) + "/maps/" + name + ".bt");
    baselines::PathPlanner p(*w, w->resolution(), 1);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int solved = 0;
    for (int k = 0; k < 20; ++k) {
      baselines::PlanRequest q;
      q.timeBudget = 0.5;
      do {
        q.from = Vec3(100 * u(rng), 100 * u(rng), 50 * u(rng));
      } while (!p.valid(q.from, q.bodyRadius));
      do {
        q.to = Vec3(100 * u(rng), 100 * u(rng), 50 * u(rng));
      } while (!p.valid(q.to, q.bodyRadius));
      const auto r = p.plan(q);
      if (!r.solved) continue;
      ++solved;
      // OMPL checked edges every 0.5 x resolution; re-check every resolution / 8.
      EXPECT_EQ(collisionsAlong(*w, r.waypoints, guaranteedRadius(q.bodyRadius, q.resolutionFactor * w->resolution()),
                                w->resolution() / 8.0),
                0)
          << name << " query " << k;
    }
    EXPECT_GE(solved, 15) << name;
  }
}

TEST(PathPlanner, QueriesAreReproducibleWhateverOtherThreadsPlan) {
  const auto w = forest();
  // Unsimplified RRTConnect paths: the raw samples, so any change in OMPL's random numbers shows.
  baselines::PlanRequest q1, q2;
  q1.from = Vec3(10, 10, 5);
  q1.to = Vec3(90, 85, 20);
  q2.from = Vec3(80, 20, 10);
  q2.to = Vec3(20, 80, 30);
  for (auto* q : {&q1, &q2}) {
    q->simplify = false;
    q->timeBudget = 5.0;
  }
  using Paths = std::pair<std::vector<Vec3>, std::vector<Vec3>>;
  auto twoQueries = [&](std::uint64_t seed) {
    baselines::PathPlanner p(*w, w->resolution(), seed);
    const auto a = p.plan(q1), b = p.plan(q2);
    EXPECT_TRUE(a.solved && b.solved) << a.status << " / " << b.status;
    return Paths{a.waypoints, b.waypoints};
  };
  const Paths ref = twoQueries(7);
  EXPECT_EQ(twoQueries(7), ref);
  // Another planner in another thread, with another seed, planning all the while.
  std::atomic<bool> stop{false};
  std::atomic<int> otherQueries{0};
  std::thread other([&] {
    baselines::PathPlanner p(*w, w->resolution(), 99);
    while (!stop || otherQueries < 3) {
      (void)p.plan(otherQueries % 2 == 0 ? q2 : q1);
      ++otherQueries;
    }
  });
  while (otherQueries < 1) std::this_thread::yield();  // its queries interleave with ours from here
  const Paths during = twoQueries(7);
  stop = true;
  other.join();
  EXPECT_GE(otherQueries, 3);
  EXPECT_EQ(during, ref);
  // A planner's second query draws other numbers than its first, and another seed other paths.
  const Paths seed8 = twoQueries(8);
  EXPECT_NE(seed8.first, ref.first);
  EXPECT_NE(seed8.second, ref.second);
}

TEST(PathPlanner, ParallelRrtConnectQueriesMatchSerialOnesBitForBit) {
  // RRTConnect solves outside the process-wide lock (solvesInParallel): what it answers beside
  // other threads, simplification included, must be what it answers alone. Each query ends by
  // its iteration budget, the clock only a cap out of reach: with the clock as the budget (the
  // default) a query slowed down by a loaded machine simplified less, and the test failed once
  // under ctest -j2.
  ASSERT_TRUE(baselines::solvesInParallel("RRTConnect"));
  ASSERT_FALSE(baselines::solvesInParallel("PRM"));
  const auto w = forest();
  std::vector<baselines::PlanRequest> qs;
  for (int k = 0; k < 12; ++k) {
    baselines::PlanRequest q;
    q.from = Vec3(5.0 + 7.0 * k, 10.0, 5.0 + k);
    q.to = Vec3(95.0 - 6.0 * k, 90.0, 20.0 - k);
    q.iterationBudget = 2000;
    q.timeBudget = 60;
    qs.push_back(q);
  }
  auto one = [&](int k) {
    baselines::PathPlanner p(*w, w->resolution(), static_cast<std::uint64_t>(100 + k));
    return p.plan(qs[static_cast<std::size_t>(k)]);
  };
  std::vector<baselines::PlanResult> serial;
  for (int k = 0; k < 12; ++k) serial.push_back(one(k));
  std::vector<baselines::PlanResult> parallel(12);
  std::vector<std::thread> ts;
  for (int t = 0; t < 3; ++t) {
    ts.emplace_back([&, t] {
      for (int k = t; k < 12; k += 3) parallel[static_cast<std::size_t>(k)] = one(k);
    });
  }
  // A planner that holds the lock to the end of its queries, all the while.
  std::thread prm([&] {
    baselines::PathPlanner p(*w, w->resolution(), 5);
    baselines::PlanRequest q = qs[0];
    q.planner = "PRM";
    for (int i = 0; i < 3; ++i) (void)p.plan(q);
  });
  for (auto& t : ts) t.join();
  prm.join();
  int solved = 0;
  for (int k = 0; k < 12; ++k) {
    solved += serial[static_cast<std::size_t>(k)].solved ? 1 : 0;
    EXPECT_EQ(parallel[static_cast<std::size_t>(k)].status, serial[static_cast<std::size_t>(k)].status) << k;
    EXPECT_EQ(parallel[static_cast<std::size_t>(k)].waypoints, serial[static_cast<std::size_t>(k)].waypoints) << k;
    EXPECT_EQ(parallel[static_cast<std::size_t>(k)].length, serial[static_cast<std::size_t>(k)].length) << k;
    EXPECT_FALSE(serial[static_cast<std::size_t>(k)].clockCut) << k;
    EXPECT_FALSE(parallel[static_cast<std::size_t>(k)].clockCut) << k;
  }
  EXPECT_GE(solved, 8);  // a few endpoints fall in trees: refused alike
}

TEST(Roadmap, LaterQueriesReuseAndGrowTheRoadmap) {
  const auto w = forest();
  baselines::Roadmap rm(*w, w->resolution(), "PRM", 0.5, 0.5, {}, 3);
  EXPECT_EQ(rm.vertices(), 0U);
  const auto a = rm.plan(Vec3(10, 10, 5), Vec3(90, 85, 20), 2.0);
  ASSERT_TRUE(a.solved) << a.status;
  const std::size_t after1 = rm.vertices();
  EXPECT_GT(after1, 1U);
  EXPECT_GT(rm.edges(), 0U);
  const auto b = rm.plan(Vec3(80, 20, 10), Vec3(20, 80, 30), 2.0);
  ASSERT_TRUE(b.solved) << b.status;
  // Either the roadmap joined these (nothing added) or it grew, with them as milestones.
  EXPECT_TRUE(rm.vertices() == after1 || rm.vertices() >= after1 + 2) << rm.vertices() << " vs " << after1;
  EXPECT_EQ(rm.queries(), 2U);
  EXPECT_EQ(collisionsAlong(*w, a.waypoints, guaranteedRadius(0.5, 0.5 * w->resolution()), w->resolution() / 4), 0);
  EXPECT_EQ(collisionsAlong(*w, b.waypoints, guaranteedRadius(0.5, 0.5 * w->resolution()), w->resolution() / 4), 0);
  EXPECT_EQ(b.waypoints.front(), Vec3(80, 20, 10));
  EXPECT_EQ(b.waypoints.back(), Vec3(20, 80, 30));
  // Refused endpoints are refused before OMPL sees them; the roadmap is left as it was.
  const std::size_t before = rm.vertices();
  EXPECT_EQ(rm.plan(Vec3(-5, 10, 5), Vec3(90, 85, 20), 1.0).outcome, baselines::PlanStatus::InvalidStart);
  EXPECT_EQ(rm.vertices(), before);
  EXPECT_EQ(rm.queries(), 2U);
  // A query the roadmap already joins is answered by its query phase (connect, search):
  // nothing is added (not even its start and goal), and the path is the roadmap's.
  const std::size_t joined = rm.vertices();
  const auto c = rm.plan(Vec3(10, 10, 5), Vec3(90, 85, 20), 2.0, false);
  ASSERT_TRUE(c.solved) << c.status;
  EXPECT_EQ(rm.vertices(), joined);
  EXPECT_EQ(rm.queries(), 3U);
  EXPECT_EQ(c.waypoints.front(), Vec3(10, 10, 5));
  EXPECT_EQ(c.waypoints.back(), Vec3(90, 85, 20));
  EXPECT_EQ(collisionsAlong(*w, c.waypoints, guaranteedRadius(0.5, 0.5 * w->resolution()), w->resolution() / 4), 0);
  EXPECT_THROW(baselines::Roadmap(*w, w->resolution(), "RRTConnect", 0.5, 0.5, {}, 3), std::invalid_argument);
  EXPECT_THROW(baselines::Roadmap(*w, w->resolution(), "PRM", 0.5, 0.5, {{"nope", "1"}}, 3), std::invalid_argument);
}

// One message for a refused start or goal, with the point and the reason (mapping::checkBody):
// vmcs plan, the service and Python all print it.
TEST(PathPlanner, ARefusedPlanEndSaysWhyWithThePoint) {
  const vmcs::mapping::OccupancyWorld w(vmcs::testing::blockWorld(true), vmcs::mapping::UnknownPolicy::Occupied,
                                        "block");
  const std::string outside =
      vmcs::baselines::endpointMessage(w, vmcs::mapping::Vec3(-1, 2, 2), 0.5, "--from", "--radius");
  EXPECT_EQ(outside.rfind("--from: expected a point inside the map [0, 0, 0] to [10, 10, 6] m, at least 0.5 m "
                          "(--radius) from obstacles; got [-1, 2, 2]: 1 m outside the map's box on x",
                          0),
            0U)
      << outside;
  EXPECT_NE(vmcs::baselines::endpointMessage(w, vmcs::mapping::Vec3(5, 5, 1), 0.5, "to", "radius_m")
                .find("got [5, 5, 1]: in an occupied cell"),
            std::string::npos);
  EXPECT_NE(vmcs::baselines::endpointMessage(w, vmcs::mapping::Vec3(9, 5, 3), 0.5, "goal", "radius")
                .find("in an unknown cell"),
            std::string::npos);
  EXPECT_NE(vmcs::baselines::endpointMessage(w, vmcs::mapping::Vec3(3.6, 5, 1), 1.0, "start", "radius")
                .find("m from the nearest obstacle, less than the radius 1 m"),
            std::string::npos);
}

TEST(PathPlanner, SnappingMovesABadEndToTheNearestValidPoint) {
  using vmcs::mapping::Vec3;
  const vmcs::mapping::OccupancyWorld w(vmcs::testing::blockWorld(true), vmcs::mapping::UnknownPolicy::Occupied,
                                        "block");
  const Vec3 inBlock(4.6, 5.2, 1.0);  // inside the occupied block [4, 6] x [4, 6] x [0, 4]
  const double radius = 0.5;
  const auto q = vmcs::baselines::nearestValidPoint(w, inBlock, radius, 3.0);
  ASSERT_TRUE(q.has_value());
  // The oracle: every point of the same lattice (the map's 0.5 m around the point), checked
  // by the planner's own validity, nearest first: no nearer one is valid.
  vmcs::baselines::PathPlanner checker(w, w.resolution());
  EXPECT_TRUE(checker.valid(*q, radius));
  const double dq = (*q - inBlock).norm();
  EXPECT_LE(dq, 3.0);
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j)
      for (int k = -6; k <= 6; ++k) {
        const Vec3 c = inBlock + 0.5 * Vec3(i, j, k);
        if ((c - inBlock).norm() < dq - 1e-12) {
          EXPECT_FALSE(checker.valid(c, radius)) << c.transpose();
        }
      }
  EXPECT_EQ(vmcs::baselines::nearestValidPoint(w, *q, radius, 1.0), q) << "a valid point is its own nearest";
  EXPECT_FALSE(vmcs::baselines::nearestValidPoint(w, inBlock, radius, 0.2).has_value());

  // A plan snaps its start, says where, and starts there; the valid goal stays as asked.
  vmcs::baselines::PlanRequest r;
  r.from = inBlock;
  r.to = Vec3(2, 2, 2);
  r.bodyRadius = radius;
  r.iterationBudget = 2000;
  r.timeBudget = 60.0;
  r.snapRadius = 3.0;
  vmcs::baselines::PathPlanner p(w, w.resolution());
  const auto got = p.plan(r);
  ASSERT_TRUE(got.solved) << got.status;
  ASSERT_TRUE(got.snappedFrom.has_value());
  EXPECT_EQ(*got.snappedFrom, *q);
  EXPECT_FALSE(got.snappedTo.has_value());
  EXPECT_EQ(got.waypoints.front(), *q);
  EXPECT_EQ(got.waypoints.back(), r.to);
  const auto j = vmcs::baselines::planResultJson(got);
  EXPECT_EQ(j["snapped_from_m"], nlohmann::json::array({q->x(), q->y(), q->z()}));
  EXPECT_TRUE(j["snapped_to_m"].is_null());
  // The same on a kept roadmap.
  vmcs::baselines::Roadmap roadmap(w, w.resolution(), "PRM", radius, 0.5, {});
  const auto viaRoadmap = roadmap.plan(inBlock, r.to, 5.0, true, 3.0);
  ASSERT_TRUE(viaRoadmap.solved) << viaRoadmap.status;
  EXPECT_EQ(viaRoadmap.snappedFrom, q);
  // Without snapping the end is refused, and the message offers the point; with too small a
  // radius it says there is none.
  r.snapRadius = 0.0;
  const auto refused = p.plan(r);
  EXPECT_EQ(refused.outcome, vmcs::baselines::PlanStatus::InvalidStart);
  EXPECT_FALSE(vmcs::baselines::planResultJson(refused).contains("snapped_from_m"));
  const std::string offer = vmcs::baselines::endpointMessage(w, inBlock, radius, "--from", "--radius", 0.0, "--snap");
  EXPECT_NE(offer.find("in an occupied cell; the nearest valid point is " + vmcs::mapping::formatPoint(*q)),
            std::string::npos)
      << offer;
  EXPECT_NE(offer.find(" plans from it"), std::string::npos) << offer;
  r.snapRadius = 0.2;
  EXPECT_EQ(p.plan(r).outcome, vmcs::baselines::PlanStatus::InvalidStart);
  EXPECT_NE(vmcs::baselines::endpointMessage(w, inBlock, radius, "--from", "--radius", 0.2, "--snap")
                .find("; no valid point within 0.2 m (--snap)"),
            std::string::npos);
  // The goal snaps too.
  r.from = Vec3(2, 2, 2);
  r.to = inBlock;
  r.snapRadius = 3.0;
  const auto goal = p.plan(r);
  ASSERT_TRUE(goal.solved);
  EXPECT_EQ(goal.snappedTo, q);
  EXPECT_FALSE(goal.snappedFrom.has_value());
}
