// vmcs map info / vmcs map query / vmcs map generate / vmcs map convert.
#include "commands.hpp"

#include "vmcs/swarm/map_info.hpp"

#include "vmcs/baselines/path_planner.hpp"

#include "vmcs/mapping/generators.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/mapping/point_cloud.hpp"
#include "vmcs/mapping/scan_set.hpp"

#include <octomap/OcTree.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace vmcs::app {

namespace {
void printInfo(const mapping::OccupancyWorld& w, bool json) {
  const mapping::MapInfo& i = w.info();
  const auto dims = w.gridDims();
  if (json) {
    const nlohmann::json j = swarm::mapInfoJson(w);  // the fields GET /v1/maps answers too
    std::cout << j.dump(2) << "\n";
    return;
  }
  const mapping::Vec3 s = i.bounds.size();
  const double box = s.prod();
  std::cout << std::fixed << std::setprecision(3);
  std::cout << i.file << ": OctoMap " << i.treeType << ", resolution " << i.resolution << " m\n";
  std::cout << "  name     " << std::filesystem::path(i.file).stem().string()
            << "; frame: the map's own (runs on it use it as the world frame, x y z in m)\n";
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
  info->add_option("file", *file, "OctoMap file (.bt or .ot), or a shipped map by name")
      ->required()
      ->transform(shippedFile(Shipped::Map));
  info->add_flag("--json", *json, "Print JSON instead of text");

  CLI::App* query = app.add_subcommand(
      "query", "Whether a body fits at a point of a .bt/.ot map: the cell's state, the clearance, and why not");
  auto qFile = std::make_shared<std::string>();
  auto qPoint = std::make_shared<std::vector<double>>();
  auto qRadius = std::make_shared<double>(0.5);
  auto qUnknown = std::make_shared<std::string>("occupied");
  auto qJson = std::make_shared<bool>(false);
  query->add_option("file", *qFile, "OctoMap file (.bt or .ot), or a shipped map by name")
      ->required()
      ->transform(shippedFile(Shipped::Map));
  query->add_option("point", *qPoint, "x,y,z in the map's frame, m")->required()->delimiter(',')->expected(3);
  query->add_option("--radius", *qRadius, "Body radius, m")
      ->capture_default_str()
      ->check(CLI::Range(baselines::kBodyRadiusRange.min, baselines::kBodyRadiusRange.max));
  query->add_option("--unknown", *qUnknown, "Never-observed cells count as")
      ->capture_default_str()
      ->check(CLI::IsMember({"occupied", "free"}));
  query->add_flag("--json", *qJson, "Print JSON instead of text");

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
  auto origin = std::make_shared<std::vector<double>>(std::vector<double>{0, 0, 0});
  auto centered = std::make_shared<bool>(false);
  gen->add_option("--origin", *origin, "Lower corner of the world box x,y,z in m (a multiple of the resolution)")
      ->delimiter(',')
      ->expected(3)
      ->capture_default_str();
  gen->add_flag("--centered", *centered,
                "Centre the world on the map frame's origin (negative coordinates; overrides --origin)");
  gen->add_option("--clear-radius", opts->clearRadius, "Free ball around the world centre, m")->capture_default_str();
  gen->add_option("-o,--output", *out, "Output .bt file")->required();

  CLI::App* conv = app.add_subcommand(
      "convert",
      "Convert a point cloud (.ply, .pcd, .xyz), an OctoMap scan graph (.graph) or a scan list (.yaml) to an "
      "OctoMap .bt/.ot with OctoMap's own insertion (as its graph2tree)");
  auto cloudIn = std::make_shared<std::string>();
  auto convOut = std::make_shared<std::string>();
  auto convRes = std::make_shared<double>(0.1);
  auto sensor = std::make_shared<std::vector<double>>();
  auto maxRange = std::make_shared<double>(-1.0);
  auto global = std::make_shared<bool>(false);
  conv->add_option("input", *cloudIn,
                   "A point cloud (.ply ascii/binary, .pcd ascii/binary, .xyz); an OctoMap scan graph (.graph, "
                   "each node a scan in its sensor's frame with the sensor's pose); or a scan list (.yaml: scans: "
                   "[{cloud, origin, frame, orientation}], docs/worlds.md)")
      ->required();
  conv->add_option("-o,--output", *convOut,
                   "Output map: .bt (maximum likelihood, pruned) or .ot (every cell's probability), as graph2tree "
                   "writes them")
      ->required();
  conv->add_option("--resolution", *convRes, "Voxel edge, m")->capture_default_str();
  conv->add_option("--sensor-origin", *sensor,
                   "A single cloud's sensor, x,y,z in m: cells along each ray become free (insertPointCloud); "
                   "without it only the points' cells are marked occupied (scan graphs and lists carry their own)")
      ->delimiter(',')
      ->expected(3);
  conv->add_option("--max-range", *maxRange, "Rays are cut at this range, m (-1 = unlimited; graph2tree's -m)")
      ->capture_default_str();
  conv->add_flag("--global", *global,
                 "A scan graph's points are in the map frame already; node poses give only the sensor's position "
                 "(graph2tree's -g)");

  return [=]() -> int {
    return reportErrors("map", [&]() -> int {
      if (conv->parsed()) {
        const std::string ext = std::filesystem::path(*cloudIn).extension().string();
        const bool graph = ext == ".graph", list = ext == ".yaml" || ext == ".yml";
        auto endsWith = [&](const char* tail) {
          const std::size_t n = std::char_traits<char>::length(tail);
          return convOut->size() > n && convOut->compare(convOut->size() - n, n, tail) == 0;
        };
        if (!endsWith(".bt") && !endsWith(".ot")) {
          std::cerr << "vmcs map convert: error: --output: expected a file name ending in .bt or .ot, got '" << *convOut
                    << "'\n";
          return kExitBadInput;
        }
        if ((graph || list) && !sensor->empty()) {
          std::cerr << "vmcs map convert: error: --sensor-origin: a " << (graph ? "scan graph" : "scan list")
                    << " gives each scan's sensor pose; expected no --sensor-origin with " << *cloudIn << "\n";
          return kExitBadInput;
        }
        if (*global && !graph) {
          std::cerr << "vmcs map convert: error: --global: only for a scan graph (.graph), got " << *cloudIn << "\n";
          return kExitBadInput;
        }
        const auto t0 = std::chrono::steady_clock::now();
        std::unique_ptr<octomap::OcTree> tree;
        std::string what, note;
        try {
          if (graph || list) {
            const mapping::ScanSet set =
                graph ? mapping::readScanGraph(*cloudIn, *global) : mapping::readScanList(*cloudIn);
            tree = mapping::scansToOctree(set, *convRes, *maxRange);
            what = std::string(set.format) + ", " + std::to_string(set.scans.size()) + " scans, " +
                   std::to_string(set.points()) + " points) -> " + *convOut + " at " + mapping::formatNumber(*convRes) +
                   " m, rays from each scan's sensor";
          } else {
            const mapping::PointCloud cloud = mapping::readPointCloud(*cloudIn);
            mapping::CloudInsertion how;
            how.resolution = *convRes;
            how.maxRange = *maxRange;
            if (!sensor->empty()) how.sensorOrigin = mapping::Vec3((*sensor)[0], (*sensor)[1], (*sensor)[2]);
            tree = mapping::cloudToOctree(cloud, how);
            what = cloud.format + ", " + std::to_string(cloud.points.size()) + " points) -> " + *convOut + " at " +
                   mapping::formatNumber(how.resolution) + " m, " +
                   (how.sensorOrigin ? "rays from " + mapping::formatPoint(*how.sensorOrigin)
                                     : std::string("points only (no sensor origin: free space stays unknown)"));
            if (cloud.viewpoint && !how.sensorOrigin) {
              std::ostringstream n;
              n << "  note: the .pcd gives VIEWPOINT " << mapping::formatPoint(*cloud.viewpoint) << "; --sensor-origin "
                << cloud.viewpoint->x() << "," << cloud.viewpoint->y() << "," << cloud.viewpoint->z()
                << " would mark the space it saw free\n";
              note = n.str();
            }
          }
        } catch (const std::invalid_argument& e) {
          throw mapping::InputError(*cloudIn + ": " + e.what());
        }
        mapping::writeMapFile(*tree, *convOut);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::cout << "vmcs map convert: " << *cloudIn << " (" << what << ", " << tree->size() << " nodes, "
                  << std::fixed << std::setprecision(2) << s << " s\n"
                  << note;
        return 0;
      }
      if (query->parsed()) {
        const mapping::Vec3 p((*qPoint)[0], (*qPoint)[1], (*qPoint)[2]);
        if (!p.allFinite()) throw mapping::InputError("point: expected finite coordinates x,y,z");
        const auto w = mapping::OccupancyWorld::load(*qFile, mapping::parseUnknownPolicy(*qUnknown));
        nlohmann::json j = swarm::pointQueryJson(*w, p, *qRadius);
        if (*qJson) {
          j["map"] = *qFile;
          std::cout << j.dump(2) << "\n";
          return 0;
        }
        std::cout << *qFile << " at " << mapping::formatPoint(p) << " m: cell " << j["cell"].get<std::string>();
        if (!j["clearance_m"].is_null())
          std::cout << ", clearance " << mapping::formatNumber(j["clearance_m"].get<double>()) << " m";
        std::cout << ", box wall " << mapping::formatNumber(j["wall_distance_m"].get<double>()) << " m\n";
        std::cout << "  a body of radius " << mapping::formatNumber(*qRadius) << " m ";
        if (j["fits"].get<bool>())
          std::cout << "fits here\n";
        else
          std::cout << "does not fit: " << j["reason"].get<std::string>() << "\n";
        return 0;
      }
      if (info->parsed()) {
        const auto w = mapping::OccupancyWorld::load(*file);
        printInfo(*w, *json);
        return 0;
      }
      opts->kind = mapping::parseWorldKind(*kind);
      opts->size = mapping::Vec3((*size)[0], (*size)[1], (*size)[2]);
      opts->origin = mapping::Vec3((*origin)[0], (*origin)[1], (*origin)[2]);
      if (*centered)  // half the size, rounded to whole voxels so the lattice stays aligned
        opts->origin = -((0.5 * opts->size / opts->resolution).array().round() * opts->resolution).matrix();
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
