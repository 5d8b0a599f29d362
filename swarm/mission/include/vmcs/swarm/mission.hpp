#pragma once
/// @file
/// One way to set up a run: the environment the scenario asks for, the controller its
/// scheme makes (SchemeRegistry), the obstacle sensor and the simulator, built in that
/// order and destroyed in reverse, so every reference the simulator holds stays valid.
/// The CLI, sweeps, benchmarks and tests all start runs here.
///
/// Thread-safety rule: a Mission is used from one thread; missions are independent
/// (a shared environment is only read).

#include "vmcs/swarm/schemes.hpp"
#include "vmcs/swarm/sensor.hpp"
#include "vmcs/swarm/simulator.hpp"

#include <functional>
#include <memory>

namespace vmcs::swarm {

class Mission {
 public:
  /// Builds the run. @p env: a world already loaded (it must match world.size); null =
  /// make it from world.map (open space when empty). Throws ScenarioError for a bad map
  /// or values the map makes invalid, std::invalid_argument for an unknown scheme or a
  /// scenario the world cannot host (gateway in an obstacle, no room for the UVs).
  explicit Mission(Scenario scenario, std::shared_ptr<const mapping::Environment> env = nullptr,
                   const SchemeRegistry& schemes = SchemeRegistry::global());
  Mission(const Mission&) = delete;
  Mission& operator=(const Mission&) = delete;
  ~Mission();

  /// Steps to the end (progress every @p progressWallSeconds of wall time) and returns the summary.
  RunSummary run(const std::function<void(const Simulator&)>& progress = {}, double progressWallSeconds = 1.0);

  [[nodiscard]] Simulator& simulator() { return *sim_; }
  [[nodiscard]] const Simulator& simulator() const { return *sim_; }
  [[nodiscard]] const mapping::Environment& environment() const { return *env_; }
  [[nodiscard]] Controller& controller() { return *controller_; }
  /// The scenario as run (with a map: world.size is the map's extent).
  [[nodiscard]] const Scenario& scenario() const { return sim_->scenario(); }

 private:
  std::shared_ptr<const mapping::Environment> env_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<ObstacleSensor> sensor_;
  std::unique_ptr<Simulator> sim_;
};

/// The world a scenario asks for: open space spanning Scenario::box(), or the OctoMap
/// world.map cropped or extended to world.bounds_m (then world.bounds_m becomes the world's
/// box and the scenario is fitted to the map, fit.hpp). Throws mapping::MapError for a bad
/// map and std::invalid_argument for values the map makes invalid.
[[nodiscard]] std::unique_ptr<mapping::Environment> makeEnvironment(Scenario& s);

/// The range of the obstacle sensor a scenario asks for, m: sensor.range_m, or VMCS's
/// D_c (vmcs.collision_range_m, as vmcsOptionsFor() sets it) when that is 0.
[[nodiscard]] double sensorRange(const Scenario& s);

/// The sensor a scenario asks for in @p env (nullptr when sensing is off or the world
/// has no obstacles to sense: open space).
[[nodiscard]] std::unique_ptr<ObstacleSensor> makeSensor(const Scenario& s, const mapping::Environment& env,
                                                         bool worldHasObstacles);

/// Fits @p s to a world already loaded (@p env, from s.world.map): the box becomes the
/// world's, the values left at their defaults are fitted (fit.hpp), and the result is
/// validated, as makeEnvironment does after loading. A value the world makes invalid throws
/// ScenarioError naming the field first, the map after it. The service fits a mission on a
/// loaded map with it at submission.
void fitToWorld(Scenario& s, const mapping::Environment& env);

/// makeEnvironment(@p s) for a user's scenario: a value the map makes invalid is reported as
/// the scenario's (ScenarioError naming the field first, the map after it).
[[nodiscard]] std::unique_ptr<mapping::Environment> loadEnvironment(Scenario& s);

/// Builds and runs one mission; the summary of Mission::run().
[[nodiscard]] RunSummary runMission(const Scenario& scenario, const SchemeRegistry& schemes = SchemeRegistry::global());

}  // namespace vmcs::swarm
