// vmcs plan: one OMPL query through a map.
#include "commands.hpp"

#include "vmcs/baselines/path_planner.hpp"
#include "vmcs/mapping/occupancy_world.hpp"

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
  auto req = std::make_shared<baselines::PlanRequest>();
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
  app.add_option("--planner", req->planner, "OMPL planner: " + names)->capture_default_str();
  app.add_option("--time", req->timeBudget, "Planning time budget, s")
      ->capture_default_str()
      ->check(CLI::Range(baselines::kTimeBudgetRange.min, baselines::kTimeBudgetRange.max));
  app.add_option("--radius", req->bodyRadius, "UV body radius, m")
      ->capture_default_str()
      ->check(CLI::Range(baselines::kBodyRadiusRange.min, baselines::kBodyRadiusRange.max));
  app.add_option("--resolution-factor", req->resolutionFactor, "Edge check step as a fraction of the map resolution")
      ->capture_default_str()
      ->check(CLI::Range(baselines::kResolutionFactorRange.min, baselines::kResolutionFactorRange.max));
  app.add_option("--param", *params, "Planner parameter NAME=VALUE (OMPL's names, e.g. range=5)");
  app.add_flag("--no-simplify", *noSimplify, "Keep the raw planner path");
  app.add_option("--unknown", *unknown, "Never-observed cells count as")
      ->check(CLI::IsMember({"occupied", "free"}))
      ->capture_default_str();
  app.add_option("--seed", *seed, "OMPL random seed")->capture_default_str();
  app.add_option("--json", *json, "Also write the result as JSON to this file");
  return [=]() -> int {
    return reportErrors("plan", [&]() -> int {
      baselines::PlanRequest q = *req;
      q.simplify = !*noSimplify;
      q.from = baselines::Vec3((*from)[0], (*from)[1], (*from)[2]);
      q.to = baselines::Vec3((*to)[0], (*to)[1], (*to)[2]);
      if (!q.from.allFinite() || !q.to.allFinite())
        throw std::invalid_argument("--from/--to: expected finite coordinates");
      for (const auto& p : *params) {
        const auto eq = p.find('=');
        if (eq == std::string::npos || eq == 0)
          throw std::invalid_argument("--param: expected NAME=VALUE, got '" + p + "'");
        q.params[p.substr(0, eq)] = p.substr(eq + 1);
      }
      const auto world = mapping::OccupancyWorld::load(*map, mapping::parseUnknownPolicy(*unknown));
      // Positions are given in the map's frame (its lower corner is wherever the map says).
      baselines::PathPlanner planner(*world, world->resolution(), *seed);
      const baselines::PlanResult r = planner.plan(q);
      // A start or goal outside the map or in an obstacle is bad input, not a planning failure.
      if (r.status.rfind("invalid start", 0) == 0)
        throw std::invalid_argument(baselines::endpointMessage(*world, q.bodyRadius, "--from", "--radius"));
      if (r.status.rfind("invalid goal", 0) == 0)
        throw std::invalid_argument(baselines::endpointMessage(*world, q.bodyRadius, "--to", "--radius"));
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
        std::ofstream f(*json);
        if (!f) throw mapping::InputError(*json + ": cannot write file");
        f << j.dump(2) << "\n";
      }
      return r.solved ? 0 : 1;
    });
  };
}

}  // namespace vmcs::app
