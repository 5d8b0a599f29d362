// Sweeps: fixed run order and seeds, thread-count independence, resume, shards.
#include "vmcs/baselines/planner_benchmark.hpp"
#include "vmcs/baselines/registry.hpp"
#include "vmcs/experiments/results_db.hpp"
#include "vmcs/experiments/sweep.hpp"
#include "vmcs/swarm/schemes.hpp"

#include <sqlite3.h>
#include "vmcs/mapping/environment.hpp"
#include "vmcs/mapping/occupancy_world.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <sys/stat.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>

using namespace vmcs;
namespace fs = std::filesystem;

namespace {
/// The tools register the baseline schemes at startup; so does this test binary.
class RegisterSchemes : public ::testing::Environment {
 public:
  void SetUp() override { baselines::registerSchemes(); }
};
const auto* const kRegistered = ::testing::AddGlobalTestEnvironment(new RegisterSchemes);

fs::path dir() {
  const fs::path d = fs::temp_directory_path() / ("vmcs_sweep_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}
fs::path experiment(const std::string& extra = "") {
  const fs::path p = dir() / "exp.yaml";
  std::ofstream(p)
      << "name: t\nseed: 3\nseeds: 2\nscenario:\n  time:\n    timeout_s: 6\n  uvs:\n    count: 5\n"
         "schemes: [vmcs, centralized]\nparameters:\n  network.range_m: [20, 30]\n  mission.targets: [2, 3]\n"
      << extra;
  return p;
}
/// Runs the whole sweep @p e on @p threads threads into a fresh file @p out; returns the runs done.
long long sweepFresh(const experiments::Experiment& e, const fs::path& out, int threads) {
  fs::remove(out);
  experiments::SweepOptions o;
  o.threads = threads;
  return experiments::runSweep(e, out.string(), o).ran;
}
/// The first column of the first row of @p sql on the database @p db (-1 when none).
double scalarOf(const fs::path& db, const std::string& sql) {
  sqlite3* h = nullptr;
  double v = -1;
  if (sqlite3_open(db.string().c_str(), &h) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(h, sql.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
      v = sqlite3_column_double(st, 0);
    sqlite3_finalize(st);
  }
  sqlite3_close(h);
  return v;
}
std::map<long long, nlohmann::json> rows(const fs::path& p) {
  std::map<long long, nlohmann::json> out;
  std::ifstream f(p);
  for (std::string line; std::getline(f, line);) {
    auto j = nlohmann::json::parse(line);
    out[j["run"].get<long long>()] = j;
  }
  return out;
}
}  // namespace

TEST(Sweep, EnumeratesEveryCombinationWithFixedSeeds) {
  const auto e = experiments::loadExperiment(experiment().string());
  const auto runs = experiments::enumerateRuns(e);
  ASSERT_EQ(runs.size(), 2u * 2u * 2u * 2u);  // 2 ranges x 2 target counts x 2 schemes x 2 seeds
  for (std::size_t k = 0; k < runs.size(); ++k) EXPECT_EQ(runs[k].index, static_cast<long long>(k));
  EXPECT_EQ(experiments::enumerateRuns(e)[5].seed, runs[5].seed);
  EXPECT_NE(runs[0].seed, runs[1].seed);
}

TEST(Sweep, ResultsDoNotDependOnThreadsShardsOrResumption) {
  const auto e = experiments::loadExperiment(experiment().string());
  const fs::path one = dir() / "one.jsonl", two = dir() / "two.jsonl", sharded = dir() / "shards.jsonl";
  fs::remove(sharded);
  EXPECT_EQ(sweepFresh(e, one, 1), 16);
  EXPECT_EQ(sweepFresh(e, two, 2), 16);
  // Shards 0/2 and 1/2 into one file (resume lets the second append).
  experiments::SweepOptions s0;
  s0.shardIndex = 0;
  s0.shardCount = 2;
  EXPECT_EQ(experiments::runSweep(e, sharded.string(), s0).ran, 8);
  experiments::SweepOptions s1 = s0;
  s1.shardIndex = 1;
  s1.resume = true;
  EXPECT_EQ(experiments::runSweep(e, sharded.string(), s1).ran, 8);
  const auto a = rows(one), b = rows(two), c = rows(sharded);
  ASSERT_EQ(a.size(), 16u);
  ASSERT_EQ(b.size(), 16u);
  ASSERT_EQ(c.size(), 16u);
  for (const auto& [k, j] : a) {
    for (const auto* other : {&b, &c}) {
      const auto& o = other->at(k);
      EXPECT_EQ(j["seed"], o["seed"]);
      EXPECT_EQ(j["completion_time_s"], o["completion_time_s"]);
      EXPECT_EQ(j["delivered_load"], o["delivered_load"]);
      EXPECT_EQ(j["params"], o["params"]);
    }
  }
  EXPECT_EQ(a.at(0)["params"]["network.range_m"], 20);
}

TEST(Sweep, PlannedRunsDoNotDependOnThreads) {
  // centralized-ompl in the forest: OMPL's random numbers are reseeded per query under one
  // lock (PathPlanner), so two threads give the one-thread results. Routes end by their
  // iteration budget, never by the clock: the wall-clock cap is out of reach even under TSan
  // (with the default 0.2 s cap a slowed-down query could be cut short, and the run with it).
  const fs::path p = dir() / "ompl.yaml";
  std::ofstream(p) << "name: ompl\nseed: 5\nseeds: 4\nbase: " << VMCS_SOURCE_DIR << "/maps/forest.yaml\n"
                   << "scenario:\n  time:\n    timeout_s: 8\n  uvs:\n    count: 4\n  mission:\n    targets: 2\n"
                      "  routes:\n    time_budget_s: 60\nschemes: [centralized-ompl]\n";
  const auto e = experiments::loadExperiment(p.string());
  const fs::path one = dir() / "ompl1.jsonl", two = dir() / "ompl2.jsonl";
  ASSERT_EQ(sweepFresh(e, one, 1), 4);
  ASSERT_EQ(sweepFresh(e, two, 2), 4);
  const auto a = rows(one), b = rows(two);
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), 4u);
  for (auto [k, j] : a) {
    auto o = b.at(k);
    for (auto* r : {&j, &o}) {
      r->erase("wall_time_s");  // the only fields that may differ: the clocks
      r->erase("real_time_factor");
      r->erase("cpu_time_s");
    }
    EXPECT_EQ(j, o) << "run " << k;
    // The claim holds only where no route was cut by the clock: none was, and routes were planned.
    EXPECT_EQ(j["scheme_counters"]["routes_cut_by_clock"], 0) << "run " << k;
    EXPECT_GT(j["scheme_counters"]["routes_planned"].get<long long>(), 0) << "run " << k;
  }
}

TEST(Sweep, EverySchemeInOpenSpaceAndInAMapDoesNotDependOnThreads) {
  // tests/tsan/sweep.yaml: the sweep ThreadSanitizer watches (scripts/ci-sanitizers.sh runs the
  // Sweep tests under TSan): vmcs, centralized and centralized-ompl, open space and the forest,
  // 2 seeds. Every field but the clocks is the same at 1 and 2 threads.
  const auto e = experiments::loadExperiment(std::string(VMCS_SOURCE_DIR) + "/tests/tsan/sweep.yaml");
  const fs::path one = dir() / "tsan1.jsonl", two = dir() / "tsan2.jsonl";
  ASSERT_EQ(sweepFresh(e, one, 1), 12);
  ASSERT_EQ(sweepFresh(e, two, 2), 12);
  auto a = rows(one), b = rows(two);
  ASSERT_EQ(a.size(), 12u);
  ASSERT_EQ(b.size(), 12u);
  for (auto* m : {&a, &b})
    for (auto& [k, r] : *m)
      for (const char* clock : {"wall_time_s", "cpu_time_s", "real_time_factor"}) r.erase(clock);
  for (const auto& [k, j] : a) EXPECT_EQ(j, b.at(k)) << "run " << k;
}

TEST(Sweep, ResumeSkipsFinishedRunsAndDropsACutLine) {
  const auto e = experiments::loadExperiment(experiment().string());
  const fs::path p = dir() / "resume.jsonl";
  fs::remove(p);
  experiments::SweepOptions half;
  half.shardIndex = 0;
  half.shardCount = 2;
  EXPECT_EQ(experiments::runSweep(e, p.string(), half).ran, 8);
  std::ofstream(p, std::ios::app) << "{\"run\": 1, \"experim";  // interrupted mid-line
  experiments::SweepOptions rest;
  rest.resume = true;
  EXPECT_EQ(experiments::runSweep(e, p.string(), rest).ran, 8);
  EXPECT_EQ(rows(p).size(), 16u);
  experiments::SweepOptions again;
  again.resume = true;
  EXPECT_EQ(experiments::runSweep(e, p.string(), again).ran, 0);
  experiments::SweepOptions fresh;  // not resuming into a non-empty file: refused
  EXPECT_THROW(experiments::runSweep(e, p.string(), fresh), mapping::InputError);
}

TEST(Sweep, BadExperimentsNameTheField) {
  auto err = [](const std::string& text) {
    const fs::path p = dir() / "bad.yaml";
    std::ofstream(p) << text;
    try {
      (void)experiments::loadExperiment(p.string());
    } catch (const mapping::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("seeds: 0\n").find("seeds"), std::string::npos);
  EXPECT_NE(err("colour: red\n").find("colour: unknown key"), std::string::npos);
  EXPECT_NE(err("schemes: [telepathy]\n").find("schemes"), std::string::npos);
  EXPECT_NE(err("parameters:\n  network.range_m: [30, -1]\n").find("network.range_m"), std::string::npos);
  EXPECT_NE(err("parameters:\n  uvs.colour: [1]\n").find("uvs.colour: unknown key"), std::string::npos);
  // Issue 17: an empty parameter key crashed (segfault); duplicate keys and bad shapes name the field.
  EXPECT_NE(err("parameters:\n  \"\": [1]\n").find("parameters: expected scenario keys as names"), std::string::npos);
  EXPECT_NE(err("seeds: 2\nseeds: 3\n").find("seeds: expected one value, got the key twice"), std::string::npos);
  EXPECT_NE(err("seeds: [2]\n").find("seeds: expected an integer in [1, 1000000], got a list"), std::string::npos);
  EXPECT_NE(err("seed: -4\n").find("seed: expected an integer in [0, 9223372036854775807], got '-4'"),
            std::string::npos);
  EXPECT_NE(err("schemes: [[vmcs]]\n").find("schemes: expected scheme names, got a list"), std::string::npos);
  // Issue 17: 10^6 seeds x 200 combinations listed its runs for minutes; now refused at once.
  EXPECT_NE(err("seeds: 1000000\nparameters:\n  uvs.count: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n"
                "  network.range_m: [10, 20, 30, 40, 50, 60, 70, 80, 90, 100]\n  mission.targets: [1, 2]\n")
                .find("seeds: expected at most 1000000 runs (seeds x schemes x parameter combinations), got 2e+08"),
            std::string::npos);
  EXPECT_EQ(err("seeds: 1000\nparameters:\n  uvs.count: [1, 2]\n"), "");
  // A FIFO as experiment file is refused, not waited on.
  const fs::path fifo = dir() / "exp.fifo";
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    (void)experiments::loadExperiment(fifo.string());
    ADD_FAILURE() << "a FIFO was read as an experiment";
  } catch (const mapping::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a FIFO, not a regular file"), std::string::npos) << e.what();
  }
  fs::remove(fifo);
}

TEST(ResultsDb, OmplBenchmarkLayout) {
  const auto e = experiments::loadExperiment(experiment().string());
  const fs::path out = dir() / "db.jsonl", db = dir() / "r.db";
  fs::remove(db);
  ASSERT_EQ(sweepFresh(e, out, 2), 16);
  experiments::writeResultsDb(experiments::readResultRows({out.string()}), db.string());
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.string().c_str(), &h), SQLITE_OK);
  auto scalar = [&](const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(h, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql;
    double v = -1;
    if (sqlite3_step(st) == SQLITE_ROW) v = sqlite3_column_double(st, 0);
    sqlite3_finalize(st);
    return v;
  };
  EXPECT_EQ(scalar("SELECT count(*) FROM experiments"), 4);     // 2 ranges x 2 target counts
  EXPECT_EQ(scalar("SELECT count(*) FROM plannerConfigs"), 2);  // the schemes
  EXPECT_EQ(scalar("SELECT count(*) FROM runs"), 16);
  EXPECT_EQ(scalar("SELECT runcount FROM experiments LIMIT 1"), 2);
  EXPECT_EQ(scalar("SELECT count(*) FROM experiments WHERE network_range_m = 30"), 2);
  EXPECT_EQ(scalar("SELECT count(*) FROM enums WHERE name = 'status'"), 4);  // completed timeout duration failed
  EXPECT_GE(
      scalar("SELECT count(*) FROM runs WHERE time IS NOT NULL AND solved IS NOT NULL AND simplification_time = 0"),
      16);
  EXPECT_EQ(scalar("SELECT count(*) FROM bestPlannerConfigs"), 2);
  EXPECT_EQ(scalar("SELECT count(*) FROM bestPlannerConfigsPerExperiment"), 8);
  // Progress: each run's samples (20 over its timeout, and the start).
  EXPECT_GE(scalar("SELECT count(*) FROM progress"), 16 * 20);
  EXPECT_EQ(scalar("SELECT count(DISTINCT runid) FROM progress WHERE remaining_load IS NOT NULL AND "
                   "delivered_load IS NOT NULL AND connected_fraction IS NOT NULL"),
            16);
  // Both clocks of every run: CPU time of the loop's thread, never above its wall time.
  EXPECT_EQ(scalar("SELECT count(*) FROM runs WHERE cpu_time > 0 AND cpu_time <= wall_time + 0.002"), 16);
  // Every run row references its experiment and planner.
  EXPECT_EQ(scalar("SELECT count(*) FROM runs INNER JOIN experiments ON runs.experimentid = experiments.id "
                   "INNER JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id"),
            16);
  sqlite3_close(h);
}

