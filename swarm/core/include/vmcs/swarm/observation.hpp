#pragma once
/// @file
/// What one UV can know when it decides: the decentralization of VMCS is this type.
/// The simulator builds one Observation per UV per step from broadcasts and sensing;
/// a VMCS agent receives nothing else.

#include "vmcs/swarm/broadcast.hpp"
#include "vmcs/swarm/types.hpp"

#include <span>

namespace vmcs::mapping {
class SensedMap;
}

namespace vmcs::swarm {

/// An obstacle point with a weight (eq. 4 sums weight * f_c). UVs have weight 1; a ray
/// sensor gives each hit a weight so the sum does not grow with the ray count.
struct WeightedPoint {
  Vec3 position = Vec3::Zero();  ///< m, world frame
  double weight = 1.0;           ///< dimensionless, >= 0
};

/// A target's broadcast: its position and remaining load.
struct TargetBroadcast {
  TargetId id = 0;
  Vec3 position = Vec3::Zero();  ///< m, world frame
  double remaining = 0.0;        ///< R_k, load units (> 0 for every broadcast target)
};

/// One UV's view of the world at one control step.
struct Observation {
  double time = 0.0;  ///< simulated time, s
  UvId self = 0;
  Vec3 position = Vec3::Zero();  ///< own position P_i, m
  double load = 0.0;             ///< own load C_i, load units
  double capacity = 0.0;         ///< C_max, load units (known a priori)
  Vec3 gateway = Vec3::Zero();   ///< gateway position, m (known a priori)
  /// Whether the radio link to the gateway is up apart from range (a wall may block it:
  /// network.link_model); the range is checked by whoever uses it.
  bool gatewayLinked = true;
  Vec3 station = Vec3::Zero();  ///< station position, m (known a priori)
  /// Broadcasts of UVs within radio range (D_n) of this UV, never itself.
  NeighborView neighbors;
  /// Broadcasts of targets with remaining load (R_k > 0).
  std::span<const TargetBroadcast> targets;
  /// Obstacle surface points sensed within range (empty in open space).
  std::span<const WeightedPoint> obstacles;
  /// With world.sensing_map: this UV's own sensed map (its scans so far, this step's included);
  /// null otherwise. Read on the simulation's thread only (SensedMap's rule).
  const mapping::SensedMap* ownMap = nullptr;
};

}  // namespace vmcs::swarm
