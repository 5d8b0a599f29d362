#pragma once
/// @file
/// Command delays of the centralized schemes: eq. 20 (delay = t_onehop x N_hops) with
/// t_onehop from Bianchi's 802.11 DCF model, a fixed value, or none. The options are the
/// centralized schemes' own block, section `network.delay:` of a scenario.

#include "vmcs/swarm/scenario.hpp"
#include "vmcs/swarm/settings.hpp"

#include <array>
#include <cstdint>

namespace vmcs::baselines {

/// Parameters of Bianchi's saturated IEEE 802.11 DCF model (basic access). Defaults are
/// the FHSS parameter set of Bianchi's own evaluation (G. Bianchi, "Performance Analysis
/// of the IEEE 802.11 Distributed Coordination Function", IEEE JSAC 18(3), 2000, Table II).
struct BianchiParams {
  int cwMin = 32;             ///< W, minimum contention window, slots
  int maxBackoffStage = 3;    ///< m: CW_max = 2^m W
  double slot = 50e-6;        ///< sigma, s
  double sifs = 28e-6;        ///< s
  double difs = 128e-6;       ///< s
  double propagation = 1e-6;  ///< delta, s
  double bitRate = 1e6;       ///< channel bit rate, bit/s
  double payloadBits = 8184;  ///< E[P], bits
  double macHeaderBits = 272;
  double phyHeaderBits = 128;
  double ackBits = 112;  ///< plus a PHY header
};

/// The solution of Bianchi's model for @p n saturated stations.
struct BianchiResult {
  double tau = 0.0;            ///< probability a station transmits in a slot
  double p = 0.0;              ///< conditional collision probability
  double successTime = 0.0;    ///< T_s, s
  double collisionTime = 0.0;  ///< T_c, s
  double meanSlot = 0.0;       ///< expected duration of a generic slot, s
  double throughput = 0.0;     ///< normalised system throughput S
  /// Mean time between two successful transmissions of one station (its mean service
  /// time under saturation), s: n E[slot] / (P_tr P_s). Used as the one-hop delay.
  double oneHopDelay = 0.0;
};

/// Solves the fixed point tau(p), p = 1 - (1 - tau)^(n-1) (bisection on p) and derives
/// the timing. @p n >= 1. Throws std::invalid_argument for n < 1 or bad parameters.
[[nodiscard]] BianchiResult solveBianchi(int n, const BianchiParams& b = {});

/// Eq. 20: the delay of a command from the station to a UV @p hops hops away.
[[nodiscard]] inline double commandDelay(double oneHop, int hops) { return oneHop * (hops < 1 ? 1 : hops); }

/// How the one-hop delay t_onehop of eq. 20 is obtained.
enum class DelayModel : std::uint8_t { None, Fixed, Bianchi };
inline constexpr std::array<std::pair<DelayModel, const char*>, 3> kDelayModelNames{
    {{DelayModel::None, "none"}, {DelayModel::Fixed, "fixed"}, {DelayModel::Bianchi, "bianchi"}}};
[[nodiscard]] const char* toString(DelayModel d);

/// Scenario block `network.delay:` (schemes centralized and centralized-ompl).
struct DelayOptions {
  static constexpr const char* kSection = "network.delay";
  DelayModel model = DelayModel::Bianchi;  ///< how t_onehop is obtained
  double fixedOneHop = 0.01;               ///< t_onehop for DelayModel::Fixed, s
  int contenders = 0;     ///< stations contending for the channel in Bianchi's model; 0 = UVs + station
  BianchiParams bianchi;  ///< 802.11 DCF parameters (Bianchi 2000, Table II)
  void describe(swarm::SettingList& l);
};

/// t_onehop (s) the scenario's delay block gives for its swarm.
[[nodiscard]] double oneHopDelay(const swarm::Scenario& s);

}  // namespace vmcs::baselines