namespace {
/// Every row of @p sql on the database @p db, each column as text ("NULL" for none).
std::vector<std::vector<std::string>> rowsOf(const fs::path& db, const std::string& sql) {
  sqlite3* h = nullptr;
  std::vector<std::vector<std::string>> out;
  EXPECT_EQ(sqlite3_open(db.string().c_str(), &h), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(h, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql << ": " << sqlite3_errmsg(h);
  while (st != nullptr && sqlite3_step(st) == SQLITE_ROW) {
    std::vector<std::string> r;
    for (int c = 0; c < sqlite3_column_count(st); ++c) {
      const auto* t = sqlite3_column_text(st, c);
      r.emplace_back(t ? reinterpret_cast<const char*>(t) : "NULL");
    }
    out.push_back(r);
  }
  sqlite3_finalize(st);
  sqlite3_close(h);
  return out;
}
/// A parameter study: W_max (network.range_m) x scheme x the OMPL planner of
/// centralized-ompl (routes.planner) x 2 seeds, in open space; its database, made once.
const fs::path& arenaDb() {
  static const fs::path db = [] {
    const fs::path p = dir() / "arena.yaml", out = dir() / "arena.jsonl", file = dir() / "arena.db";
    std::ofstream(p) << "name: arena\nseed: 8\nseeds: 2\nprogress_samples: 5\nscenario:\n  time:\n    timeout_s: 6\n"
                        "  uvs:\n    count: 4\n  mission:\n    targets: 2\n  routes:\n    time_budget_s: 0.01\n"
                        "schemes: [vmcs, centralized-ompl]\n"
                        "parameters:\n  network.range_m: [20, 30]\n  routes.planner: [RRTConnect, RRTstar]\n";
    const auto e = experiments::loadExperiment(p.string());
    EXPECT_EQ(sweepFresh(e, out, 2), 16);
    fs::remove(file);
    EXPECT_EQ(experiments::writeResultsDb(experiments::readResultRows({out.string()}), file.string()), 16U);
    return file;
  }();
  return db;
}
}  // namespace

TEST(ResultsDb, ASweepIsOneProblemWithItsParametersSelectableAndItsPlannersSideBySide) {
  const fs::path& db = arenaDb();
  // Planner Arena's own queries (ompl/scripts/plannerarena/app.R), with its quoting.
  const auto q = [&](const std::string& sql) { return rowsOf(db, sql); };
  using Rows = std::vector<std::vector<std::string>>;
  EXPECT_EQ(q("SELECT DISTINCT name FROM experiments"), (Rows{{"arena"}}));
  // problemParams(): the columns after OMPL's twelve; routes.planner is a planner setting.
  const auto info = q("PRAGMA table_info(experiments)");
  ASSERT_EQ(info.size(), 13U);
  EXPECT_EQ(info[12][1], "network_range_m");
  EXPECT_EQ(info[12][2], "INTEGER");  // whole numbers; REAL when any value is not, TEXT for text
  EXPECT_EQ(q("SELECT DISTINCT network_range_m FROM experiments WHERE name=\"arena\" ORDER BY network_range_m"),
            (Rows{{"20"}, {"30"}}));
  EXPECT_EQ(q("SELECT DISTINCT version FROM experiments WHERE name=\"arena\""), (Rows{{"vmcs 0.1.0"}}));
  // plannerSelectWidget(): the schemes and the OMPL planners side by side.
  EXPECT_EQ(
      q("SELECT DISTINCT plannerConfigs.name FROM plannerConfigs INNER JOIN runs ON plannerConfigs.id = "
        "runs.plannerid INNER JOIN experiments ON experiments.id = runs.experimentid WHERE "
        "experiments.name=\"arena\" AND experiments.version=\"vmcs 0.1.0\" ORDER BY plannerConfigs.name;"),
      (Rows{
          {"centralized-ompl [routes.planner=RRTConnect]"}, {"centralized-ompl [routes.planner=RRTstar]"}, {"vmcs"}}));
  // output$plannerConfigs: every configuration with its settings filled.
  for (const auto& r :
       q("SELECT DISTINCT plannerConfigs.name, plannerConfigs.settings FROM plannerConfigs INNER "
         "JOIN runs ON plannerConfigs.id = runs.plannerid INNER JOIN experiments ON experiments.id = "
         "runs.experimentid WHERE experiments.name=\"arena\" AND experiments.version=\"vmcs 0.1.0\";")) {
    EXPECT_NE(r[1], "NULL") << r[0];
    if (r[0] == "vmcs") {
      EXPECT_NE(r[1].find("vmcs."), std::string::npos) << r[1];
    }
    if (r[0].find("RRTstar") != std::string::npos) {
      EXPECT_NE(r[1].find("routes.planner = RRTstar\n"), std::string::npos) << r[1];
    }
  }
  // perfPlot with one W_max selected (sqlProblemParamSelect: experiments.P = "V").
  const auto perf =
      q("SELECT plannerConfigs.name AS planner, runs.time FROM plannerConfigs INNER JOIN runs ON plannerConfigs.id = "
        "runs.plannerid INNER JOIN experiments ON experiments.id = runs.experimentid WHERE experiments.name=\"arena\" "
        "AND experiments.version=\"vmcs 0.1.0\" AND (plannerConfigs.name = \"vmcs\" OR plannerConfigs.name = "
        "\"centralized-ompl [routes.planner=RRTstar]\") AND experiments.network_range_m = \"30\";");
  EXPECT_EQ(perf.size(), 6U);  // vmcs: 2 seeds x 2 (routes.planner, which it ignores); RRTstar: 2 seeds
  // perfAttrs(): OMPL's columns, then every scalar summary field (units dropped from names).
  std::map<std::string, std::string> runColumns;
  for (const auto& r : q("PRAGMA table_info(runs)")) runColumns[r[1]] = r[2];
  EXPECT_EQ(runColumns["time"], "REAL");
  EXPECT_EQ(runColumns["solved"], "BOOLEAN");
  EXPECT_EQ(runColumns["status"], "ENUM");
  EXPECT_EQ(runColumns["completion_time"], "REAL");
  EXPECT_EQ(runColumns["collisions"], "INTEGER");
  EXPECT_EQ(runColumns["end_reason"], "TEXT");
  std::ifstream rowsFile(dir() / "arena.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(rowsFile, line));
  const nlohmann::json firstRow = nlohmann::json::parse(line);  // held: items() of a temporary dangles
  for (const auto& [k, v] : firstRow.items()) {
    if (!v.is_primitive() || k == "run" || k == "scheme" || k.rfind("experiment", 0) == 0) continue;
    const bool stripped =
        k.size() > 2 && (k.ends_with("_s") || k.ends_with("_m")) && runColumns.count(k.substr(0, k.size() - 2)) != 0;
    EXPECT_TRUE(runColumns.count(k) != 0 || stripped) << "summary field " << k << " has no runs column";
  }
  EXPECT_EQ(q("SELECT description FROM enums WHERE name=\"status\" AND value = 0;"), (Rows{{"completed"}}));
  // The progress tab: the attributes after runid and time, and their samples per planner.
  const auto progressInfo = q("PRAGMA table_info(progress)");
  std::set<std::string> progressAttrs;
  for (std::size_t k = 2; k < progressInfo.size(); ++k) progressAttrs.insert(progressInfo[k][1]);
  EXPECT_EQ(progressAttrs,
            (std::set<std::string>{"carried_load", "connected_fraction", "delivered_load", "remaining_load"}));
  const auto progress =
      q("SELECT plannerConfigs.name AS planner, progress.time, progress.remaining_load FROM plannerConfigs INNER JOIN "
        "runs ON plannerConfigs.id = runs.plannerid INNER JOIN experiments ON experiments.id = runs.experimentid INNER "
        "JOIN progress ON progress.runid = runs.id WHERE experiments.name=\"arena\" AND experiments.version=\"vmcs "
        "0.1.0\" AND progress.remaining_load IS NOT NULL AND (plannerConfigs.name = \"vmcs\");");
  EXPECT_GE(progress.size(), 8U * 5U);  // 8 vmcs runs, 5 samples each (and the start)
  // benchmarkInfo: the experiment rows, cpuinfo filled.
  const auto about =
      q("SELECT cpuinfo, runcount, setup FROM experiments WHERE name=\"arena\" AND version=\"vmcs 0.1.0\"");
  ASSERT_EQ(about.size(), 2U);
  EXPECT_NE(about[0][0].find("logical cores"), std::string::npos) << about[0][0];
  EXPECT_EQ(about[0][1], "4");  // runs per planner configuration: vmcs's 2 seeds x 2 routes.planner values
}

TEST(ResultsDb, OmplsStatisticsScriptReadsTheSweepDatabase) {
  // ompl_benchmark_statistics.py plots a database it is given (-d DB -p PDF). Debian 12's
  // OMPL packages do not ship it: VMCS_OMPL_STATISTICS names a copy, else the usual places.
  std::vector<fs::path> candidates{"/usr/share/ompl/ompl_benchmark_statistics.py",
                                   "/usr/local/share/ompl/ompl_benchmark_statistics.py",
                                   "/usr/bin/ompl_benchmark_statistics.py"};
  if (const char* env = std::getenv("VMCS_OMPL_STATISTICS")) candidates.insert(candidates.begin(), env);
  fs::path script;
  for (const auto& c : candidates)
    if (fs::exists(c)) {
      script = c;
      break;
    }
  if (script.empty()) GTEST_SKIP() << "ompl_benchmark_statistics.py is not on this machine (set VMCS_OMPL_STATISTICS)";
  const fs::path pdf = dir() / "arena.pdf";
  fs::remove(pdf);
  const std::string cmd = "/usr/bin/python3 '" + script.string() + "' -d '" + arenaDb().string() + "' -p '" +
                          pdf.string() + "' > '" + (dir() / "stats.log").string() + "' 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_TRUE(fs::exists(pdf));
}

TEST(ResultsDb, PlannerBenchmarkDatabaseAnswersPlannerArenasQueries) {
  // Two problems (maps) x two planners, from a real ompl::tools::Benchmark.
  std::vector<nlohmann::json> experiments;
  for (const char* name : {"boxes", "urban"}) {
    const auto w = mapping::OccupancyWorld::load(std::string(VMCS_SOURCE_DIR) + "/maps/" + name + ".bt");
    baselines::BenchmarkProblem problem;
    problem.name = name;
    problem.env = w.get();
    problem.mapResolution = w->resolution();
    const mapping::Aabb b = w->bounds();
    baselines::PathPlanner checker(*w, w->resolution(), 1);
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    auto valid = [&] {
      mapping::Vec3 p;
      do p = b.min + b.size().cwiseProduct(mapping::Vec3(u(rng), u(rng), u(rng)));
      while (!checker.valid(p, 0.5));
      return p;
    };
    for (int k = 0; k < 2; ++k) {
      const mapping::Vec3 a = valid();
      problem.queries.emplace_back(a, valid());
    }
    problem.parameters["map_file TEXT"] = std::string(name) + ".bt";
    baselines::PlannerBenchmarkOptions o;
    o.planners = {"RRTConnect", "RRTstar"};
    o.timeS = 0.1;  // RRTConnect solves within it; RRTstar usually does
    experiments.push_back(baselines::toJson(baselines::runPlannerBenchmark(problem, o)));
  }
  const fs::path db = dir() / "bench.db";
  fs::remove(db);
  experiments::writeBenchmarkDb(experiments, db.string());
  const auto rows = [&](const std::string& sql) { return rowsOf(db, sql); };
  // Planner Arena's queries (ompl/scripts/plannerarena): problems, their planners side by
  // side, the attributes it can plot with their types, progress, the status names.
  const auto problems = rows("SELECT id, name, timelimit, memorylimit FROM experiments ORDER BY id");
  ASSERT_EQ(problems.size(), 2U);
  EXPECT_EQ(problems[0][1], "boxes");
  EXPECT_EQ(problems[1][1], "urban");
  EXPECT_EQ(rows("SELECT DISTINCT plannerConfigs.name FROM plannerConfigs INNER JOIN runs ON plannerConfigs.id = "
                 "runs.plannerid WHERE runs.experimentid = 1 ORDER BY plannerConfigs.name"),
            (std::vector<std::vector<std::string>>{{"geometric_RRTConnect"}, {"geometric_RRTstar"}}));
  EXPECT_EQ(rows("SELECT count(*) FROM plannerConfigs").at(0).at(0), "2");  // one per planner and settings
  EXPECT_NE(
      rows("SELECT settings FROM plannerConfigs WHERE name = 'geometric_RRTConnect'").at(0).at(0).find("range = "),
      std::string::npos);
  std::map<std::string, std::string> runColumns;
  for (const auto& r : rows("PRAGMA table_info(runs)")) runColumns[r[1]] = r[2];
  EXPECT_EQ(runColumns["time"], "REAL");
  EXPECT_EQ(runColumns["solved"], "BOOLEAN");
  EXPECT_EQ(runColumns["status"], "ENUM");
  EXPECT_EQ(runColumns["solution_clearance"], "REAL");
  EXPECT_EQ(runColumns["simplified_solution_length"], "REAL");
  EXPECT_EQ(runColumns["query"], "INTEGER");
  // OMPL's Benchmark ends each run by its time limit: how many solve within 0.1 s is the
  // machine's (one RRTstar run once did not, under ASan in a CI rehearsal), so the test asks
  // only what the database must hold: every run, and a length for every solved one.
  EXPECT_EQ(rows("SELECT count(*) FROM runs WHERE experimentid = 2").at(0).at(0), "4");
  EXPECT_EQ(rows("SELECT count(*) FROM runs WHERE experimentid = 2 AND solved = 1 AND solution_length > 0"),
            rows("SELECT count(*) FROM runs WHERE experimentid = 2 AND solved = 1"));
  EXPECT_NE(rows("SELECT count(*) FROM runs WHERE experimentid = 2 AND solved = 1").at(0).at(0), "0");
  EXPECT_EQ(rows("SELECT map_file FROM experiments WHERE name = 'urban'").at(0).at(0), "urban.bt");  // TEXT column
  EXPECT_EQ(rows("SELECT description FROM enums WHERE name = 'status' AND value = 6").at(0).at(0), "Exact solution");
  const auto progress = rows(
      "SELECT plannerConfigs.name, progress.runid, progress.time, progress.best_cost FROM plannerConfigs INNER JOIN "
      "runs ON plannerConfigs.id = runs.plannerid INNER JOIN progress ON runs.id = progress.runid WHERE "
      "runs.experimentid = 1");
  ASSERT_FALSE(progress.empty());
  for (const auto& r : progress) EXPECT_EQ(r[0], "geometric_RRTstar");
  EXPECT_EQ(rows("SELECT count(*) FROM bestPlannerConfigsPerExperiment").at(0).at(0), "4");
  // Replaced only because we wrote it; a foreign file is refused and kept.
  experiments::writeBenchmarkDb(experiments, db.string());
  const fs::path foreign = dir() / "foreign.db";
  std::ofstream(foreign) << "not ours";
  EXPECT_THROW(experiments::writeBenchmarkDb(experiments, foreign.string()), mapping::InputError);
  std::ifstream kept(foreign);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(kept)), {}), "not ours");
}

