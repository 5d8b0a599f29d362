#include "vmcs/experiments/sweep.hpp"

#include "vmcs/mapping/file_lock.hpp"
#include "vmcs/mapping/input_file.hpp"
#include "vmcs/mapping/output_file.hpp"
#include "vmcs/swarm/limits.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/run_output.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/schemes.hpp"
#include "vmcs/swarm/settings.hpp"

#include <yaml-cpp/yaml.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

namespace vmcs::experiments {

namespace fs = std::filesystem;

namespace {
std::string scalarText(const YAML::Node& n) {
  YAML::Emitter e;
  e << n;
  return e.c_str();
}
}  // namespace

namespace {
/// FNV-1a, 64 bits, as 16 hex digits: a stable fingerprint of text (not a secure hash).
std::string fingerprintOf(const std::string& text) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  std::ostringstream os;
  os << std::hex << std::setw(16) << std::setfill('0') << h;
  return os.str();
}

/// The sweep's lock on its results file: the file itself, flocked for the sweep's life (every
/// spelling of it, a symlink or a hard link, meets the same lock; nothing is left beside it).
/// A file the lock created is removed again if the sweep ends without writing into it.
class OutputLock {
 public:
  explicit OutputLock(const std::string& jsonlPath) : lock_(take(jsonlPath)) {}
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  ~OutputLock() { lock_.releaseRemovingIfEmpty(); }

 private:
  static mapping::FileLock take(const std::string& path) {
    try {
      return mapping::FileLock::onFile(path, "a results file for the sweep's JSON lines (e.g. results.jsonl)",
                                       "another vmcs sweep");
    } catch (const mapping::InputError& e) {
      const std::string what = e.what();
      if (what.find(": in use by ") == std::string::npos) throw;
      throw mapping::InputError(what + "; wait for it to finish, or choose another output file");
    }
  }
  mapping::FileLock lock_;
};

/// A map path given in a file is relative to that file's folder (world.map, world.sensing_prior).
void resolveMap(swarm::Scenario& s, const std::pair<std::string, std::string>& before, const fs::path& dir) {
  for (auto [file, was] : {std::pair{&s.world.map, &before.first}, std::pair{&s.world.sensingPrior, &before.second}})
    if (*file != *was && !file->empty() && fs::path(*file).is_relative())
      *file = (dir / *file).lexically_normal().string();
}
std::pair<std::string, std::string> mapPaths(const swarm::Scenario& s) { return {s.world.map, s.world.sensingPrior}; }
}  // namespace

Experiment loadExperiment(const std::string& path) {
  return parseExperiment(mapping::readInputFile(path, mapping::kMaxTextInputBytes, "a readable YAML experiment file"),
                         path);
}

