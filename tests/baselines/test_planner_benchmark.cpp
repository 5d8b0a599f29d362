// ompl::tools::Benchmark on a map and a query set: every planner answers every query, OMPL's
// properties come back, its log is written, bad input is refused before any run.
#include "vmcs/baselines/planner_benchmark.hpp"
#include "vmcs/mapping/occupancy_world.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

using namespace vmcs;
using baselines::Vec3;

namespace {
std::unique_ptr<mapping::OccupancyWorld> forest() {
  return mapping::OccupancyWorld::load(std::string(VMCS_SOURCE_DIR) + "/maps/forest.bt");
}

/// @p n seeded queries between valid points of @p w for a 0.5 m body.
std::vector<std::pair<Vec3, Vec3>> queries(const mapping::OccupancyWorld& w, int n) {
  baselines::PathPlanner checker(w, w.resolution(), 1);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto sample = [&] {
    Vec3 p;
    do {
      const double x = u(rng);  // one draw per statement: the same points with GCC and clang
      const double y = u(rng);
      const double z = u(rng);
      p = w.bounds().min + w.bounds().size().cwiseProduct(Vec3(x, y, z));
    } while (!checker.valid(p, 0.5));
    return p;
  };
  std::vector<std::pair<Vec3, Vec3>> qs;
  for (int k = 0; k < n; ++k) {
    const Vec3 a = sample();
    qs.emplace_back(a, sample());
  }
  return qs;
}

/// The forest problem with @p n of those queries.
baselines::BenchmarkProblem forestProblem(const mapping::OccupancyWorld& w, int n) {
  baselines::BenchmarkProblem problem;
  problem.name = "forest";
  problem.env = &w;
  problem.mapResolution = w.resolution();
  problem.queries = queries(w, n);
  return problem;
}

double num(const std::map<std::string, std::string>& run, const std::string& key) {
  const auto it = run.find(key);
  return it == run.end() ? std::nan("") : std::stod(it->second);
}
}  // namespace

