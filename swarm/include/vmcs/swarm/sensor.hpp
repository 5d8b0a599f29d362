#pragma once
/// @file
/// Obstacle sensing: how sensed obstacle surfaces reach a UV's Observation.

#include "vmcs/swarm/potentials.hpp"

#include <vector>

namespace vmcs::swarm {

/// Produces the obstacle points one UV senses (fed into F_c, eq. 3-4).
///
/// Required: sense(). Thread-safety rule: sense() may be called concurrently for
/// different UVs; it must not mutate shared state (per-UV state indexed by @p id only).
class ObstacleSensor {
 public:
  virtual ~ObstacleSensor() = default;
  /// Appends to @p out (already cleared) the obstacle points UV @p id senses at
  /// @p position (m) at simulated time @p time (s).
  virtual void sense(UvId id, const Vec3& position, double time, std::vector<WeightedPoint>& out) = 0;
  /// Rays cast so far, over all UVs (for reports; not called while sense() runs).
  /// Default: 0, a sensor without rays.
  [[nodiscard]] virtual long long raysCast() const { return 0; }
};

}  // namespace vmcs::swarm
