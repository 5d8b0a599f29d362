#pragma once
/// @file
/// A map's facts as JSON: `vmcs map info --json`, the service's GET /v1/maps and the Python
/// package's map_info() write this one object (file, name, frame, resolution, bounds,
/// volumes, grid).

#include "vmcs/mapping/occupancy_world.hpp"

#include <nlohmann/json.hpp>

namespace vmcs::swarm {

/// `vmcs map info --json` of a loaded world.
[[nodiscard]] nlohmann::json mapInfoJson(const mapping::OccupancyWorld& w);

}  // namespace vmcs::swarm