namespace {
std::string dbError(const std::vector<std::string>& parts, const fs::path& db) {
  try {
    experiments::writeResultsDb(experiments::readResultRows(parts), db.string());
  } catch (const mapping::InputError& e) {
    return e.what();
  }
  return "";
}
std::size_t countFiles(const fs::path& d) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(d)) ++n;
  return n;
}
}  // namespace

TEST(Sweep, ListValuedParametersAreArraysInRowsAndTextInTheDatabase) {
  // A point swept (mission.gateway_m) was text YAML could not read back as one scalar: the
  // sweep stopped after its first run (and, once failed runs were rows, aborted). Now the
  // row holds the point as an array, and a failing run of such a sweep is a row too.
  const fs::path p = dir() / "points.yaml";
  std::ofstream(p) << "name: points\nseed: 2\nseeds: 1\nscenario:\n  time: {timeout_s: 3}\n  uvs: {count: 3}\n"
                      "schemes: [vmcs]\nparameters:\n  mission.gateway_m: [[10, 10, 5], center]\n"
                      "  world.map: [~, "
                   << (dir() / "no-such-map.bt").string() << "]\n";
  const auto e = experiments::loadExperiment(p.string());
  const fs::path out = dir() / "points.jsonl";
  fs::remove(out);
  experiments::SweepOptions o;
  const experiments::SweepReport r = experiments::runSweep(e, out.string(), o);
  EXPECT_EQ(r.ran, 4);
  EXPECT_EQ(r.failed, 2);  // the two runs on the missing map
  auto rs = rows(out);
  ASSERT_EQ(rs.size(), 4U);
  EXPECT_EQ(rs[0]["params"]["mission.gateway_m"], nlohmann::json::parse("[10, 10, 5]"));
  EXPECT_EQ(rs[1]["params"]["mission.gateway_m"], "center");
  EXPECT_EQ(rs[2]["params"]["mission.gateway_m"], nlohmann::json::parse("[10, 10, 5]"));
  EXPECT_TRUE(rs[2]["failed"].get<bool>());
  EXPECT_TRUE(
      rs[2]["scheme_settings"].contains("vmcs.collision_range_m"));  // failed runs keep their planner configuration
  const fs::path db = dir() / "points.db";
  fs::remove(db);
  EXPECT_EQ(experiments::writeResultsDb(experiments::readResultRows({out.string()}), db.string()), 4U);
  EXPECT_EQ(rowsOf(db, "SELECT type FROM pragma_table_info('experiments') WHERE name = 'mission_gateway_m'"),
            (std::vector<std::vector<std::string>>{{"TEXT"}}));
  EXPECT_EQ(scalarOf(db, "SELECT count(*) FROM experiments WHERE mission_gateway_m = '[10,10,5]'"), 2);
  EXPECT_EQ(scalarOf(db, "SELECT count(*) FROM plannerConfigs"), 1);  // finished and failed runs: one vmcs
}

