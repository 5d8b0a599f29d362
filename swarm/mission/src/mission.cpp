#include "vmcs/swarm/mission.hpp"

#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/fit.hpp"
#include "vmcs/swarm/ray_sensor.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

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
}  // namespace

std::unique_ptr<mapping::Environment> makeEnvironment(Scenario& s) {
  if (s.world.map.empty()) return std::make_unique<mapping::OpenSpace>(s.box());
  auto w = mapping::OccupancyWorld::load(
      s.world.map, s.world.unknownIsOccupied ? mapping::UnknownPolicy::Occupied : mapping::UnknownPolicy::Free,
      s.world.bounds);
  fitWorld(s, *w);
  return w;
}

void fitToWorld(Scenario& s, const mapping::Environment& env) {
  try {
    fitWorld(s, env);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(std::string(e.what()) + " (in the world of map " + s.world.map + ")");
  }
}

double sensorRange(const Scenario& s) {
  return s.sensor.range > 0.0 ? s.sensor.range : vmcsOptionsFor(s).potentials.collisionRange;
}

std::unique_ptr<ObstacleSensor> makeSensor(const Scenario& s, const mapping::Environment& env, bool worldHasObstacles) {
  if (!s.sensor.enabled || !worldHasObstacles) return nullptr;
  return std::make_unique<RaySensor>(env, s.sensor, sensorRange(s), s.uvs.count, s.seed);
}

std::unique_ptr<mapping::Environment> loadEnvironment(Scenario& s) {
  try {
    return makeEnvironment(s);
  } catch (const std::invalid_argument& e) {
    // A field the map makes invalid is the scenario's: named first, the map after it.
    throw ScenarioError(std::string(e.what()) + " (in the world of map " + s.world.map + ")");
  }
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
