#include "vmcs/baselines/registry.hpp"
#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/simulator.hpp"

#include <gtest/gtest.h>

using namespace vmcs;

TEST(Registry, EveryListedSchemeConstructsByName) {
  const swarm::Scenario s;
  const mapping::OpenSpace env(s.world.size);
  ASSERT_FALSE(baselines::schemes().empty());
  for (const auto& info : baselines::schemes()) {
    auto c = baselines::makeController(info.name, s, &env);
    ASSERT_NE(c, nullptr) << info.name;
    EXPECT_EQ(c->name(), info.name);
    EXPECT_FALSE(info.description.empty());
  }
}

TEST(Registry, EverySchemeRunsTheDefaultMission) {
  swarm::Scenario s;
  s.time.timeout = 8.0;
  s.syncDerived();
  const mapping::OpenSpace env(s.world.size);
  for (const auto& info : baselines::schemes()) {
    auto c = baselines::makeController(info.name, s, &env);
    swarm::Simulator sim(s, env, *c);
    sim.run();
    const auto r = sim.summary();
    EXPECT_EQ(r.scheme, info.name);
    EXPECT_GT(r.deliveredLoad + r.carriedLoad, 0.0) << info.name << " moved no load in 8 s";
  }
  EXPECT_THROW((void)baselines::makeController("centralized-ompl", s), std::invalid_argument);  // needs a world
}

TEST(Registry, UnknownSchemeNamesTheKnownOnes) {
  try {
    (void)baselines::makeController("telepathy", swarm::Scenario{});
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("telepathy"), std::string::npos);
    EXPECT_NE(msg.find("vmcs"), std::string::npos);
  }
}

// The OMPL-planned scheme flies only planned, validated routes: no obstacle collisions in
// the shipped worlds.
TEST(Registry, PlannedSchemeHasNoObstacleCollisionsInTheShippedWorlds) {
  for (const char* name : {"forest", "urban", "boxes"}) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      swarm::Scenario s = swarm::loadScenario(std::string(VMCS_SOURCE_DIR) + "/maps/" + name + ".yaml");
      s.seed = seed;
      s.time.timeout = 30.0;
      const auto env = swarm::makeEnvironment(s);
      auto c = baselines::makeController("centralized-ompl", s, env.get());
      swarm::Simulator sim(s, *env, *c);
      sim.run();
      EXPECT_EQ(sim.summary().collisions, 0) << name << " seed " << seed;
      EXPECT_GT(sim.summary().deliveredLoad + sim.summary().carriedLoad, 0.0) << name << " seed " << seed;
    }
  }
}
