#pragma once
/// @file
/// The real communication graph (unit-disk, range D_n = W_max) and hop counts to the
/// gateway over it, independent of what the UVs believe (their c).

#include "vmcs/swarm/spatial_index.hpp"

#include <span>
#include <vector>

namespace vmcs::swarm {

/// Hop count of every UV to the gateway by breadth-first search over a graph given as
/// adjacency lists in CSR form: the neighbours of UV i are
/// @p adjacency[@p offsets[i] .. @p offsets[i+1]). @p gatewayNeighbors are the UVs
/// linked to the gateway (hop count 1). A UV with no route gets -1. O(N + E).
void computeTrueHops(std::span<const int> gatewayNeighbors, std::span<const std::size_t> offsets,
                     std::span<const int> adjacency, std::vector<int>& hops);

/// The same over the unit-disk graph of radius @p range (m) on @p positions, using
/// neighbour queries on @p index (built over @p positions): a link iff distance < range.
void computeTrueHops(std::span<const Vec3> positions, const SpatialIndex& index, const Vec3& gateway, double range,
                     std::vector<int>& hops);

}  // namespace vmcs::swarm
