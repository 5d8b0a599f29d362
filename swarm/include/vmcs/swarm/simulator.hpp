#pragma once
/// @file
/// The mission simulator: world, UVs, targets, the real network, metrics.

#include "vmcs/swarm/controller.hpp"
#include "vmcs/swarm/scenario.hpp"
#include "vmcs/swarm/sensor.hpp"
#include "vmcs/swarm/spatial_index.hpp"
#include "vmcs/swarm/throughput.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vmcs::swarm {

/// Ground-truth state of one UV.
struct UvState {
  Vec3 position = Vec3::Zero();  ///< m
  Vec3 velocity = Vec3::Zero();  ///< applied velocity of the last step, m/s
  double load = 0.0;             ///< C_i, load units
  double collected = 0.0;        ///< load picked up from targets so far, load units
  double delivered = 0.0;        ///< load unloaded at the station so far, load units
  double distanceFlown = 0.0;    ///< m
};

/// Ground-truth state of one target.
struct TargetState {
  TargetId id = 0;
  Vec3 position = Vec3::Zero();  ///< m
  double initialLoad = 0.0;      ///< load units
  double remaining = 0.0;        ///< R_k, load units
  double spawnTime = 0.0;        ///< s
  std::optional<double> emptiedTime;  ///< s, when R_k reached 0
};

/// Where all load is: spawned == remaining + carried + delivered at every step.
struct LoadLedger {
  double spawned = 0.0;
  double remaining = 0.0;
  double carried = 0.0;
  double delivered = 0.0;
};

/// One row of timeseries.csv.
struct TimeSample {
  double time = 0.0;                ///< s
  LoadLedger load;                  ///< load units
  int activeTargets = 0;            ///< targets with R_k > 0
  double connectedFraction = 0.0;   ///< UVs with a route to the gateway / N
  double minUvDistance = 0.0;       ///< min over UVs of the distance to the nearest other UV, m
  double meanTrueHops = 0.0;        ///< mean real hop count over connected UVs
  double meanSpeed = 0.0;           ///< m/s
  int topologyChanges = 0;          ///< next-hop-set changes since the previous row
};

/// One row of uvs.csv (per UV).
struct UvSample {
  double time = 0.0;       ///< s
  UvId uv = 0;
  Vec3 position = Vec3::Zero();
  double load = 0.0;
  double collected = 0.0;
  double delivered = 0.0;
  double nearestUvDistance = 0.0;  ///< m (+inf with one UV)
  int trueHops = -1;               ///< real hop count, -1 = no route
  int believedHops = 0;            ///< c as broadcast
  HopSet nextHops;                 ///< H as broadcast
  std::vector<double> levels;      ///< non-movement mapping levels
};

/// The summary.json contract (docs/outputs.md documents every field).
struct RunSummary {
  std::string scheme;
  std::uint64_t seed = 0;
  int numUvs = 0;
  int numTargets = 0;  ///< targets spawned
  bool completed = false;
  std::optional<double> completionTime;    ///< s, by the scenario's completion rule
  std::optional<double> targetsEmptyTime;  ///< s, all targets empty (the paper's metric)
  std::optional<double> allDeliveredTime;  ///< s, all load unloaded
  std::string completionRule;
  std::string endReason;  ///< "completed" | "timeout" | "duration"
  double totalLoad = 0.0, deliveredLoad = 0.0, carriedLoad = 0.0, remainingLoad = 0.0;
  double minUvDistance = 0.0;            ///< m, over the whole run
  std::optional<double> minUvDistanceAfterSpawn;  ///< m, from the first target spawn on
  double connectivityFraction = 0.0;     ///< connected UV-steps / all UV-steps
  double jainFairness = 0.0;             ///< Jain's index over per-UV collected load
  double simTime = 0.0, wallTime = 0.0;  ///< s
  /// s: CPU time of the thread that ran the loop. Unlike wallTime it does not count time
  /// spent waiting (for the CPU, or for another run's OMPL query in a parallel sweep).
  double cpuTime = 0.0;
  long long steps = 0;
  long long topologyChanges = 0;
  double meanDistanceFlown = 0.0;        ///< m per UV
  double meanNeighbors = 0.0;            ///< UVs within radio range of a UV, mean over UV-steps
  std::vector<double> perUvCollected, perUvDelivered;
  std::vector<std::pair<std::string, double>> meanLevels;  ///< per channel "name_unit", mean over UV-steps
  long long collisions = 0;               ///< UV-obstacle collision events (a UV entering collision)
  long long collisionUvSteps = 0;         ///< UV-steps spent in collision
  std::optional<double> firstCollisionTime;  ///< s
  std::optional<double> minObstacleClearance;  ///< m, body surface to obstacle surface (0 in collision); null without obstacles
  long long uvContacts = 0;               ///< UV-UV contact events (two bodies overlapping)
  long long raysCast = 0;                 ///< sensor rays cast
  /// UV-steps in which a UV stalled: applied speed below kStallSpeed while some target
  /// had load left, and it neither loaded nor unloaded in that step (an APF equilibrium
  /// or a UV held by its scheme).
  long long stalledUvSteps = 0;
  /// UV-seconds full UVs (load >= C_max) spent not unloading: flying home, or stuck.
  double fullNotUnloadingUvSeconds = 0.0;
  /// Continuous schedules only (else unset): the load units/s the targets bring, and the
  /// round-trip bound of what the swarm can deliver (throughput.hpp).
  std::optional<double> arrivalRate, throughputBound;
};

