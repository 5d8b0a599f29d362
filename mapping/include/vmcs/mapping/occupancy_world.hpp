#pragma once
/// @file
/// OctoMap worlds: loading .bt/.ot OcTrees, map statistics, and a dense query grid
/// built from the tree (occupancy bytes, a 3D DDA ray caster validated against
/// OctoMap's castRay, and a Euclidean clearance field). OctoMap stays the map format
/// and the reference; the grid is what the simulator queries every step.

#include "vmcs/mapping/environment.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace vmcs::mapping {

/// A map file that cannot be used. what() names the file and what was expected.
class MapError : public InputError {
 public:
  using InputError::InputError;
};

/// How cells the map never observed are treated, everywhere (sensing, collisions,
/// sampling). Default: occupied (a planner must not fly where nobody looked).
enum class UnknownPolicy : std::uint8_t { Occupied, Free };

[[nodiscard]] const char* toString(UnknownPolicy p);
/// Parses "occupied" / "free"; throws std::invalid_argument otherwise.
[[nodiscard]] UnknownPolicy parseUnknownPolicy(const std::string& s);

/// Statistics of a loaded map (`vmcs map info`).
struct MapInfo {
  std::string file;
  std::string treeType;     ///< "OcTree"
  double resolution = 0.0;  ///< m (finest voxel edge)
  Aabb bounds;              ///< metric bounding box of all known leaves, world frame, m
  std::size_t nodes = 0;    ///< tree nodes (inner + leaves)
  std::size_t leaves = 0;
  double occupiedVolume = 0.0;      ///< m^3
  double freeVolume = 0.0;          ///< m^3
  double unknownVolume = 0.0;       ///< m^3 inside `bounds` neither occupied nor free
  double occupancyThreshold = 0.5;  ///< probability above which a cell is occupied
};

/// Memory of the dense query grid per cell: state, blocked flag, clearance (float).
inline constexpr std::uint64_t kGridBytesPerCell = 6;
/// A map whose grid would need more than this is refused before allocation (1 GiB;
/// docs/reliability.md). The grid spans the known leaves' bounding box at the finest resolution.
inline constexpr std::uint64_t kMaxGridBytes = 1ULL << 30;

/// Cell states of the dense grid.
enum class Cell : std::uint8_t { Free = 0, Occupied = 1, Unknown = 2 };

/// An OcTree-backed world. Thread-safety rule: all const methods may be called
/// concurrently (the tree and grid are never modified after construction).
class OccupancyWorld final : public Environment {
 public:
  /// Loads @p path (.bt binary or .ot full OcTree). Throws MapError for a missing,
  /// unreadable, truncated or corrupt file, or an .ot of another tree type.
  /// @p box: the world box (world frame = the map's frame, m) to crop or extend the map to;
  /// cells of it the map does not cover are unknown. Default: the map's known bounds.
  /// @p freeWhenPointsOnly: a map in which not one cell is observed free (a points-only cloud)
  /// is made with unknown space free whatever @p unknown says (unknownPolicy() tells which),
  /// without building the grid of the other policy first.
  static std::unique_ptr<OccupancyWorld> load(const std::string& path, UnknownPolicy unknown = UnknownPolicy::Occupied,
                                              const std::optional<Aabb>& box = std::nullopt,
                                              bool freeWhenPointsOnly = false);
  /// load() on the bytes of a map file already read; @p name stands for the file in messages
  /// (for the fuzzer and tests). The same checks, the same errors.
  /// @p maxGridBytes lowers the grid cap (the fuzzer keeps each input fast with it).
  static std::unique_ptr<OccupancyWorld> fromBytes(const std::string& bytes, const std::string& name,
                                                   UnknownPolicy unknown = UnknownPolicy::Occupied,
                                                   std::uint64_t maxGridBytes = kMaxGridBytes,
                                                   const std::optional<Aabb>& box = std::nullopt,
                                                   bool freeWhenPointsOnly = false);
  /// Takes ownership of an in-memory tree (for generators and tests).
  OccupancyWorld(std::shared_ptr<octomap::OcTree> tree, UnknownPolicy unknown, std::string name = "map",
                 std::uint64_t maxGridBytes = kMaxGridBytes, const std::optional<Aabb>& box = std::nullopt);
  ~OccupancyWorld() override;
  /// @p world's map under another unknown policy: the same tree (shared, not read again), the
  /// same box and name; the query grid and clearance are built anew, after @p world's are
  /// released (a campus-size map's grid is about 1 GB: the two never coexist).
  [[nodiscard]] static std::unique_ptr<OccupancyWorld> withUnknownPolicy(std::unique_ptr<OccupancyWorld> world,
                                                                         UnknownPolicy unknown);