TEST(Sweep, AFailedRunIsRecordedAndTheOthersFinishThenResumeRunsItAgain) {
  // Two maps; the second is gone when the sweep runs (loaded per run, so the experiment
  // loads): its runs fail, the others finish, and each failed row says why.
  const fs::path there = dir() / "there.bt", gone = dir() / "gone.bt";
  fs::copy_file(fs::path(VMCS_SOURCE_DIR) / "maps" / "boxes.bt", there, fs::copy_options::overwrite_existing);
  fs::copy_file(there, gone, fs::copy_options::overwrite_existing);
  const fs::path p = dir() / "failing.yaml";
  std::ofstream(p) << "name: failing\nseed: 3\nseeds: 2\nscenario:\n  time: {timeout_s: 3}\n  uvs: {count: 3}\n"
                      "schemes: [vmcs]\nparameters:\n  world.map: ["
                   << there.string() << ", " << gone.string() << "]\n";
  const auto e = experiments::loadExperiment(p.string());
  fs::remove(gone);
  const fs::path out = dir() / "failing.jsonl";
  fs::remove(out);
  experiments::SweepOptions o;
  o.threads = 2;
  const experiments::SweepReport first = experiments::runSweep(e, out.string(), o);
  EXPECT_EQ(first.ran, 4);
  EXPECT_EQ(first.failed, 2);
  EXPECT_EQ(first.failedRuns, (std::vector<long long>{2, 3}));
  EXPECT_NE(first.firstError.find(gone.string() + ": cannot open"), std::string::npos) << first.firstError;
  auto r = rows(out);
  ASSERT_EQ(r.size(), 4U);
  for (long long k : {0LL, 1LL}) EXPECT_FALSE(r[k].value("failed", false)) << k;
  for (long long k : {2LL, 3LL}) {
    EXPECT_TRUE(r[k]["failed"].get<bool>());
    EXPECT_EQ(r[k]["end_reason"], "failed");
    EXPECT_EQ(r[k]["params"]["world.map"], gone.string());
    EXPECT_EQ(r[k]["seed"], experiments::enumerateRuns(e)[static_cast<std::size_t>(k)].seed);
    EXPECT_NE(r[k]["error"].get<std::string>().find("cannot open"), std::string::npos);
  }
  // Failed rows reach the database as status "failed", with no metrics.
  const fs::path db = dir() / "failing.db";
  fs::remove(db);
  experiments::writeResultsDb(experiments::readResultRows({out.string()}), db.string());
  // A text parameter (a map path) is a TEXT column, its values the paths.
  EXPECT_EQ(rowsOf(db, "SELECT type FROM pragma_table_info('experiments') WHERE name = 'world_map'"),
            (std::vector<std::vector<std::string>>{{"TEXT"}}));
  EXPECT_EQ(scalarOf(db, "SELECT count(*) FROM experiments WHERE world_map = '" + gone.string() + "'"), 1);
  EXPECT_EQ(scalarOf(db,
                     "SELECT COUNT(*) FROM runs r JOIN enums e ON e.name = 'status' AND e.value = r.status "
                     "WHERE e.description = 'failed' AND r.delivered_load IS NULL"),
            2);
  // The map is back: --resume runs the two failed runs again, and skips the finished ones.
  fs::copy_file(there, gone, fs::copy_options::overwrite_existing);
  o.resume = true;
  const experiments::SweepReport again = experiments::runSweep(e, out.string(), o);
  EXPECT_EQ(again.ran, 2);
  EXPECT_EQ(again.failed, 0);
  // The file holds both rows of each retried run; readers take the finished one, once.
  const auto read = experiments::readResultRows({out.string()});
  ASSERT_EQ(read.size(), 4U);
  for (const auto& row : read) EXPECT_FALSE(row.value("failed", false)) << row.dump();
  // A failed row never replaces a finished one, whichever file comes first.
  const fs::path stale = dir() / "failing-stale.jsonl";
  {
    std::ofstream f(stale);
    f << experiments::failedRunRow(e, experiments::enumerateRuns(e)[0], "stale").dump() << "\n";
  }
  for (const auto& files : {std::vector<std::string>{out.string(), stale.string()},
                            std::vector<std::string>{stale.string(), out.string()}}) {
    const auto merged = experiments::readResultRows(files);
    ASSERT_EQ(merged.size(), 4U);
    for (const auto& row : merged) EXPECT_FALSE(row.value("failed", false)) << row.dump();
  }
}

