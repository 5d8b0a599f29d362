// The world frame and fitting a scenario to its map: `vmcs run --map FILE` alone must run.
#include "../mapping/map_fixtures.hpp"
#include "scenario_fixtures.hpp"
#include "vmcs/mapping/generators.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/fit.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/simulator.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <unistd.h>

using namespace vmcs::swarm;
using vmcs::mapping::Aabb;
using vmcs::mapping::OccupancyWorld;
using vmcs::mapping::UnknownPolicy;
namespace fs = std::filesystem;

namespace {
const std::string kRealMap = std::string(VMCS_SOURCE_DIR) + "/../shared/maps/ecmrv4_withfree.ot";

std::string errorOf(Scenario s) {
  try {
    (void)makeEnvironment(s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

/// A generated forest centred on the map frame's origin (negative coordinates), written once.
/// A generated forest centred on the map frame's origin (negative coordinates), written once
/// and removed when the tests end.
std::string centredForest() {
  struct File {
    fs::path path = fs::temp_directory_path() / ("vmcs_centred_forest_" + std::to_string(::getpid()) + ".bt");
    File() {
      vmcs::mapping::GeneratorOptions o;
      o.size = Vec3(60, 60, 20);
      o.origin = Vec3(-30, -30, -10);
      o.clearRadius = 8.0;
      vmcs::mapping::writeBinaryTree(*vmcs::mapping::generateWorld(o), path.string());
    }
    File(const File&) = delete;
    File& operator=(const File&) = delete;
    ~File() {
      std::error_code ec;
      fs::remove(path, ec);
    }
  };
  static const File file;
  return file.path.string();
}
}  // namespace

TEST(WorldFrame, BoundsReadAndWriteBackAndDriveTheSize) {
  Scenario s = parseScenario("world:\n  bounds_m: [[-10, -20, -5], [10, 20, 5]]\n", "t");
  ASSERT_TRUE(s.world.bounds.has_value());
  EXPECT_TRUE(s.world.size.isApprox(Vec3(20, 40, 10)));
  EXPECT_TRUE(s.gatewayPosition().isApprox(Vec3::Zero()));  // the box centre, in the world frame
  const Scenario back = parseScenario(dumpScenario(s), "dump");
  ASSERT_TRUE(back.world.bounds.has_value());
  EXPECT_EQ(back.world.bounds->min, s.world.bounds->min);
  EXPECT_EQ(back.world.bounds->max, s.world.bounds->max);
  const auto env = makeEnvironment(s);
  EXPECT_TRUE(env->bounds().min.isApprox(Vec3(-10, -20, -5)));
  const RunSummary r = runMission(s);
  EXPECT_GT(r.steps, 0);
}

TEST(WorldFrame, BadBoundsAreRefusedNamingTheField) {
  auto err = [](const std::string& yaml) { return vmcs::testing::parseError(yaml, "t"); };
  EXPECT_NE(
      err("world:\n  bounds_m: [[0, 0, 0], [0, 1, 1]]\n").find("t: world.bounds_m: expected 'auto' or two corners"),
      std::string::npos);
  EXPECT_NE(err("world:\n  bounds_m: [1, 2, 3]\n").find("world.bounds_m: expected"), std::string::npos);
  EXPECT_NE(err("world:\n  bounds_m: [[0, 0, 0], [1e300, 1, 1]]\n").find("world.bounds_m: expected"),
            std::string::npos);
  EXPECT_NE(err("world:\n  size_m: [1, 2, 3]\n  bounds_m: [[0, 0, 0], [5, 5, 5]]\n")
                .find("world.size_m: expected the extent of world.bounds_m [5, 5, 5]"),
            std::string::npos);
  EXPECT_NE(err("world:\n  bounds_m: [[-10, -10, -10], [10, 10, 10]]\nmission:\n  gateway_m: [15, 0, 0]\n")
                .find("mission.gateway_m: expected a point inside the world box [-10, 10]"),
            std::string::npos);
}

TEST(WorldFrame, PositionsInAMapAreInItsOwnFrame) {
  Scenario s;
  s.world.map = centredForest();
  s.uvs.count = 5;
  s.mission.gateway = Vec3(-2, 3, 1);
  Mission m(s);
  EXPECT_TRUE(m.environment().bounds().min.isApprox(Vec3(-30, -30, -10)));
  EXPECT_TRUE(m.simulator().gateway().isApprox(Vec3(-2, 3, 1)));
  for (const UvState& u : m.simulator().uvs()) EXPECT_LE((u.position - Vec3(-2, 3, 1)).norm(), s.uvs.startRadius);
  // The user's gateway is kept; what the 60 m map changes is the scale of the paper's
  // distances (k = 0.6), nothing else.
  for (const std::string& line : m.scenario().fitted) {
    const bool scaled = line.find("the free space spans 60 m") != std::string::npos;
    EXPECT_TRUE(scaled) << line;
  }
}

TEST(Fit, TheShippedScenariosFitTheShippedMapsUnchanged) {
  for (const char* map : {"forest", "urban", "boxes"}) {
    Scenario s;
    s.world.map = std::string(VMCS_SOURCE_DIR) + "/maps/" + map + ".bt";
    const Scenario before = s;
    (void)makeEnvironment(s);
    EXPECT_TRUE(s.fitted.empty()) << map << ": " << (s.fitted.empty() ? "" : s.fitted.front());
    EXPECT_EQ(s.world.placementClearance, before.world.placementClearance);
    EXPECT_FALSE(s.mission.gateway.has_value());
  }
}

TEST(Fit, TheRealIndoorMapRunsFromTheMapAlone) {
  if (!fs::exists(kRealMap)) GTEST_SKIP() << "real map not found at " << kRealMap << " (../shared/maps absent)";
  Scenario s;
  s.world.map = kRealMap;
  const auto env = makeEnvironment(s);
  ASSERT_FALSE(s.fitted.empty());
  EXPECT_TRUE(env->isFree(s.gatewayPosition(), s.uvs.bodyRadius + s.world.placementClearance));
  EXPECT_LT(2.0 * s.mission.targetMargin, env->bounds().size().minCoeff());
  // The fitted scenario, written and read back, needs no more fitting and gives the same run.
  Scenario again = parseScenario(dumpScenario(s), "scenario.yaml");
  (void)makeEnvironment(again);
  EXPECT_TRUE(again.fitted.empty()) << (again.fitted.empty() ? std::string() : again.fitted.front());
  Scenario fresh;
  fresh.world.map = kRealMap;
  const RunSummary a = runMission(fresh);
  const RunSummary b = runMission(again);
  EXPECT_GT(a.steps, 0);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.deliveredLoad, b.deliveredLoad);
}

// Issue 34: a narrow corridor converted from a cloud (tests/data/corridor.bt: 8 cm voxels,
// 0.45-0.65 m half-width, door frames, negative coordinates; made by vmcs.corpus.corridor()
// and `vmcs map convert --sensor-origin`). At the defaults no UV could be placed, and one that
// was hit the walls 172 times: the fit scales the body, the speed and the ranges to it.
TEST(Fit, ANarrowCorridorScalesTheSwarmAndRunsWithoutCollisions) {
  const std::string corridor = std::string(VMCS_SOURCE_DIR) + "/tests/data/corridor.bt";
  for (const std::uint64_t seed : {1, 2, 3}) {
    Scenario s;
    s.world.map = corridor;
    s.seed = seed;
    s.time.timeout = 20.0;
    Mission m(s);
    const Scenario& fitted = m.scenario();
    EXPECT_LT(fitted.uvs.bodyRadius, 0.2);
    EXPECT_LE(fitted.uvs.maxSpeed, 4.0);
    EXPECT_LT(fitted.options<VmcsOptions>().potentials.collisionRange, 16.2);
    auto names = [&](const std::string& key) {
      return std::any_of(fitted.fitted.begin(), fitted.fitted.end(),
                         [&](const std::string& line) { return line.rfind(key + ":", 0) == 0; });
    };
    EXPECT_TRUE(names("uvs.body_radius_m") && names("uvs.max_speed_mps") && names("vmcs.collision_range_m"));
    const RunSummary r = m.run();
    EXPECT_EQ(r.collisions, 0) << "seed " << seed;
    EXPECT_GT(r.deliveredLoad + r.carriedLoad, 0.0) << "seed " << seed;
  }
}

// The README's real map at the defaults collided twice (V_max 20 m/s and a 0.5 m body in a
// 2 m-high room); fitted it flies without.
TEST(Fit, TheRealIndoorMapRunsWithoutCollisions) {
  if (!fs::exists(kRealMap)) GTEST_SKIP() << "real map not found at " << kRealMap;
  for (const std::uint64_t seed : {1, 2, 3}) {
    Scenario s;
    s.world.map = kRealMap;
    s.seed = seed;
    s.time.timeout = 30.0;
    Mission m(s);
    EXPECT_LT(m.scenario().uvs.maxSpeed, 20.0);
    EXPECT_EQ(m.run().collisions, 0) << "seed " << seed;
  }
}

// Flown slower than the fit's V_max, the real map's UVs used to collide more, not less: D_o =
// r + t_o V_max shrank with the speed until a UV heading home (eq. 6 at its cap) pushed
// through a wall (docs/model.md, "Obstacle horizon"). The floor of 4 body radii keeps the
// wall's push; without it (0) these seeds collide.
TEST(Fit, UvsSlowerThanTheFitKeepTheirObstacleRange) {
  if (!fs::exists(kRealMap)) GTEST_SKIP() << "real map not found at " << kRealMap;
  long long without = 0;
  for (const std::uint64_t seed : {1, 2, 3, 5}) {
    for (const double floor : {0.0, 4.0}) {
      Scenario s;
      s.world.map = kRealMap;
      s.seed = seed;
      s.uvs.maxSpeed = 1.5;  // the fit chooses 4 m/s
      s.time.timeout = 20.0;
      s.options<VmcsOptions>().obstacleRangeMinRadii = floor;
      Mission m(s);
      const VmcsOptions o = vmcsOptionsFor(m.scenario());
      const double r = m.scenario().uvs.bodyRadius;
      EXPECT_DOUBLE_EQ(o.potentials.obstacleRange, floor > 0.0 ? 4.0 * r : r + 0.3 * 1.5);
      const auto collisions = m.run().collisions;
      if (floor > 0.0)
        EXPECT_EQ(collisions, 0) << "seed " << seed;
      else
        without += collisions;
    }
  }
  EXPECT_GT(without, 0);  // the floor is what keeps them off the walls
}

// One scan converted with its sensor origin is free only along its rays: refused in one line
// before the run (it used to fail mid-run placing a target).
TEST(Fit, FreeSpaceOnlyAlongRaysIsRefusedBeforeTheRun) {
  octomap::OcTree tree(0.1);
  // Rays of a fan from one origin, 16 beams from -15 to 15 degrees: free cells only along the
  // rays, the rest unknown (unknown counts as occupied by default).
  const octomap::point3d origin(0.0F, 0.0F, 0.0F);
  for (int e = -15; e <= 15; e += 2)
    for (int a = 0; a < 360; a += 2) {
      const double az = a * 3.14159265358979 / 180.0, el = e * 3.14159265358979 / 180.0;
      const double d = 8.0;
      tree.insertRay(origin, octomap::point3d(static_cast<float>(d * std::cos(el) * std::cos(az)),
                                              static_cast<float>(d * std::cos(el) * std::sin(az)),
                                              static_cast<float>(d * std::sin(el))));
    }
  const std::string path = ::testing::TempDir() + "/rays.bt";
  ASSERT_TRUE(tree.writeBinary(path));
  Scenario s;
  s.world.map = path;
  const std::string e = errorOf(s);
  EXPECT_NE(e.find("no usable free space"), std::string::npos) << e;
  EXPECT_NE(e.find("--unknown free"), std::string::npos) << e;
}

// Random draws in the start ball fail where the free space with room is a tiny share of it
// (here a start radius far larger than the map); the UVs then take lattice points with room,
// spaced as asked, and every one is placed. Targets likewise, with a margin that leaves a thin
// slab of the box.
TEST(Fit, UvsAndTargetsArePlacedWhereRandomDrawsRarelyFindRoom) {
  const auto w = std::make_shared<OccupancyWorld>(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  Scenario s;
  s.setBox(w->bounds());
  s.world.placementClearance = 0.2;
  s.mission.targetMargin = 0.5;
  s.uvs.startRadius = 500.0;  // the 10 x 10 x 6 m map is a millionth of the ball
  s.mission.gateway = Vec3(2, 2, 2);
  Mission m(s, w);
  const auto& uvs = m.simulator().uvs();
  for (std::size_t i = 0; i < uvs.size(); ++i) {
    EXPECT_TRUE(m.environment().isFree(uvs[i].position, s.uvs.bodyRadius + s.world.placementClearance)) << i;
    for (std::size_t j = 0; j < i; ++j) EXPECT_GE((uvs[i].position - uvs[j].position).norm(), s.uvs.startSpacing);
  }
  // The same again: placement depends on the seed only.
  Mission again(s, w);
  for (std::size_t i = 0; i < uvs.size(); ++i) EXPECT_EQ(again.simulator().uvs()[i].position, uvs[i].position);
}

TEST(Fit, AValueTheUserSetIsNeverChangedAndRefusedWithWhatWouldWork) {
  if (!fs::exists(kRealMap)) GTEST_SKIP() << "real map not found at " << kRealMap;
  Scenario s;
  s.world.map = kRealMap;
  s.mission.targetMargin = 1.5;
  EXPECT_NE(errorOf(s).find("mission.target_margin_m: expected less than 1 m (half the smallest side of the world "
                            "box; 0.5 would work), got 1.5"),
            std::string::npos)
      << errorOf(s);
  s = Scenario();
  s.world.map = kRealMap;
  s.world.placementClearance = 2.0;
  EXPECT_NE(errorOf(s).find("world.placement_clearance_m: expected at most"), std::string::npos) << errorOf(s);
  s = Scenario();
  s.world.map = kRealMap;
  s.uvs.bodyRadius = 1.5;
  EXPECT_NE(errorOf(s).find("uvs.body_radius_m: expected less than"), std::string::npos) << errorOf(s);
}

// A value the user set is theirs even when it equals the default: set by setScenarioKey (flags,
// Python, sweeps) the fit keeps it; left out, or equal to its default in a file, the fit chooses.
TEST(Fit, AValueTheUserGaveEqualToItsDefaultIsStillNotFitted) {
  if (!fs::exists(kRealMap)) GTEST_SKIP() << "real map not found at " << kRealMap;
  auto fittedKeys = [](const Scenario& s) {
    std::string keys;
    for (const std::string& line : s.fitted) keys += line.substr(0, line.find(':')) + " ";
    return keys;
  };
  Scenario left = parseScenario("world: {map: " + kRealMap + "}\n", "left.yaml");
  (void)makeEnvironment(left);
  ASSERT_NE(fittedKeys(left).find("uvs.max_speed_mps"), std::string::npos) << fittedKeys(left);
  EXPECT_LT(left.uvs.maxSpeed, 20.0);
  Scenario given = parseScenario("world: {map: " + kRealMap + "}\n", "given.yaml");
  setScenarioKey(given, "uvs.max_speed_mps", "20", "--param");  // as Python's s.uvs.max_speed_mps = 20
  EXPECT_TRUE(given.userGave("uvs.max_speed_mps"));
  EXPECT_FALSE(given.userGave("uvs.body_radius_m"));
  (void)makeEnvironment(given);
  EXPECT_EQ(given.uvs.maxSpeed, 20.0);
  EXPECT_EQ(fittedKeys(given).find("uvs.max_speed_mps"), std::string::npos) << fittedKeys(given);
  // A file's value equal to its default is left to the fit: a file vmcs wrote lists every key
  // (the default scenario's dump, used on a map, is fitted as the map alone is).
  Scenario dump = parseScenario(dumpScenario(Scenario()), "default.yaml");
  dump.world.map = kRealMap;
  (void)makeEnvironment(dump);
  EXPECT_NE(fittedKeys(dump).find("uvs.max_speed_mps"), std::string::npos) << fittedKeys(dump);
  EXPECT_EQ(dump.uvs.maxSpeed, left.uvs.maxSpeed);
  Scenario key = parseScenario("world: {map: " + kRealMap + "}\n", "key.yaml");
  setScenarioKey(key, "vmcs.collision_range_m", "16.2", "sweep");
  (void)makeEnvironment(key);
  EXPECT_EQ(key.options<VmcsOptions>().potentials.collisionRange, 16.2);
  EXPECT_EQ(fittedKeys(key).find("vmcs.collision_range_m"), std::string::npos) << fittedKeys(key);
}

TEST(Fit, AGatewayInsideAWallMovesToFreeSpaceWithRoom) {
  // The block world's centre (5, 5, 3) is free, so crop the box to put its centre in the block.
  Scenario s;
  s.setBox(Aabb{Vec3(0, 0, 0), Vec3(10, 10, 4)});
  s.uvs.count = 3;
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block",
                         vmcs::mapping::kMaxGridBytes, s.world.bounds);
  ASSERT_FALSE(w.isFree(w.bounds().center(), 0.1));
  fitScenarioToWorld(s, w);
  ASSERT_TRUE(s.mission.gateway.has_value());
  EXPECT_TRUE(w.isFree(*s.mission.gateway, s.uvs.bodyRadius + s.world.placementClearance));
  ASSERT_FALSE(s.fitted.empty());
  EXPECT_EQ(s.fitted.back().rfind("mission.gateway_m: ", 0), 0u) << s.fitted.back();
}

TEST(Fit, AMapWithNoFreeCellIsRefusedSayingWhatWouldWork) {
  // A points-only cloud converted without a sensor origin marks no cell free: with unknown space
  // counted occupied, the fit said "uvs.body_radius_m: expected less than 0 m".
  auto tree = std::make_shared<octomap::OcTree>(0.2);
  for (double x = -5.0; x <= 5.0; x += 2.5)
    for (double y = -5.0; y <= 5.0; y += 2.5)
      for (double z = 0.1; z < 3.0; z += 0.2)
        tree->updateNode(octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)), true);
  tree->updateInnerOccupancy();
  Scenario s;
  s.world.map = "pillars.bt";
  const OccupancyWorld occupied(tree, UnknownPolicy::Occupied, "pillars");
  try {
    fitScenarioToWorld(s, occupied);
    ADD_FAILURE() << "a map without free space was fitted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("world.map: pillars.bt: no free space for a UV", 0), 0u) << what;
    EXPECT_NE(what.find("--unknown free"), std::string::npos) << what;
    EXPECT_NE(what.find("--sensor-origin"), std::string::npos) << what;
    EXPECT_EQ(what.find("expected less than 0"), std::string::npos) << what;
  }
  // With unknown space counted free the pillars stand in free space and the fit goes on.
  Scenario f;
  f.world.map = "pillars.bt";
  f.world.unknownIsOccupied = false;
  const OccupancyWorld free(tree, UnknownPolicy::Free, "pillars");
  f.uvs.bodyRadius = 0.2;
  EXPECT_NO_THROW(fitScenarioToWorld(f, free));
  // From the file, as `vmcs run --map` loads it: unknown space is flown as free, said first;
  // a policy the user chose stands, and so does the refusal.
  const std::string path = ::testing::TempDir() + "/points-only.bt";
  vmcs::mapping::writeBinaryTree(*tree, path);
  Scenario m = parseScenario("world: {map: " + path + "}\n", "m.yaml");
  const auto env = makeEnvironment(m);
  EXPECT_FALSE(m.world.unknownIsOccupied);
  ASSERT_FALSE(m.fitted.empty());
  EXPECT_EQ(m.fitted.front().rfind("world.unknown: free (default occupied; no cell of the map is observed free", 0), 0u)
      << m.fitted.front();
  EXPECT_EQ(dynamic_cast<const OccupancyWorld&>(*env).unknownPolicy(), UnknownPolicy::Free);
  Scenario chosen = parseScenario("world: {map: " + path + "}\n", "c.yaml");
  setScenarioKey(chosen, "world.unknown", "occupied", "--unknown");  // as `--unknown occupied`
  EXPECT_NE(errorOf(chosen).find("no free space for a UV"), std::string::npos) << errorOf(chosen);
}

