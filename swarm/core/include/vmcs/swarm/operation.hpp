#pragma once
/// @file
/// What a controller commands a UV to do in one control step: the engine applies it, a scheme
/// writes it (VMCS through the mappings of operation_mapping.hpp).

#include "vmcs/swarm/types.hpp"

#include <vector>

namespace vmcs::swarm {

/// What a UV does this control step.
struct Operation {
  /// Commanded velocity, world frame, m/s. The simulator moves the UV by tau * velocity.
  Vec3 velocity = Vec3::Zero();
  /// Levels of non-movement actuators, one per non-movement mapping, in the order the
  /// mappings were given (units: OperationMapping::unit()).
  std::vector<double> levels;
};

}  // namespace vmcs::swarm
