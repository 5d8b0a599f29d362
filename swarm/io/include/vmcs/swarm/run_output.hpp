#pragma once
/// @file
/// Run outputs: summary.json, timeseries.csv, uvs.csv, targets.csv, scenario.yaml
/// (docs/outputs.md), written all-or-nothing into an output folder.

#include "vmcs/swarm/simulator.hpp"

#include <nlohmann/json.hpp>  // summaryJson() returns one: callers need the whole type

#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace vmcs::swarm {

/// An output folder that cannot be used. what() names the folder and the reason.
class OutputError : public mapping::InputError {
 public:
  using mapping::InputError::InputError;
};

/// The file every run folder holds, so a later run recognises a folder it may replace.
inline constexpr const char* kRunMarker = ".vmcs-run";
/// Every file `vmcs run` writes into a run folder (docs/outputs.md, docs/recording.md).
inline constexpr std::array<const char*, 11> kRunFolderFiles{
    ".vmcs-run",      "summary.json",  "timeseries.csv", "uvs.csv",    "targets.csv", "scenario.yaml",
    "recording.json", "recording.bin", "obstacles.bin",  "sensed.bin", "routes.jsonl"};
/// Whether @p name is one of kRunFolderFiles, or a sensed map a run writes (world.sensing_map:
/// sensed_station.bt, sensed_uvN.bt).
[[nodiscard]] bool isRunFolderEntry(const std::string& name);

/// Writes into a hidden staging folder beside @p target and renames it into place on
/// commit(), so a failed or interrupted run leaves no partial output. The target is
/// normalised first ("out/", "./out" and "out" are one folder). An existing target is
/// replaced only if it is empty, or holds the run marker and nothing but files vmcs run
/// writes; anything else is refused before any work, never deleted.
class StagedDirectory {
 public:
  explicit StagedDirectory(const std::filesystem::path& target);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const { return staging_; }
  [[nodiscard]] const std::filesystem::path& target() const { return target_; }
  /// Moves the staged folder to the target (replacing a previous run).
  void commit();

 private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};

/// The summary.json object.
[[nodiscard]] nlohmann::json summaryJson(const RunSummary& s);

/// Writes every output file of @p sim into folder @p dir (which must exist).
void writeRunOutputs(const Simulator& sim, const std::filesystem::path& dir);

}  // namespace vmcs::swarm
