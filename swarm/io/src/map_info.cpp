#include "vmcs/swarm/map_info.hpp"

#include "vmcs/mapping/body_check.hpp"

#include <filesystem>

namespace vmcs::swarm {

namespace fs = std::filesystem;

nlohmann::json mapInfoJson(const mapping::OccupancyWorld& w) {
  const mapping::MapInfo& i = w.info();
  const auto dims = w.gridDims();
  return nlohmann::json{{"file", i.file},
                        {"name", fs::path(i.file).stem().string()},
                        {"frame", "map"},  // runs on the map use its frame as the world frame
                        {"tree_type", i.treeType},
                        {"resolution_m", i.resolution},
                        {"bounds_min_m", {i.bounds.min.x(), i.bounds.min.y(), i.bounds.min.z()}},
                        {"bounds_max_m", {i.bounds.max.x(), i.bounds.max.y(), i.bounds.max.z()}},
                        {"nodes", i.nodes},
                        {"leaves", i.leaves},
                        {"occupied_volume_m3", i.occupiedVolume},
                        {"free_volume_m3", i.freeVolume},
                        {"unknown_volume_m3", i.unknownVolume},
                        {"occupancy_threshold", i.occupancyThreshold},
                        {"grid_cells", {dims[0], dims[1], dims[2]}}};
}

nlohmann::json pointQueryJson(const mapping::OccupancyWorld& w, const mapping::Vec3& p, double radius) {
  const mapping::BodyCheck c = mapping::checkBody(w, p, radius);
  const bool inside = p.allFinite() && w.bounds().contains(p);
  const mapping::Cell cell = inside ? w.cellAt(p) : mapping::Cell::Unknown;
  const char* cellName = !inside                           ? "outside"
                         : cell == mapping::Cell::Free     ? "free"
                         : cell == mapping::Cell::Occupied ? "occupied"
                                                           : "unknown";
  const bool fits = c.problem == mapping::BodyProblem::None && !w.makeBodyChecker(radius)->collides(p);
  nlohmann::json j{{"point_m", {p.x(), p.y(), p.z()}},
                   {"cell", cellName},
                   {"unknown", w.unknownPolicy() == mapping::UnknownPolicy::Occupied ? "occupied" : "free"},
                   {"clearance_m", inside ? nlohmann::json(c.clearance) : nlohmann::json(nullptr)},
                   {"wall_distance_m", c.wallDistance},
                   {"radius_m", radius},
                   {"fits", fits},
                   {"problem", fits ? "none" : mapping::toString(c.problem)}};
  if (!fits) j["reason"] = mapping::describeBodyProblem(c, w, p, radius);
  return j;
}

}  // namespace vmcs::swarm
