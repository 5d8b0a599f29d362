#include "vmcs/swarm/map_info.hpp"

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

}  // namespace vmcs::swarm
