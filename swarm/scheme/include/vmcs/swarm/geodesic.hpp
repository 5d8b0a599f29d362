#pragma once
/// @file
/// Shortest-path distance through free space (beyond the paper: the geodesic attraction of
/// `vmcs-geodesic`, docs/model.md "Escape from stalls"). A grid of cells over the world box,
/// a cell free when a body at its centre is free (Environment::isFree), and per goal a
/// Dijkstra wavefront over the 26-neighbour graph (edge lengths 1, sqrt 2, sqrt 3 cells): the
/// distance field of that goal. It needs a map: the scenario's world (a "known environment"),
/// or with world.sensing_map each UV's own sensed map (what it has scanned, unknown cells free).
///
/// Thread-safety rule: a FreeGrid and the fields made from it are read-only after
/// construction; const methods may be called concurrently.

#include "vmcs/mapping/environment.hpp"
#include "vmcs/mapping/sensed_map.hpp"
#include "vmcs/swarm/types.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace vmcs::swarm {

/// Which cells of a world a body may be in.
class FreeGrid {
 public:
  /// @p cell: edge (m, > 0); @p bodyRadius (m): a cell is free when a sphere of this radius at
  /// its centre is free in @p env. @p repulsionRange (m, D_c; 0 = none): moving through a cell
  /// closer than that to an obstacle costs more, 1 + log(D_c / clearance) per metre (eq. 3's
  /// magnitude), so shortest paths keep to where the repulsion is weak. Throws
  /// std::invalid_argument for a grid over 2^27 cells.
  FreeGrid(const mapping::Environment& env, double cell, double bodyRadius, double repulsionRange = 0.0);
  /// The same over the world box @p box (m) from the occupied boxes @p occupied alone (a sensed
  /// map's cells; everything else free): a cell is blocked when its centre is closer than
  /// @p bodyRadius to an occupied box, and its clearance is the distance to the nearest one
  /// (looked for within max(bodyRadius, repulsionRange) only).
  FreeGrid(const mapping::Aabb& box, std::span<const mapping::Aabb> occupied, double cell, double bodyRadius,
           double repulsionRange = 0.0);
  [[nodiscard]] double cell() const { return cell_; }
  [[nodiscard]] const std::array<int, 3>& dims() const { return dims_; }
  [[nodiscard]] const Vec3& origin() const { return origin_; }
  /// The cell containing @p p, clamped into the grid.
  [[nodiscard]] std::array<int, 3> cellOf(const Vec3& p) const;
  [[nodiscard]] Vec3 centre(const std::array<int, 3>& c) const;
  [[nodiscard]] std::size_t index(const std::array<int, 3>& c) const {
    return (static_cast<std::size_t>(c[2]) * static_cast<std::size_t>(dims_[1]) + static_cast<std::size_t>(c[1])) *
               static_cast<std::size_t>(dims_[0]) +
           static_cast<std::size_t>(c[0]);
  }
  [[nodiscard]] bool free(std::size_t i) const { return free_[i] != 0; }
  /// Cost per metre of moving through cell @p i (>= 1; see the constructor).
  [[nodiscard]] float cost(std::size_t i) const { return cost_.empty() ? 1.0F : cost_[i]; }
  [[nodiscard]] std::size_t size() const { return free_.size(); }

 private:
  /// Sets origin_ and dims_ over @p box; throws for a grid over 2^27 cells.
  void sizeOver(const mapping::Aabb& box);
  double cell_;
  Vec3 origin_;
  std::array<int, 3> dims_{};
  std::vector<std::uint8_t> free_;
  std::vector<float> cost_;  // empty: 1 everywhere
};

