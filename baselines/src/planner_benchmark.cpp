#include "vmcs/baselines/planner_benchmark.hpp"

#include "ompl_support.hpp"
#include "vmcs/swarm/types.hpp"

#include <ompl/base/PlannerStatus.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/config.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>
#include <ompl/util/Time.h>

#include <cmath>
#include <ctime>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace vmcs::baselines {

namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace ot = ompl::tools;

namespace {
/// Validity through the environment's body checker; clearance from its distance field less
/// the body radius (what OMPL records as "solution clearance"). Used by one thread at a
/// time: the Benchmark runs one planner at a time and simplifies after it has stopped.
class BodyValidityChecker final : public ob::StateValidityChecker {
 public:
  BodyValidityChecker(const ob::SpaceInformationPtr& si, const mapping::Environment& env, double radius)
      : ob::StateValidityChecker(si), env_(env), radius_(radius), checker_(env.makeBodyChecker(radius)) {
    specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::APPROXIMATE;
  }
  bool isValid(const ob::State* s) const override {
    return detail::bodyValid(env_.bounds(), *checker_, detail::toVec(s), radius_);
  }
  double clearance(const ob::State* s) const override { return env_.clearance(detail::toVec(s)) - radius_; }

 private:
  const mapping::Environment& env_;
  double radius_;
  std::unique_ptr<mapping::BodyChecker> checker_;  // FCL objects: used by one thread at a time
};

/// BIT* without the progress properties that walk its containers ("current free states",
/// "current graph vertices", "edge queue size"): OMPL's Benchmark samples progress from a
/// second thread while the planner runs, and BITstar::ImplicitGraph::numVertices() lists its
/// nearest-neighbour structure as the planner grows it, which crashed this benchmark
/// (munmap_chunk(): invalid pointer; cf. ompl/ompl#779). Its counters (best cost,
/// iterations, batches, collision checks, ...) are read as OMPL reads every planner's.
class BenchmarkBitStar final : public og::BITstar {
 public:
  explicit BenchmarkBitStar(const ob::SpaceInformationPtr& si) : og::BITstar(si) {
    for (auto it = plannerProgressProperties_.begin(); it != plannerProgressProperties_.end();) {
      const std::string& n = it->first;
      if (n.find("current") != std::string::npos || n.find("queue") != std::string::npos)
        it = plannerProgressProperties_.erase(it);
      else
        ++it;
    }
  }
};

std::string utc(const ompl::time::point& t) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

std::string number(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}
}  // namespace

