#pragma once
/// @file
/// Parameter sweeps: every combination of parameter values x schemes x seeds, run in
/// parallel, one JSON line per finished run, resumable and shardable.

#include "vmcs/swarm/scenario.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace vmcs::experiments {

/// An experiment file (YAML):
///   name: fig10a            # label written into every row
///   seed: 1                 # experiment seed: run r gets scenario seed f(seed, r)
///   seeds: 30               # runs per (parameter combination, scheme)
///   base: default.yaml      # optional base scenario, relative to the experiment file
///   scenario: {...}         # optional inline overrides of the base (a scenario mapping)
///   schemes: [vmcs, centralized]   # any scheme in swarm::SchemeRegistry::global()
///   parameters:             # scenario keys (dotted) -> lists of values
///     network.range_m: [20, 30, 40]
///   progress_samples: 20    # time-series samples kept per run (0: none), for databases
struct Experiment {
  std::string name;
  std::uint64_t seed = 1;
  int seeds = 1;
  /// Samples of the load and connectivity over each run kept in its row (`progress`), evenly
  /// spaced over the timeout; 0 keeps none. Observation only: results do not depend on it.
  int progressSamples = 20;
  swarm::Scenario base;  ///< the base scenario (file + inline overrides; validated per run)
  std::string origin;    ///< the experiment file, for messages
  std::string baseDir;   ///< folder of the experiment file (relative maps)
  std::vector<std::string> schemes{"vmcs"};
  std::vector<std::pair<std::string, std::vector<std::string>>> parameters;  ///< key -> values (YAML scalars)
  /// 16 hex digits over everything that decides the results (name, seeds, schemes, the
  /// resolved base scenario, parameters, kResultsVersion). Written into every row; a
  /// --resume refuses rows of the same experiment name with another fingerprint.
  std::string fingerprint;
};

/// The version of what runs compute. Bump it when a change alters results (the golden
/// outputs, tests/golden, are regenerated for it), so old results are never resumed into new.
inline constexpr const char* kResultsVersion = "vmcs-results-1";

/// One run of a sweep.
struct SweepRun {
  long long index = 0;
  std::string scheme;
  std::uint64_t seed = 0;
  std::vector<std::pair<std::string, std::string>> params;  ///< key -> value
};

/// Reads and checks an experiment file; throws mapping::InputError naming the field.
[[nodiscard]] Experiment loadExperiment(const std::string& path);
/// loadExperiment on text already read; @p path names it in messages and locates `base`
/// and relative maps (for tests and the fuzzer).
[[nodiscard]] Experiment parseExperiment(const std::string& text, const std::string& path);

/// All runs, in a fixed order (parameters in file order, then scheme, then seed).
/// Run r's scenario seed is derived from (experiment seed, r) only, so results do not
/// depend on threads, shards or resumption.
[[nodiscard]] std::vector<SweepRun> enumerateRuns(const Experiment& e);

/// The scenario of one run (base, parameters, seed, scheme); throws mapping::InputError
/// for a combination the scenario rules reject.
[[nodiscard]] swarm::Scenario scenarioFor(const Experiment& e, const SweepRun& run);

/// Runs one sweep run and returns its result row: summary.json fields (docs/outputs.md) but
/// the per-UV arrays, plus `run`, `experiment`, `experiment_seed`, `experiment_fingerprint`,
/// `params` (the swept values), `scheme_settings` (every setting of the sections the run's
/// scheme reads, as text: what its planner configuration was) and `progress` (columns
/// `time_s`, `remaining_load`, `carried_load`, `delivered_load`, `connected_fraction` over
/// Experiment::progressSamples instants). Throws mapping::InputError for a combination the
/// scenario rules reject.
[[nodiscard]] nlohmann::json executeRun(const Experiment& e, const SweepRun& run);

struct SweepOptions {
  int threads = 1;
  int shardIndex = 0, shardCount = 1;  ///< run r belongs to shard r % shardCount
  bool resume = false;                 ///< skip runs already in the output file
  std::function<void(long long done, long long total, double elapsedS)> progress;
};

/// The row of a run that failed: its identity (`run`, `scheme`, `seed`, `params`, the
/// experiment's name, seed and fingerprint), `"failed": true`, `"end_reason": "failed"`,
/// `"completed": false` and the `error` message. Readers leave it out of statistics
/// (experiments::readResultRows keeps a finished row of the same run over it).
[[nodiscard]] nlohmann::json failedRunRow(const Experiment& e, const SweepRun& run, const std::string& error);

/// What runSweep did now.
struct SweepReport {
  long long ran = 0;                  ///< runs executed now, finished or failed
  long long failed = 0;               ///< of those, runs that failed (a failedRunRow each)
  std::vector<long long> failedRuns;  ///< their indices, ascending
  std::string firstError;             ///< the message of the lowest-numbered failed run
};

/// Runs the sweep, appending one JSON line per run to @p jsonlPath as it ends. A run that
/// throws (a parameter combination the scenario rules reject, a map that cannot be read,
/// ...) is written as failedRunRow and the sweep goes on; --resume (SweepOptions::resume)
/// retries failed runs and skips finished ones. Failing to write the file ends the sweep.
/// Holds an exclusive lock (@p jsonlPath + ".lock", which names the holder) for the whole
/// sweep: a second writer is refused, naming the first.
SweepReport runSweep(const Experiment& e, const std::string& jsonlPath, const SweepOptions& o);

}  // namespace vmcs::experiments