Experiment parseExperiment(const std::string& text, const std::string& path) {
  Experiment e;
  e.origin = path;
  e.baseDir = fs::path(path).parent_path().string();
  const YAML::Node root = swarm::loadOneYamlDocument(text, path);
  if (!root.IsMap()) throw mapping::InputError(path + ": expected one YAML document, a mapping of experiment keys");
  auto fail = [&](const std::string& f, const std::string& what) {
    throw mapping::InputError(path + ": " + f + ": expected " + what);
  };
  // Every value read through these, so a wrong shape names its field (never a bare conversion error).
  auto scalar = [&](const YAML::Node& n, const std::string& field, const std::string& what) {
    if (!n.IsScalar() || n.Scalar().empty())
      fail(field, what + ", got " + (n.IsSequence() ? "a list" : n.IsMap() ? "a mapping" : "nothing"));
    return n.Scalar();
  };
  auto integer = [&](const YAML::Node& n, const std::string& field, long long lo, long long hi) {
    const std::string what = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    long long v = 0;
    const std::string t = scalar(n, field, what);
    if (!swarm::parseDecimal(t, v) || v < lo || v > hi) fail(field, what + ", got '" + t + "'");
    return v;
  };
  const std::set<std::string> allowed{"name",     "seed",    "seeds",      "base",
                                      "scenario", "schemes", "parameters", "progress_samples"};
  std::set<std::string> seen;
  for (const auto& kv : root) {
    const std::string k = scalar(kv.first, "(top level)", "key names");
    if (!allowed.count(k))
      throw mapping::InputError(path + ": " + k +
                                ": unknown key (expected name, seed, seeds, base, scenario, schemes, parameters, "
                                "progress_samples)");
    if (!seen.insert(k).second)
      fail(k, "one value, got the key twice (again at line " + std::to_string(kv.first.Mark().line + 1) + ")");
  }
  e.name = root["name"] ? scalar(root["name"], "name", "a name") : fs::path(path).stem().string();
  if (root["seed"])
    e.seed = static_cast<std::uint64_t>(integer(root["seed"], "seed", 0, std::numeric_limits<std::int64_t>::max()));
  if (root["seeds"]) e.seeds = static_cast<int>(integer(root["seeds"], "seeds", 1, 1000000));
  if (root["progress_samples"])
    e.progressSamples = static_cast<int>(integer(root["progress_samples"], "progress_samples", 0, 1000));
  swarm::SchemeRegistry::global().addOptionBlocks(e.base);
  try {
    if (const auto b = root["base"]) {
      const fs::path bp = fs::path(e.baseDir) / scalar(b, "base", "a scenario file name");
      std::string baseText;
      try {
        baseText = mapping::readInputFile(bp.string(), mapping::kMaxTextInputBytes, "a readable YAML scenario file");
      } catch (const mapping::InputError& ex) {
        fail("base", std::string("a readable scenario file (") + ex.what() + ")");
      }
      const auto before = mapPaths(e.base);
      swarm::readScenarioOver(e.base, baseText, bp.string());
      resolveMap(e.base, before, bp.parent_path());
    }
    if (const auto sc = root["scenario"]) {
      if (!sc.IsMap()) fail("scenario", "a scenario mapping");
      const auto before = mapPaths(e.base);
      swarm::readScenarioOver(e.base, YAML::Dump(sc), path + ": scenario");
      resolveMap(e.base, before, e.baseDir);
    }
  } catch (const YAML::Exception& ex) {
    fail("base", std::string("a scenario file (") + ex.what() + ")");
  }
  if (const auto sc = root["schemes"]) {
    if (!sc.IsSequence() || sc.size() == 0) fail("schemes", "a non-empty list of scheme names");
    e.schemes.clear();
    for (const auto& n : sc) e.schemes.push_back(scalar(n, "schemes", "scheme names"));
  }
  for (const auto& name : e.schemes) {
    if (!swarm::SchemeRegistry::global().contains(name))
      fail("schemes", "names from " + swarm::SchemeRegistry::global().names() + ", got '" + name + "'");
  }
  if (const auto ps = root["parameters"]) {
    if (!ps.IsMap()) fail("parameters", "a mapping of scenario keys to lists of values");
    std::set<std::string> keys;
    for (const auto& kv : ps) {
      const std::string key = scalar(kv.first, "parameters", "scenario keys as names");
      if (!keys.insert(key).second) fail("parameters." + key, "one list of values, got the key twice");
      if (!kv.second.IsSequence() || kv.second.size() == 0) fail("parameters." + key, "a non-empty list of values");
      std::vector<std::string> values;
      for (const auto& v : kv.second) values.push_back(scalarText(v));
      e.parameters.emplace_back(key, values);
    }
  }
  {
    std::ostringstream id;
    id << kResultsVersion << '\n' << e.name << '\n' << e.seed << '\n' << e.seeds << '\n';
    for (const auto& sc : e.schemes) id << sc << ',';
    id << '\n' << swarm::dumpScenario(e.base);
    for (const auto& [key, values] : e.parameters) {
      id << key << ':';
      for (const auto& v : values) id << v << ',';
      id << '\n';
    }
    e.fingerprint = fingerprintOf(id.str());
  }
  {
    // Counted before anything is listed (64-bit, saturating): 10^6 seeds x 1000 combinations
    // must be refused at once, not after minutes of enumeration.
    std::int64_t runs = std::int64_t{e.seeds} * static_cast<std::int64_t>(e.schemes.size());
    double approx = static_cast<double>(runs);  // for the message only
    for (const auto& [key, values] : e.parameters) {
      const auto n = static_cast<std::int64_t>(values.size());
      approx *= static_cast<double>(n);
      runs = runs > swarm::limits::kMaxRunsPerExperiment / n ? swarm::limits::kMaxRunsPerExperiment + 1 : runs * n;
    }
    if (runs > swarm::limits::kMaxRunsPerExperiment)
      fail("seeds", "at most " + std::to_string(swarm::limits::kMaxRunsPerExperiment) +
                        " runs (seeds x schemes x parameter combinations), got " + mapping::formatNumber(approx) +
                        "; split the experiment or use fewer seeds");
  }
  // Every combination must make a valid scenario: check them all now, not mid-sweep.
  for (const SweepRun& r : enumerateRuns(e)) {
    if (r.index % e.seeds == 0) (void)scenarioFor(e, r);  // once per combination and scheme
  }
  return e;
}

