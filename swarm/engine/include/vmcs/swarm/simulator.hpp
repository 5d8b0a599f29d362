#pragma once
/// @file
/// The mission simulator: world, UVs, targets, the real network, metrics.

#include "vmcs/swarm/controller.hpp"
#include "vmcs/swarm/fault_injector.hpp"
#include "vmcs/swarm/metrics.hpp"
#include "vmcs/swarm/radio_graph.hpp"
#include "vmcs/swarm/run_summary.hpp"
#include "vmcs/swarm/scenario.hpp"
#include "vmcs/swarm/sensing_map.hpp"
#include "vmcs/swarm/sensor.hpp"
#include "vmcs/swarm/state.hpp"
#include "vmcs/swarm/step_view.hpp"
#include "vmcs/swarm/target_field.hpp"
#include "vmcs/swarm/throughput.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vmcs::swarm {

/// The simulator steps a mission through its stages, each of which owns its state:
/// TargetField (targets), FaultInjector (faults), RadioGraph (the real network), the
/// sensing maps, then the controller's decision, the move, collisions and loads, and the
/// StandardMetrics with the observers added.
class Simulator final : public StepView {
 public:
  /// Places the UVs and draws the targets; throws std::invalid_argument on a scenario
  /// that cannot be set up (invalid values, gateway/station in an obstacle, no room).
  /// @p env, @p controller and @p sensor must outlive the simulator.
  Simulator(Scenario scenario, const mapping::Environment& env, Controller& controller,
            ObstacleSensor* sensor = nullptr);
  ~Simulator() override;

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

  [[nodiscard]] double time() const override { return static_cast<double>(stepIndex_) * scenario_.time.dt; }
  [[nodiscard]] const Scenario& scenario() const override { return scenario_; }
  [[nodiscard]] const std::vector<UvState>& uvs() const override { return uvs_; }
  /// Moves UV @p id to @p p (world frame, m; kept inside the box), as a scripted event or a
  /// test's setup; counts as no flight.
  void setUvPosition(UvId id, const Vec3& p);
  /// What each UV observed in the last step (index = UvId).
  [[nodiscard]] const std::vector<Observation>& observations() const override { return observations_; }
  /// Gateway and station positions, world frame, m.
  [[nodiscard]] const Vec3& gateway() const { return gateway_; }
  [[nodiscard]] const Vec3& station() const { return station_; }
  /// The maps built from sensing (world.sensing_map), or null.
  [[nodiscard]] const SensingMaps* sensingMaps() const override { return sensing_.get(); }
  /// Segment walks the link model has made (0 under the disk model).
  [[nodiscard]] long long linkChecks() const { return radio_->linkChecks(); }
  [[nodiscard]] const std::vector<TargetState>& targets() const override { return targets_->all(); }
  [[nodiscard]] LoadLedger ledger() const override;
  [[nodiscard]] const std::vector<int>& trueHops() const override { return radio_->trueHops(); }
  /// Rows of timeseries.csv and uvs.csv (the SeriesRecorder observer's).
  [[nodiscard]] const std::vector<TimeSample>& timeSeries() const { return metrics_->series().timeSeries(); }
  [[nodiscard]] const std::vector<UvSample>& uvSeries() const { return metrics_->series().uvSeries(); }
  /// Steps done so far (the current step's index while observers run).
  [[nodiscard]] long long stepIndex() const override { return stepIndex_; }
  /// Per UV: distance to the nearest other UV at the current step, m (+inf with one UV).
  [[nodiscard]] const std::vector<double>& nearestUvDistances() const override { return radio_->nearest(); }
  /// The operations the controller decided in the current step, index = UvId.
  [[nodiscard]] const std::vector<Operation>& operations() const override { return ops_; }
  /// Targets with remaining load as broadcast in the current step.
  [[nodiscard]] const std::vector<TargetBroadcast>& activeTargets() const override { return targets_->active(); }
  /// Neighbour entries (UV pairs in radio range, counted from both ends) in the current step.
  [[nodiscard]] long long neighborEntries() const override { return radio_->inRangeEntries(); }
  [[nodiscard]] const mapping::Environment& environment() const override { return env_; }
  [[nodiscard]] const Controller& controller() const override { return controller_; }
  [[nodiscard]] RunSummary summary() const;
  /// (c, H) each UV broadcast in the current step.
  [[nodiscard]] const std::vector<TopologyState>& broadcasts() const override { return broadcast_; }
  /// Per UV: the body collides with an obstacle at the current position.
  [[nodiscard]] const std::vector<bool>& colliding() const override { return colliding_; }
  /// Per UV: the body overlaps another UV's at the current position.
  [[nodiscard]] const std::vector<bool>& inContact() const override { return inContact_; }
  /// The round-trip bound of the swarm in this world (continuous schedules; else unset).
  [[nodiscard]] const std::optional<ThroughputBound>& throughputBound() const { return throughputBound_; }
  /// Cumulative UV-obstacle collision events and UV-UV contact events (pairs).
  [[nodiscard]] long long collisionEvents() const override { return metrics_->collisions().collisionEvents(); }
  /// Per UV: 1 once it has failed (faults.hpp); empty when no fault is configured.
  [[nodiscard]] const std::vector<std::uint8_t>& failed() const override { return faults_->failedFlags(); }
  /// Fault counts so far: UVs failed, broadcasts lost (one per receiver and sender).
  [[nodiscard]] int failedUvs() const { return faults_->failedCount(); }
  /// UVs that crashed (world.on_collision: crash).
  [[nodiscard]] int crashedUvs() const { return faults_->crashedCount(); }
  /// True when collisions crash UVs (world.on_collision: crash).
  [[nodiscard]] bool crashes() const { return scenario_.world.onCollision == CollisionResponse::Crash; }
  [[nodiscard]] long long broadcastsLost() const { return faults_->broadcastsLost(); }
  /// (Each contact is seen by both UVs: nearest-neighbour pairs.)
  [[nodiscard]] long long contactEvents() const override { return metrics_->network().contactEvents(); }
  /// Adds an observer (it must outlive the simulator); observers run after the standard
  /// metrics, in the order added. Recorders and live views attach here.
  void addObserver(StepObserver& observer) { observers_.push_back(&observer); }
  /// Detaches an observer added before (one that will not outlive the simulator).
  void removeObserver(const StepObserver& observer) { std::erase(observers_, &observer); }

