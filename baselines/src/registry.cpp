#include "vmcs/baselines/registry.hpp"

#include "vmcs/baselines/centralized.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <stdexcept>

namespace vmcs::baselines {

std::vector<SchemeInfo> schemes() {
  return {
      {"vmcs", "decentralized APF swarm (the paper's VMCS: eq. 1-8, Algorithm 1)"},
      {"centralized", "the paper's centralized reactive assignment (Sec. V-A) with eq. 20 command delays"},
      {"centralized-ompl", "the same assignment, every route planned by OMPL through the world (routes: planner, budget)"},
  };
}

std::unique_ptr<swarm::Controller> makeController(const std::string& name, const swarm::Scenario& scenario,
                                                  const mapping::Environment* env) {
  if (name == "vmcs") {
    swarm::Scenario s = scenario;
    s.syncDerived();
    return std::make_unique<swarm::VmcsController>(s.vmcs);
  }
  if (name == "centralized") return std::make_unique<CentralizedController>(scenario);
  if (name == "centralized-ompl") {
    if (env == nullptr) throw std::invalid_argument("scheme centralized-ompl: needs the world to plan in");
    RouteOptions r;
    r.env = env;
    r.planner = scenario.routes.planner;
    r.timeBudget = scenario.routes.timeBudget;
    r.simplify = scenario.routes.simplify;
    r.planningTimeAsDelay = scenario.routes.planningTimeAsDelay;
    r.params = scenario.routes.params;
    const auto* grid = dynamic_cast<const mapping::OccupancyWorld*>(env);
    r.mapResolution = grid != nullptr ? grid->resolution() : 0.5;
    // Routes are planned for a body inflated by a quarter cell: validity is sampled every
    // half cell along edges, and a corner can cut between two samples.
    r.bodyRadius = scenario.uvs.bodyRadius + 0.25 * r.mapResolution;
    return std::make_unique<CentralizedController>(scenario, r);
  }
  std::string known;
  for (const auto& s : schemes()) known += (known.empty() ? "" : ", ") + s.name;
  throw std::invalid_argument("scheme: expected one of " + known + ", got '" + name + "'");
}

}  // namespace vmcs::baselines