std::vector<SweepRun> enumerateRuns(const Experiment& e) {
  std::vector<SweepRun> runs;
  std::vector<std::size_t> idx(e.parameters.size(), 0);
  long long r = 0;
  while (true) {
    std::vector<std::pair<std::string, std::string>> params;
    for (std::size_t k = 0; k < e.parameters.size(); ++k)
      params.emplace_back(e.parameters[k].first, e.parameters[k].second[idx[k]]);
    for (const auto& scheme : e.schemes) {
      for (int s = 0; s < e.seeds; ++s) {
        SweepRun run;
        run.index = r;
        run.scheme = scheme;
        run.params = params;
        swarm::Rng rng = swarm::makeStream(e.seed, swarm::streams::kSweepRuns, static_cast<std::uint64_t>(r));
        run.seed = rng() >> 11;  // 53 bits: exact in JSON numbers
        runs.push_back(run);
        ++r;
      }
    }
    std::size_t k = 0;
    for (; k < idx.size(); ++k) {
      if (++idx[k] < e.parameters[k].second.size()) break;
      idx[k] = 0;
    }
    if (k == idx.size()) break;
  }
  return runs;
}

swarm::Scenario scenarioFor(const Experiment& e, const SweepRun& run) {
  const std::string origin = e.origin + " (run " + std::to_string(run.index) + ")";
  swarm::Scenario s = e.base;
  for (const auto& [key, value] : run.params) {
    const auto before = mapPaths(s);
    swarm::setScenarioKey(s, key, value, origin + ": parameters");
    resolveMap(s, before, e.baseDir);
  }
  s.seed = run.seed;
  s.scheme = run.scheme;
  // Rows only: the few time-series samples a row keeps (progress), no per-UV series.
  s.time.sampleInterval =
      e.progressSamples > 0 ? std::max(s.time.dt, s.time.timeout / e.progressSamples) : s.time.timeout;
  s.time.uvSampleInterval = s.time.timeout;
  try {
    s.validate();
  } catch (const std::invalid_argument& ex) {
    throw mapping::InputError(origin + ": " + ex.what());
  }
  return s;
}

namespace {
/// A run's parameters as its row holds them: numbers and booleans typed, the rest text.
/// A swept value as JSON: numbers and booleans typed, lists and mappings (points, boxes, name
/// lists) as arrays and objects, the rest text.
nlohmann::json yamlToJson(const YAML::Node& n) {
  if (n.IsSequence()) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& x : n) a.push_back(yamlToJson(x));
    return a;
  }
  if (n.IsMap()) {
    nlohmann::json o = nlohmann::json::object();
    for (const auto& kv : n) o[kv.first.Scalar()] = yamlToJson(kv.second);
    return o;
  }
  if (!n.IsScalar()) return nullptr;
  const std::string& text = n.Scalar();
  try {
    nlohmann::json v = nlohmann::json::parse(text);
    if (v.is_number() || v.is_boolean()) return v;
  } catch (const std::exception&) {}
  return text;
}