/// The geodesic distance field of one goal on a FreeGrid.
class GeodesicField {
 public:
  /// @p goal (m). A goal whose cell is blocked starts the wave from the free cells within two
  /// cells of it, at their distance from the goal.
  GeodesicField(std::shared_ptr<const FreeGrid> grid, const Vec3& goal);
  /// Length (m) of the cheapest path from @p p to the goal through free cells: to the best
  /// cell next to p, then that cell's path; +inf when no path exists.
  [[nodiscard]] double distance(const Vec3& p) const;
  /// Unit vector from @p p along the cheapest path (toward the neighbouring cell, or the goal in
  /// its own cell, that minimises cost to go); zero when no path exists or p is at the goal.
  [[nodiscard]] Vec3 direction(const Vec3& p) const;
  [[nodiscard]] const Vec3& goal() const { return goal_; }
  /// The cost to go at a cell (m, cost-weighted; +inf: unreachable or blocked).
  [[nodiscard]] float at(std::size_t i) const { return dist_[i]; }

 private:
  /// The next point from @p p on the cheapest path, and that path's true length (m).
  struct Step {
    double length;
    Vec3 next;
  };
  [[nodiscard]] Step best(const Vec3& p) const;
  std::shared_ptr<const FreeGrid> grid_;
  Vec3 goal_;
  std::vector<float> dist_;  // cost to go, m (cost-weighted)
  std::vector<float> len_;   // true length of that path, m
};

/// Eq. 5 and eq. 6 with the shortest path (vmcs-geodesic): where a UV sees its goal (no
/// obstacle on the straight segment) the paper's straight line; else the distance and
/// direction of the goal's geodesic field, made the first time it is needed and kept.
/// Thread-safety rule: one instance per simulation (the known map) or per UV (its sensed
/// map), used from its thread (fields are made on demand).
class GeodesicAttraction {
 public:
  /// On the known world @p env (it must outlive this); @p cell, @p bodyRadius,
  /// @p repulsionRange: as FreeGrid's.
  GeodesicAttraction(const mapping::Environment& env, double cell, double bodyRadius, double repulsionRange = 0.0);
  /// On a UV's own sensed map @p map (it must outlive this) over the world box @p box: a goal is
  /// in view when the segment crosses no occupied cell of the map; the grid and every field are
  /// made anew when the map has changed, at most every @p refresh seconds (of toward()'s time).
  GeodesicAttraction(const mapping::SensedMap& map, const mapping::Aabb& box, double cell, double bodyRadius,
                     double repulsionRange, double refresh);
  struct Pull {
    double distance = 0.0;          ///< m
    Vec3 direction = Vec3::Zero();  ///< unit (zero: at the goal, or no path)
    bool straight = true;           ///< the paper's straight line (the goal is in view)
  };
  /// From @p p to @p goal at @p time (s); @p key names the goal (a target id, or kStationKey)
  /// for its field.
  [[nodiscard]] Pull toward(std::uint64_t key, const Vec3& goal, const Vec3& p, double time = 0.0);
  static constexpr std::uint64_t kStationKey = ~0ULL;
  /// Fields made so far (all grids), grids made so far, and the wall time spent making them (s).
  [[nodiscard]] long long fieldsMade() const { return fieldsMade_; }
  [[nodiscard]] long long gridsMade() const { return gridsMade_; }
  /// Fields held now.
  [[nodiscard]] std::size_t fields() const { return fields_.size(); }
  [[nodiscard]] double buildSeconds() const { return buildSeconds_; }

 private:
  const mapping::Environment* env_ = nullptr;  // known world, or
  const mapping::SensedMap* map_ = nullptr;    // a UV's own sensed map
  mapping::Aabb box_;
  double cell_, bodyRadius_, repulsionRange_, refresh_ = 0.0;
  long long revision_ = -1;  // of map_ when grid_ was made
  double nextRemake_ = 0.0;  // s
  std::shared_ptr<const FreeGrid> grid_;
  std::vector<std::pair<std::uint64_t, std::unique_ptr<GeodesicField>>> fields_;
  long long fieldsMade_ = 0, gridsMade_ = 0;
  double buildSeconds_ = 0.0;
};

}  // namespace vmcs::swarm
