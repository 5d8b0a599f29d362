// vmcs plan: one OMPL query through a map.
#include "commands.hpp"

#include "vmcs/baselines/path_planner.hpp"
#include "vmcs/baselines/plan_request.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/mapping/output_file.hpp"

#include <nlohmann/json.hpp>

#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace vmcs::app {

Command addPlanCommand(CLI::App& app) {
  auto map = std::make_shared<std::string>();
  auto from = std::make_shared<std::vector<double>>();
  auto to = std::make_shared<std::vector<double>>();
  // The flags as the plan request's JSON fields: one reader (baselines::readPlanFields) checks
  // them for the CLI, the service and Python alike, with one message each.
  auto planner = std::make_shared<std::string>(baselines::PlanRequest{}.planner);
  auto time = std::make_shared<double>(baselines::PlanRequest{}.timeBudget);
  auto radius = std::make_shared<double>(baselines::PlanRequest{}.bodyRadius);
  auto resolutionFactor = std::make_shared<double>(baselines::PlanRequest{}.resolutionFactor);
  auto iterations = std::make_shared<std::uint64_t>(0);
  auto snap = std::make_shared<double>(0.0);
  auto json = std::make_shared<std::string>();
  auto unknown = std::make_shared<std::string>("occupied");
  auto params = std::make_shared<std::vector<std::string>>();
  auto noSimplify = std::make_shared<bool>(false);
  auto seed = std::make_shared<std::uint64_t>(1);
  std::string names;
  for (const auto& n : baselines::plannerNames()) names += (names.empty() ? "" : ", ") + n;
  app.add_option("--map", *map, "OctoMap world (.bt/.ot), or a shipped map by name (forest, urban, boxes)")
      ->required()
      ->transform(shippedFile(Shipped::Map));
  app.add_option("--from", *from, "Start x,y,z in m (map frame)")->required()->delimiter(',')->expected(3);
  app.add_option("--to", *to, "Goal x,y,z in m (map frame)")->required()->delimiter(',')->expected(3);
  app.add_option("--planner", *planner, "OMPL planner: " + names)->capture_default_str();
  app.add_option("--time", *time,
                 "Planning time budget, s (" + mapping::formatNumber(baselines::kTimeBudgetRange.min) + " to " +
                     mapping::formatNumber(baselines::kTimeBudgetRange.max) + ")")
      ->capture_default_str();
  app.add_option("--iterations", *iterations,
                 "Planner iterations for solving and again for simplifying (0: --time alone); with a budget the "
                 "path depends only on --seed, --time then a cap")
      ->capture_default_str();
  app.add_option("--radius", *radius,
                 "UV body radius, m (" + mapping::formatNumber(baselines::kBodyRadiusRange.min) + " to " +
                     mapping::formatNumber(baselines::kBodyRadiusRange.max) + ")")
      ->capture_default_str();
  app.add_option("--resolution-factor", *resolutionFactor,
                 "Edge check step as a fraction of the map resolution (" +
                     mapping::formatNumber(baselines::kResolutionFactorRange.min) + " to " +
                     mapping::formatNumber(baselines::kResolutionFactorRange.max) + ")")
      ->capture_default_str();
  app.add_option("--snap", *snap,
                 "A start or goal where the body does not fit moves to the nearest valid point within this "
                 "distance, m (0: refused; at most " +
                     mapping::formatNumber(baselines::kSnapRange.max) + "); the answer says where")
      ->capture_default_str();
  app.add_option("--param", *params, "Planner parameter NAME=VALUE (OMPL's names, e.g. range=5)");
  app.add_flag("--no-simplify", *noSimplify, "Keep the raw planner path");
  app.add_option("--unknown", *unknown, "Never-observed cells count as")
      ->check(CLI::IsMember({"occupied", "free"}))
      ->capture_default_str();
  app.add_option("--seed", *seed, "OMPL random seed")->capture_default_str();
  app.add_option("--json", *json, "Also write the result as JSON to this file");
  return [=]() -> int {
    return reportErrors("plan", [&]() -> int {
      nlohmann::json fields{{"planner", *planner},      {"time_s", *time},
                            {"radius_m", *radius},      {"resolution_factor", *resolutionFactor},
                            {"simplify", !*noSimplify}, {"iteration_budget", *iterations},
                            {"snap_m", *snap}};
      for (const auto& p : *params) {
        const auto eq = p.find('=');
        if (eq == std::string::npos || eq == 0)
          throw std::invalid_argument("--param: expected NAME=VALUE, got '" + mapping::quoteValue(p) + "'");
        fields["params"][p.substr(0, eq)] = p.substr(eq + 1);
      }
      baselines::PlanRequest q;
      try {
        q = baselines::readPlanFields(fields);
      } catch (const baselines::FieldError& e) {
        throw std::invalid_argument(e.messageAs({{"planner", "--planner"},
                                                 {"time_s", "--time"},
                                                 {"radius_m", "--radius"},
                                                 {"resolution_factor", "--resolution-factor"},
                                                 {"iteration_budget", "--iterations"},
                                                 {"snap_m", "--snap"}},
                                                "--param "));
      }
      q.from = baselines::Vec3((*from)[0], (*from)[1], (*from)[2]);
      q.to = baselines::Vec3((*to)[0], (*to)[1], (*to)[2]);
      if (!q.from.allFinite() || !q.to.allFinite())
        throw std::invalid_argument("--from/--to: expected finite coordinates");
      const auto world = mapping::OccupancyWorld::load(*map, mapping::parseUnknownPolicy(*unknown));
      // Positions are given in the map's frame (its lower corner is wherever the map says).
      baselines::PathPlanner pathPlanner(*world, world->resolution(), *seed);
      const baselines::PlanResult r = pathPlanner.plan(q);
      // A start or goal outside the map or in an obstacle is bad input, not a planning failure.
      if (r.outcome == baselines::PlanStatus::InvalidStart)
        throw std::invalid_argument(
            baselines::endpointMessage(*world, q.from, q.bodyRadius, "--from", "--radius", q.snapRadius, "--snap"));
      if (r.outcome == baselines::PlanStatus::InvalidGoal)
        throw std::invalid_argument(
            baselines::endpointMessage(*world, q.to, q.bodyRadius, "--to", "--radius", q.snapRadius, "--snap"));
      auto snapped = [](const char* flag, const baselines::Vec3& asked, const std::optional<baselines::Vec3>& used) {
        if (!used) return;
        std::cout << "vmcs plan: " << flag << " " << mapping::formatPoint(asked) << " snapped to "
                  << mapping::formatPoint(*used) << ", " << mapping::formatNumber((*used - asked).norm())
                  << " m away (the nearest point the body fits at)\n";
      };
      snapped("--from", q.from, r.snappedFrom);
      snapped("--to", q.to, r.snappedTo);
      std::cout << std::fixed << std::setprecision(3) << "vmcs plan: " << q.planner << " on " << *map << ": "
                << r.status << "\n  planning " << r.planningTime << " s, simplification " << r.simplificationTime
                << " s";
      if (r.solved) std::cout << ", length " << r.length << " m, " << r.waypoints.size() << " waypoints";
      std::cout << "\n" << std::defaultfloat;
      if (!json->empty()) {
        nlohmann::json j = baselines::planResultJson(r);
        j["planner"] = q.planner;
        j["map"] = *map;
        j["time_budget_s"] = q.timeBudget;
        mapping::writeWholeFile<mapping::InputError>(*json, j.dump(2) + "\n");
      }
      return r.solved ? 0 : 1;
    });
  };
}

}  // namespace vmcs::app
