#include "vmcs/baselines/registry.hpp"

#include "vmcs/baselines/centralized.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <stdexcept>

namespace vmcs::baselines {

std::vector<SchemeInfo> schemes() {
  return {
      {"vmcs", "decentralized APF swarm (the paper's VMCS: eq. 1-8, Algorithm 1)"},
      {"centralized", "the paper's centralized reactive assignment (Sec. V-A) with eq. 20 command delays"},
  };
}

std::unique_ptr<swarm::Controller> makeController(const std::string& name, const swarm::Scenario& scenario) {
  if (name == "vmcs") {
    swarm::Scenario s = scenario;
    s.syncDerived();
    return std::make_unique<swarm::VmcsController>(s.vmcs);
  }
  if (name == "centralized") return std::make_unique<CentralizedController>(scenario);
  std::string known;
  for (const auto& s : schemes()) known += (known.empty() ? "" : ", ") + s.name;
  throw std::invalid_argument("scheme: expected one of " + known + ", got '" + name + "'");
}

}  // namespace vmcs::baselines
