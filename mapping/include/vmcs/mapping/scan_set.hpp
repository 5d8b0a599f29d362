#pragma once
/// @file
/// Scans with their sensor poses, as OctoMap users keep them, and their insertion into one tree
/// the way OctoMap's own graph2tree builds a map (`vmcs map convert SCANS.graph` or
/// `SCANS.yaml`). Two inputs:
/// - an OctoMap scan graph (.graph, ScanGraph::writeBinary): each node a cloud in its sensor's
///   frame with the sensor's 6D pose, read with OctoMap's own ScanNode reader after a check of
///   the file's layout (counts that the file's size cannot hold are refused before anything is
///   allocated);
/// - a scan list (.yaml): clouds in any format readPointCloud reads, each with where its sensor
///   stood (docs/worlds.md, "Maps from scans").
/// The insertion is graph2tree's, call for call: each scan is moved by its pose with
/// OctoMap's own Pointcloud::transform (floats, as in the tool) and inserted with
/// insertPointCloud from the moved sensor origin, so the same scans give the same tree, byte
/// for byte (tests/mapping/test_scan_set.cpp runs graph2tree beside it).

#include "vmcs/mapping/environment.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace vmcs::mapping {

/// One scan: its points and the pose of the sensor that took them.
struct PosedScan {
  std::string name;                               ///< for messages: "node 3", "scans[2] (a.pcd)"
  std::vector<Vec3> points;                       ///< m; the map frame, or the sensor's (inSensorFrame)
  Vec3 position = Vec3::Zero();                   ///< where the sensor stood, map frame, m
  std::array<double, 4> orientation{1, 0, 0, 0};  ///< the sensor's orientation, unit quaternion (w, x, y, z)
  /// The points are in the sensor's frame: each is rotated by the orientation and moved by
  /// the position (graph2tree's default); else they are in the map frame already (its -g).
  bool inSensorFrame = false;
};

/// Scans read from one file.
struct ScanSet {
  std::vector<PosedScan> scans;
  std::string format;  ///< "octomap scan graph", "scan list"
  [[nodiscard]] std::size_t points() const;
};

/// Reads an OctoMap scan graph (binary .graph). @p global: the nodes' points are in the map
/// frame already and each pose's translation is only the sensor's position (graph2tree's -g).
/// Edges are checked for layout and otherwise ignored, as graph2tree ignores them. Throws
/// InputError naming the file, the node and the byte offset of what does not fit.
[[nodiscard]] ScanSet readScanGraph(const std::string& path, bool global);
/// readScanGraph on bytes already read; @p name stands for the file.
[[nodiscard]] ScanSet parseScanGraph(const std::string& bytes, const std::string& name, bool global);

/// Reads a scan list (YAML):
///
///     scans:
///       - cloud: scans/0001.pcd       # any readPointCloud format; relative to this file
///         origin: [x, y, z]           # where the sensor stood, m (map frame)
///         frame: sensor               # optional: map (default) or sensor
///         orientation: [w, x, y, z]   # frame: sensor only; default [1, 0, 0, 0]
///
/// With `frame: map` the cloud's points are already in the map frame; with `frame: sensor` they
/// are rotated by the orientation and moved to the origin. Unknown keys are refused; throws
/// InputError naming the file and the field ("scans[2].origin: expected ...").
[[nodiscard]] ScanSet readScanList(const std::string& path);

/// Builds one tree of resolution @p resolution (m) from @p set with OctoMap's insertion, in
/// the file's order: per scan, free along each ray, occupied at its end, rays cut at
/// @p maxRange m (< 0: unlimited). A point within 1e-3 resolution of its sensor is skipped.
/// Throws std::invalid_argument naming the scan and point for what OctoMap cannot hold (a
/// point beyond its key range, a ray longer than its ray buffer) and for a resolution outside
/// [1e-3, 100] m or no points at all.
[[nodiscard]] std::unique_ptr<octomap::OcTree> scansToOctree(const ScanSet& set, double resolution, double maxRange);

}  // namespace vmcs::mapping
