#pragma once
/// @file
/// The settings of the LIDAR-like obstacle sensor (scenario block `sensor:`); the engine's
/// RaySensor (ray_sensor.hpp) casts the rays.

#include "vmcs/swarm/settings.hpp"

#include <string>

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

}  // namespace vmcs::swarm