/// A run's parameters as its row holds them. Never throws: a value that is not YAML is kept
/// as its text (failedRunRow calls this for a run that already failed).
nlohmann::json paramsJson(const SweepRun& run) {
  nlohmann::json p = nlohmann::json::object();
  for (const auto& [k, v] : run.params) {
    try {
      p[k] = yamlToJson(YAML::Load(v));
    } catch (const std::exception&) {
      p[k] = v;
    }
  }
  return p;
}

/// Every setting of the sections @p s's scheme reads (its registry row), as text.
nlohmann::json schemeSettings(const swarm::Scenario& s) {
  std::vector<std::string> sections;
  for (const swarm::SchemeSpec& spec : swarm::SchemeRegistry::global().all())
    if (spec.name == s.scheme)
      for (const swarm::OptionBlockSpec& b : spec.options) sections.push_back(b.section + ".");
  nlohmann::json out = nlohmann::json::object();
  swarm::Scenario copy = s;  // describe() binds to a mutable scenario; reading only
  swarm::SettingList list;
  copy.describe(list);
  for (const swarm::Setting& row : list.rows())
    for (const std::string& sec : sections)
      if (row.key.rfind(sec, 0) == 0) out[row.key] = swarm::settingText(row);
  return out;
}
}  // namespace

nlohmann::json executeRun(const Experiment& e, const SweepRun& run) {
  std::unique_ptr<swarm::Mission> mission;
  try {
    mission = std::make_unique<swarm::Mission>(scenarioFor(e, run));
  } catch (const std::invalid_argument& ex) {
    throw mapping::InputError(e.origin + " (run " + std::to_string(run.index) + "): " + ex.what());
  }
  nlohmann::json j = swarm::summaryJson(mission->run());
  j["scheme_settings"] = schemeSettings(mission->scenario());
  if (e.progressSamples > 0) {
    nlohmann::json t = nlohmann::json::array(), remaining = t, carried = t, delivered = t, connected = t;
    for (const swarm::TimeSample& x : mission->simulator().timeSeries()) {
      t.push_back(x.time);
      remaining.push_back(x.load.remaining);
      carried.push_back(x.load.carried);
      delivered.push_back(x.load.delivered);
      connected.push_back(x.connectedFraction);
    }
    j["progress"] = {{"time_s", t},
                     {"remaining_load", remaining},
                     {"carried_load", carried},
                     {"delivered_load", delivered},
                     {"connected_fraction", connected}};
  }
  j["run"] = run.index;
  j["experiment"] = e.name;
  j["experiment_seed"] = e.seed;
  j["experiment_fingerprint"] = e.fingerprint;
  j["params"] = paramsJson(run);
  j.erase("per_uv_collected_load");
  j.erase("per_uv_delivered_load");
  return j;
}

