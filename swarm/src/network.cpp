#include "vmcs/swarm/network.hpp"

#include <cmath>
#include <stdexcept>

namespace vmcs::swarm {

void computeTrueHops(std::span<const int> gatewayNeighbors, std::span<const std::size_t> offsets,
                     std::span<const int> adjacency, std::vector<int>& hops) {
  const std::size_t n = offsets.empty() ? 0 : offsets.size() - 1;
  hops.assign(n, -1);
  thread_local std::vector<int> frontier, next;  // reused: this runs every step
  frontier.clear();
  std::size_t reached = 0;
  for (int j : gatewayNeighbors) {
    if (hops[static_cast<std::size_t>(j)] < 0) {
      hops[static_cast<std::size_t>(j)] = 1;
      frontier.push_back(j);
      ++reached;
    }
  }
  // Stop as soon as every UV has its hop count: in a gathered swarm most UVs hear the
  // gateway, and scanning their lists again would find nothing new.
  for (int level = 2; !frontier.empty() && reached < n; ++level) {
    next.clear();
    for (std::size_t f = 0; f < frontier.size() && reached < n; ++f) {
      const auto u = static_cast<std::size_t>(frontier[f]);
      for (std::size_t k = offsets[u]; k < offsets[u + 1]; ++k) {
        const int j = adjacency[k];
        if (hops[static_cast<std::size_t>(j)] < 0) {
          hops[static_cast<std::size_t>(j)] = level;
          next.push_back(j);
          ++reached;
        }
      }
    }
    frontier.swap(next);
  }
}

void computeTrueHops(std::span<const Vec3> positions, const SpatialIndex& index, const Vec3& gateway,
                     double range, std::vector<int>& hops) {
  std::vector<std::pair<int, double>> nb;
  std::vector<int> gw, adjacency;
  std::vector<std::size_t> offsets{0};
  index.radiusSearch(gateway, range, nb);
  for (const auto& [j, d] : nb) gw.push_back(j);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    index.radiusSearch(positions[i], range, nb);
    for (const auto& [j, d] : nb) {
      if (static_cast<std::size_t>(j) != i) adjacency.push_back(j);
    }
    offsets.push_back(adjacency.size());
  }
  computeTrueHops(gw, offsets, adjacency, hops);
}

BianchiResult solveBianchi(int n, const BianchiParams& b) {
  if (n < 1) throw std::invalid_argument("network.delay.contenders: expected at least 1 station");
  if (b.cwMin < 1 || b.maxBackoffStage < 0 || !(b.slot > 0) || !(b.bitRate > 0))
    throw std::invalid_argument("network.delay: expected positive 802.11 parameters");
  const double W = b.cwMin;
  const int m = b.maxBackoffStage;
  auto tauOf = [&](double p) {  // Bianchi eq. (7)
    return 2.0 * (1.0 - 2.0 * p) / ((1.0 - 2.0 * p) * (W + 1.0) + p * W * (1.0 - std::pow(2.0 * p, m)));
  };
  double p = 0.0;
  if (n > 1) {
    double lo = 0.0, hi = 1.0 - 1e-12;
    for (int it = 0; it < 200; ++it) {  // g(p) = p - (1 - (1 - tau(p))^(n-1)) is increasing in p
      const double mid = 0.5 * (lo + hi);
      const double g = mid - (1.0 - std::pow(1.0 - tauOf(mid), n - 1));
      (g < 0 ? lo : hi) = mid;
    }
    p = 0.5 * (lo + hi);
  }
  BianchiResult r;
  r.p = p;
  r.tau = tauOf(p);
  const double ptr = 1.0 - std::pow(1.0 - r.tau, n);
  const double ps = n * r.tau * std::pow(1.0 - r.tau, n - 1) / ptr;
  const double header = (b.macHeaderBits + b.phyHeaderBits) / b.bitRate;
  const double payload = b.payloadBits / b.bitRate;
  const double ack = (b.ackBits + b.phyHeaderBits) / b.bitRate;
  r.successTime = header + payload + b.sifs + b.propagation + ack + b.difs + b.propagation;
  r.collisionTime = header + payload + b.difs + b.propagation;
  r.meanSlot = (1.0 - ptr) * b.slot + ptr * ps * r.successTime + ptr * (1.0 - ps) * r.collisionTime;
  r.throughput = ps * ptr * payload / r.meanSlot;
  r.oneHopDelay = n * r.meanSlot / (ptr * ps);
  return r;
}

}  // namespace vmcs::swarm
