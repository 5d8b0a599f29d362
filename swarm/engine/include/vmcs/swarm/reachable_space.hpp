#pragma once
/// @file
/// The free space a UV body can reach from the gateway: where starts and targets may be placed
/// so that the swarm can fly to them (a map's sealed room, or a pocket behind a wall, gets
/// none). A lattice over the world box at the map's resolution (coarser when that would be
/// more than about a million points) whose points have a clearance of at least the body radius
/// less one lattice step (the clearance field is exact to about a cell; never a point inside
/// an obstacle), 6-connected to the lattice point nearest the gateway. A map larger than a
/// million points at its resolution gets a coarser lattice, which can step over a wall thinner
/// than its step (a 100 m forest at 0.5 m: a 0.79 m step). Costs about 35 ms on the forest map
/// (docs/performance.md).
///
/// Thread-safety rule: const methods may be called from any thread once built.

#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/types.hpp"

#include <cstdint>
#include <vector>

namespace vmcs::swarm {

class ReachableSpace {
 public:
  /// Floods @p env's box from @p from for a body of @p radius (m). In a world without
  /// obstacles (resolution 0: open space) every point inside the box is reachable.
  ReachableSpace(const mapping::Environment& env, const Vec3& from, double radius, double maxPoints = 1e6);

  /// Whether @p p (m, world frame) is reachable: one of the lattice points at the corners of
  /// its lattice cell is (a point the body fits at lies within a step of one).
  [[nodiscard]] bool contains(const Vec3& p) const;
  /// Lattice points reached, and in all (0 in open space).
  [[nodiscard]] std::size_t reached() const { return reached_; }
  [[nodiscard]] std::size_t points() const { return mask_.size(); }
  [[nodiscard]] double step() const { return h_; }  ///< m

 private:
  [[nodiscard]] std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(ny_) + static_cast<std::size_t>(j)) *
               static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(i);
  }

  mapping::Aabb box_;
  bool open_ = false;
  double h_ = 0.0;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<std::uint8_t> mask_;  // 2: reached, 1: free enough but not reached, 0: blocked
  std::size_t reached_ = 0;
};

}  // namespace vmcs::swarm
