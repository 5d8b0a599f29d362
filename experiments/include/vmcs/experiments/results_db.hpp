#pragma once
/// @file
/// Sweep results in the SQLite layout of OMPL's benchmark database (as OMPL 1.5.2's
/// ompl_benchmark_statistics.py creates it: experiments, plannerConfigs, enums, runs,
/// progress, and the bestPlannerConfigs views), so tools made for OMPL benchmarks read it.

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace vmcs::experiments {

/// How a database file may be written.
enum class DbWrite {
  New,          ///< refuse an existing file (`vmcs db`, `vmcs sweep --db`)
  Append,       ///< add to a database vmcs wrote, or create it (`--append`)
  ReplaceOurs,  ///< replace a database vmcs wrote (`vmcs bench --planning --db`)
};

/// Writes @p rows (sweep result rows, as `vmcs sweep` writes them) to the SQLite file
/// @p dbPath in OMPL's benchmark layout, for Planner Arena and ompl_benchmark_statistics.py:
/// - `experiments`: one row per (experiment, combination of the swept keys that are not
///   settings of a scheme), named by the bare experiment name, those keys as typed columns
///   after OMPL's twelve (REAL for numbers, BOOLEAN, TEXT for anything else; dots become
///   underscores), so Planner Arena shows one problem with its parameters selectable;
///   `cpuinfo` (/proc/cpuinfo's model and core count), `setup` (the combination as JSON).
/// - `plannerConfigs`: one row per (scheme, values of its swept settings) — e.g.
///   "centralized-ompl [routes.planner=RRTstar]" — with `settings` the run's
///   `scheme_settings` as "key = value" lines, so planners sit side by side.
/// - `runs`: OMPL's `time` (completion time, or the simulated time when not completed),
///   `solved`, `simplification_time` (0), `status` (ENUM of end_reason), `memory` (0), then
///   every scalar field of the rows (every summary.json metric) as a typed column, a trailing
///   `_s` or `_m` unit dropped from the name (completion_time_s -> completion_time).
/// - `progress`: each row's `progress` samples (time, remaining_load, carried_load,
///   delivered_load, connected_fraction), for Planner Arena's progress tab.
/// - `vmcs_rows`: the rows themselves (ours; OMPL's tools ignore it), so an append rebuilds.
/// A run is stored once: its identity is (experiment, params, scheme, seed); rows met again
/// must agree but for timing (else refused, naming the run), and a finished row beats a
/// failed one. @p mode New refuses an existing file; Append merges @p rows into the stored
/// ones of a database vmcs wrote (a file without `vmcs_rows` is refused: rebuild it). All or
/// nothing: the file is built under a hidden name beside it and renamed; a failure leaves
/// the old file (or nothing). Parameter keys must be scenario keys ([A-Za-z0-9_.]) that stay
/// distinct as columns. Returns the number of runs the database holds. Throws
/// mapping::InputError.
std::size_t writeResultsDb(const std::vector<nlohmann::json>& rows, const std::string& dbPath,
                           DbWrite mode = DbWrite::New);

/// Writes OMPL benchmark results (`vmcs bench --planning`: baselines::toJson of each
/// problem) to a new SQLite file @p dbPath in the layout ompl_benchmark_statistics.py makes
/// of OMPL's log: one `experiments` row per problem with its parameters as typed columns,
/// one `plannerConfigs` row per planner with its settings ("name = value" lines, as the
/// script stores them), every run property OMPL recorded as a `runs` column (spaces become
/// underscores: "solution clearance" -> solution_clearance; ENUM values as integers, their
/// names in `enums`), progress samples in `progress`, and the bestPlannerConfigs views.
/// All or nothing, like writeResultsDb; an existing file is replaced only if vmcs wrote it. Throws
/// mapping::InputError.
void writeBenchmarkDb(const std::vector<nlohmann::json>& experiments, const std::string& dbPath);

/// Throws mapping::InputError unless @p dbPath could be written in @p mode (checked before
/// a sweep or a benchmark, so a refused database does not cost the work).
void checkResultsDbTarget(const std::string& dbPath, DbWrite mode);

/// Reads JSON-lines result files (one or more shards). A run (experiment, fingerprint, run
/// index) met twice is kept once when both rows agree but for timing, and refused when they
/// differ; a failed row (experiments::failedRunRow) gives way to a later row of its run and
/// never replaces a finished one; rows of two versions of one experiment, and a file given
/// twice, are refused.
[[nodiscard]] std::vector<nlohmann::json> readResultRows(const std::vector<std::string>& jsonlPaths);

}  // namespace vmcs::experiments
