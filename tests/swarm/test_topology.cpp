// Algorithm 1 (topology control), including the paper's worked example (Fig. 3).
#include "vmcs/swarm/topology.hpp"

#include <gtest/gtest.h>

#include <vector>

using namespace vmcs::swarm;

namespace {
NeighborBroadcast uv(UvId id, Vec3 p, int c, std::vector<std::int32_t> hops) {
  NeighborBroadcast n;
  n.id = id;
  n.position = p;
  n.hopCount = c;
  n.nextHops.clear();
  for (auto h : hops) n.nextHops.push(h);
  return n;
}
TopologyInput strained(UvId self, Vec3 p, std::span<const NeighborBroadcast> nb, double draw) {
  TopologyInput in;
  in.self = self;
  in.position = p;
  in.gateway = Vec3::Zero();
  in.commRange = 30.0;
  in.networkMagnitude = 50.0;  // |F_n| > |F_m| + |F_c|: line 4 holds even with kappa = 1
  in.missionMagnitude = 30.0;
  in.collisionMagnitude = 5.0;
  in.neighbors = nb;
  in.uniformDraw = draw;
  return in;
}
TopologyOptions literal() {
  TopologyOptions o;
  o.strainRatio = 1.0;
  return o;
}
}  // namespace

TEST(Algorithm1, StartsAsAStarOnTheGateway) {
  const TopologyState s;
  EXPECT_EQ(s.hopCount, 1);
  ASSERT_EQ(s.nextHops.size, 1);
  EXPECT_EQ(s.nextHops.ids[0], kGatewayNode);
}

// Fig. 3: UV1..UV3 all start with c = 1 on the gateway. UV2, far out and held back by
// F_n, switches to its neighbours and gets c = 2. With the literal "c_e < c" no
// neighbour (all c = 1) would qualify; the example needs "c_e <= c".
TEST(Algorithm1, Fig3WorkedExample) {
  const std::vector<NeighborBroadcast> nb{uv(1, Vec3(10, 0, 0), 1, {kGatewayNode}),
                                          uv(3, Vec3(0, 10, 0), 1, {kGatewayNode})};
  TopologyState uv2;
  const Vec3 p2(28, 5, 0);  // 28.4 m from the gateway: in range, but F_n is large
  const auto ev = updateTopology(strained(2, p2, nb, 0.5), uv2, literal());
  EXPECT_EQ(ev, TopologyEvent::ChangedNextHops);
  EXPECT_EQ(uv2.hopCount, 2);
  ASSERT_EQ(uv2.nextHops.size, 2);
  EXPECT_EQ(uv2.nextHops.ids[0], 1);  // nearer of the two c = 1 neighbours first
  EXPECT_EQ(uv2.nextHops.ids[1], 3);

  // "The rest of the UVs hold their H if all nearby UVs are c = 2."
  const std::vector<NeighborBroadcast> nb1{uv(2, p2, 2, {1, 3})};
  TopologyState uv1;
  EXPECT_EQ(updateTopology(strained(1, Vec3(10, 0, 0), nb1, 0.5), uv1, literal()), TopologyEvent::None);
  EXPECT_EQ(uv1.hopCount, 1);
  EXPECT_EQ(uv1.nextHops.ids[0], kGatewayNode);
}

TEST(Algorithm1, NotStrainedMeansNoChange) {
  const std::vector<NeighborBroadcast> nb{uv(1, Vec3(10, 0, 0), 1, {kGatewayNode})};
  TopologyState s;
  TopologyInput in = strained(2, Vec3(28, 5, 0), nb, 0.0);
  in.networkMagnitude = 34.0;  // < 30 + 5
  EXPECT_EQ(updateTopology(in, s, literal()), TopologyEvent::None);
  EXPECT_EQ(s.hopCount, 1);
}

TEST(Algorithm1, StrainRatioScalesLine4) {
  const std::vector<NeighborBroadcast> nb{uv(1, Vec3(10, 0, 0), 1, {kGatewayNode})};
  TopologyInput in = strained(2, Vec3(28, 5, 0), nb, 0.5);
  in.networkMagnitude = 30.0;  // a force balance: |F_n| = |F_m|, F_c = 0
  in.missionMagnitude = 30.0;
  in.collisionMagnitude = 0.0;
  TopologyState a, b;
  EXPECT_EQ(updateTopology(in, a, literal()), TopologyEvent::None);  // literal test never fires at balance
  TopologyOptions k;
  k.strainRatio = 0.7;
  EXPECT_EQ(updateTopology(in, b, k), TopologyEvent::ChangedNextHops);
  EXPECT_EQ(b.hopCount, 2);
}

