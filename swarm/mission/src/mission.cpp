#include "vmcs/swarm/mission.hpp"

#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/fit.hpp"
#include "vmcs/swarm/ray_sensor.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <algorithm>
#include <cmath>

namespace vmcs::swarm {

Mission::Mission(Scenario scenario, std::shared_ptr<const mapping::Environment> env, const SchemeRegistry& schemes) {
  if (env == nullptr)
    env_ = loadEnvironment(scenario);  // with a map: the box and the fitted values set
  else
    env_ = std::move(env);
  controller_ = schemes.make(scenario, *env_);
  sensor_ = makeSensor(scenario, *env_, !scenario.world.map.empty());
  sim_ = std::make_unique<Simulator>(std::move(scenario), *env_, *controller_, sensor_.get());
}

Mission::~Mission() = default;

namespace {
/// What a scenario becomes in a world of a map: its box, the fitted values, validated.
void fitWorld(Scenario& s, const mapping::Environment& env) {
  s.setBox(env.bounds());
  fitScenarioToWorld(s, env);
  s.worldFitted = true;
  s.validate();
}
/// @p f's std::invalid_argument for a field the map makes invalid, as the scenario's error: the
/// field named first, the map after it.
template <class F>
auto asScenarioError(const Scenario& s, F f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(std::string(e.what()) + " (in the world of map " + s.world.map + ")");
  }
}

/// Why a points-only map is flown with unknown space free (the fit's first line).
std::string pointsOnlyWhy(const mapping::MapInfo& info) {
  const double box = info.occupiedVolume + info.freeVolume + info.unknownVolume;
  std::string why = "world.unknown: free (default occupied; no cell of the map is observed free, ";
  why += mapping::formatNumber(std::round(1000.0 * info.unknownVolume / std::max(1e-12, box)) / 10.0);
  why +=
      "% of its box is unknown: a points-only cloud; its occupied cells are the obstacles and the rest is "
      "flown as free)";
  return why;
}
}  // namespace

std::unique_ptr<mapping::Environment> makeEnvironment(Scenario& s) {
  if (s.world.map.empty()) return std::make_unique<mapping::OpenSpace>(s.box());
  // Not one cell observed free (a points-only cloud): the points are all the map knows, so
  // unknown space is flown as free and the occupied cells are the obstacles; unless the user
  // chose the policy, then the refusal stands. Known from the tree, before any grid is built
  // (a campus-size map's grid takes seconds and a gigabyte).
  const bool mayFree = !s.userGave("world.unknown") && s.world.unknownIsOccupied;
  auto w = mapping::OccupancyWorld::load(
      s.world.map, s.world.unknownIsOccupied ? mapping::UnknownPolicy::Occupied : mapping::UnknownPolicy::Free,
      s.world.bounds, mayFree);
  if (mayFree && w->unknownPolicy() == mapping::UnknownPolicy::Free) {
    s.world.unknownIsOccupied = false;
    fitWorld(s, *w);
    s.fitted.insert(s.fitted.begin(), pointsOnlyWhy(w->info()));
    return w;
  }
  const Scenario before = s;
  try {
    fitWorld(s, *w);
  } catch (const NoFreeSpace&) {
    // No free space with room although some cell is observed free (inside a cropped box, none
    // is): the same, from the grid already built.
    if (!mayFree) throw;
    s = before;
    s.world.unknownIsOccupied = false;
    const std::string why = pointsOnlyWhy(w->info());
    w = mapping::OccupancyWorld::withUnknownPolicy(std::move(w), mapping::UnknownPolicy::Free);  // the tree read
    fitWorld(s, *w);
    s.fitted.insert(s.fitted.begin(), why);
  }
  return w;
}

void fitToWorld(Scenario& s, const mapping::Environment& env) {
  asScenarioError(s, [&] { fitWorld(s, env); });
}

double sensorRange(const Scenario& s) {
  return s.sensor.range > 0.0 ? s.sensor.range : vmcsOptionsFor(s).potentials.collisionRange;
}

std::unique_ptr<ObstacleSensor> makeSensor(const Scenario& s, const mapping::Environment& env, bool worldHasObstacles) {
  if (!s.sensor.enabled || !worldHasObstacles) return nullptr;
  return std::make_unique<RaySensor>(env, s.sensor, sensorRange(s), s.uvs.count, s.seed);
}

std::unique_ptr<mapping::Environment> loadEnvironment(Scenario& s) {
  return asScenarioError(s, [&] { return makeEnvironment(s); });
}

RunSummary Mission::run(const std::function<void(const Simulator&)>& progress, double progressWallSeconds) {
  sim_->run(progress, progressWallSeconds);
  return sim_->summary();
}

RunSummary runMission(const Scenario& scenario, const SchemeRegistry& schemes) {
  Mission m(scenario, nullptr, schemes);
  return m.run();
}

}  // namespace vmcs::swarm
