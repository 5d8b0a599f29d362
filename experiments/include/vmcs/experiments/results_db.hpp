#pragma once
/// @file
/// Sweep results in the SQLite layout of OMPL's benchmark database (as OMPL 1.5.2's
/// ompl_benchmark_statistics.py creates it: experiments, plannerConfigs, enums, runs,
/// progress, and the bestPlannerConfigs views), so tools made for OMPL benchmarks read it.

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace vmcs::experiments {

/// Writes @p rows (sweep result rows, as `vmcs sweep` writes them) to a new SQLite file
/// @p dbPath: each (experiment, parameter combination) is an experiment with one column
/// per parameter, each scheme a "planner", each run a row of `runs` with `time`
/// (completion time, or the simulated time when not completed), `solved` (completed),
/// `simplification_time` (0) and our metrics as run properties. All or nothing: the file
/// is built under a hidden name beside it and renamed; a failure leaves nothing. An existing
/// @p dbPath is replaced only if this function wrote it (PRAGMA application_id 'vmcs').
/// Parameter keys must be scenario keys ([A-Za-z0-9_.]) that stay distinct as columns.
/// Throws mapping::InputError.
void writeResultsDb(const std::vector<nlohmann::json>& rows, const std::string& dbPath);

/// Writes OMPL benchmark results (`vmcs bench --planning`: baselines::toJson of each
/// problem) to a new SQLite file @p dbPath in the layout ompl_benchmark_statistics.py makes
/// of OMPL's log: one `experiments` row per problem with its parameters as typed columns,
/// one `plannerConfigs` row per planner with its settings ("name = value" lines, as the
/// script stores them), every run property OMPL recorded as a `runs` column (spaces become
/// underscores: "solution clearance" -> solution_clearance; ENUM values as integers, their
/// names in `enums`), progress samples in `progress`, and the bestPlannerConfigs views.
/// Same all-or-nothing write and replacement rule as writeResultsDb. Throws
/// mapping::InputError.
void writeBenchmarkDb(const std::vector<nlohmann::json>& experiments, const std::string& dbPath);

/// Throws mapping::InputError unless writeResultsDb could write @p dbPath (checked before a
/// sweep, so a refused database does not cost the sweep).
void checkResultsDbTarget(const std::string& dbPath);

/// Reads JSON-lines result files (one or more shards). A run (experiment, fingerprint, run
/// index) met twice is kept once when both rows agree but for timing, and refused when they
/// differ; a failed row (experiments::failedRunRow) gives way to a later row of its run and
/// never replaces a finished one; rows of two versions of one experiment, and a file given
/// twice, are refused.
[[nodiscard]] std::vector<nlohmann::json> readResultRows(const std::vector<std::string>& jsonlPaths);

}  // namespace vmcs::experiments