BenchmarkExperiment runPlannerBenchmark(const BenchmarkProblem& problem, const PlannerBenchmarkOptions& o) {
  if (problem.env == nullptr) throw std::invalid_argument("benchmark: no environment");
  if (problem.queries.empty()) throw std::invalid_argument("benchmark: expected at least one query");
  if (o.planners.empty()) throw std::invalid_argument("planners: expected at least one");
  if (o.runsPerQuery < 1) throw std::invalid_argument("runs: expected at least 1 per query");
  if (!kTimeBudgetRange.contains(o.timeS)) throw std::invalid_argument("time: expected a limit in [0.001, 3600] s");
  if (!kBodyRadiusRange.contains(o.bodyRadius)) throw std::invalid_argument("radius: expected [0.001, 100] m");
  if (!kResolutionFactorRange.contains(o.resolutionFactor))
    throw std::invalid_argument("resolution factor: expected [0.01, 10]");
  const mapping::Environment& env = *problem.env;
  const auto checker = env.makeBodyChecker(o.bodyRadius);  // one FCL checker for all endpoints
  for (std::size_t k = 0; k < problem.queries.size(); ++k) {
    if (!detail::bodyValid(env.bounds(), *checker, problem.queries[k].first, o.bodyRadius))
      throw std::invalid_argument(endpointMessage(env, problem.queries[k].first, o.bodyRadius,
                                                  "queries[" + std::to_string(k) + "].from", "radius"));
    if (!detail::bodyValid(env.bounds(), *checker, problem.queries[k].second, o.bodyRadius))
      throw std::invalid_argument(endpointMessage(env, problem.queries[k].second, o.bodyRadius,
                                                  "queries[" + std::to_string(k) + "].to", "radius"));
  }

  static std::once_flag quiet;
  std::call_once(quiet, [] { ompl::msg::setLogLevel(ompl::msg::LOG_ERROR); });  // as PathPlanner does
  const std::lock_guard<std::mutex> lock(detail::omplMutex());
  swarm::Rng rng = swarm::makeStream(o.seed, swarm::streams::kPlanner, 0);
  detail::reseedOmpl(static_cast<std::uint32_t>(rng() % 0xFFFFFFFEULL) + 1U);

  auto space = detail::boxSpace(env.bounds());
  og::SimpleSetup ss(space);
  const ob::SpaceInformationPtr si = ss.getSpaceInformation();
  ss.setStateValidityChecker(std::make_shared<BodyValidityChecker>(si, env, o.bodyRadius));
  si->setStateValidityCheckingResolution(o.resolutionFactor * problem.mapResolution / space->getMaximumExtent());
  auto setQuery = [&](std::size_t k) {
    ob::ScopedState<> start(space), goal(space);
    for (unsigned d = 0; d < 3; ++d) {
      start[d] = problem.queries[k].first[static_cast<int>(d)];
      goal[d] = problem.queries[k].second[static_cast<int>(d)];
    }
    ss.setStartAndGoalStates(start, goal);
  };
  setQuery(0);  // before any setup(): OMPL 1.5 crashes setting up without a goal
  // All planners share the problem definition, and the first optimizing planner's setup()
  // would install its objective there (cost threshold 0: never satisfied), after which PRM
  // runs to the time limit. One objective is installed up front instead, and each run gets
  // the threshold a `vmcs plan` query gives its planner: any solution satisfies the
  // feasibility planners (they stop at their first), none the optimizing ones.
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  ss.setOptimizationObjective(objective);

  ot::Benchmark b(ss, problem.name);
  for (const auto& [k, v] : problem.parameters)
    b.addExperimentParameter(k.substr(0, k.rfind(' ')), k.substr(k.rfind(' ') + 1), v);
  b.addExperimentParameter("body_radius", "REAL", number(o.bodyRadius));
  b.addExperimentParameter("resolution_factor", "REAL", number(o.resolutionFactor));
  b.addExperimentParameter("queries", "INTEGER", std::to_string(problem.queries.size()));
  b.addExperimentParameter("runs_per_query", "INTEGER", std::to_string(o.runsPerQuery));
  for (const std::string& name : o.planners) {
    ob::PlannerPtr p = name == "BITstar" ? std::make_shared<BenchmarkBitStar>(si) : detail::makePlanner(name, si);
    const auto it = o.params.find(name);
    if (it != o.params.end()) detail::setParams(*p, name, it->second);
    b.addPlanner(p);
  }
  for (const auto& [name, params] : o.params) {
    bool listed = false;
    for (const auto& n : o.planners) listed = listed || n == name;
    if (!listed) throw std::invalid_argument("planner parameters for '" + name + "', which is not benchmarked");
  }
  // Run r of every planner answers query r / runsPerQuery: the same queries, in the same
  // order, for each planner. The pre-run event comes after OMPL's clear() of the planner.
  std::size_t run = 0, query = 0, planner = 0;
  const std::size_t perPlanner = problem.queries.size() * static_cast<std::size_t>(o.runsPerQuery);
  b.setPlannerSwitchEvent([&](const ob::PlannerPtr& /*p*/) {
    run = 0;
    // The name the user gave (--planners BITstar), not OMPL's (kBITstar): planners run in their order.
    if (o.progress)
      o.progress(problem.name + ": " + o.planners[planner] + " (" + std::to_string(perPlanner) + " runs, planner " +
                 std::to_string(planner + 1) + " of " + std::to_string(o.planners.size()) + ")");
    ++planner;
  });
  // The query is chosen (and counted) before the run: OMPL skips the post-run event of a
  // run whose results it could not read, and the numbering must not drift after one.
  b.setPreRunEvent([&](const ob::PlannerPtr& p) {
    query = run / static_cast<std::size_t>(o.runsPerQuery);
    ++run;
    setQuery(query);
    const std::string& n = p->getName();
    objective->setCostThreshold(n == "RRTConnect" || n == "RRT" || n == "PRM" ? objective->infiniteCost()
                                                                              : ob::Cost(0.0));
  });
  // A planner that kept the previous query's start or goal would answer the wrong problem:
  // every solution is checked against its query.
  std::string wrongEndpoints;
  b.setPostRunEvent([&](const ob::PlannerPtr& p, ot::Benchmark::RunProperties& props) {
    const std::size_t q = query;
    props["query INTEGER"] = std::to_string(q);
    const ob::ProblemDefinitionPtr& pdef = ss.getProblemDefinition();
    if (!pdef->hasExactSolution() || !wrongEndpoints.empty()) return;
    const auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
    if (path->getStateCount() < 2) return;
    const Vec3 a = detail::toVec(path->getState(0)),
               z = detail::toVec(path->getState(static_cast<unsigned>(path->getStateCount() - 1)));
    if ((a - problem.queries[q].first).norm() > 1e-9 || (z - problem.queries[q].second).norm() > 1e-9)
      wrongEndpoints = p->getName() + " run " + std::to_string(run - 1);
  });
  ot::Benchmark::Request req(o.timeS, o.memoryMb, static_cast<unsigned>(perPlanner), 0.05, false, false, o.simplify);
  b.benchmark(req);
  if (!wrongEndpoints.empty())
    throw std::logic_error("benchmark: " + wrongEndpoints + " solved another query than the one set");
  if (!o.logPath.empty() && !b.saveResultsToFile(o.logPath.c_str()))
    throw std::runtime_error(o.logPath + ": cannot write OMPL's benchmark log");

  const ot::Benchmark::CompleteExperiment& e = b.getRecordedExperimentData();
  BenchmarkExperiment out;
  out.name = e.name;
  out.maxTime = e.maxTime;
  out.maxMem = e.maxMem;
  out.runCount = e.runCount;
  out.totalDuration = e.totalDuration;
  out.startTime = utc(e.startTime);
  out.version = "OMPL " + std::to_string(OMPL_MAJOR_VERSION) + "." + std::to_string(OMPL_MINOR_VERSION) + "." +
                std::to_string(OMPL_PATCH_VERSION);
  out.host = e.host;
  out.cpuInfo = e.cpuInfo;
  out.setupInfo = e.setupInfo;
  out.seed = e.seed;
  out.parameters = e.parameters;
  std::vector<std::string>& status = out.enums["status"];
  for (int k = 0; k < ob::PlannerStatus::TYPE_COUNT; ++k)
    status.push_back(ob::PlannerStatus(static_cast<ob::PlannerStatus::StatusType>(k)).asString());
  for (std::size_t k = 0; k < e.planners.size(); ++k) {
    const auto& p = e.planners[k];
    BenchmarkPlannerData d;
    d.name = p.name;
    d.given = o.planners[k];  // OMPL runs and records the planners in the order they were added
    d.settings = p.common;
    d.runs = p.runs;
    d.progressNames = p.progressPropertyNames;
    d.progress = p.runsProgressData;
    out.planners.push_back(std::move(d));
  }
  return out;
}

nlohmann::json toJson(const BenchmarkExperiment& e) {
  nlohmann::json planners = nlohmann::json::array();
  for (const auto& p : e.planners) {
    planners.push_back({{"name", p.name},
                        {"settings", p.settings},
                        {"runs", p.runs},
                        {"progress_names", p.progressNames},
                        {"progress", p.progress}});
  }
  return {{"name", e.name},
          {"max_time_s", e.maxTime},
          {"max_mem_mb", e.maxMem},
          {"run_count", e.runCount},
          {"total_duration_s", e.totalDuration},
          {"start_time", e.startTime},
          {"version", e.version},
          {"host", e.host},
          {"cpuinfo", e.cpuInfo},
          {"setup", e.setupInfo},
          {"seed", e.seed},
          {"parameters", e.parameters},
          {"enums", e.enums},
          {"planners", planners}};
}

}  // namespace vmcs::baselines
