#pragma once
/// @file
/// Ground-truth state of the UVs and targets of a mission (what the simulator knows, not
/// what the UVs observe).

#include "vmcs/swarm/types.hpp"

#include <optional>

namespace vmcs::swarm {

/// Ground-truth state of one UV.
struct UvState {
  Vec3 position = Vec3::Zero();  ///< m
  Vec3 velocity = Vec3::Zero();  ///< applied velocity of the last step, m/s
  double load = 0.0;             ///< C_i, load units
  double collected = 0.0;        ///< load picked up from targets so far, load units
  double delivered = 0.0;        ///< load unloaded at the station so far, load units
  double distanceFlown = 0.0;    ///< m
};

/// Ground-truth state of one target.
struct TargetState {
  TargetId id = 0;
  Vec3 position = Vec3::Zero();       ///< m
  double initialLoad = 0.0;           ///< load units
  double remaining = 0.0;             ///< R_k, load units
  double spawnTime = 0.0;             ///< s
  std::optional<double> emptiedTime;  ///< s, when R_k reached 0
};

}  // namespace vmcs::swarm
