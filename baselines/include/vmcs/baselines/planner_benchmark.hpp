#pragma once
/// @file
/// OMPL planners compared the way OMPL users compare them: ompl::tools::Benchmark on one
/// problem (a map and a set of queries), its log written by OMPL itself, and what it
/// recorded handed back in plain types (OMPL's property names and types, as its log and
/// ompl_benchmark_statistics.py's database carry them), so that OMPL stays in this module.

#include "vmcs/baselines/path_planner.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace vmcs::baselines {

/// One problem: every planner answers every query on one map.
struct BenchmarkProblem {
  std::string name;                            ///< experiment name (e.g. the map's stem)
  const mapping::Environment* env = nullptr;   ///< the world; must outlive the run
  double mapResolution = 0.5;                  ///< m; edges are checked every resolutionFactor x this
  std::vector<std::pair<Vec3, Vec3>> queries;  ///< start, goal (m, map frame); each valid for the body
  /// Experiment parameters recorded with it, OMPL-style "name TYPE" -> value
  /// (e.g. {"map_file TEXT", "maps/forest.bt"}); the body and resolution are added.
  std::map<std::string, std::string> parameters;
};

/// How the problem is run (ompl::tools::Benchmark::Request and the planners).
struct PlannerBenchmarkOptions {
  std::vector<std::string> planners = plannerNames();  ///< names of plannerNames()
  /// Parameters by planner name, OMPL's names ("PRM" -> {"max_nearest_neighbors", "8"}).
  std::map<std::string, std::map<std::string, std::string>> params;
  double timeS = 0.5;             ///< planning time limit per run, s
  double memoryMb = 4096.0;       ///< memory limit per run, MB (OMPL's)
  int runsPerQuery = 1;           ///< runs of each planner on each query
  double bodyRadius = 0.5;        ///< m
  double resolutionFactor = 0.5;  ///< edge check step as a fraction of the map resolution
  bool simplify = true;           ///< OMPL's Benchmark simplifies each solution and records it
  std::uint64_t seed = 1;         ///< OMPL's process-wide generator is seeded from it (recorded as `seed`)
  std::string logPath;            ///< OMPL's own log of the problem (Benchmark::saveResultsToFile); empty: none
  std::function<void(const std::string&)> progress;  ///< one line per planner started; may be empty
};

/// What one planner recorded: runs and progress samples as OMPL names them ("time REAL",
/// "solved BOOLEAN", "status ENUM", "solution clearance REAL", "best cost REAL", ...).
struct BenchmarkPlannerData {
  std::string name;   ///< OMPL's, e.g. "geometric_kBITstar"
  std::string given;  ///< as PlannerBenchmarkOptions::planners names it, e.g. "BITstar" (tables, progress)
  std::map<std::string, std::string> settings;                            ///< its parameters, name -> value
  std::vector<std::map<std::string, std::string>> runs;                   ///< one per run, plus "query INTEGER"
  std::vector<std::string> progressNames;                                 ///< "time REAL", "best cost REAL", ...
  std::vector<std::vector<std::map<std::string, std::string>>> progress;  ///< per run, samples in time order
};

/// One problem's results (ompl::tools::Benchmark::CompleteExperiment in plain types).
struct BenchmarkExperiment {
  std::string name;
  double maxTime = 0.0;        ///< s
  double maxMem = 0.0;         ///< MB
  unsigned runCount = 0;       ///< runs per planner (queries x runs per query)
  double totalDuration = 0.0;  ///< s
  std::string startTime;       ///< UTC, "YYYY-MM-DD HH:MM:SS"
  std::string version;         ///< "OMPL 1.5.2"
  std::string host, cpuInfo, setupInfo;
  std::uint64_t seed = 0;                         ///< OMPL's seed
  std::map<std::string, std::string> parameters;  ///< "name TYPE" -> value
  /// The values an ENUM property takes, by property ("status" -> OMPL's PlannerStatus names).
  std::map<std::string, std::vector<std::string>> enums;
  std::vector<BenchmarkPlannerData> planners;
};

/// Runs ompl::tools::Benchmark on @p problem: each planner of @p options, queries x
/// runsPerQuery runs (run r answers query r / runsPerQuery, recorded as the run property
/// "query"), OMPL's validity checks through the environment's body checker and clearance
/// from its distance field (less the body radius). Holds the process-wide OMPL lock
/// throughout. Throws std::invalid_argument for an unknown planner or parameter, an empty
/// query set or an invalid query endpoint.
[[nodiscard]] BenchmarkExperiment runPlannerBenchmark(const BenchmarkProblem& problem,
                                                      const PlannerBenchmarkOptions& options);

/// @p e as JSON (what `vmcs bench --planning --json` writes and experiments::writeBenchmarkDb
/// reads): {name, max_time_s, max_mem_mb, run_count, total_duration_s, start_time, version,
/// host, cpuinfo, setup, seed, parameters {"name TYPE": value}, enums {name: [value names]},
/// planners [{name, settings {}, runs [{"time REAL": "0.01", ...}], progress_names [...],
/// progress [[{...}, ...] per run]}]}; values stay OMPL's strings.
[[nodiscard]] nlohmann::json toJson(const BenchmarkExperiment& e);

}  // namespace vmcs::baselines
