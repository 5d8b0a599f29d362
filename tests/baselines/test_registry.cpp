// The baseline schemes as registry rows: each constructs by name, runs the default
// mission through the one mission builder, and the OMPL scheme flies collision-free.
#include "vmcs/baselines/centralized.hpp"
#include "vmcs/baselines/registry.hpp"
#include "vmcs/mapping/environment.hpp"
#include "vmcs/mapping/generators.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/scenario_io.hpp"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

#include <unistd.h>

using namespace vmcs;

namespace {
const swarm::SchemeRegistry& registry() {
  baselines::registerSchemes();
  return swarm::SchemeRegistry::global();
}
}  // namespace

TEST(Registry, EveryListedSchemeConstructsByName) {
  const mapping::OpenSpace env;
  const auto all = registry().all();
  ASSERT_GE(all.size(), 3u);
  for (const auto& spec : all) {
    swarm::Scenario s;
    s.scheme = spec.name;
    auto c = registry().make(s, env);
    ASSERT_NE(c, nullptr) << spec.name;
    EXPECT_EQ(c->name(), spec.name);
    EXPECT_FALSE(spec.description.empty());
  }
}

TEST(Registry, RegistrationIsIdempotent) {
  const std::size_t n = registry().all().size();
  baselines::registerSchemes();
  EXPECT_EQ(swarm::SchemeRegistry::global().all().size(), n);
}

TEST(Registry, EverySchemeRunsTheDefaultMission) {
  for (const auto& spec : registry().all()) {
    swarm::Scenario s;
    s.scheme = spec.name;
    s.time.timeout = 8.0;
    const auto r = swarm::runMission(s);
    EXPECT_EQ(r.scheme, spec.name);
    EXPECT_GT(r.deliveredLoad + r.carriedLoad, 0.0) << spec.name << " moved no load in 8 s";
  }
}

TEST(Registry, UnknownSchemeNamesTheKnownOnes) {
  swarm::Scenario s;
  s.scheme = "telepathy";
  try {
    (void)registry().make(s, mapping::OpenSpace());
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("telepathy"), std::string::npos);
    EXPECT_NE(msg.find("vmcs"), std::string::npos);
    EXPECT_NE(msg.find("centralized-ompl"), std::string::npos);
  }
}

TEST(Registry, SchemeOptionsLiveInTheirOwnSections) {
  (void)registry();
  // The centralized schemes' blocks are read from a file once they are registered...
  const swarm::Scenario s = swarm::parseScenario(
      "scheme: centralized\nnetwork: {range_m: 35, delay: {model: fixed, one_hop_s: 0.04}}\nroutes: {planner: PRM}\n",
      "s.yaml");
  EXPECT_EQ(s.options<baselines::DelayOptions>().model, baselines::DelayModel::Fixed);
  EXPECT_EQ(baselines::oneHopDelay(s), 0.04);
  EXPECT_EQ(s.options<baselines::RoutePlanningOptions>().planner, "PRM");
  EXPECT_EQ(s.network.commRange, 35.0);
  // ...and their values are checked with the rest of the scenario.
  try {
    (void)swarm::parseScenario("routes: {time_budget_s: 1000}\n", "s.yaml");
    FAIL();
  } catch (const swarm::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("routes.time_budget_s: expected a number in [0.001, 60]"), std::string::npos)
        << e.what();
  }
}

// The OMPL-planned scheme flies only planned, validated routes: no obstacle collisions in
// the shipped worlds.
TEST(Registry, PlannedSchemeHasNoObstacleCollisionsInTheShippedWorlds) {
  (void)registry();
  for (const char* name : {"forest", "urban", "boxes"}) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      swarm::Scenario s = swarm::loadScenario(std::string(VMCS_SOURCE_DIR) + "/maps/" + name + ".yaml");
      s.seed = seed;
      s.scheme = "centralized-ompl";
      s.time.timeout = 30.0;
      const auto r = swarm::runMission(s);
      EXPECT_EQ(r.collisions, 0) << name << " seed " << seed;
      EXPECT_GT(r.deliveredLoad + r.carriedLoad, 0.0) << name << " seed " << seed;
    }
  }
}

// Planned on the station's sensed map (routes.map: sensed), with unknown space counted free:
// routes cross what nobody has seen, are replanned when the map shows an obstacle on them,
// and a UV stops short of what its own sensor sees first. Collisions are counted against the
// true world: none in the shipped worlds.
TEST(Registry, PlannedSchemeOnTheSensedMapHasNoObstacleCollisionsInTheShippedWorlds) {
  (void)registry();
  long long replans = 0, stops = 0;
  for (const char* name : {"forest", "urban", "boxes"}) {
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      swarm::Scenario s = swarm::loadScenario(std::string(VMCS_SOURCE_DIR) + "/maps/" + name + ".yaml");
      s.seed = seed;
      s.scheme = "centralized-ompl";
      s.time.timeout = 20.0;
      s.world.sensingMap = true;
      s.options<baselines::RoutePlanningOptions>().map = baselines::RouteMap::Sensed;
      swarm::Mission m(s, nullptr, registry());
      const swarm::RunSummary r = m.run();
      const auto& c = dynamic_cast<const baselines::CentralizedController&>(m.controller());
      EXPECT_EQ(r.collisions, 0) << name << " seed " << seed;
      EXPECT_GT(r.deliveredLoad + r.carriedLoad, 0.0) << name << " seed " << seed;
      EXPECT_GT(c.mapUpdates(), 1) << name << " seed " << seed;  // the copy follows the station's map
      replans += c.routesPlanned();
      stops += c.sensorStops();
    }
  }
  EXPECT_GT(replans, 0);
  std::cout << "routes planned " << replans << ", steps stopped by a UV's own sensor " << stops << "\n";
}

