#pragma once
/// @file
/// A k-d tree over UV positions (nanoflann) for the neighbour queries of every step.

#include "vmcs/swarm/types.hpp"

#include <memory>
#include <span>
#include <utility>
#include <vector>

namespace vmcs::swarm {

/// Static k-d tree over a point set, rebuilt once per step (O(N log N)).
/// Thread-safety rule: queries are const and may run concurrently; build() may not run
/// concurrently with anything.
class SpatialIndex {
 public:
  SpatialIndex();
  ~SpatialIndex();
  SpatialIndex(const SpatialIndex&) = delete;
  SpatialIndex& operator=(const SpatialIndex&) = delete;

  /// (Re)builds over @p points (m). The index keeps a copy.
  void build(std::span<const Vec3> points);

  /// Indices and distances (m) of the points strictly within @p radius (m) of @p query,
  /// sorted by distance if @p sorted. @p out is cleared first.
  void radiusSearch(const Vec3& query, double radius, std::vector<std::pair<int, double>>& out,
                    bool sorted = true) const;

  /// Index and distance (m) of the point nearest to @p query other than index @p exclude
  /// (-1 = none); {-1, +inf} when there is no such point.
  [[nodiscard]] std::pair<int, double> nearest(const Vec3& query, int exclude = -1) const;

  [[nodiscard]] std::size_t size() const { return points_.size(); }

 private:
  struct Tree;
  std::vector<Vec3> points_;
  std::unique_ptr<Tree> tree_;
};

/// Exact fixed-radius neighbour lists of a moving point set, updated every step in
/// O(N k) from Verlet candidate lists (radius + skin) that are rebuilt from a uniform
/// cell grid (cells of radius + skin: a spatial index that costs O(N k), no tree) only
/// when some point has moved more than skin / 2 since
/// the last rebuild. Up to kDenseUpTo points every pair is tested instead, once per pair
/// and vectorized: like a k-d tree's leaf, a block that small is cheaper to scan than to
/// index (docs/performance.md has the measured crossover). The lists are always exact for
/// the current positions.
class NeighborList {
 public:
  /// Default size up to which all pairs are tested (no candidate lists).
  static constexpr std::size_t kDenseUpTo = 128;

  /// @param range neighbour radius (m, strict: distance < range); @param skin extra
  /// candidate radius (m, > 0); @param denseUpTo point count up to which every pair is
  /// tested (0: always candidate lists).
  NeighborList(double range, double skin, std::size_t denseUpTo = kDenseUpTo);

  /// Recomputes the lists for @p positions (m).
  void update(std::span<const Vec3> positions);

  /// Neighbours of point i (never i itself): ids()[offsets()[i] .. offsets()[i+1]),
  /// with squaredDistances() (m^2, |p_j - p_i|^2 as Eigen's squaredNorm() computes it)
  /// alongside; in increasing id order up to denseUpTo points, else in no particular order.
  [[nodiscard]] std::span<const std::size_t> offsets() const { return offsets_; }
  [[nodiscard]] std::span<const int> ids() const { return {ids_.data(), count_}; }
  [[nodiscard]] std::span<const double> squaredDistances() const { return {dist2_.data(), count_}; }
  /// Distance (m) from point i to its nearest neighbour within range, +inf when it has none.
  [[nodiscard]] std::span<const double> nearestDistances() const { return nearest_; }
  [[nodiscard]] long long rebuilds() const { return rebuilds_; }
  [[nodiscard]] double range() const { return range_; }

 private:
  void rebuild(std::span<const Vec3> positions);
  void updateDense(std::span<const Vec3> positions);

  double range_, skin_;
  std::size_t denseUpTo_;
  std::vector<double> xs_, ys_, zs_, pair2_;                    // dense mode: coordinates, upper triangle of d^2
  std::vector<Vec3> anchor_;                                    // positions at the last rebuild
  std::vector<std::size_t> cellStart_, cellOf_, scratchCells_;  // cell grid of the last rebuild
  std::vector<int> order_;
  std::vector<std::size_t> candOffsets_;
  std::vector<int> candIds_;
  std::vector<std::size_t> offsets_;
  std::vector<int> ids_;
  std::vector<double> dist2_;
  std::vector<double> nearest_;
  std::size_t count_ = 0;  // entries of ids_ / dist2_ in use
  long long rebuilds_ = 0;
};

}  // namespace vmcs::swarm