SweepReport runSweep(const Experiment& e, const std::string& jsonlPath, const SweepOptions& o) {
  const auto all = enumerateRuns(e);
  const OutputLock outputLock(jsonlPath);  // before reading: two resumes must not both run everything
  std::set<long long> done;
  if (o.resume && fs::exists(jsonlPath)) {
    std::string text =
        mapping::readInputFile(jsonlPath, mapping::kMaxResultsFileBytes, "the JSONL results of an earlier sweep");
    const std::size_t end = text.rfind('\n');
    const std::size_t keep = end == std::string::npos ? 0 : end + 1;
    if (keep != text.size()) fs::resize_file(jsonlPath, keep);  // drop a line cut by an interruption
    std::stringstream ss(text.substr(0, keep));
    for (std::string line; std::getline(ss, line);) {
      try {
        const auto j = nlohmann::json::parse(line);
        if (j.value("experiment", "") != e.name) continue;
        const std::string was = j.value("experiment_fingerprint", "none");
        if (was != e.fingerprint) {
          throw mapping::InputError(jsonlPath + ": holds runs of experiment '" + e.name +
                                    "' made from another experiment file, base scenario or vmcs version "
                                    "(fingerprint " +
                                    was + ", now " + e.fingerprint +
                                    "); --resume does not mix them: choose another output file");
        }
        if (!j.value("failed", false)) done.insert(j.at("run").get<long long>());  // failed ones run again
      } catch (const mapping::InputError&) {
        throw;
      } catch (const std::exception&) {
        throw mapping::InputError(jsonlPath + ": not a results file of this tool (a line is not JSON)");
      }
    }
  } else if (!o.resume && fs::exists(jsonlPath) && fs::file_size(jsonlPath) > 0) {
    throw mapping::InputError(jsonlPath + ": exists; pass --resume to continue it or choose another file");
  }
  std::vector<SweepRun> todo;
  for (const auto& r : all) {
    if (r.index % o.shardCount == o.shardIndex && !done.count(r.index)) todo.push_back(r);
  }
  std::ofstream out(jsonlPath, std::ios::app | std::ios::binary);
  if (!out) throw mapping::InputError(jsonlPath + ": cannot write results file");
  std::mutex m;
  std::atomic<std::size_t> next{0};
  SweepReport report;
  std::map<long long, std::string> errors;  // failed run -> message
  std::exception_ptr writeFailure;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    while (true) {
      const std::size_t k = next++;
      if (k >= todo.size()) return;
      {
        const std::lock_guard<std::mutex> lock(m);
        if (writeFailure) return;
      }
      nlohmann::json row;
      std::string error;
      bool failed = false;
      try {
        row = executeRun(e, todo[k]);
      } catch (const std::exception& ex) {
        failed = true;
        error = ex.what();
      } catch (...) {
        failed = true;
      }
      if (failed && error.empty()) error = "unknown error";
      if (failed) row = failedRunRow(e, todo[k], error);
      const std::string line = row.dump() + "\n";
      const std::lock_guard<std::mutex> lock(m);
      try {
        errno = 0;
        out << line << std::flush;  // one whole line per run, as it ends
        if (!out)
          mapping::throwWriteFailure<mapping::InputError>(jsonlPath + ": cannot write results file",
                                                          mapping::writeFailureCause(errno, jsonlPath));
      } catch (...) {
        if (!writeFailure) writeFailure = std::current_exception();
        return;
      }
      ++report.ran;
      if (failed) errors.emplace(todo[k].index, error);
      if (o.progress)
        o.progress(report.ran, static_cast<long long>(todo.size()),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  };
  std::vector<std::thread> pool;
  for (int k = 0; k < std::max(1, o.threads); ++k) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (writeFailure) std::rethrow_exception(writeFailure);
  report.failed = static_cast<long long>(errors.size());
  for (const auto& [index, message] : errors) report.failedRuns.push_back(index);
  if (!errors.empty()) report.firstError = errors.begin()->second;
  return report;
}

nlohmann::json failedRunRow(const Experiment& e, const SweepRun& run, const std::string& error) {
  nlohmann::json j{{"run", run.index},
                   {"scheme", run.scheme},
                   {"seed", run.seed},
                   {"experiment", e.name},
                   {"experiment_seed", e.seed},
                   {"experiment_fingerprint", e.fingerprint},
                   {"params", paramsJson(run)},
                   {"failed", true},
                   {"completed", false},
                   {"end_reason", "failed"},
                   {"error", error}};
  try {  // the planner configuration it belongs to, so databases count it there
    j["scheme_settings"] = schemeSettings(scenarioFor(e, run));
  } catch (const std::exception&) {}
  return j;
}

}  // namespace vmcs::experiments