TEST(PlannerBenchmark, EveryPlannerAnswersEveryQueryAndOmplsPropertiesComeBack) {
  const auto w = forest();
  baselines::BenchmarkProblem problem = forestProblem(*w, 3);
  problem.parameters["map_file TEXT"] = "forest.bt";
  baselines::PlannerBenchmarkOptions o;
  o.planners = {"RRTConnect", "PRM", "RRTstar", "BITstar"};
  o.params["RRTConnect"]["range"] = "8";
  o.timeS = 0.25;  // enough for RRTstar's first solution under the sanitizers too
  o.runsPerQuery = 2;
  const std::filesystem::path log =
      std::filesystem::temp_directory_path() / ("vmcs_bench_" + std::to_string(::getpid()) + ".log");
  o.logPath = log.string();
  int started = 0;
  o.progress = [&](const std::string&) { ++started; };
  const baselines::BenchmarkExperiment e = baselines::runPlannerBenchmark(problem, o);

  EXPECT_EQ(started, 4);
  EXPECT_EQ(e.name, "forest");
  EXPECT_EQ(e.runCount, 6U);
  EXPECT_EQ(e.version, "OMPL 1.5.2");
  EXPECT_EQ(e.parameters.at("map_file TEXT"), "forest.bt");
  EXPECT_EQ(e.parameters.at("queries INTEGER"), "3");
  EXPECT_EQ(e.enums.at("status").at(6), "Exact solution");  // ob::PlannerStatus::EXACT_SOLUTION
  ASSERT_EQ(e.planners.size(), 4U);
  EXPECT_EQ(e.planners[0].name, "geometric_RRTConnect");
  EXPECT_EQ(e.planners[0].settings.at("range"), "8");
  for (const auto& p : e.planners) {
    ASSERT_EQ(p.runs.size(), 6U) << p.name;
    const bool stopsAtFirst = p.name == "geometric_RRTConnect" || p.name == "geometric_PRM";
    int solved = 0;
    for (std::size_t r = 0; r < p.runs.size(); ++r) {
      const auto& run = p.runs[r];
      EXPECT_EQ(num(run, "query INTEGER"), static_cast<double>(r / 2)) << p.name;  // same order for every planner
      // The feasibility planners solve these easy queries every time; the optimizing ones
      // (one direction, goal bias 0.05) may miss one within the limit under the sanitizers.
      if (num(run, "solved BOOLEAN") != 1.0) {
        EXPECT_FALSE(stopsAtFirst) << p.name << " run " << r << " unsolved";
        continue;
      }
      ++solved;
      const auto& [a, b] = problem.queries[r / 2];
      // The path of its own query (the benchmark checks the endpoints too), no shorter than
      // the straight line, simplified no longer than raw, clear by the field's estimate.
      EXPECT_GE(num(run, "simplified solution length REAL"), (b - a).norm() * (1.0 - 1e-6)) << p.name;  // OMPL rounds
      EXPECT_LE(num(run, "simplified solution length REAL"), num(run, "solution length REAL") * (1.0 + 1e-6)) << p.name;
      EXPECT_GT(num(run, "solution clearance REAL"), -w->resolution()) << p.name;
      EXPECT_GE(num(run, "simplification time REAL"), 0.0);
    }
    EXPECT_GE(solved, stopsAtFirst ? 6 : 2) << p.name;
  }
  // A feasibility planner stops at its first solution even after an optimizing planner's
  // setup (the shared objective's threshold is set per run): were it optimizing, every run
  // would use the whole limit (under the sanitizers a first solution may itself come late, so
  // not every run need be early); the optimizing one always uses the limit.
  int early = 0;
  for (const auto& run : e.planners[1].runs) early += num(run, "time REAL") < 0.9 * o.timeS ? 1 : 0;
  EXPECT_GE(early, 1) << "PRM used the whole limit in every run: it did not stop at its first solution";
  for (const auto& run : e.planners[2].runs) EXPECT_GE(num(run, "time REAL"), 0.9 * o.timeS) << "RRTstar";
  // RRTstar reports its best cost as it goes: OMPL's progress samples.
  bool bestCost = false;
  for (const auto& n : e.planners[2].progressNames) bestCost = bestCost || n == "best cost REAL";
  EXPECT_TRUE(bestCost);
  ASSERT_EQ(e.planners[2].progress.size(), 6U);
  EXPECT_FALSE(e.planners[2].progress[0].empty());
  // BIT* runs without the progress properties that walk its containers while it plans
  // (sampling them from OMPL's progress thread crashed), with its counters.
  EXPECT_EQ(e.planners[3].name, "geometric_kBITstar");
  for (const auto& n : e.planners[3].progressNames) {
    EXPECT_EQ(n.find("current"), std::string::npos) << n;
    EXPECT_EQ(n.find("queue"), std::string::npos) << n;
  }
  EXPECT_FALSE(e.planners[3].progressNames.empty());
  // OMPL's own log, as its statistics script reads it.
  std::ifstream f(log);
  std::string first, second;
  std::getline(f, first);
  std::getline(f, second);
  EXPECT_EQ(first.rfind("OMPL version", 0), 0U) << first;
  EXPECT_EQ(second, "Experiment forest");
  std::filesystem::remove(log);
  // The JSON form keeps OMPL's keys.
  const nlohmann::json j = baselines::toJson(e);
  EXPECT_EQ(j["planners"][2]["runs"][0]["query INTEGER"], "0");
  EXPECT_EQ(j["parameters"]["body_radius REAL"], "0.5");
}

TEST(PlannerBenchmark, BadInputIsRefusedBeforeAnyRun) {
  const auto w = forest();
  const baselines::BenchmarkProblem problem = forestProblem(*w, 1);
  baselines::PlannerBenchmarkOptions o;
  o.planners = {"RRTConnect"};
  o.timeS = 0.01;
  auto message = [&](const baselines::BenchmarkProblem& p, const baselines::PlannerBenchmarkOptions& opt) {
    try {
      (void)baselines::runPlannerBenchmark(p, opt);
    } catch (const std::invalid_argument& ex) {
      return std::string(ex.what());
    }
    return std::string();
  };
  auto bad = o;
  bad.planners = {"RRTConnect", "Dijkstra"};
  EXPECT_NE(message(problem, bad).find("expected one of RRTConnect"), std::string::npos);
  bad = o;
  bad.params["PRM"]["max_nearest_neighbors"] = "5";
  EXPECT_NE(message(problem, bad).find("'PRM', which is not benchmarked"), std::string::npos);
  bad = o;
  bad.params["RRTConnect"]["range"] = "far";
  EXPECT_NE(message(problem, bad).find("planner parameter 'range'"), std::string::npos);
  auto inObstacle = problem;
  inObstacle.queries[0].second = Vec3(-1.0, 5.0, 5.0);  // outside the map
  EXPECT_NE(message(inObstacle, o).find("queries[0].to: expected a point inside the map"), std::string::npos);
  auto none = problem;
  none.queries.clear();
  EXPECT_NE(message(none, o).find("at least one query"), std::string::npos);
}