/// m/s: a UV moving slower than this while targets are live counts as stalled (one
/// hundredth of the paper's V_max: well below any useful flight, above rounding).
inline constexpr double kStallSpeed = 0.2;

class Simulator {
 public:
  /// Places the UVs and draws the targets; throws std::invalid_argument on a scenario
  /// that cannot be set up (invalid values, gateway/station in an obstacle, no room).
  /// @p env, @p controller and @p sensor must outlive the simulator.
  Simulator(Scenario scenario, const mapping::Environment& env, Controller& controller,
            ObstacleSensor* sensor = nullptr);
  ~Simulator();

  /// Advances one step of tau.
  void step();
  /// True once the completion rule holds or the timeout is reached.
  [[nodiscard]] bool done() const { return done_; }
  /// Steps until done(); calls @p progress about every @p progressWallSeconds of wall time.
  void run(const std::function<void(const Simulator&)>& progress = {}, double progressWallSeconds = 1.0);

  [[nodiscard]] double time() const { return static_cast<double>(stepIndex_) * scenario_.time.dt; }
  [[nodiscard]] const Scenario& scenario() const { return scenario_; }
  [[nodiscard]] const std::vector<UvState>& uvs() const { return uvs_; }
  [[nodiscard]] const std::vector<TargetState>& targets() const { return targets_; }
  [[nodiscard]] LoadLedger ledger() const;
  [[nodiscard]] const std::vector<int>& trueHops() const { return trueHops_; }
  [[nodiscard]] const std::vector<TimeSample>& timeSeries() const { return timeSeries_; }
  [[nodiscard]] const std::vector<UvSample>& uvSeries() const { return uvSeries_; }
  [[nodiscard]] const Controller& controller() const { return controller_; }
  [[nodiscard]] RunSummary summary() const;
  /// (c, H) each UV broadcast in the current step.
  [[nodiscard]] const std::vector<TopologyState>& broadcasts() const { return broadcast_; }
  /// Per UV: the body collides with an obstacle at the current position.
  [[nodiscard]] const std::vector<bool>& colliding() const { return colliding_; }
  /// Per UV: the body overlaps another UV's at the current position.
  [[nodiscard]] const std::vector<bool>& inContact() const { return inContact_; }
  /// The round-trip bound of the swarm in this world (continuous schedules; else unset).
  [[nodiscard]] const std::optional<ThroughputBound>& throughputBound() const { return throughputBound_; }
  /// Cumulative UV-obstacle collision events and UV-UV contact events (pairs).
  [[nodiscard]] long long collisionEvents() const { return collisions_; }
  /// (Each contact is seen by both UVs: nearest-neighbour pairs.)
  [[nodiscard]] long long contactEvents() const { return uvContacts_ / 2; }
  /// Called every step at time t with the state at t (where uvs.csv rows are sampled),
  /// after the controller decided and before the UVs move. Used by recorders.
  void setStepHook(std::function<void(const Simulator&, double)> hook) { stepHook_ = std::move(hook); }

