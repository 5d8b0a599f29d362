// Radio links the map obstructs: a wall between two UVs in range.
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/links.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/simulator.hpp"
#include "vmcs/swarm/topology.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace vmcs::swarm;
using vmcs::mapping::OccupancyWorld;
using vmcs::mapping::UnknownPolicy;

namespace {
/// A 40 x 20 x 10 m room at 0.5 m, free but for a wall x in [19.5, 20.5] (one cell at
/// 0.5 m is too thin to see; two cells) across the whole room.
std::shared_ptr<octomap::OcTree> walledRoom() {
  auto t = std::make_shared<octomap::OcTree>(0.5);
  for (double x = 0.25; x < 40.0; x += 0.5)
    for (double y = 0.25; y < 20.0; y += 0.5)
      for (double z = 0.25; z < 10.0; z += 0.5) {
        const bool wall = x > 19.5 && x < 20.5;
        t->updateNode(octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)), wall,
                      true);
      }
  t->updateInnerOccupancy();
  return t;
}
}  // namespace

TEST(Links, AWallBetweenTwoNodesInRange) {
  const OccupancyWorld w(walledRoom(), UnknownPolicy::Occupied, "walled");
  const Vec3 a(15, 10, 5), b(25, 10, 5);  // 10 m apart, the wall between
  const Vec3 c(15, 4, 5);                 // 6 m from a, same side
  for (const LinkModel m : {LinkModel::Disk, LinkModel::LineOfSight, LinkModel::MultiWall}) {
    LinkOptions o;
    o.model = m;
    o.commRange = 30.0;
    LinkTable t(o, w, 3);
    t.beginStep(0.0);
    EXPECT_TRUE(t.linked(0, 2, a, c)) << static_cast<int>(m);  // no wall: linked under every model
    // One wall of 6.9 dB under multi_wall: the reach is 30 m x 10^(-6.9/20) = 13.5 m > 10 m:
    // linked, attenuated (a 12 dB wall cuts it, below).
    EXPECT_EQ(t.linked(0, 1, a, b), m != LinkModel::LineOfSight) << static_cast<int>(m);
  }
  EXPECT_NEAR(multiWallReach(30.0, 1, 6.9), 30.0 * std::pow(10.0, -6.9 / 20.0), 1e-12);
  EXPECT_NEAR(multiWallReach(30.0, 0, 6.9), 30.0, 1e-12);
  LinkOptions o;
  o.model = LinkModel::MultiWall;
  o.wallLossDb = 12.0;  // reach 30 x 10^(-0.6) = 7.5 m < 10 m: the same wall now cuts the link
  LinkTable t(o, w, 2);
  t.beginStep(0.0);
  EXPECT_FALSE(t.linked(0, 1, a, b));
  t.beginStep(1.0);                                 // the next update
  EXPECT_TRUE(t.linked(0, 1, a, Vec3(21, 10, 5)));  // 6 m through the wall: within 7.5 m
}

TEST(Links, EachPairIsRecomputedAtTheStatedRate) {
  const OccupancyWorld w(walledRoom(), UnknownPolicy::Occupied, "walled");
  LinkOptions o;
  o.model = LinkModel::LineOfSight;
  o.updateInterval = 0.1;
  LinkTable t(o, w, 2);
  t.beginStep(0.0);
  EXPECT_TRUE(t.linked(0, 1, Vec3(15, 10, 5), Vec3(18, 10, 5)));
  EXPECT_TRUE(t.linked(1, 0, Vec3(18, 10, 5), Vec3(15, 10, 5)));  // same pair, either order: cached
  EXPECT_EQ(t.checks(), 1);
  t.beginStep(0.05);
  EXPECT_TRUE(t.linked(0, 1, Vec3(15, 10, 5), Vec3(25, 10, 5)));  // moved behind the wall: not yet seen
  t.beginStep(0.1);
  EXPECT_FALSE(t.linked(0, 1, Vec3(15, 10, 5), Vec3(25, 10, 5)));
  EXPECT_EQ(t.checks(), 2);
}

TEST(Links, TheSimulatorsGraphBroadcastsAndGatewayUseTheLinks) {
  const auto w = std::make_shared<const OccupancyWorld>(walledRoom(), UnknownPolicy::Occupied, "walled");
  for (const char* model : {"disk", "line_of_sight"}) {
    Scenario s;
    s.setBox(w->bounds());
    s.worldFitted = true;
    s.uvs.count = 2;
    s.uvs.startRadius = 3.0;
    s.mission.gateway = Vec3(10, 10, 5);
    s.mission.targetMargin = 1.0;
    s.network.commRange = 30.0;
    setScenarioKey(s, "network.link_model", model, "test");
    Mission m(s, w);
    Simulator& sim = m.simulator();
    sim.setUvPosition(0, Vec3(15, 10, 5));  // the gateway's side
    sim.setUvPosition(1, Vec3(25, 10, 5));  // beyond the wall
    sim.step();
    const bool los = std::string(model) == "line_of_sight";
    EXPECT_EQ(sim.trueHops()[0], 1) << model;
    EXPECT_EQ(sim.trueHops()[1], los ? -1 : 1) << model;
    EXPECT_EQ(sim.observations()[1].neighbors.size(), los ? 0u : 1u) << model;
    EXPECT_EQ(sim.observations()[1].gatewayLinked, !los) << model;
    EXPECT_EQ(sim.linkChecks() > 0, los) << model;
  }
}

TEST(Links, AlgorithmOneDoesNotReconnectToAGatewayBehindAWall) {
  TopologyInput in;
  in.position = Vec3(25, 10, 5);
  in.gateway = Vec3(10, 10, 5);
  in.commRange = 30.0;
  in.networkMagnitude = 1e9;
  in.uniformDraw = 0.0;  // the reconnect chance always fires
  TopologyOptions o;
  TopologyState st;
  st.hopCount = o.maxHopCount;
  in.gatewayLinked = false;
  EXPECT_EQ(updateTopology(in, st, o), TopologyEvent::None);
  in.gatewayLinked = true;
  EXPECT_EQ(updateTopology(in, st, o), TopologyEvent::ReconnectedToGateway);
}