  /// The flyable world: the box given at load, else the map's known bounding box (info().bounds).
  [[nodiscard]] Aabb bounds() const override { return box_; }
  /// True when no occupied (or, per policy, unknown) cell overlaps the sphere and the
  /// sphere is inside bounds().
  [[nodiscard]] bool isFree(const Vec3& p, double radius) const override;
  /// First blocking cell along the ray (DDA over the grid); the hit point is where the
  /// ray enters that cell's surface (not its centre). A ray leaving bounds() hits nothing.
  /// An origin inside a blocking cell hits at range 0.
  [[nodiscard]] std::optional<RayHit> castRay(const Vec3& origin, const Vec3& direction,
                                              double maxRange) const override;
  [[nodiscard]] std::string describe() const override;
  /// Runs of blocking cells (occupied; unknown too if @p unknownBlocks) the segment crosses,
  /// by a cell-by-cell walk (Amanatides-Woo) over the grid; the parts outside the grid cross
  /// nothing. An endpoint inside a blocking cell counts that run.
  [[nodiscard]] int wallsCrossed(const Vec3& a, const Vec3& b, bool unknownBlocks) const override;
  /// Occupied grid cells (never unknown ones) with a face on a non-occupied cell or the grid edge.
  [[nodiscard]] VoxelSet surfaceVoxels() const override;

  /// Distance (m) from @p p to the nearest blocking cell surface (0 inside one), from the
  /// precomputed Euclidean distance field; exact to within one cell (resolution).
  [[nodiscard]] double clearance(const Vec3& p) const override;
  /// A guaranteed lower bound (m) on the distance from @p p to every blocking cell of the
  /// grid (0 inside one): the field at p's cell less the field's error there, which is
  /// p's own distance to its cell centre plus the centre-to-surface slack of the nearest
  /// cell (half a diagonal less half a side). Tighter than clearance() minus the worst
  /// case (1.23 cells) wherever p is not in a cell corner.
  [[nodiscard]] double clearanceLowerBound(const Vec3& p) const;
  /// The box the query grid covers (m): the cells clearance() and clearanceLowerBound() know.
  [[nodiscard]] Aabb gridBox() const { return {origin_, origin_ + Vec3(nx_, ny_, nz_) * res_}; }
  /// FCL sphere-vs-octree checker (CollisionChecker).
  [[nodiscard]] std::unique_ptr<BodyChecker> makeBodyChecker(double radius) const override;

  [[nodiscard]] const MapInfo& info() const { return info_; }
  [[nodiscard]] UnknownPolicy unknownPolicy() const { return unknown_; }
  [[nodiscard]] const octomap::OcTree& tree() const { return *tree_; }
  [[nodiscard]] std::shared_ptr<const octomap::OcTree> sharedTree() const { return tree_; }
  /// True when a sphere at @p p of @p radius overlaps an unknown cell (any policy).
  [[nodiscard]] bool touchesUnknown(const Vec3& p, double radius) const;
  /// The grid state of the cell containing @p p (Unknown outside the grid).
  [[nodiscard]] Cell cellAt(const Vec3& p) const;
  [[nodiscard]] bool blocks(Cell c) const {
    return c == Cell::Occupied || (c == Cell::Unknown && unknown_ == UnknownPolicy::Occupied);
  }

  /// The same ray through OctoMap's own castRay (the reference the grid is tested
  /// against): ignoreUnknown per the policy, maxRange honoured, surface point from
  /// getRayIntersection. Slower; not used by the simulator.
  [[nodiscard]] std::optional<RayHit> castRayOctomap(const Vec3& origin, const Vec3& direction, double maxRange) const;

  /// Grid geometry (for tests and renderers): the world box snapped out to the map's voxel lattice.
  [[nodiscard]] double resolution() const override { return res_; }
  [[nodiscard]] const Vec3& gridOrigin() const { return origin_; }
  [[nodiscard]] std::array<int, 3> gridDims() const { return {nx_, ny_, nz_}; }

 private:
  void buildGrid(std::uint64_t maxGridBytes, const std::optional<Aabb>& box);
  void buildClearance();
  [[nodiscard]] std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(ny_) + static_cast<std::size_t>(j)) *
               static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(i);
  }
  [[nodiscard]] bool blockedCell(int i, int j, int k) const;
  template <class Pred>
  [[nodiscard]] bool sphereTouches(const Vec3& p, double radius, Pred pred) const;

  std::shared_ptr<octomap::OcTree> tree_;
  UnknownPolicy unknown_;
  MapInfo info_;
  Aabb box_;  // world box, m
  double res_ = 1.0;
  Vec3 origin_ = Vec3::Zero();  // corner of cell (0,0,0), m
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<Cell> cells_;
  std::vector<std::uint8_t> blocked_;  // 1 where blocks(cells_) under the policy
  std::vector<float> clearance_;       // m, per cell centre
};

/// While alive, silences OctoMap's progress messages (it prints to stdout and, through
/// OCTOMAP_DEBUG, to stderr). Instances in several threads take turns (a process-wide
/// lock is held while one is alive).
class QuietOctomap {
 public:
  QuietOctomap();
  ~QuietOctomap();
  QuietOctomap(const QuietOctomap&) = delete;
  QuietOctomap& operator=(const QuietOctomap&) = delete;

 private:
  int savedErr_ = -1;
  std::streambuf* savedOut_ = nullptr;
};

}  // namespace vmcs::mapping
