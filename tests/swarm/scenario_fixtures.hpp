#pragma once
// Helpers of the swarm tests that read scenarios.
#include "vmcs/swarm/scenario_io.hpp"

#include <string>

namespace vmcs::testing {

/// The message parseScenario(@p yaml, @p origin) refuses it with, or "" if it is accepted.
inline std::string parseError(const std::string& yaml, const std::string& origin = "s.yaml") {
  try {
    (void)swarm::parseScenario(yaml, origin);
  } catch (const swarm::ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace vmcs::testing