TEST(Algorithm1, GatewayReconnectWithProbability) {
  const std::vector<NeighborBroadcast> nb{uv(1, Vec3(10, 0, 0), 1, {kGatewayNode})};
  TopologyState s;
  s.nextHops.clear();
  s.nextHops.push(1);
  s.hopCount = 2;
  // Draw below 5%, gateway within D_n: lines 5-8 reset to the gateway.
  EXPECT_EQ(updateTopology(strained(2, Vec3(20, 5, 0), nb, 0.01), s, literal()), TopologyEvent::ReconnectedToGateway);
  EXPECT_EQ(s.hopCount, 1);
  EXPECT_EQ(s.nextHops.ids[0], kGatewayNode);
  // Draw below 5% but the gateway is out of range: falls through to lines 10-13.
  TopologyState far;
  far.nextHops.clear();
  far.nextHops.push(1);
  far.hopCount = 2;
  const std::vector<NeighborBroadcast> nb2{uv(1, Vec3(25, 0, 0), 1, {kGatewayNode})};
  EXPECT_EQ(updateTopology(strained(2, Vec3(40, 0, 0), nb2, 0.01), far, literal()), TopologyEvent::None);
  EXPECT_EQ(far.nextHops.ids[0], 1);
}

TEST(Algorithm1, AtMostTwoNextHopsBestFirst) {
  const std::vector<NeighborBroadcast> nb{uv(4, Vec3(40, 5, 0), 2, {9}), uv(5, Vec3(45, 0, 0), 1, {kGatewayNode}),
                                          uv(6, Vec3(30, 0, 0), 1, {kGatewayNode}), uv(7, Vec3(41, 0, 0), 3, {4}),
                                          uv(8, Vec3(90, 0, 0), 1, {kGatewayNode})};  // 8 is out of range (50 m)
  TopologyState s;
  s.hopCount = 3;
  const auto ev = updateTopology(strained(2, Vec3(40, 0, 0), nb, 0.5), s, literal());
  EXPECT_EQ(ev, TopologyEvent::ChangedNextHops);
  ASSERT_EQ(s.nextHops.size, 2);
  EXPECT_EQ(s.nextHops.ids[0], 5);  // c = 1, 5 m
  EXPECT_EQ(s.nextHops.ids[1], 6);  // c = 1, 10 m
  EXPECT_EQ(s.hopCount, 2);
}

TEST(Algorithm1, NeverTakesANeighbourThatRoutesThroughItself) {
  const std::vector<NeighborBroadcast> nb{uv(1, Vec3(45, 0, 0), 2, {2})};  // 1 routes via 2
  TopologyState s;
  s.hopCount = 2;
  EXPECT_EQ(updateTopology(strained(2, Vec3(40, 0, 0), nb, 0.5), s, literal()), TopologyEvent::None);
}

TEST(Algorithm1, RefreshFollowsTheHopsBroadcastCount) {
  const TopologyOptions o = literal();
  std::vector<NeighborBroadcast> nb{uv(1, Vec3(20, 0, 0), 3, {7})};
  TopologyState s;
  s.nextHops.clear();
  s.nextHops.push(1);
  s.hopCount = 2;
  TopologyInput in = strained(2, Vec3(40, 0, 0), nb, 0.5);
  refreshHopCount(in, s, o);
  EXPECT_EQ(s.hopCount, 4);         // c_1 + 1
  nb[0].position = Vec3(80, 0, 0);  // the hop moved out of range: no route believed
  in.neighbors = nb;
  refreshHopCount(in, s, o);
  EXPECT_EQ(s.hopCount, o.maxHopCount);
  TopologyState g;  // H = {g}, gateway in range
  in.position = Vec3(5, 0, 0);
  refreshHopCount(in, g, o);
  EXPECT_EQ(g.hopCount, 1);
}
