#include "vmcs/swarm/topology.hpp"

#include <algorithm>
#include <limits>

namespace vmcs::swarm {

void refreshHopCount(const TopologyInput& in, TopologyState& state, const TopologyOptions& o) {
  int best = std::numeric_limits<int>::max();
  for (std::int32_t h : state.nextHops.view()) {
    if (h == kGatewayNode) {
      if (in.gatewayLinked && (in.gateway - in.position).norm() < in.commRange) best = std::min(best, 0);
      continue;
    }
    const NeighborBroadcast* n = in.neighbors.find(h);
    if (n != nullptr && (n->position - in.position).norm() < in.commRange) {
      best = std::min(best, n->hopCount);
    }
  }
  state.hopCount = best == std::numeric_limits<int>::max() ? o.maxHopCount : std::min(best + 1, o.maxHopCount);
}

TopologyEvent updateTopology(const TopologyInput& in, TopologyState& state, const TopologyOptions& o) {
  if (!(in.networkMagnitude > o.strainRatio * (in.missionMagnitude + in.collisionMagnitude))) {
    return TopologyEvent::None;  // line 4
  }
  // Lines 5-8, tried with probability p so the swarm can leave the star topology.
  if (in.uniformDraw < o.gatewayReconnectProbability && in.gatewayLinked &&
      (in.gateway - in.position).norm() < in.commRange) {
    HopSet g;
    g.push(kGatewayNode);
    const bool changed = !(state.nextHops == g) || state.hopCount != 1;
    state.nextHops = g;
    state.hopCount = 1;
    return changed ? TopologyEvent::ReconnectedToGateway : TopologyEvent::None;
  }
  // Lines 10-13.
  struct Candidate {
    int c;
    double d;
    UvId id;
  };
  std::array<Candidate, kMaxNextHopsCapacity> best{};
  int nBest = 0;
  const int limit = std::clamp(o.maxNextHops, 1, kMaxNextHopsCapacity);
  auto better = [](const Candidate& a, const Candidate& b) {
    if (a.c != b.c) return a.c < b.c;
    if (a.d != b.d) return a.d < b.d;
    return a.id < b.id;
  };
  for (const NeighborBroadcast& n : in.neighbors) {
    if (n.id == in.self) continue;
    const double d = (n.position - in.position).norm();
    if (d >= in.commRange || n.hopCount > state.hopCount || n.hopCount >= o.maxHopCount ||
        n.nextHops.contains(in.self)) {
      continue;
    }
    const Candidate cand{n.hopCount, d, n.id};
    // Keep the `limit` best candidates, sorted (insertion into a tiny array).
    int pos = nBest;
    while (pos > 0 && better(cand, best[static_cast<std::size_t>(pos - 1)])) --pos;
    if (pos >= limit) continue;
    const int last = std::min(nBest, limit - 1);
    for (int k = last; k > pos; --k) best[static_cast<std::size_t>(k)] = best[static_cast<std::size_t>(k - 1)];
    best[static_cast<std::size_t>(pos)] = cand;
    nBest = std::min(nBest + 1, limit);
  }
  if (nBest == 0) return TopologyEvent::None;
  HopSet h;
  for (int k = 0; k < nBest; ++k) h.push(best[static_cast<std::size_t>(k)].id);
  const int c = std::min(best[0].c + 1, o.maxHopCount);
  const bool changed = !(state.nextHops == h) || state.hopCount != c;
  state.nextHops = h;
  state.hopCount = c;
  return changed ? TopologyEvent::ChangedNextHops : TopologyEvent::None;
}

}  // namespace vmcs::swarm
