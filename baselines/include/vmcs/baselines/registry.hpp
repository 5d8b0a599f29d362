#pragma once
/// @file
/// The scheme registry: every control scheme made by name, from one plain function
/// (no static-initialisation tricks). Baseline schemes (centralized, OMPL-planned)
/// register here as they are added.

#include "vmcs/swarm/controller.hpp"
#include "vmcs/swarm/scenario.hpp"

#include <memory>
#include <string>
#include <vector>

namespace vmcs::baselines {

/// One registered scheme.
struct SchemeInfo {
  std::string name;         ///< as given to --scheme / scenario `scheme:`
  std::string description;  ///< one line for --help
};

/// All schemes, in the order --help lists them.
[[nodiscard]] std::vector<SchemeInfo> schemes();

/// Makes the scheme @p name configured from @p scenario; throws std::invalid_argument
/// naming the known schemes if @p name is not one. Schemes that plan through the world
/// (centralized-ompl) need @p env, which must outlive the controller.
[[nodiscard]] std::unique_ptr<swarm::Controller> makeController(const std::string& name,
                                                                const swarm::Scenario& scenario,
                                                                const mapping::Environment* env = nullptr);

}  // namespace vmcs::baselines
