#pragma once
/// @file
/// What an observer of a run reads of it at each step: the ground truth, what the UVs
/// observed and decided, and the collision and contact counts so far. The Simulator is one;
/// the metrics (metrics.hpp) and tools (a recorder, a live view) read the run only through
/// it, so they need not know the simulator that owns them.
///
/// Thread-safety rule: a view is read from the thread that steps its simulation, between
/// steps or inside an observer's hook; what it returns is valid until the next step.

#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/broadcast.hpp"
#include "vmcs/swarm/controller.hpp"
#include "vmcs/swarm/observation.hpp"
#include "vmcs/swarm/operation.hpp"
#include "vmcs/swarm/run_summary.hpp"
#include "vmcs/swarm/scenario.hpp"
#include "vmcs/swarm/state.hpp"

#include <cstdint>
#include <vector>

namespace vmcs::swarm {

class SensingMaps;

/// A run's state as observers see it. Required: every accessor (a view of the whole run).
class StepView {
 public:
  virtual ~StepView() = default;
  [[nodiscard]] virtual double time() const = 0;  ///< s
  [[nodiscard]] virtual long long stepIndex() const = 0;
  [[nodiscard]] virtual const Scenario& scenario() const = 0;
  [[nodiscard]] virtual const std::vector<UvState>& uvs() const = 0;
  /// This step's observations, index = UvId.
  [[nodiscard]] virtual const std::vector<Observation>& observations() const = 0;
  /// This step's operations, index = UvId.
  [[nodiscard]] virtual const std::vector<Operation>& operations() const = 0;
  /// What each UV broadcasts of its topology (H and c), index = UvId.
  [[nodiscard]] virtual const std::vector<TopologyState>& broadcasts() const = 0;
  /// Every target spawned so far, in spawn order.
  [[nodiscard]] virtual const std::vector<TargetState>& targets() const = 0;
  /// The broadcasts of targets with remaining load.
  [[nodiscard]] virtual const std::vector<TargetBroadcast>& activeTargets() const = 0;
  /// Where the load is now (targets, UVs, station), load units.
  [[nodiscard]] virtual LoadLedger ledger() const = 0;
  /// Real hop counts to the gateway, -1 = no route, index = UvId.
  [[nodiscard]] virtual const std::vector<int>& trueHops() const = 0;
  /// Distance to the nearest other UV, m (infinity when alone), index = UvId.
  [[nodiscard]] virtual const std::vector<double>& nearestUvDistances() const = 0;
  /// UV pairs in radio range this step (each pair counted from both ends).
  [[nodiscard]] virtual long long neighborEntries() const = 0;
  /// Whether each UV's body touched an obstacle over its last move.
  [[nodiscard]] virtual const std::vector<bool>& colliding() const = 0;
  /// Whether each UV's body touched another UV's.
  [[nodiscard]] virtual const std::vector<bool>& inContact() const = 0;
  /// 1 for a UV that has failed (faults), index = UvId.
  [[nodiscard]] virtual const std::vector<std::uint8_t>& failed() const = 0;
  /// Obstacle collision and UV contact events so far.
  [[nodiscard]] virtual long long collisionEvents() const = 0;
  [[nodiscard]] virtual long long contactEvents() const = 0;
  /// The sensed maps (world.sensing_map), or null.
  [[nodiscard]] virtual const SensingMaps* sensingMaps() const = 0;
  /// The world the UVs fly in.
  [[nodiscard]] virtual const mapping::Environment& environment() const = 0;
  /// The scheme that decides (for the routes a planning scheme follows).
  [[nodiscard]] virtual const Controller& controller() const = 0;
};

}  // namespace vmcs::swarm
