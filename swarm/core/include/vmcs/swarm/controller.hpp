#pragma once
/// @file
/// The control-scheme interface every scheme (VMCS, centralized, OMPL-planned) implements.

#include "vmcs/swarm/observation.hpp"
#include "vmcs/swarm/operation.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vmcs::mapping {
class SensedMap;
}

namespace vmcs::swarm {

/// Ground truth a central station could gather over the network. Only centralized
/// schemes may read it; VMCS agents never see it (they get Observation only).
struct WorldView {
  double time = 0.0;                  ///< s
  std::span<const Vec3> uvPositions;  ///< m, index = UvId
  std::span<const double> uvLoads;    ///< load units, index = UvId
  std::span<const int> uvTrueHops;    ///< hops to the gateway over the real graph, -1 = no route
  /// 1 for a UV that has failed (the station hears no more of it); empty: none failed.
  std::span<const std::uint8_t> uvFailed;
  std::span<const TargetBroadcast> targets;  ///< targets with remaining load
  Vec3 gateway = Vec3::Zero();
  Vec3 station = Vec3::Zero();
  double capacity = 0.0;   ///< C_max
  double commRange = 0.0;  ///< D_n, m
  /// What the station has mapped from the scans it received (world.sensing_map), or null.
  /// Read on the simulation's thread only (see SensedMap's rule).
  const mapping::SensedMap* stationMap = nullptr;
};

/// Everything a controller gets each control step.
struct StepContext {
  double time = 0.0;                          ///< s
  double dt = 0.01;                           ///< tau, s
  std::span<const Observation> observations;  ///< one per UV, index = UvId
  const WorldView* world = nullptr;           ///< ground truth (centralized schemes only)
};

/// Facts fixed for a whole mission, given to Controller::reset().
struct MissionInfo {
  int numUvs = 0;
  std::uint64_t seed = 0;  ///< scenario seed; derive streams with makeStream()
  double dt = 0.01;        ///< s
};

/// The route a planning scheme has one UV follow, for renders and replays.
struct RouteView {
  const std::vector<Vec3>* waypoints = nullptr;  ///< world frame, m; null or empty: none (or a failed plan)
  std::uint64_t plans = 0;                       ///< plans made for this UV so far: it changes at every (re)plan
  const char* reason = "";                       ///< why the last plan was made ("new goal", "blocked", "retry", ...)
};

/// A control scheme.
///
/// Required: decide(). Thread-safety rule: one controller instance serves one
/// simulation from one thread; decide() may parallelise internally only if its result
/// does not depend on the thread count.
class Controller {
 public:
  virtual ~Controller() = default;
  /// Writes one operation per UV (ops.size() == ctx.observations.size()).
  virtual void decide(const StepContext& ctx, std::span<Operation> ops) = 0;
  /// Called once before the first step.
  virtual void reset(const MissionInfo& /*info*/) {}
  /// What UV @p id broadcasts of its topology (H and c). Default: a star on the gateway.
  [[nodiscard]] virtual TopologyState broadcastState(UvId /*id*/) const { return {}; }
  /// Station commands lost on the way (faults.message_loss); 0 for schemes without commands.
  [[nodiscard]] virtual long long commandsLost() const { return 0; }
  /// The scheme's own work counters by name (snake_case; summary.json's scheme_counters).
  [[nodiscard]] virtual std::vector<std::pair<std::string, long long>> counters() const { return {}; }
  /// Scheme name ("vmcs", ...).
  [[nodiscard]] virtual std::string name() const { return "controller"; }
  /// Names and units of the non-movement levels written into Operation::levels.
  [[nodiscard]] virtual std::vector<std::pair<std::string, std::string>> levelChannels() const { return {}; }
  /// The route UV @p id follows now (schemes that plan routes; recordings poll it after every
  /// decide() and record each new plan). Default: none. The view is valid until the next decide().
  [[nodiscard]] virtual RouteView route(UvId /*id*/) const { return {}; }
};

}  // namespace vmcs::swarm