// Issue 17: `vmcs db` imported a file given twice as twice the runs, left FILE.db.partial
// on failure, overwrote any file, and made SQL columns of unchecked parameter names.
TEST(ResultsDb, EachRunIsImportedOnceAndChangedResultsAreRefused) {
  const auto e = experiments::loadExperiment(experiment().string());
  const fs::path out = dir() / "once.jsonl", copy = dir() / "once-copy.jsonl", db = dir() / "once.db";
  fs::remove(db);
  ASSERT_EQ(sweepFresh(e, out, 2), 16);
  EXPECT_NE(dbError({out.string(), out.string()}, db).find("given twice"), std::string::npos);
  EXPECT_NE(dbError({out.string(), (dir() / "." / "once.jsonl").string()}, db).find("given twice"), std::string::npos);
  // The same rows in a second file (a shard merged twice): each run counted once.
  fs::copy_file(out, copy, fs::copy_options::overwrite_existing);
  EXPECT_EQ(experiments::readResultRows({out.string(), copy.string()}).size(), 16U);
  // A row that differs from its run's first row (not only in timing) is refused with both places.
  {
    std::ifstream in(out);
    std::string first;
    std::getline(in, first);
    auto j = nlohmann::json::parse(first);
    j["delivered_load"] = j["delivered_load"].get<double>() + 1.0;
    j["wall_time_s"] = 99.0;
    std::ofstream(copy) << j.dump() << "\n";
  }
  const std::string differs = dbError({out.string(), copy.string()}, db);
  EXPECT_NE(differs.find("differs from the same run at " + out.string() + ": line 1"), std::string::npos) << differs;
  // A row of another version of the experiment.
  {
    std::ifstream in(out);
    std::string first;
    std::getline(in, first);
    auto j = nlohmann::json::parse(first);
    j["experiment_fingerprint"] = "0000";
    j["run"] = 999;
    std::ofstream(copy) << j.dump() << "\n";
  }
  EXPECT_NE(dbError({out.string(), copy.string()}, db).find("expected results of one version of each experiment"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(db));
}

TEST(ResultsDb, WritingIsAllOrNothingAndAppendsOnlyToItsOwnFiles) {
  const auto e = experiments::loadExperiment(experiment().string());
  const fs::path folder = dir() / "dbout";
  fs::remove_all(folder);
  fs::create_directories(folder);
  const fs::path out = dir() / "aon.jsonl", db = folder / "r.db";
  ASSERT_EQ(sweepFresh(e, out, 2), 16);
  const auto rows = experiments::readResultRows({out.string()});
  EXPECT_EQ(experiments::writeResultsDb(rows, db.string()), 16U);
  // An existing file is refused without --append, and left as it was.
  const std::string exists = dbError({out.string()}, db);
  EXPECT_NE(exists.find(db.string() + ": exists; pass --append"), std::string::npos) << exists;
  EXPECT_EQ(scalarOf(db, "SELECT count(*) FROM runs"), 16);
  // Appending the same runs again (the same JSONL twice) stores each once.
  EXPECT_EQ(experiments::writeResultsDb(rows, db.string(), experiments::DbWrite::Append), 16U);
  EXPECT_EQ(scalarOf(db, "SELECT count(*) FROM runs"), 16);
  EXPECT_EQ(scalarOf(db, "SELECT count(*) FROM vmcs_rows"), 16);
  // Half the runs, then the other half: all of them, once.
  const fs::path halves = folder / "halves.db";
  const std::vector<nlohmann::json> first(rows.begin(), rows.begin() + 8), second(rows.begin() + 4, rows.end());
  EXPECT_EQ(experiments::writeResultsDb(first, halves.string(), experiments::DbWrite::Append), 8U);  // a new file
  EXPECT_EQ(experiments::writeResultsDb(second, halves.string(), experiments::DbWrite::Append), 16U);
  EXPECT_EQ(scalarOf(halves, "SELECT count(*) FROM runs"), 16);
  EXPECT_EQ(scalarOf(halves, "SELECT count(DISTINCT experimentid) FROM runs"), 4);
  // A stored run that a new row contradicts is refused, naming it; the file is kept.
  auto changed = rows;
  changed[3]["delivered_load"] = changed[3]["delivered_load"].get<double>() + 1.0;
  try {
    (void)experiments::writeResultsDb(changed, halves.string(), experiments::DbWrite::Append);
    ADD_FAILURE() << "a contradicting run was appended";
  } catch (const mapping::InputError& ex) {
    EXPECT_NE(std::string(ex.what()).find("differs from the one stored"), std::string::npos) << ex.what();
  }
  EXPECT_EQ(scalarOf(halves, "SELECT count(*) FROM runs"), 16);
  fs::remove(halves);
  EXPECT_EQ(countFiles(folder), 1U);
  // A file the tool did not write is refused, untouched, with or without --append.
  const fs::path mine = folder / "notes.db";
  std::ofstream(mine) << "my notes";
  const std::string foreign = dbError({out.string()}, mine);
  EXPECT_NE(foreign.find("exists; pass --append"), std::string::npos) << foreign;
  try {
    (void)experiments::writeResultsDb(rows, mine.string(), experiments::DbWrite::Append);
    ADD_FAILURE() << "appended to a foreign file";
  } catch (const mapping::InputError& ex) {
    EXPECT_NE(std::string(ex.what()).find("exists and is not a database vmcs wrote"), std::string::npos) << ex.what();
  }
  std::ifstream in(mine);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "my notes");
  // A parameter key that is not a scenario key is refused before anything is written.
  auto bad = rows;
  bad.front()["params"]["x\"); DROP TABLE runs; --"] = 1;
  const std::string sql = [&] {
    try {
      experiments::writeResultsDb(bad, (folder / "bad.db").string());
    } catch (const mapping::InputError& ex) {
      return std::string(ex.what());
    }
    return std::string();
  }();
  EXPECT_NE(sql.find("expected a scenario key"), std::string::npos) << sql;
  auto clash = rows;
  clash.front()["params"]["network_range_m"] = 1;  // becomes the same column as network.range_m
  EXPECT_THROW(experiments::writeResultsDb(clash, (folder / "clash.db").string()), mapping::InputError);
  // Row fields that would repeat a runs column (SQLite ignores case) are refused, not an SQL error.
  for (const char* field : {"time", "Solved", "experimentid", "Collisions"}) {
    auto odd = rows;
    odd.front()[field] = 1;
    EXPECT_THROW(experiments::writeResultsDb(odd, (folder / "odd.db").string()), mapping::InputError) << field;
  }
  auto nullTimes = rows;
  nullTimes.front()["wall_time_s"] = nullptr;
  nullTimes.front()["sim_time_s"] = nullptr;
  EXPECT_EQ(experiments::writeResultsDb(nullTimes, (folder / "nulls.db").string()), 16U);
  fs::remove(folder / "nulls.db");
  EXPECT_EQ(countFiles(folder), 2U);  // r.db and notes.db, nothing else
  fs::remove_all(folder);
}

