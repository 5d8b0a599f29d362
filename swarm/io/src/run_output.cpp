#include "vmcs/swarm/run_output.hpp"

#include "vmcs/mapping/input_file.hpp"
#include "vmcs/mapping/output_file.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <limits>

#include "vmcs/swarm/scenario_io.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string_view>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

namespace vmcs::swarm {

namespace fs = std::filesystem;

namespace {
nlohmann::json optNum(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::ostream& openOut(mapping::OutputFile& file, const fs::path& p) {
  if (!file.ok()) mapping::throwWriteFailure<OutputError>(p.string() + ": cannot write file", file.error());
  file.stream().precision(10);
  return file.stream();
}
void closeOut(mapping::OutputFile& file, const fs::path& p) {
  if (const int err = file.finish(); err != 0)
    mapping::throwWriteFailure<OutputError>(p.string() + ": write failed", err);
}
std::string hopsString(const HopSet& h) {
  std::string s;
  for (std::int32_t id : h.view()) {
    if (!s.empty()) s += ';';
    s += id == kGatewayNode ? std::string("g") : std::to_string(id);
  }
  return s;
}
}  // namespace

namespace {
/// The folder a user named, spelled one way: absolute, normalised, no trailing separator
/// ("out/", "./out", "." and "out/../out" all name the same folder).
fs::path normalisedFolder(const fs::path& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec).lexically_normal();
  if (!a.has_filename() && a.has_parent_path() && a != a.root_path()) a = a.parent_path();
  return a;
}
}  // namespace

/// Throws unless @p target is absent, empty, or a run folder of this tool (marker, and
/// nothing but files vmcs run writes). @p spelled is the path as the user gave it.
static void checkReplaceable(const fs::path& target, const std::string& spelled) {
  std::error_code ec;
  if (!fs::exists(target, ec)) return;
  if (!fs::is_directory(target, ec)) throw OutputError(spelled + ": output folder exists and is not a folder");
  if (fs::is_empty(target, ec)) return;
  // Replace only what this tool wrote: a folder with our marker holding nothing else.
  if (!fs::exists(target / kRunMarker, ec)) {
    throw OutputError(spelled + ": output folder exists and is not a vmcs run folder (no " + std::string(kRunMarker) +
                      "); refusing to replace it: choose an empty or new folder");
  }
  for (const auto& entry : fs::directory_iterator(target, ec)) {
    const std::string name = entry.path().filename().string();
    if (!isRunFolderEntry(name) || entry.is_symlink(ec) || !entry.is_regular_file(ec)) {
      throw OutputError(
          spelled + ": output folder holds '" + name +
          "', which vmcs run did not write; refusing to replace it (move it away or choose another folder)");
    }
  }
}

bool isRunFolderEntry(const std::string& name) {
  for (const char* known : kRunFolderFiles)
    if (name == known) return true;
  if (name == "sensed_station.bt") return true;
  constexpr std::string_view prefix = "sensed_uv", suffix = ".bt";
  if (name.size() > prefix.size() + suffix.size() && name.compare(0, prefix.size(), prefix) == 0 &&
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
    const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    return digits.size() <= 6 && std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
  }
  return false;
}

/// Staging folders of earlier runs into @p target whose process is gone (killed by SIGKILL,
/// or the machine stopped): ".NAME.partial-PID-N" beside it, holding our marker and nothing
/// vmcs run does not write. Removed, so no kill leaves a leftover for good.
static void removeStaleStaging(const fs::path& parent, const fs::path& target) {
  std::error_code ec;
  const std::string prefix = mapping::stagingPrefix(target);
  for (const auto& entry : fs::directory_iterator(parent, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || !entry.is_directory(ec) || entry.is_symlink(ec)) continue;
    const std::string rest = name.substr(prefix.size());
    const std::size_t dash = rest.find('-');
    if (dash == std::string::npos || dash == 0) continue;
    long long pid = 0;
    try {
      std::size_t used = 0;
      pid = std::stoll(rest.substr(0, dash), &used);
      if (used != dash) continue;
    } catch (const std::exception&) {
      continue;
    }
    if (pid <= 0 || pid > std::numeric_limits<pid_t>::max()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    if (!fs::exists(entry.path() / kRunMarker, ec)) continue;
    bool ours = true;
    for (const auto& f : fs::directory_iterator(entry.path(), ec))
      ours = ours && isRunFolderEntry(f.path().filename().string()) && f.is_regular_file(ec) && !f.is_symlink(ec);
    if (ours) fs::remove_all(entry.path(), ec);
  }
}

StagedDirectory::StagedDirectory(const fs::path& target) {
  std::error_code ec;
  if (target.empty()) throw OutputError("output folder: expected a path, got an empty string");
  const std::string spelled = target.string();
  target_ = normalisedFolder(target);
  if (target_ == target_.root_path())
    throw OutputError(spelled + ": expected an output folder, got the file-system root");
  checkReplaceable(target_, spelled);
  const fs::path parent = target_.parent_path();
  fs::create_directories(parent, ec);
  if (ec) mapping::throwWriteFailure<OutputError>(spelled + ": cannot create output folder", ec.value());
  removeStaleStaging(parent, target_);
  std::random_device rd;       // only names the temporary folder; never touches results
  std::string suffix(1, '-');  // appended piece by piece: GCC 12's false -Wrestrict (GCC bug 105329)
  suffix += std::to_string(rd() % 100000);
  staging_ = mapping::stagingPath(target_, suffix);  // ".NAME.partial-PID-N"
  fs::create_directory(staging_, ec);
  if (ec) mapping::throwWriteFailure<OutputError>(spelled + ": cannot write output folder", ec.value());
  std::ofstream marker(staging_ / kRunMarker, std::ios::binary);
  errno = 0;
  marker << "{\"written_by\": \"vmcs run\", \"format\": 1}\n";
  if (!marker.flush()) mapping::throwWriteFailure<OutputError>(spelled + ": cannot write output folder", errno);
}

StagedDirectory::~StagedDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagedDirectory::commit() {
  std::error_code ec;
  checkReplaceable(target_, target_.string());  // again: the folder may have changed during the run
  fs::path old;
  if (fs::exists(target_, ec)) {
    old = staging_.string() + ".old";
    fs::rename(target_, old, ec);
    if (ec) throw OutputError(target_.string() + ": cannot replace previous run (" + ec.message() + ")");
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, target_, ec);
    throw OutputError(target_.string() + ": cannot move output into place (" + ec.message() + ")");
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

nlohmann::json summaryJson(const RunSummary& s) {
  nlohmann::json j;
  j["scheme"] = s.scheme;
  j["seed"] = s.seed;
  j["num_uvs"] = s.numUvs;
  j["num_targets"] = s.numTargets;
  j["completed"] = s.completed;
  j["completion_time_s"] = optNum(s.completionTime);
  j["completion_rule"] = s.completionRule;
  j["targets_empty_time_s"] = optNum(s.targetsEmptyTime);
  j["all_delivered_time_s"] = optNum(s.allDeliveredTime);
  j["end_reason"] = s.endReason;
  j["total_load"] = s.totalLoad;
  j["delivered_load"] = s.deliveredLoad;
  j["carried_load"] = s.carriedLoad;
  j["remaining_load"] = s.remainingLoad;
  j["lost_load"] = s.lostLoad;
  j["failed_uvs"] = s.failedUvs;
  j["crashed_uvs"] = s.crashedUvs;
  j["broadcasts_lost"] = s.broadcastsLost;
  j["commands_lost"] = s.commandsLost;
  if (!s.schemeCounters.empty()) {
    nlohmann::json c = nlohmann::json::object();
    for (const auto& [k, v] : s.schemeCounters) c[k] = v;
    j["scheme_counters"] = c;
  }
  j["min_uv_distance_m"] = finiteOrNull(s.minUvDistance);
  j["min_uv_distance_after_spawn_m"] = optNum(s.minUvDistanceAfterSpawn);
  j["connectivity_fraction"] = s.connectivityFraction;
  j["jain_fairness"] = s.jainFairness;
  j["sim_time_s"] = s.simTime;
  j["wall_time_s"] = s.wallTime;
  j["cpu_time_s"] = s.cpuTime;
  j["real_time_factor"] = s.wallTime > 0 ? nlohmann::json(s.simTime / s.wallTime) : nlohmann::json(nullptr);
  j["steps"] = s.steps;
  j["topology_changes"] = s.topologyChanges;
  j["mean_distance_flown_m"] = s.meanDistanceFlown;
  j["mean_neighbors"] = s.meanNeighbors;
  j["collisions"] = s.collisions;
  j["collision_uv_steps"] = s.collisionUvSteps;
  j["first_collision_time_s"] = optNum(s.firstCollisionTime);
  j["min_obstacle_clearance_m"] = optNum(s.minObstacleClearance);
  j["uv_contacts"] = s.uvContacts;
  j["rays_cast"] = s.raysCast;
  j["link_checks"] = s.linkChecks;
  if (s.stationMappedVolume) {  // world.sensing_map
    j["station_mapped_volume_m3"] = *s.stationMappedVolume;
    j["sensing_scans"] = s.sensingScans;
    j["sensing_scans_pending"] = s.sensingScansPending;
  }
  j["stalled_uv_steps"] = s.stalledUvSteps;
  j["stalls"] = s.stalls;
  j["stalled_uv_s"] = s.stalledUvSeconds;
  j["full_not_unloading_uv_s"] = s.fullNotUnloadingUvSeconds;
  j["arrival_rate_ups"] = optNum(s.arrivalRate);
  j["throughput_bound_ups"] = optNum(s.throughputBound);
  j["per_uv_collected_load"] = s.perUvCollected;
  j["per_uv_delivered_load"] = s.perUvDelivered;
  nlohmann::json levels = nlohmann::json::object();
  for (const auto& [k, v] : s.meanLevels) levels[k] = v;
  j["mean_levels"] = levels;
  return j;
}

void writeRunOutputs(const Simulator& sim, const fs::path& dir) {
  const RunSummary sum = sim.summary();
  {
    const fs::path p = dir / "summary.json";
    mapping::OutputFile file(p);
    std::ostream& f = openOut(file, p);
    f << summaryJson(sum).dump(2) << "\n";
    closeOut(file, p);
  }
  {
    const fs::path p = dir / "scenario.yaml";
    mapping::OutputFile file(p);
    std::ostream& f = openOut(file, p);
    f << dumpScenario(withAbsoluteFilePaths(sim.scenario()));  // reruns from any folder
    closeOut(file, p);
  }
  {
    const fs::path p = dir / "timeseries.csv";
    mapping::OutputFile file(p);
    std::ostream& f = openOut(file, p);
    f << "time_s,remaining_load,carried_load,delivered_load,spawned_load,active_targets,connected_fraction,"
         "min_uv_distance_m,mean_true_hops,mean_speed_mps,topology_changes";
    const bool mapped = sim.sensingMaps() != nullptr;
    if (mapped) f << ",mapped_volume_m3";  // world.sensing_map only
    f << '\n';
    for (const TimeSample& s : sim.timeSeries()) {
      f << s.time << ',' << s.load.remaining << ',' << s.load.carried << ',' << s.load.delivered << ','
        << s.load.spawned << ',' << s.activeTargets << ',' << s.connectedFraction << ',';
      if (std::isfinite(s.minUvDistance)) f << s.minUvDistance;
      f << ',' << s.meanTrueHops << ',' << s.meanSpeed << ',' << s.topologyChanges;
      if (mapped) f << ',' << s.mappedVolume.value_or(0.0);
      f << '\n';
    }
    closeOut(file, p);
  }
  if (const SensingMaps* m = sim.sensingMaps()) m->write(dir.string());  // the sensed maps, .bt
  {
    const fs::path p = dir / "uvs.csv";
    mapping::OutputFile file(p);
    std::ostream& f = openOut(file, p);
    f << "time_s,uv,x_m,y_m,z_m,load,collected_load,delivered_load,throughput_ups,nearest_uv_m,true_hops,"
         "believed_hops,next_hops";
    const auto channels = sim.controller().levelChannels();
    for (const auto& [name, unit] : channels) f << ',' << name << '_' << unit;
    f << '\n';
    for (const UvSample& u : sim.uvSeries()) {
      f << u.time << ',' << u.uv << ',' << u.position.x() << ',' << u.position.y() << ',' << u.position.z() << ','
        << u.load << ',' << u.collected << ',' << u.delivered << ',';
      if (u.time > 0) f << u.collected / u.time;
      f << ',';
      if (std::isfinite(u.nearestUvDistance)) f << u.nearestUvDistance;
      f << ',' << u.trueHops << ',' << u.believedHops << ',' << hopsString(u.nextHops);
      for (std::size_t c = 0; c < channels.size(); ++c) {
        f << ',';
        if (c < u.levels.size()) f << u.levels[c];
      }
      f << '\n';
    }
    closeOut(file, p);
  }
  {
    const fs::path p = dir / "targets.csv";
    mapping::OutputFile file(p);
    std::ostream& f = openOut(file, p);
    f << "target,spawn_time_s,x_m,y_m,z_m,initial_load,remaining_load,emptied_time_s\n";
    for (const TargetState& t : sim.targets()) {
      f << t.id << ',' << t.spawnTime << ',' << t.position.x() << ',' << t.position.y() << ',' << t.position.z() << ','
        << t.initialLoad << ',' << t.remaining << ',';
      if (t.emptiedTime) f << *t.emptiedTime;
      f << '\n';
    }
    closeOut(file, p);
  }
}

}  // namespace vmcs::swarm
