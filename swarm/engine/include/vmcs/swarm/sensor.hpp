#pragma once
/// @file
/// Obstacle sensing: how sensed obstacle surfaces reach a UV's Observation.

#include "vmcs/swarm/observation.hpp"

#include <vector>

namespace vmcs::swarm {

/// One scan as sensed (for maps built from sensing): where it was taken and where each ray
/// ended, world frame, m.
struct SensorScan {
  Vec3 origin = Vec3::Zero();
  std::vector<Vec3> hits;      ///< surface points rays hit within range
  std::vector<Vec3> missEnds;  ///< ends of rays that hit nothing (at range, or where they left the world box)
  double range = 0.0;          ///< the sensor's range, m
};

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
  /// The farthest an obstacle point sense() reports can be, m. Default: 0, not known (a
  /// sensor that does not keep scans need not say).
  [[nodiscard]] virtual double range() const { return 0.0; }
  /// Keep each new scan for lastScan() (off by default: it costs the misses' end points).
  virtual void keepScans(bool /*on*/) {}
  /// The scan UV @p id made in its last sense() call, or null when that call reused an older
  /// scan (or scans are not kept). Valid until the next sense() for @p id. Default: null.
  [[nodiscard]] virtual const SensorScan* lastScan(UvId /*id*/) const { return nullptr; }
};

}  // namespace vmcs::swarm