// A scheme written outside the library (here: in the test) is one options struct, one
// controller and one registry row; it then runs in a sweep with its own options swept.
namespace {
struct DriftOptions {
  static constexpr const char* kSection = "drift";
  double speed = 1.0;  ///< m/s along +x
  void describe(swarm::SettingList& l) {
    l.real("speed_mps", speed, "m/s", swarm::SettingRange::nonNegative(), "every UV drifts along +x at this speed");
  }
};
class DriftController final : public swarm::Controller {
 public:
  explicit DriftController(double speed) : speed_(speed) {}
  void decide(const swarm::StepContext& /*ctx*/, std::span<swarm::Operation> ops) override {
    for (auto& op : ops) op.velocity = swarm::Vec3(speed_, 0.0, 0.0);
  }
  [[nodiscard]] std::string name() const override { return "drift"; }

 private:
  double speed_;
};
}  // namespace

TEST(Sweep, SchemeRegisteredByUserCodeRunsWithItsOwnOptions) {
  swarm::SchemeRegistry::global().addIfAbsent({"drift",
                                               "test scheme: every UV drifts along +x",
                                               {swarm::optionBlock<DriftOptions>()},
                                               [](const swarm::Scenario& s, const mapping::Environment&) {
                                                 return std::make_unique<DriftController>(
                                                     s.options<DriftOptions>().speed);
                                               }});
  const fs::path p = dir() / "drift.yaml";
  std::ofstream(p) << "name: drift\nseeds: 1\nscenario: {time: {timeout_s: 3}, uvs: {count: 3}}\n"
                      "schemes: [drift, vmcs]\nparameters:\n  drift.speed_mps: [0, 2]\n";
  const auto e = experiments::loadExperiment(p.string());
  const fs::path out = dir() / "drift.jsonl";
  ASSERT_EQ(sweepFresh(e, out, 2), 4);
  const auto r = rows(out);
  ASSERT_EQ(r.size(), 4u);
  // Runs: (speed 0: drift, vmcs), (speed 2: drift, vmcs).
  EXPECT_EQ(r.at(0)["scheme"], "drift");
  EXPECT_EQ(r.at(0)["mean_distance_flown_m"].get<double>(), 0.0);
  EXPECT_EQ(r.at(2)["scheme"], "drift");
  EXPECT_GT(r.at(2)["mean_distance_flown_m"].get<double>(), 1.0);  // about 2 m/s x 3 s, less at the wall
  EXPECT_LE(r.at(2)["mean_distance_flown_m"].get<double>(), 6.0 + 1e-9);
  // VMCS ignores the drift block: both of its runs are the same mission.
  EXPECT_EQ(r.at(1)["delivered_load"], r.at(3)["delivered_load"]);
  // The block is part of the scenario: an out-of-range value names its key.
  std::ofstream(p) << "name: drift\nschemes: [drift]\nparameters:\n  drift.speed_mps: [-1]\n";
  try {
    (void)experiments::loadExperiment(p.string());
    FAIL();
  } catch (const mapping::InputError& ex) {
    EXPECT_NE(std::string(ex.what()).find("drift.speed_mps: expected a finite number >= 0"), std::string::npos)
        << ex.what();
  }
}

