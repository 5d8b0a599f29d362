#pragma once
/// @file
/// Point clouds in (.ply, .pcd, .xyz) and their conversion to an OctoMap OcTree with
/// OctoMap's own insertion (`vmcs map convert`). The readers accept the common layouts of
/// each format and refuse the rest with one line naming the file, the place and what was
/// expected; a NaN or infinite coordinate is refused, not dropped.

#include "vmcs/mapping/environment.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace vmcs::mapping {

/// Largest point cloud file read (bytes): 4 GiB.
inline constexpr std::uint64_t kMaxPointCloudFileBytes = 4ULL << 30;

/// Points of a cloud, in the cloud's (the map's) frame, m.
struct PointCloud {
  std::vector<Vec3> points;
  std::string format;             ///< "ply ascii", "ply binary_little_endian", "pcd binary", "xyz", ...
  std::optional<Vec3> viewpoint;  ///< a .pcd's VIEWPOINT translation, if not the origin
};

/// Reads @p path by its extension: .ply (ascii, binary little or big endian; the vertex
/// element's x, y, z of any scalar type), .pcd (DATA ascii or binary; fields x, y, z of type
/// F), .xyz (one point per line, "x y z" with anything after ignored; # comments). Throws
/// InputError naming the file and, where it helps, the line or point.
[[nodiscard]] PointCloud readPointCloud(const std::string& path);
/// readPointCloud on bytes already read; @p name stands for the file (extension included).
[[nodiscard]] PointCloud parsePointCloud(const std::string& bytes, const std::string& name);

/// How a cloud becomes occupancy.
struct CloudInsertion {
  double resolution = 0.1;  ///< voxel edge of the tree, m
  /// The sensor that saw the cloud: with it, OctoMap's insertPointCloud marks the cells along
  /// each ray free and the end cell occupied (its probabilistic update); without, every point's
  /// cell is updated as occupied only and the rest stays unknown. Points within 1e-3 resolution
  /// of the origin are skipped (returns at the sensor itself measure nothing).
  std::optional<Vec3> sensorOrigin;
  double maxRange = -1.0;  ///< m; rays longer than this are cut (end not occupied); < 0 = unlimited
};

/// Builds a tree from @p cloud with OctoMap's insertion (see CloudInsertion). Throws
/// std::invalid_argument for a resolution outside [1e-3, 100] m, an empty cloud, a point
/// beyond OctoMap's key range, or a ray longer than OctoMap's ray buffer (99000 cells).
[[nodiscard]] std::unique_ptr<octomap::OcTree> cloudToOctree(const PointCloud& cloud, const CloudInsertion& how);

}  // namespace vmcs::mapping
