#pragma once
/// @file
/// The mission simulator: world, UVs, targets, the real network, metrics.

#include "vmcs/swarm/controller.hpp"
#include "vmcs/swarm/links.hpp"
#include "vmcs/swarm/metrics.hpp"
#include "vmcs/swarm/run_summary.hpp"
#include "vmcs/swarm/scenario.hpp"
#include "vmcs/swarm/sensing_map.hpp"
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
  Vec3 position = Vec3::Zero();       ///< m
  double initialLoad = 0.0;           ///< load units
  double remaining = 0.0;             ///< R_k, load units
  double spawnTime = 0.0;             ///< s
  std::optional<double> emptiedTime;  ///< s, when R_k reached 0
};

class Simulator {
 public:
  /// Places the UVs and draws the targets; throws std::invalid_argument on a scenario
  /// that cannot be set up (invalid values, gateway/station in an obstacle, no room).
  /// @p env, @p controller and @p sensor must outlive the simulator.
  Simulator(Scenario scenario, const mapping::Environment& env, Controller& controller,
            ObstacleSensor* sensor = nullptr);
  ~Simulator();

  /// Advances one step of tau: beginStep() then finishStep().
  void step();
  /// The first half of step(): targets due spawn, faults due strike, every UV observes
  /// (observations(), trueHops() and nearestUvDistances() then hold the state the controller
  /// will decide on). For callers that look at the observations before the decision is
  /// made (the Python environment); does nothing when done() or when already begun.
  void beginStep();
  /// The rest of the step: decide, move, transfer loads, metrics (begins it first if needed).
  void finishStep();
  /// Whether beginStep() ran and finishStep() has not yet.
  [[nodiscard]] bool stepBegun() const { return begun_; }
  /// True once the completion rule holds or the timeout is reached.
  [[nodiscard]] bool done() const { return done_; }
  /// Steps until done(); calls @p progress about every @p progressWallSeconds of wall time.
  void run(const std::function<void(const Simulator&)>& progress = {}, double progressWallSeconds = 1.0);

  [[nodiscard]] double time() const { return static_cast<double>(stepIndex_) * scenario_.time.dt; }
  [[nodiscard]] const Scenario& scenario() const { return scenario_; }
  [[nodiscard]] const std::vector<UvState>& uvs() const { return uvs_; }
  /// Moves UV @p id to @p p (world frame, m; kept inside the box), as a scripted event or a
  /// test's setup; counts as no flight.
  void setUvPosition(UvId id, const Vec3& p);
  /// What each UV observed in the last step (index = UvId).
  [[nodiscard]] const std::vector<Observation>& observations() const { return observations_; }
  /// Gateway and station positions, world frame, m.
  [[nodiscard]] const Vec3& gateway() const { return gateway_; }
  [[nodiscard]] const Vec3& station() const { return station_; }
  /// The maps built from sensing (world.sensing_map), or null.
  [[nodiscard]] const SensingMaps* sensingMaps() const { return sensing_.get(); }
  /// Segment walks the link model has made (0 under the disk model).
  [[nodiscard]] long long linkChecks() const { return links_->checks(); }
  [[nodiscard]] const std::vector<TargetState>& targets() const { return targets_; }
  [[nodiscard]] LoadLedger ledger() const;
  [[nodiscard]] const std::vector<int>& trueHops() const { return trueHops_; }
  /// Rows of timeseries.csv and uvs.csv (the SeriesRecorder observer's).
  [[nodiscard]] const std::vector<TimeSample>& timeSeries() const { return series_->timeSeries(); }
  [[nodiscard]] const std::vector<UvSample>& uvSeries() const { return series_->uvSeries(); }
  /// Steps done so far (the current step's index while observers run).
  [[nodiscard]] long long stepIndex() const { return stepIndex_; }
  /// Per UV: distance to the nearest other UV at the current step, m (+inf with one UV).
  [[nodiscard]] const std::vector<double>& nearestUvDistances() const { return nearest_; }
  /// The operations the controller decided in the current step, index = UvId.
  [[nodiscard]] const std::vector<Operation>& operations() const { return ops_; }
  /// Targets with remaining load as broadcast in the current step.
  [[nodiscard]] const std::vector<TargetBroadcast>& activeTargets() const { return activeTargets_; }
  /// Neighbour entries (UV pairs in radio range, counted from both ends) in the current step.
  [[nodiscard]] long long neighborEntries() const;
  [[nodiscard]] const mapping::Environment& environment() const { return env_; }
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
  [[nodiscard]] long long collisionEvents() const { return collisionMetrics_->collisionEvents(); }
  /// Per UV: 1 once it has failed (faults.hpp); empty when no fault is configured.
  [[nodiscard]] const std::vector<std::uint8_t>& failed() const { return failed_; }
  /// Fault counts so far: UVs failed, broadcasts lost (one per receiver and sender).
  [[nodiscard]] int failedUvs() const { return failedCount_; }
  [[nodiscard]] long long broadcastsLost() const { return broadcastsLost_; }
  /// (Each contact is seen by both UVs: nearest-neighbour pairs.)
  [[nodiscard]] long long contactEvents() const { return networkMetrics_->contactEvents(); }
  /// Adds an observer (it must outlive the simulator); observers run after the standard
  /// metrics, in the order added. Recorders and live views attach here.
  void addObserver(StepObserver& observer) { observers_.push_back(&observer); }
  /// Detaches an observer added before (one that will not outlive the simulator).
  void removeObserver(const StepObserver& observer) { std::erase(observers_, &observer); }