 private:
  void placeUvs();
  void observe(double t);
  void transferLoads(double tAfter);
  void finishIfDone(double tAfter);

  Scenario scenario_;
  const mapping::Environment& env_;
  Controller& controller_;
  ObstacleSensor* sensor_;
  mapping::Aabb box_;
  Vec3 gateway_, station_;
  std::vector<UvState> uvs_;

  // the stages, each owning its state
  std::unique_ptr<TargetField> targets_;
  std::unique_ptr<FaultInjector> faults_;
  std::unique_ptr<RadioGraph> radio_;
  std::unique_ptr<SensingMaps> sensing_;  // occupancy from sensing (world.sensing_map); null when off
  std::unique_ptr<mapping::BodyChecker> bodyChecker_;
  std::unique_ptr<StandardMetrics> metrics_;
  std::vector<StepObserver*> observers_;  // added by tools, after the standard metrics

  // progress of the run
  long long stepIndex_ = 0;
  bool done_ = false;
  bool begun_ = false;  // beginStep() ran and finishStep() has not yet
  std::string endReason_;
  std::optional<double> targetsEmptyTime_, allDeliveredTime_;
  double wallTime_ = 0.0, cpuTime_ = 0.0;
  std::optional<ThroughputBound> throughputBound_;  // continuous schedules, computed once

  // the step's state: what the UVs broadcast and observe, what they decided, collisions
  std::vector<Vec3> positions_;
  std::vector<double> loads_;
  std::vector<TopologyState> broadcast_;
  std::vector<NeighborBroadcast> neighborFlat_;  // one broadcast per UV, index = UvId
  std::vector<std::vector<WeightedPoint>> obstacles_;
  std::vector<Observation> observations_;
  std::vector<Operation> ops_;
  std::vector<bool> colliding_, inContact_;
};

/// Jain's fairness index (sum x)^2 / (n * sum x^2); 1 for an empty or all-zero input.
[[nodiscard]] double jainIndex(std::span<const double> x);

}  // namespace vmcs::swarm
