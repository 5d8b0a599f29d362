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

void computeTrueHops(std::span<const Vec3> positions, const SpatialIndex& index, const Vec3& gateway, double range,
                     std::vector<int>& hops) {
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

}  // namespace vmcs::swarm
