#pragma once
/// @file
/// Metrics as observers of a run. The simulator moves the world; everything it reports
/// beyond the state itself is measured by a StepObserver: the time series, network and
/// spacing metrics, collisions, and load diagnostics. Each standard observer fills its
/// part of RunSummary; a tool adds its own (a recorder, a live view) the same way.
///
/// Thread-safety rule: an observer serves one simulation, from the thread that steps it.

#include "vmcs/swarm/run_summary.hpp"
#include "vmcs/swarm/stall.hpp"
#include "vmcs/swarm/step_view.hpp"

#include <array>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace vmcs::swarm {

/// Watches a run. Required: nothing (every hook defaults to doing nothing).
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  /// Every step at time @p t with the state at t, after the controller decided and before
  /// the UVs move (where uvs.csv rows are sampled).
  virtual void onDecided(const StepView& /*sim*/, double /*t*/) {}
  /// Every step after the UVs moved, collisions were checked and load changed hands;
  /// @p tAfter is the time the step ends at.
  virtual void onStepped(const StepView& /*sim*/, double /*tAfter*/) {}
  /// Writes this observer's fields of the summary.
  virtual void contribute(RunSummary& /*summary*/) const {}
};

class NetworkMetrics;

/// Rows of timeseries.csv and uvs.csv, every sampleEvery / uvSampleEvery steps. Next-hop
/// changes per row come from @p network, which must observe each step before this one.
class SeriesRecorder final : public StepObserver {
 public:
  SeriesRecorder(long long sampleEvery, long long uvSampleEvery, const NetworkMetrics& network);
  void onDecided(const StepView& sim, double t) override;
  [[nodiscard]] const std::vector<TimeSample>& timeSeries() const { return timeSeries_; }
  [[nodiscard]] const std::vector<UvSample>& uvSeries() const { return uvSeries_; }

 private:
  long long sampleEvery_, uvSampleEvery_;
  const NetworkMetrics* network_;
  int changesSinceSample_ = 0;
  std::vector<TimeSample> timeSeries_;
  std::vector<UvSample> uvSeries_;
};

/// Connectivity, neighbours, next-hop changes, UV spacing and UV-UV contacts.
class NetworkMetrics final : public StepObserver {
 public:
  void onDecided(const StepView& sim, double t) override;
  void contribute(RunSummary& s) const override;
  /// UV-UV contact events so far (pairs: each contact is seen by both UVs).
  [[nodiscard]] long long contactEvents() const { return contacts_ / 2; }
  /// UVs whose next-hop set changed in the step observed last.
  [[nodiscard]] int changesLastStep() const { return changesLastStep_; }

 private:
  int changesLastStep_ = 0;
  std::vector<TopologyState> prev_;
  std::vector<bool> wasInContact_;  // contact state of the previous step (events are rising edges)
  long long connectedUvSteps_ = 0, uvSteps_ = 0, neighborEntries_ = 0, topologyChanges_ = 0, contacts_ = 0;
  double minUvDistance_ = std::numeric_limits<double>::infinity();
  std::optional<double> minUvDistanceAfterSpawn_;
};

/// UV-obstacle collisions and the closest approach to an obstacle.
class CollisionMetrics final : public StepObserver {
 public:
  void onStepped(const StepView& sim, double tAfter) override;
  void contribute(RunSummary& s) const override;
  [[nodiscard]] long long collisionEvents() const { return collisions_; }

 private:
  std::vector<bool> colliding_;
  long long collisions_ = 0, collisionUvSteps_ = 0;
  std::optional<double> firstCollisionTime_;
  double minClearance_ = std::numeric_limits<double>::infinity();
};

/// Stalls (slow while targets are live and no load moved), full UVs, mean actuator levels.
class LoadMetrics final : public StepObserver {
 public:
  /// @p channels: the controller's level channels; @p dt: the step, s.
  LoadMetrics(std::vector<std::pair<std::string, std::string>> channels, std::size_t numUvs, double dt);
  void onDecided(const StepView& sim, double t) override;
  void onStepped(const StepView& sim, double tAfter) override;
  void contribute(RunSummary& s) const override;

 private:
  std::vector<double> handled_;  // collected + delivered of each UV at the end of the last step (one per UV)
  long long stalledUvSteps_ = 0, fullUvSteps_ = 0, levelSamples_ = 0;
  double dt_ = 0.0;
  std::vector<double> levelSums_;
  std::vector<std::pair<std::string, std::string>> channels_;
};

/// Stalls as each UV detects them on its own observation (stall.hpp): episodes and UV-seconds.
class StallMetrics final : public StepObserver {
 public:
  StallMetrics(const StallOptions& o, std::size_t numUvs, double dt);
  void onDecided(const StepView& sim, double t) override;
  void contribute(RunSummary& s) const override;

 private:
  std::vector<StallDetector> uvs_;
  long long stalledUvSteps_ = 0;
  double dt_ = 0.0;
};

/// The standard metrics of every run, in the order they observe each step and write the
/// summary: network, series (it reads the network's next-hop changes of the same step),
/// collisions, loads, stalls. A new standard metric is a member here and a place in that
/// list. Observers a tool adds run after these (Simulator::addObserver).
class StandardMetrics {
 public:
  /// @p sampleEvery / @p uvSampleEvery: steps between rows of timeseries.csv / uvs.csv;
  /// @p channels: the controller's level channels; @p dt: the step, s.
  StandardMetrics(long long sampleEvery, long long uvSampleEvery,
                  std::vector<std::pair<std::string, std::string>> channels, std::size_t numUvs, double dt,
                  const StallOptions& stall);
  StandardMetrics(const StandardMetrics&) = delete;
  StandardMetrics& operator=(const StandardMetrics&) = delete;

  /// Every standard observer, in order.
  [[nodiscard]] std::span<StepObserver* const> observers() const { return order_; }
  [[nodiscard]] const SeriesRecorder& series() const { return series_; }
  [[nodiscard]] const NetworkMetrics& network() const { return network_; }
  [[nodiscard]] const CollisionMetrics& collisions() const { return collisions_; }

 private:
  NetworkMetrics network_;
  SeriesRecorder series_;
  CollisionMetrics collisions_;
  LoadMetrics load_;
  StallMetrics stall_;
  std::array<StepObserver*, 5> order_;
};

}  // namespace vmcs::swarm
