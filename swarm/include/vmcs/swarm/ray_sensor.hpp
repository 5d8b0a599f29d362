#pragma once
/// @file
/// A LIDAR-like obstacle sensor: rays cast into the Environment, hits within range
/// become the obstacle points of eq. 3-4, with weights that make the summed repulsion
/// independent of the number of rays (docs/model.md, "Ray-count normalisation").

#include "vmcs/swarm/sensor.hpp"
#include "vmcs/swarm/settings.hpp"
#include "vmcs/swarm/types.hpp"

#include <string>
#include <vector>

namespace vmcs::swarm {

/// Sensor parameters. The sensor frame is aligned with the world frame (the paper's
/// UVs have no heading); azimuth 0 = +x, elevation 0 = horizontal.
struct RaySensorOptions {
  bool enabled = true;              ///< sense obstacles at all (only worlds with obstacles are sensed)
  std::string pattern = "sphere";   ///< "sphere": Fibonacci sphere (full 4 pi, the default: UVs move in 3D); "grid":
                                    ///< azimuth x elevation grid
  int horizontalRays = 16;          ///< grid: rays per elevation ring
  int verticalRays = 4;             ///< grid: elevation rings; sphere: total rays = horizontal x vertical
  double fovHorizontalDeg = 360.0;  ///< grid: horizontal field of view, deg, centred on +x
  double fovVerticalDeg = 90.0;     ///< grid: vertical field of view, deg, centred on the horizon
  double range = 0.0;               ///< maximum range, m; 0 = D_c (vmcs.collision_range_m)
  double rateHz = 20.0;             ///< scans per second per UV (independent of the control step)
  double noiseStd = 0.0;            ///< Gaussian range noise, m (standard deviation)
  /// The summed weight of all rays: a surface filling the whole field of view weighs as
  /// much as this many point obstacles (UVs), whatever the ray count.
  double referenceRays = 64.0;

  [[nodiscard]] int rayCount() const { return horizontalRays * verticalRays; }
  /// The `sensor:` settings.
  void describe(SettingList& l);
};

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
