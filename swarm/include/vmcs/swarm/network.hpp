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
void computeTrueHops(std::span<const Vec3> positions, const SpatialIndex& index, const Vec3& gateway,
                     double range, std::vector<int>& hops);

/// Parameters of Bianchi's saturated IEEE 802.11 DCF model (basic access). Defaults are
/// the FHSS parameter set of Bianchi's own evaluation (G. Bianchi, "Performance Analysis
/// of the IEEE 802.11 Distributed Coordination Function", IEEE JSAC 18(3), 2000, Table II).
struct BianchiParams {
  int cwMin = 32;                 ///< W, minimum contention window, slots
  int maxBackoffStage = 3;        ///< m: CW_max = 2^m W
  double slot = 50e-6;            ///< sigma, s
  double sifs = 28e-6;            ///< s
  double difs = 128e-6;           ///< s
  double propagation = 1e-6;      ///< delta, s
  double bitRate = 1e6;           ///< channel bit rate, bit/s
  double payloadBits = 8184;      ///< E[P], bits
  double macHeaderBits = 272;
  double phyHeaderBits = 128;
  double ackBits = 112;           ///< plus a PHY header
};

/// The solution of Bianchi's model for @p n saturated stations.
struct BianchiResult {
  double tau = 0.0;           ///< probability a station transmits in a slot
  double p = 0.0;             ///< conditional collision probability
  double successTime = 0.0;   ///< T_s, s
  double collisionTime = 0.0; ///< T_c, s
  double meanSlot = 0.0;      ///< expected duration of a generic slot, s
  double throughput = 0.0;    ///< normalised system throughput S
  /// Mean time between two successful transmissions of one station (its mean service
  /// time under saturation), s: n E[slot] / (P_tr P_s). Used as the one-hop delay.
  double oneHopDelay = 0.0;
};

/// Solves the fixed point tau(p), p = 1 - (1 - tau)^(n-1) (bisection on p) and derives
/// the timing. @p n >= 1. Throws std::invalid_argument for n < 1 or bad parameters.
[[nodiscard]] BianchiResult solveBianchi(int n, const BianchiParams& b = {});

/// Eq. 20: the delay of a command from the station to a UV @p hops hops away.
[[nodiscard]] inline double commandDelay(double oneHop, int hops) { return oneHop * (hops < 1 ? 1 : hops); }

}  // namespace vmcs::swarm
