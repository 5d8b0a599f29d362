#pragma once
/// @file
/// The targets of a mission: when and where they appear (mission.schedule), which of them
/// still hold load and which each UV hears of (mission.target_broadcast_range_m), and the
/// loading of UVs within pickup distance. One stage of the simulator (simulator.hpp).
///
/// Thread-safety rule: used from the simulator's thread only.

#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/observation.hpp"
#include "vmcs/swarm/reachable_space.hpp"
#include "vmcs/swarm/scenario.hpp"
#include "vmcs/swarm/spatial_index.hpp"
#include "vmcs/swarm/state.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <utility>
#include <vector>

namespace vmcs::swarm {

/// The points of a lattice over [@p lo, @p hi] (m) where @p keep holds and a body of
/// @p radius (m) is free in @p env, z outermost: at @p env's resolution, or coarser so that the
/// lattice has at most about @p maxPoints points. Where random draws of starts and targets find
/// no room, placement takes its points from here.
template <class Keep>
[[nodiscard]] std::vector<Vec3> pointsWithRoom(const mapping::Environment& env, const Vec3& lo, const Vec3& hi,
                                               double radius, double maxPoints, Keep keep) {
  const Vec3 size = (hi - lo).cwiseMax(Vec3::Zero());
  const double h = std::max({env.resolution(), std::cbrt(size.prod() / maxPoints), 1e-3});
  const Eigen::Vector3i n = (size / h).array().floor().cast<int>();
  std::vector<Vec3> points;
  for (int z = 0; z <= n.z(); ++z)
    for (int y = 0; y <= n.y(); ++y)
      for (int x = 0; x <= n.x(); ++x) {
        const Vec3 p = lo + h * Vec3(x, y, z);
        if (keep(p) && env.isFree(p, radius)) points.push_back(p);
      }
  return points;
}

class TargetField {
 public:
  /// Targets of @p s in @p env (it must outlive the field); their positions are drawn from
  /// the scenario seed's kTargets stream, in free space inside the world box that a body can
  /// reach from the gateway (reachable()).
  TargetField(const Scenario& s, const mapping::Environment& env);

  /// The free space a UV body reaches from the gateway: targets, and the UVs' starts, are
  /// placed only there.
  [[nodiscard]] const ReachableSpace& reachable() const { return reach_; }

  /// Spawns the targets due at time @p t (s): the whole batch at mission.spawn_time_s, or
  /// one every mission.interval_s until the timeout.
  void spawnDue(double t);
  /// Brings the active set (targets with remaining load) up to date with the last loading.
  void refreshActive();
  /// With a finite broadcast range, finds the active targets each UV at @p positions hears
  /// (heardBy()); nothing to do when targets are heard everywhere.
  void gatherHeard(std::span<const Vec3> positions);
  /// The active targets UV @p i heard in the last gatherHeard() (all of them when targets
  /// are heard everywhere).
  [[nodiscard]] std::span<const TargetBroadcast> heardBy(std::size_t i) const;
  /// Loads @p u with up to @p budget load units from the active targets within pickup
  /// distance, nearest first; a target emptied is stamped with @p tAfter (s).
  void collect(UvState& u, double budget, double tAfter);

  /// Every target spawned so far, in spawn order (index = TargetId).
  [[nodiscard]] const std::vector<TargetState>& all() const { return targets_; }
  /// Targets with remaining load as broadcast in the current step.
  [[nodiscard]] const std::vector<TargetBroadcast>& active() const { return active_; }
  /// True once every target of a batch has spawned (never for a continuous schedule).
  [[nodiscard]] bool allSpawned() const { return planned_ >= 0 && static_cast<int>(targets_.size()) >= planned_; }
  /// True for a continuous schedule (targets spawn until the timeout).
  [[nodiscard]] bool continuous() const { return planned_ < 0; }

 private:
  TargetState draw(double t);

  const mapping::Environment& env_;
  MissionOptions mission_;
  mapping::Aabb box_;
  double keepOut_;  // m from obstacles: body radius + placement clearance
  double timeout_;  // s
  ReachableSpace reach_;
  Rng rng_;
  std::vector<TargetState> targets_;
  int planned_ = 0;  // batch: count; continuous: -1 (until timeout)
  double nextSpawnTime_ = 0.0;
  std::vector<TargetBroadcast> active_;   // targets with R_k > 0
  std::vector<std::size_t> activeIndex_;  // index into targets_ of each active target
  SpatialIndex index_;                    // over active_ positions
  bool dirty_ = true;                     // active set changed since index_ was built
  std::vector<TargetBroadcast> heard_;    // per-UV heard targets (finite broadcast range)
  std::vector<std::size_t> heardOffset_;
  std::vector<std::pair<int, double>> scratch_;
  std::vector<Vec3> lattice_;  // points with room, for when random draws fail (built at the first)
  bool latticeBuilt_ = false;
};

}  // namespace vmcs::swarm