 private:
  void placeUvs();
  void spawnDueTargets(double t);
  TargetState drawTarget(double t);
  void observe(double t);
  void refreshActiveTargets();
  void transferLoads(double tAfter);
  void finishIfDone(double tAfter);
  void failDue(double t);
  void filterForFaults(std::span<const std::size_t> offs, std::span<const int> ids, std::span<const double> dist2);

  Scenario scenario_;
  const mapping::Environment& env_;
  Controller& controller_;
  ObstacleSensor* sensor_;
  mapping::Aabb box_;
  Vec3 gateway_, station_;
  Rng targetRng_;

  std::vector<UvState> uvs_;
  std::vector<TargetState> targets_;
  int plannedTargets_ = 0;  // batch: count; continuous: -1 (until timeout)
  double nextSpawnTime_ = 0.0;
  long long stepIndex_ = 0;
  bool done_ = false;
  bool begun_ = false;  // beginStep() ran and finishStep() has not yet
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

  // occupancy from sensing (world.sensing_map); null when off
  std::unique_ptr<SensingMaps> sensing_;

  // radio links the map obstructs (links.hpp); with the disk model nothing is filtered
  std::unique_ptr<LinkTable> links_;
  std::vector<std::size_t> linkOffsets_;
  std::vector<int> linkIds_;
  std::vector<double> linkDist2_;
  std::vector<std::uint8_t> gatewayLinked_;  // per UV: the link to the gateway is up (if in range)

  // faults (faults.hpp): all empty when none is configured, and no fault path runs
  bool faultsOn_ = false;
  std::vector<std::uint8_t> failed_;                // 1 once a UV has failed
  std::vector<std::pair<double, UvId>> scheduled_;  // faults.failures_at_s, by time
  std::size_t nextScheduled_ = 0;
  std::vector<Rng> failureRng_, lossRng_, positionRng_;  // per UV
  std::vector<Vec3> believed_;                           // what each UV believes of its position, m
  std::vector<std::size_t> graphOffsets_, heardOffsets_;
  std::vector<int> graphIds_, heardIds_;  // real links without failed UVs; what each UV heard
  std::vector<double> heardDist2_;
  double lostLoad_ = 0.0;
  int failedCount_ = 0;
  long long broadcastsLost_ = 0;

  // metrics: the standard observers (metrics.hpp), then the ones added
  std::unique_ptr<SeriesRecorder> series_;
  std::unique_ptr<NetworkMetrics> networkMetrics_;
  std::unique_ptr<CollisionMetrics> collisionMetrics_;
  std::unique_ptr<LoadMetrics> loadMetrics_;
  std::unique_ptr<StallMetrics> stallMetrics_;
  std::vector<StepObserver*> observers_;
  double wallTime_ = 0.0, cpuTime_ = 0.0;

  // collisions and contacts (state; the metrics observers count them)
  std::unique_ptr<mapping::BodyChecker> bodyChecker_;
  std::vector<bool> colliding_, inContact_;
  std::optional<ThroughputBound> throughputBound_;  // continuous schedules, computed once
};

/// The world a scenario asks for: open space spanning Scenario::box(), or the OctoMap
/// world.map cropped or extended to world.bounds_m (then world.bounds_m becomes the world's
/// box and the scenario is fitted to the map, fit.hpp). Throws mapping::MapError for a bad
/// map and std::invalid_argument for values the map makes invalid.
[[nodiscard]] std::unique_ptr<mapping::Environment> makeEnvironment(Scenario& s);

/// The sensor a scenario asks for in @p env (nullptr when sensing is off or the world
/// has no obstacles to sense: open space).
[[nodiscard]] std::unique_ptr<ObstacleSensor> makeSensor(const Scenario& s, const mapping::Environment& env,
                                                         bool worldHasObstacles);

/// Jain's fairness index (sum x)^2 / (n * sum x^2); 1 for an empty or all-zero input.
[[nodiscard]] double jainIndex(std::span<const double> x);

}  // namespace vmcs::swarm
