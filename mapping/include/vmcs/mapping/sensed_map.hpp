#pragma once
/// @file
/// Occupancy built from sensing: ray scans inserted into an OctoMap with OctoMap's own
/// probabilistic update (insertPointCloud: the cells along each ray free, the end cell of a
/// ray that hit occupied; a ray that hit nothing frees its cells up to the sensor range and
/// marks no end). The swarm keeps one per UV and one at the station (swarm/sensing_map.hpp);
/// this class hides the OctoMap types from the swarm.
///
/// Thread-safety rule: one thread per map. insertScan() mutates the tree, and so may the first
/// const read after it (inner nodes of lazy insertions are updated then).

#include "vmcs/mapping/environment.hpp"

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace vmcs::mapping {

class OccupancyWorld;
enum class UnknownPolicy : std::uint8_t;

class SensedMap {
 public:
  /// An empty map (every cell unknown) of voxel edge @p resolution (m).
  explicit SensedMap(double resolution);
  /// A map starting from the prior map file @p priorPath (.bt/.ot; its resolution is used).
  /// Throws MapError for a bad file.
  static std::unique_ptr<SensedMap> fromPrior(const std::string& priorPath);
  ~SensedMap();
  SensedMap(const SensedMap&) = delete;
  SensedMap& operator=(const SensedMap&) = delete;

  /// One scan from @p origin (m): @p hits are surface points rays hit (within @p range), and
  /// @p missEnds the ends (at @p range) of rays that hit nothing. @p time (s): when it was
  /// made, kept per cell once trackOccupiedTimes() is on.
  void insertScan(const Vec3& origin, std::span<const Vec3> hits, std::span<const Vec3> missEnds, double range,
                  double time = 0.0);
  /// Scans inserted so far: a reader that keeps a copy knows whether the map changed since.
  [[nodiscard]] long long revision() const { return revision_; }

  /// From now on, remember when each cell was first marked occupied (for occupiedCells());
  /// the occupied cells already in the map (a prior's) count from time 0.
  void trackOccupiedTimes();
  /// A cell the map holds occupied now, at the finest resolution.
  struct TimedCell {
    Vec3 centre = Vec3::Zero();  ///< m, world frame
    double firstOccupied = 0.0;  ///< s: when a scan first marked it occupied
  };
  /// The occupied cells that trackOccupiedTimes() saw marked (key order: deterministic).
  [[nodiscard]] std::vector<TimedCell> occupiedCells() const;

  /// A copy of the map as a world to plan in: @p box is the world box (m); its cells the map
  /// does not know are unknown, counted per @p unknown. The copy does not change with the map.
  [[nodiscard]] std::unique_ptr<OccupancyWorld> snapshot(UnknownPolicy unknown, const Aabb& box) const;
  /// The occupied leaves now, as boxes (m, world frame; key order: deterministic).
  [[nodiscard]] std::vector<Aabb> occupiedBoxes() const;
  /// Whether the segment from @p a to @p b crosses no occupied cell (cells the map does not
  /// know count as free: what has not been seen is assumed open). True when a == b.
  [[nodiscard]] bool segmentClear(const Vec3& a, const Vec3& b) const;
  /// Volume of known (free or occupied) leaves, m^3.
  [[nodiscard]] double knownVolume() const;
  /// Over the cells of @p truth inside @p region (world frame, m) that this map knows: the
  /// fraction whose state (free / occupied) agrees with @p truth's; also how many cells that is.
  /// Cells @p truth does not know are left out.
  struct Agreement {
    double fraction = 0.0;
    long long cells = 0;
  };
  [[nodiscard]] Agreement agreementWith(const OccupancyWorld& truth, const Aabb& region) const;
  /// Writes the map as an OctoMap .bt file (all or nothing). Throws MapError.
  void write(const std::string& path) const;
  [[nodiscard]] double resolution() const;
  [[nodiscard]] const octomap::OcTree& tree() const {
    updateInner();
    return *tree_;
  }

 private:
  explicit SensedMap(std::unique_ptr<octomap::OcTree> tree);
  /// Inner nodes after lazy insertions (a read of the map calls it first).
  void updateInner() const;
  std::unique_ptr<octomap::OcTree> tree_;
  mutable bool innerStale_ = false;
  long long revision_ = 0;
  struct Times;  // first-occupied time per cell key
  std::unique_ptr<Times> times_;
};

}  // namespace vmcs::mapping
