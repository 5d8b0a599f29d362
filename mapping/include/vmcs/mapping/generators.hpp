#pragma once
/// @file
/// Seeded, reproducible generators of cluttered worlds (OctoMap OcTrees with free and
/// occupied cells), and writing trees to .bt files.

#include "vmcs/mapping/environment.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace octomap {
class OcTree;
}

namespace vmcs::mapping {

enum class WorldKind : std::uint8_t {
  Forest,  ///< vertical trunks (cylinders), radius 0.3-1.0 m, full or partial height
  Urban,   ///< buildings: boxes on the ground, footprint 5-20 m, height 5 m up to the world top
  Boxes,   ///< axis-aligned boxes of edge 2-10 m anywhere in the volume
};

[[nodiscard]] const char* toString(WorldKind k);
/// Parses "forest" / "urban" / "boxes"; throws std::invalid_argument otherwise.
[[nodiscard]] WorldKind parseWorldKind(const std::string& s);

/// Parameters of a generated world. Units: m.
struct GeneratorOptions {
  WorldKind kind = WorldKind::Forest;
  std::uint64_t seed = 1;
  /// Forest and urban: fraction of the ground area covered by trunks / building
  /// footprints; boxes: fraction of the volume filled. In (0, 0.5].
  double density = 0.05;
  Vec3 size = Vec3(100.0, 100.0, 50.0);  ///< world extent, m
  /// Lower corner of the world box [origin, origin + size], m (a multiple of the resolution).
  Vec3 origin = Vec3::Zero();
  double resolution = 0.5;  ///< voxel edge, m
  /// A ball of this radius (m) around the world centre is kept free, so the default
  /// gateway and start area of a mission are in free space.
  double clearRadius = 12.0;
};

/// Builds the world: every voxel of the box is known (free or occupied).
/// Throws std::invalid_argument for out-of-range options.
[[nodiscard]] std::unique_ptr<octomap::OcTree> generateWorld(const GeneratorOptions& o);

/// Writes @p tree as an OctoMap binary (.bt) file, all or nothing (a temporary file is
/// renamed into place). Throws MapError when the file cannot be written.
void writeBinaryTree(const octomap::OcTree& tree, const std::string& path);

/// Writes @p tree as OctoMap's tools write a map they built, by @p path's extension, all or
/// nothing: .bt is the maximum-likelihood tree, pruned (OcTree::writeBinary, which turns
/// @p tree itself into it); .ot keeps every node's probability (OcTree::write). Throws
/// MapError for another extension or when the file cannot be written.
void writeMapFile(octomap::OcTree& tree, const std::string& path);

}  // namespace vmcs::mapping
