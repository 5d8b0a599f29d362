#pragma once
/// @file
/// A map's facts as JSON: `vmcs map info --json`, the service's GET /v1/maps and the Python
/// package's map_info() write this one object (file, name, frame, resolution, bounds,
/// volumes, grid); and what a point of it holds (pointQueryJson).

#include "vmcs/mapping/occupancy_world.hpp"

#include <nlohmann/json.hpp>

namespace vmcs::swarm {

/// `vmcs map info --json` of a loaded world.
[[nodiscard]] nlohmann::json mapInfoJson(const mapping::OccupancyWorld& w);

/// `vmcs map query --json` (and Python's Map.query()): whether a body of @p radius (m) fits at
/// @p p, exactly as planning decides (FCL against the map's boxes), with the cell's state
/// (free, occupied, unknown, outside), clearance_m (null outside the box), wall_distance_m,
/// and, when it does not fit, problem (mapping::toString(BodyProblem)) and reason.
[[nodiscard]] nlohmann::json pointQueryJson(const mapping::OccupancyWorld& w, const mapping::Vec3& p, double radius);

}  // namespace vmcs::swarm