// A closet of a map: ten UVs do not fit around the gateway at the fitted spacing, so the fit
// chooses fewer (with its reason), and the count it chose places and runs. A count the user
// gave is never changed: the placement refuses it naming how many the ball holds.
TEST(Fit, TheUvCountIsCappedByTheRoomAroundTheGateway) {
  auto tree = std::make_shared<octomap::OcTree>(0.1);
  for (double x = 0.05; x < 1.6; x += 0.1)
    for (double y = 0.05; y < 1.2; y += 0.1)
      for (double z = 0.05; z < 0.8; z += 0.1)
        tree->updateNode(octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)), false,
                         true);
  tree->updateInnerOccupancy();
  const auto w = std::make_shared<OccupancyWorld>(tree, UnknownPolicy::Occupied, "closet");
  Scenario s;
  s.world.map = "closet.bt";
  s.setBox(w->bounds());
  fitScenarioToWorld(s, *w);
  s.worldFitted = true;
  s.validate();
  const auto line = std::find_if(s.fitted.begin(), s.fitted.end(),
                                 [](const std::string& l) { return l.rfind("uvs.count: ", 0) == 0; });
  ASSERT_NE(line, s.fitted.end()) << "the fit kept " << s.uvs.count << " UVs";
  EXPECT_LT(s.uvs.count, 10);
  EXPECT_GE(s.uvs.count, 1);
  EXPECT_NE(line->find("holds " + std::to_string(s.uvs.count) + " UVs"), std::string::npos) << *line;
  for (const std::uint64_t seed : {1, 2, 3, 4}) {
    Scenario run = s;
    run.seed = seed;
    run.time.timeout = 3.0;
    Mission m(run, w);
    const auto& uvs = m.simulator().uvs();
    ASSERT_EQ(uvs.size(), static_cast<std::size_t>(s.uvs.count));
    for (std::size_t i = 0; i < uvs.size(); ++i) {
      EXPECT_TRUE(w->isFree(uvs[i].position, s.uvs.bodyRadius + s.world.placementClearance)) << i;
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_GE((uvs[i].position - uvs[j].position).norm(), s.uvs.startSpacing) << i << " " << j;
    }
    EXPECT_EQ(m.run().collisions, 0) << "seed " << seed;
  }
  // A count the user gave is kept: more than the fit's count may still place (random draws pack
  // closer than the lattice), and one the ball cannot hold is refused at placement with the count.
  Scenario more = s;
  more.fitted.clear();
  more.uvs.count = 40;
  more.userSet.insert("uvs.count");
  try {
    Mission m(more, w);
    ADD_FAILURE() << "placed " << more.uvs.count << " UVs";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("room for 40 UVs"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("; packed on a lattice it holds " + std::to_string(s.uvs.count) + " ("),
              std::string::npos)
        << e.what();
  }
}
