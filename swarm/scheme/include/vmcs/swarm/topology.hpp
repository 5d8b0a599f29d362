#pragma once
/// @file
/// Topology control (Sec. IV-C, Algorithm 1) as a pure update of one UV's next-hop set H
/// and believed hop count c. docs/model.md explains each reading of the algorithm.

#include "vmcs/swarm/broadcast.hpp"
#include "vmcs/swarm/types.hpp"

#include <cstdint>

namespace vmcs::swarm {

struct TopologyOptions {
  int maxNextHops = 2;                        ///< |H| limit (Sec. IV-C: 2)
  double gatewayReconnectProbability = 0.05;  ///< chance per loop to run lines 5-8 (Sec. IV-C: 5%)
  int maxHopCount = 64;  ///< c is capped here ("no route believed"); breaks count-to-infinity in stale loops
  /// kappa in the line-4 test |F_n| > kappa (|F_m| + |F_c|). 1 is the paper's literal test,
  /// which never holds at a force balance (docs/model.md, "Line 4 at equilibrium").
  double strainRatio = 0.804;
};

/// The inputs of one loop of Algorithm 1 for one UV.
struct TopologyInput {
  UvId self = 0;
  Vec3 position = Vec3::Zero();
  Vec3 gateway = Vec3::Zero();
  double commRange = 30.0;          ///< D_n, m
  bool gatewayLinked = true;        ///< the link to the gateway is up apart from range (walls)
  double networkMagnitude = 0.0;    ///< G_n |F_n|
  double missionMagnitude = 0.0;    ///< G_m |F_m|
  double collisionMagnitude = 0.0;  ///< G_c |F_c|
  NeighborView neighbors;           ///< UVs heard this loop (any distance)
  double uniformDraw = 1.0;         ///< U(0,1) draw for the gateway-reconnect chance
};

enum class TopologyEvent : std::uint8_t { None, ReconnectedToGateway, ChangedNextHops };

/// Refreshes c from the broadcast c of the hops in H that are still in range:
/// c = min_h c_h + 1 (gateway: 0), capped at maxHopCount. With no hop in range the UV
/// believes it has no route: c = maxHopCount.
void refreshHopCount(const TopologyInput& in, TopologyState& state, const TopologyOptions& o);

/// One loop of Algorithm 1 (after refreshHopCount). Returns what changed.
/// Line 4: strained when |F_n| > kappa (|F_m| + |F_c|) (gained magnitudes).
/// Lines 5-8: with probability p, if the gateway is within D_n: H = {g}, c = 1.
/// Lines 10-13: eligible neighbours e within D_n with c_e <= c (the reading that makes the
/// paper's Fig. 3 example work), c_e < maxHopCount, and i not in H_e (no 2-loops);
/// H = the maxNextHops eligible ones with the smallest (c_e, distance); c = min c_e + 1.
TopologyEvent updateTopology(const TopologyInput& in, TopologyState& state, const TopologyOptions& o);

}  // namespace vmcs::swarm
