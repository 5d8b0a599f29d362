#pragma once
// OMPL helpers the baselines' planning code shares (path_planner.cpp defines them). Internal:
// OMPL types never leave the baselines module.

#include "vmcs/baselines/path_planner.hpp"

#include <ompl/base/Planner.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace vmcs::baselines::detail {

/// A planner of plannerNames() over @p si; throws std::invalid_argument naming the known ones.
[[nodiscard]] ompl::base::PlannerPtr makePlanner(const std::string& name, const ompl::base::SpaceInformationPtr& si);
/// The (x, y, z) of an R^3 state, m.
[[nodiscard]] Vec3 toVec(const ompl::base::State* s);
/// Sets OMPL planner parameters by name; throws std::invalid_argument naming the one refused.
void setParams(ompl::base::Planner& planner, const std::string& name, const std::map<std::string, std::string>& params);
/// The R^3 state space over the box @p b.
[[nodiscard]] std::shared_ptr<ompl::base::RealVectorStateSpace> boxSpace(const mapping::Aabb& b);
/// Whether a body of @p radius at @p p is inside @p b and clear of obstacles (@p checker).
[[nodiscard]] bool bodyValid(const mapping::Aabb& b, mapping::BodyChecker& checker, const Vec3& p, double radius);
/// Reseeds OMPL's process-wide generator without its "reseeded" error message.
void reseedOmpl(std::uint32_t seed);
/// The lock every use of OMPL's process-wide generator holds (see path_planner.cpp).
[[nodiscard]] std::mutex& omplMutex();

}  // namespace vmcs::baselines::detail
