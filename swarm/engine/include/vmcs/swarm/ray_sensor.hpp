#pragma once
/// @file
/// A LIDAR-like obstacle sensor: rays cast into the Environment, hits within range
/// become the obstacle points of eq. 3-4, with weights that make the summed repulsion
/// independent of the number of rays (docs/model.md, "Ray-count normalisation").

#include "vmcs/swarm/ray_sensor_options.hpp"
#include "vmcs/swarm/sensor.hpp"
#include "vmcs/swarm/types.hpp"

#include <string>
#include <vector>

namespace vmcs::swarm {

/// Unit ray directions and weights of a pattern (weights sum to referenceRays).
struct RayPattern {
  std::vector<Vec3> directions;
  std::vector<double> weights;
};
[[nodiscard]] RayPattern makeRayPattern(const RaySensorOptions& o);

/// Casts the pattern from each UV at rateHz (UVs staggered in phase), keeps the last
/// scan's hits between scans, and reports those within range.
class RaySensor final : public ObstacleSensor {
 public:
  /// @param range effective maximum range, m (> 0)
  RaySensor(const mapping::Environment& env, RaySensorOptions options, double range, int numUvs, std::uint64_t seed);
  void sense(UvId id, const Vec3& position, double time, std::vector<WeightedPoint>& out) override;

  /// Sum of the per-UV counts (each sense() call touches its own UV's count only).
  [[nodiscard]] long long raysCast() const override;
  [[nodiscard]] double range() const override { return range_; }
  void keepScans(bool on) override;
  [[nodiscard]] const SensorScan* lastScan(UvId id) const override;
  [[nodiscard]] const RayPattern& pattern() const { return pattern_; }

 private:
  const mapping::Environment& env_;
  RaySensorOptions options_;
  double range_;
  RayPattern pattern_;
  double period_;
  std::vector<double> nextScan_;                  // s, per UV
  std::vector<std::vector<WeightedPoint>> hits_;  // last scan's hits, per UV
  std::vector<Rng> noise_;                        // per-UV noise stream
  bool keepScans_ = false;
  std::vector<SensorScan> scans_;    // per UV: the last scan, if kept
  std::vector<std::uint8_t> fresh_;  // per UV: the last sense() made a new scan
  std::vector<long long> raysCast_;  // per UV: sense() for different UVs may run in parallel
};

}  // namespace vmcs::swarm
