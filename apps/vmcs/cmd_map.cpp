// vmcs map info / vmcs map generate.
#include "commands.hpp"

#include "vmcs/mapping/generators.hpp"
#include "vmcs/mapping/occupancy_world.hpp"

#include <octomap/OcTree.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <iomanip>
#include <iostream>

namespace vmcs::app {

namespace {
void printInfo(const mapping::OccupancyWorld& w, bool json) {
  const mapping::MapInfo& i = w.info();
  const auto dims = w.gridDims();
  if (json) {
    nlohmann::json j{{"file", i.file},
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
    std::cout << j.dump(2) << "\n";
    return;
  }
  const mapping::Vec3 s = i.bounds.size();
  const double box = s.prod();
  std::cout << std::fixed << std::setprecision(3);
  std::cout << i.file << ": OctoMap " << i.treeType << ", resolution " << i.resolution << " m\n";
  std::cout << "  bounds   [" << i.bounds.min.x() << ", " << i.bounds.min.y() << ", " << i.bounds.min.z() << "] to ["
            << i.bounds.max.x() << ", " << i.bounds.max.y() << ", " << i.bounds.max.z() << "] m (" << s.x() << " x "
            << s.y() << " x " << s.z() << " m)\n";
  std::cout << std::setprecision(1);
  std::cout << "  occupied " << i.occupiedVolume << " m^3 (" << 100.0 * i.occupiedVolume / box << "%)\n";
  std::cout << "  free     " << i.freeVolume << " m^3 (" << 100.0 * i.freeVolume / box << "%)\n";
  std::cout << "  unknown  " << i.unknownVolume << " m^3 (" << 100.0 * i.unknownVolume / box << "%)\n";
  std::cout << "  nodes    " << i.nodes << " (" << i.leaves << " leaves); query grid " << dims[0] << " x " << dims[1]
            << " x " << dims[2] << " cells\n";
}
}  // namespace

Command addMapCommand(CLI::App& app) {
  app.require_subcommand(1);
  CLI::App* info = app.add_subcommand("info", "Resolution, bounds and occupied/free/unknown volume of a .bt/.ot map");
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  info->add_option("file", *file, "OctoMap file (.bt or .ot)")->required();
  info->add_flag("--json", *json, "Print JSON instead of text");

  CLI::App* gen = app.add_subcommand("generate", "Write a seeded cluttered world (forest, urban, boxes) as a .bt file");
  auto kind = std::make_shared<std::string>();
  auto opts = std::make_shared<mapping::GeneratorOptions>();
  auto out = std::make_shared<std::string>();
  auto size = std::make_shared<std::vector<double>>(std::vector<double>{100, 100, 50});
  gen->add_option("kind", *kind, "forest | urban | boxes")
      ->required()
      ->check(CLI::IsMember({"forest", "urban", "boxes"}));
  gen->add_option("--seed", opts->seed, "Random seed")->capture_default_str();
  gen->add_option("--density", opts->density, "forest/urban: ground fraction covered; boxes: volume fraction (0, 0.5]")
      ->capture_default_str();
  gen->add_option("--resolution", opts->resolution, "Voxel edge, m")->capture_default_str();
  gen->add_option("--size", *size, "World extent x,y,z in m")->delimiter(',')->expected(3)->capture_default_str();
  gen->add_option("--clear-radius", opts->clearRadius, "Free ball around the world centre, m")->capture_default_str();
  gen->add_option("-o,--output", *out, "Output .bt file")->required();

  return [=]() -> int {
    return reportErrors("map", [&]() -> int {
      if (info->parsed()) {
        const auto w = mapping::OccupancyWorld::load(*file);
        printInfo(*w, *json);
        return 0;
      }
      opts->kind = mapping::parseWorldKind(*kind);
      opts->size = mapping::Vec3((*size)[0], (*size)[1], (*size)[2]);
      if (out->size() < 3 || out->substr(out->size() - 3) != ".bt") {
        std::cerr << "vmcs map generate: error: --output: expected a file name ending in .bt, got '" << *out << "'\n";
        return kExitBadInput;
      }
      const auto t0 = std::chrono::steady_clock::now();
      const auto tree = mapping::generateWorld(*opts);
      mapping::writeBinaryTree(*tree, *out);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::cout << "vmcs map generate: " << mapping::toString(opts->kind) << " seed " << opts->seed << " density "
                << opts->density << " -> " << *out << " (" << tree->size() << " nodes, " << std::fixed
                << std::setprecision(2) << s << " s)\n";
      return 0;
    });
  };
}

}  // namespace vmcs::app