// routes.separation hold (Rule S, separation.hpp): the planned UVs that touch each other in
// the forest without it (the same missions) never come closer than D_s = 2 r + margin with it,
// (or than they started), and the counter shows that the rule, not the routes, keeps them apart.
TEST(Registry, PlannedUvsWithTheSeparationRuleNeverTouch) {
  (void)registry();
  long long contactsWithout = 0;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    for (const bool hold : {false, true}) {
      swarm::Scenario s = swarm::loadScenario(std::string(VMCS_SOURCE_DIR) + "/maps/forest.yaml");
      s.seed = seed;
      s.scheme = "centralized-ompl";
      s.time.timeout = 20.0;
      s.options<baselines::RoutePlanningOptions>().separationHold = hold;
      swarm::Mission m(s, nullptr, registry());
      const swarm::RunSummary r = m.run();
      const auto& c = dynamic_cast<const baselines::CentralizedController&>(m.controller());
      EXPECT_EQ(r.collisions, 0) << "seed " << seed;
      if (!hold) {
        contactsWithout += r.uvContacts;
        EXPECT_EQ(c.separationHolds(), 0);
        continue;
      }
      EXPECT_EQ(r.uvContacts, 0) << "seed " << seed;
      const double ds = 2.0 * s.uvs.bodyRadius + s.options<baselines::RoutePlanningOptions>().separationMargin;
      // Starts are at least uvs.start_spacing_m apart: no pair comes closer than it started, or than D_s.
      EXPECT_GE(r.minUvDistance, std::min(ds, s.uvs.startSpacing) - 1e-9) << "seed " << seed;
      EXPECT_GT(c.separationHolds(), 0) << "seed " << seed;
      EXPECT_GT(r.deliveredLoad + r.carriedLoad, 0.0) << "seed " << seed;
    }
  }
  EXPECT_GT(contactsWithout, 0);  // the rule has something to do in these missions
}

TEST(Registry, PlanningOnTheSensedMapNeedsASensedMap) {
  (void)registry();
  swarm::Scenario s = swarm::loadScenario(std::string(VMCS_SOURCE_DIR) + "/maps/boxes.yaml");
  s.scheme = "centralized-ompl";
  s.options<baselines::RoutePlanningOptions>().map = baselines::RouteMap::Sensed;
  try {
    swarm::Mission m(s, nullptr, registry());
    FAIL() << "expected routes.map to be refused without world.sensing_map";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("routes.map: expected truth unless world.sensing_map"), std::string::npos)
        << e.what();
  }
  s.scheme = "vmcs";  // the setting is the OMPL scheme's: other schemes ignore it
  EXPECT_NO_THROW(swarm::Mission(s, nullptr, registry()));
}

// A map centred on its origin (negative coordinates) runs a 5-UV mission from the map
// alone with every scheme; VMCS and the OMPL-planned scheme touch no obstacle.
TEST(Registry, EverySchemeRunsInAMapCentredOnItsOrigin) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("vmcs_centred_" + std::to_string(::getpid()) + ".bt");
  mapping::GeneratorOptions o;
  o.size = mapping::Vec3(60, 60, 20);
  o.origin = mapping::Vec3(-30, -30, -10);  // what `vmcs map generate forest --centered --size 60,60,20` writes
  mapping::writeBinaryTree(*mapping::generateWorld(o), file.string());
  for (const auto& spec : registry().all()) {
    swarm::Scenario s;
    s.world.map = file.string();
    s.uvs.count = 5;
    s.scheme = spec.name;
    swarm::Mission m(s, nullptr, registry());
    EXPECT_TRUE(m.environment().bounds().min.isApprox(mapping::Vec3(-30, -30, -10))) << spec.name;
    const swarm::RunSummary r = m.run();
    EXPECT_GT(r.steps, 0) << spec.name;
    EXPECT_GT(r.totalLoad, 0.0) << spec.name;  // targets were placed (in the map's frame)
    if (spec.name == "vmcs" || spec.name == "centralized-ompl") {
      EXPECT_EQ(r.collisions, 0) << spec.name;
    }
  }
  std::error_code ec;
  std::filesystem::remove(file, ec);
}