// Issue 17: two sweeps on one output file both ran everything and wrote every run twice.
TEST(Sweep, ASecondWriterIsRefusedNamingTheFirst) {
  const auto e = experiments::loadExperiment(experiment().string());
  const fs::path out = dir() / "locked.jsonl";
  fs::remove(out);
  // Another sweep holds the output (here: this process through another open file). The lock is
  // the results file itself (issue 32: NAME.lock beside the path let a second --resume through
  // a symlink or a hard link run beside the first); its holder is named from /proc/locks.
  const int fd = ::open(out.c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const fs::path alias = dir() / "alias.jsonl";
  fs::remove(alias);
  fs::create_symlink(out, alias);
  for (const bool resume : {false, true}) {
    for (const fs::path& spelled : {out, alias}) {
      experiments::SweepOptions o;
      o.resume = resume;
      try {
        (void)experiments::runSweep(e, spelled.string(), o);
        FAIL() << "a second writer ran";
      } catch (const mapping::InputError& ex) {
        EXPECT_NE(std::string(ex.what()).find("in use by another vmcs sweep (pid " + std::to_string(::getpid())),
                  std::string::npos)
            << ex.what();
      }
    }
  }
  EXPECT_FALSE(fs::exists(out.string() + ".lock"));         // nothing beside it
  EXPECT_FALSE(fs::exists(out) && fs::file_size(out) > 0);  // nothing written
  ::close(fd);                                              // the first sweep ends: now it runs
  EXPECT_EQ(sweepFresh(e, out, 2), 16);
}

// Issue 17: --resume after the experiment changed kept the stale results ("0 runs done now").
TEST(Sweep, ResumeRefusesResultsOfAChangedExperiment) {
  const auto e = experiments::loadExperiment(experiment().string());
  const fs::path out = dir() / "changed.jsonl";
  ASSERT_EQ(sweepFresh(e, out, 2), 16);
  EXPECT_EQ(rows(out).at(0)["experiment_fingerprint"], e.fingerprint);
  // Same name, another timeout: a different experiment.
  std::ofstream(dir() / "exp2.yaml")
      << "name: t\nseed: 3\nseeds: 2\nscenario:\n  time:\n    timeout_s: 7\n  uvs:\n    count: 5\n"
         "schemes: [vmcs, centralized]\nparameters:\n  network.range_m: [20, 30]\n"
         "  mission.targets: [2, 3]\n";
  const auto changed = experiments::loadExperiment((dir() / "exp2.yaml").string());
  EXPECT_NE(changed.fingerprint, e.fingerprint);
  experiments::SweepOptions o;
  o.resume = true;
  try {
    (void)experiments::runSweep(changed, out.string(), o);
    FAIL() << "stale results were resumed";
  } catch (const mapping::InputError& ex) {
    EXPECT_NE(std::string(ex.what()).find("--resume does not mix them"), std::string::npos) << ex.what();
  }
  // The unchanged experiment resumes as before (nothing left to do).
  EXPECT_EQ(experiments::runSweep(e, out.string(), o).ran, 0);
}

// Found by fuzz_results: a row whose field has another type (here a numeric fingerprint)
// escaped as nlohmann's type_error (exit 1); now an input error naming the line and field.
TEST(ResultsDb, ARowFieldOfTheWrongTypeNamesTheLineAndField) {
  const fs::path rows = dir() / "typed.jsonl";
  std::ofstream(rows) << R"({"run": 1, "scheme": "vmcs", "experiment_fingerprint": 314761249404})"
                      << "\n";
  try {
    (void)experiments::readResultRows({rows.string()});
    ADD_FAILURE() << "a numeric fingerprint was accepted";
  } catch (const mapping::InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find(rows.string() + ": line 1: experiment_fingerprint: expected a string, got number"),
        std::string::npos)
        << e.what();
  }
  std::ofstream(rows) << R"({"run": 1, "scheme": "vmcs", "wall_time_s": "slow"})"
                      << "\n";
  EXPECT_THROW((void)experiments::readResultRows({rows.string()}), mapping::InputError);
}
