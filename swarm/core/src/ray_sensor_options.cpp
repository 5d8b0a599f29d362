#include "vmcs/swarm/ray_sensor_options.hpp"

#include "vmcs/swarm/limits.hpp"

namespace vmcs::swarm {

void RaySensorOptions::describe(SettingList& l) {
  l.boolean("enabled", enabled, "ray-cast obstacle sensing (worlds with obstacles only)")
      .choice("pattern", pattern, {"grid", "sphere"}, "sphere: Fibonacci sphere; grid: azimuth x elevation")
      .integer("horizontal_rays", horizontalRays, "", SettingRange::closed(1, limits::kMaxRaysPerAxis),
               "grid: rays per elevation ring")
      .integer("vertical_rays", verticalRays, "", SettingRange::closed(1, limits::kMaxRaysPerAxis),
               "grid: elevation rings; sphere: total rays = horizontal x vertical")
      .real("fov_horizontal_deg", fovHorizontalDeg, "deg", SettingRange::closed(1e-6, 360.0),
            "grid: horizontal field of view")
      .real("fov_vertical_deg", fovVerticalDeg, "deg", SettingRange::closed(0.0, 180.0), "grid: vertical field of view")
      .real("range_m", range, "m", SettingRange::closed(0.0, limits::kMaxLength),
            "maximum range; 0 = D_c (vmcs.collision_range_m)")
      .real("rate_hz", rateHz, "Hz", SettingRange::closed(1e-3, 1e4), "scans per second per UV")
      .real("noise_std_m", noiseStd, "m", SettingRange::closed(0.0, limits::kMaxLength),
            "Gaussian range noise (standard deviation)")
      .real("reference_rays", referenceRays, "", SettingRange::upTo(static_cast<double>(limits::kMaxRaysPerScan)),
            "total hit weight of a surface filling the view (ray-count normalisation)");
}

}  // namespace vmcs::swarm