 private:
  void placeUvs();
  void spawnDueTargets(double t);
  TargetState drawTarget(double t);
  void observe(double t);
  void refreshActiveTargets();
  void transferLoads(double tAfter);
  void record(double t);
  void finishIfDone(double tAfter);

  Scenario scenario_;
  const mapping::Environment& env_;
  Controller& controller_;
  ObstacleSensor* sensor_;
  mapping::Aabb box_;
  Vec3 gateway_, station_;
  Rng targetRng_;

  std::vector<UvState> uvs_;
  std::vector<TargetState> targets_;
  int plannedTargets_ = 0;       // batch: count; continuous: -1 (until timeout)
  double nextSpawnTime_ = 0.0;
  long long stepIndex_ = 0;
  bool done_ = false;
  std::string endReason_;
  std::optional<double> targetsEmptyTime_, allDeliveredTime_;

  // per-step scratch
  NeighborList neighbors_;
  SpatialIndex index_;  // built only in steps where some UV has no neighbour in range
  std::vector<Vec3> positions_;
  std::vector<double> loads_;
  std::vector<int> trueHops_;
  std::vector<double> nearest_;
  std::vector<TopologyState> broadcast_, prevBroadcast_;
  std::vector<NeighborBroadcast> neighborFlat_;  // one broadcast per UV, index = UvId
  std::vector<int> gatewayNeighbors_;
  std::vector<TargetBroadcast> activeTargets_;  // targets with R_k > 0
  std::vector<std::size_t> activeTargetIndex_;  // index into targets_ of each active target
  SpatialIndex targetIndex_;                    // over activeTargets_ positions
  bool targetsDirty_ = true;                    // active set changed since targetIndex_ was built
  std::vector<TargetBroadcast> targetFlat_;     // per-UV heard targets (finite broadcast range)
  std::vector<std::size_t> targetOffset_;
  std::vector<std::vector<WeightedPoint>> obstacles_;
  std::vector<Observation> observations_;
  std::vector<Operation> ops_;
  std::vector<std::pair<int, double>> nbScratch_;

  // metrics
  long long connectedUvSteps_ = 0;
  long long uvSteps_ = 0;
  long long neighborEntries_ = 0;
  double minUvDistance_;
  std::optional<double> minUvDistanceAfterSpawn_;
  long long topologyChanges_ = 0;
  int topologyChangesSinceSample_ = 0;
  std::vector<double> levelSums_;
  long long levelSamples_ = 0;
  std::vector<TimeSample> timeSeries_;
  std::vector<UvSample> uvSeries_;
  long long sampleEvery_ = 1, uvSampleEvery_ = 1;
  double wallTime_ = 0.0, cpuTime_ = 0.0;
  std::function<void(const Simulator&, double)> stepHook_;

  // collisions
  std::unique_ptr<mapping::BodyChecker> bodyChecker_;
  std::vector<bool> colliding_, inContact_;
  long long collisions_ = 0, collisionUvSteps_ = 0, uvContacts_ = 0;
  long long stalledUvSteps_ = 0, fullUvSteps_ = 0;
  std::optional<ThroughputBound> throughputBound_;  // continuous schedules, computed once
  std::vector<double> handledBefore_;  // collected + delivered of each UV before the transfer
  std::optional<double> firstCollisionTime_;
  double minClearance_;
};

/// The world a scenario asks for: open space of world.size, or the OctoMap world.map
/// (then world.size becomes the map's extent). Throws mapping::MapError for a bad map
/// and std::invalid_argument for values the map makes invalid.
[[nodiscard]] std::unique_ptr<mapping::Environment> makeEnvironment(Scenario& s);

/// The sensor a scenario asks for in @p env (nullptr when sensing is off or the world
/// has no obstacles to sense: open space).
[[nodiscard]] std::unique_ptr<ObstacleSensor> makeSensor(const Scenario& s, const mapping::Environment& env,
                                                         bool worldHasObstacles);

/// Jain's fairness index (sum x)^2 / (n * sum x^2); 1 for an empty or all-zero input.
[[nodiscard]] double jainIndex(std::span<const double> x);

}  // namespace vmcs::swarm
