// vmcs run / vmcs scenario.
#include "commands.hpp"

#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/recording.hpp"
#include "vmcs/swarm/run_output.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/schemes.hpp"
#include "vmcs/swarm/simulator.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

namespace vmcs::app {

namespace {

using swarm::Scenario;

/// Flags that override scenario fields; shared by `run` and `scenario`.
struct ScenarioFlags {
  std::string file;
  std::optional<int> uvs, targets;
  std::optional<double> commRange, duration, interval;
  std::optional<std::string> seed;  // parsed here: CLI11 wraps "-1" and saturates 2^64 silently
  std::optional<std::string> scheme, schedule, completion;
  std::vector<std::string> mappings;
  std::optional<std::string> map, unknown;

  void add(CLI::App& app) {
    app.add_option("scenario", file,
                   "Scenario YAML file, or a shipped scenario by name (forest, urban, boxes, default, ...) "
                   "(default: the embedded default scenario; see 'vmcs scenario')")
        ->transform(shippedFile(Shipped::Scenario));
    app.add_option("-n,--uvs", uvs, "Number of UVs |N| (uvs.count)");
    app.add_option("-m,--targets", targets, "Number of targets |M| for a batch mission (mission.targets)");
    app.add_option("-w,--comm-range", commRange, "Communication range D_n = W_max in m (network.range_m)");
    app.add_option("--seed", seed, "Random seed (seed), 0 to 2^63 - 1; same seed, same outputs")
        ->check(
            [](const std::string& text) -> std::string {
              long long v = 0;
              if (swarm::parseDecimal(text, v) && v >= 0) return {};
              return "expected a decimal integer in [0, 9223372036854775807], got '" + text + "'";
            },
            "INT in [0, 2^63-1]");
    app.add_option("-d,--duration", duration, "Simulated time limit in s (time.timeout_s)");
    app.add_option("--scheme", scheme, "Control scheme (scheme): " + schemeList());
    app.add_option("--schedule", schedule, "Target schedule (mission.schedule)")
        ->check(CLI::IsMember({"batch", "continuous"}));
    app.add_option("--interval", interval, "Seconds between targets for --schedule continuous (mission.interval_s)");
    app.add_option("--completion", completion, "Completion rule (mission.completion)")
        ->check(CLI::IsMember({"delivered", "targets_empty"}));
    app.add_option("--mapping", mappings, "Extra non-movement mapping(s) besides move (vmcs.mappings)")
        ->check(CLI::IsMember({"tx_power"}));
    app.add_option("--map", map, "OctoMap world (.bt/.ot), or a shipped map by name, instead of open space (world.map)")
        ->transform(shippedFile(Shipped::Map));
    app.add_option("--unknown", unknown, "Never-observed cells count as (world.unknown)")
        ->check(CLI::IsMember({"occupied", "free"}));
  }

  static std::string schemeList() { return swarm::SchemeRegistry::global().names(); }

  /// Loads the file (or default) and applies the overrides; throws ScenarioError.
  [[nodiscard]] Scenario resolve() const {
    // Validated once the flags are applied (--map changes the world box the file's points are in).
    Scenario s = file.empty() ? swarm::parseScenario("", "default scenario") : swarm::readScenarioFile(file);
    // A flag is the user's value as a file's key is: the fit leaves it (Scenario::userSet).
    auto gave = [&s](bool given, const char* key) {
      if (given) s.userSet.insert(key);
    };
    if (map) s.world.map = *map;  // relative to the working directory
    if (unknown) s.world.unknownIsOccupied = *unknown == "occupied";
    if (uvs) s.uvs.count = *uvs;
    if (targets) s.mission.targetCount = *targets;
    if (commRange) s.network.commRange = *commRange;
    gave(map.has_value(), "world.map");
    gave(unknown.has_value(), "world.unknown");
    gave(uvs.has_value(), "uvs.count");
    gave(targets.has_value(), "mission.targets");
    gave(commRange.has_value(), "network.range_m");
    if (seed) {
      long long v = 0;
      (void)swarm::parseDecimal(*seed, v);  // checked when the flag was parsed
      s.seed = static_cast<std::uint64_t>(v);
    }
    if (duration) s.time.timeout = *duration;
    if (scheme) s.scheme = *scheme;
    if (schedule) swarm::setScenarioKey(s, "mission.schedule", *schedule, "--schedule");
    if (interval) s.mission.interval = *interval;
    if (completion) swarm::setScenarioKey(s, "mission.completion", *completion, "--completion");
    if (!mappings.empty()) s.options<swarm::VmcsOptions>().extraMappings = mappings;
    swarm::validateScenario(s, file.empty() ? "command line" : file);
    return s;
  }
};

std::string fmt(double v, int prec = 2) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(prec) << v;
  return os.str();
}

void printSummary(const swarm::RunSummary& s, const std::string& world, const std::string& out) {
  std::cout << "vmcs run: scheme " << s.scheme << ", " << s.numUvs << " UVs, " << s.numTargets << " targets, seed "
            << s.seed << ", " << world << "\n";
  if (s.completed) {
    std::cout << "  completed in " << fmt(*s.completionTime) << " s (rule: " << s.completionRule << ")";
    if (s.targetsEmptyTime) std::cout << "; all targets empty at " << fmt(*s.targetsEmptyTime) << " s";
    std::cout << "\n";
  } else {
    std::cout << "  NOT completed: " << s.endReason << " at " << fmt(s.simTime) << " s";
    if (s.targetsEmptyTime) std::cout << " (targets empty at " << fmt(*s.targetsEmptyTime) << " s)";
    std::cout << "\n";
  }
  std::cout << "  load: " << fmt(s.deliveredLoad, 1) << " delivered of " << fmt(s.totalLoad, 1) << " (carried "
            << fmt(s.carriedLoad, 1) << ", left at targets " << fmt(s.remainingLoad, 1) << ")\n";
  std::cout << "  min UV-UV distance " << fmt(s.minUvDistance) << " m";
  if (s.minUvDistanceAfterSpawn) std::cout << " (" << fmt(*s.minUvDistanceAfterSpawn) << " m after targets appeared)";
  std::cout << ", connected " << fmt(100.0 * s.connectivityFraction, 1) << "% of UV-steps, Jain fairness "
            << fmt(s.jainFairness, 3) << "\n";
  std::cout << "  contacts: " << s.uvContacts << " UV-UV";
  if (s.minObstacleClearance) {
    std::cout << ", " << s.collisions << " UV-obstacle collisions";
    if (s.firstCollisionTime) std::cout << " (first at " << fmt(*s.firstCollisionTime) << " s)";
    std::cout << ", min obstacle clearance " << fmt(*s.minObstacleClearance) << " m, " << s.raysCast << " rays cast";
  }
  std::cout << "\n";
  const double uvSteps = static_cast<double>(std::max<long long>(1, s.steps * s.numUvs));
  std::cout << "  stalled " << fmt(100.0 * static_cast<double>(s.stalledUvSteps) / uvSteps, 1)
            << "% of UV-steps, full UVs not unloading " << fmt(s.fullNotUnloadingUvSeconds, 1) << " UV-s, "
            << s.topologyChanges << " next-hop changes\n";
  if (s.throughputBound) {
    std::cout << "  arrivals " << fmt(*s.arrivalRate, 0) << " load units/s, round-trip bound of the swarm "
              << fmt(*s.throughputBound, 0) << " load units/s\n";
  }
  if (s.linkChecks > 0) std::cout << "  radio links: " << s.linkChecks << " segment walks through the map\n";
  if (s.stationMappedVolume) {
    std::cout << "  sensed map: the station knows " << fmt(*s.stationMappedVolume, 0) << " m^3, " << s.sensingScans
              << " scans mapped, " << s.sensingScansPending << " still waiting for a route (sensed_*.bt)\n";
  }
  for (const auto& [k, v] : s.meanLevels) std::cout << "  mean " << k << ": " << fmt(v) << "\n";
  std::cout << "  simulated " << fmt(s.simTime) << " s in " << fmt(s.wallTime, 3) << " s wall ("
            << fmt(s.wallTime > 0 ? s.simTime / s.wallTime : 0.0, 0) << "x real time)\n";
  std::cout << "  outputs: " << out << "/ (summary.json, timeseries.csv, uvs.csv, targets.csv, scenario.yaml)\n";
}

/// Stops a run between steps when SIGINT or SIGTERM arrived (see catchStopSignals()).
class StopOnSignal final : public swarm::StepObserver {
 public:
  void onStepped(const swarm::StepView& /*sim*/, double /*tAfter*/) override {
    if (const int sig = stopRequested(); sig != 0) throw Interrupted(sig);
  }
};

/// A continuous schedule that brings more load than the swarm can carry piles up targets
/// for any controller (docs/model.md, "Throughput bound"): say so before a long run.
void warnIfInfeasible(const swarm::Simulator& sim) {
  if (!sim.throughputBound()) return;  // a batch mission
  const Scenario& s = sim.scenario();
  const double arrivals = swarm::arrivalRate(s);
  const swarm::ThroughputBound& b = *sim.throughputBound();
  if (!(arrivals > b.swarm)) return;
  std::cerr << "vmcs run: warning: targets bring " << fmt(arrivals, 0) << " load units/s but " << s.uvs.count
            << " UVs can deliver at most about " << fmt(b.swarm, 0) << " (uvs.capacity " << fmt(s.uvs.capacity, 0)
            << " per trip of " << fmt(b.tripTime, 2) << " s to targets " << fmt(b.meanDistance, 1)
            << " m from the station on average): remaining load will grow whatever the scheme; raise uvs.capacity,"
            << " uvs.count or mission.interval_s\n";
}

}  // namespace

Command addRunCommand(CLI::App& app) {
  auto flags = std::make_shared<ScenarioFlags>();
  auto output = std::make_shared<std::string>("vmcs-out");
  auto quiet = std::make_shared<bool>(false);
  auto progress = std::make_shared<bool>(false);
  auto record = std::make_shared<bool>(false);
  auto recordRate = std::make_shared<double>(10.0);
  flags->add(app);
  app.add_flag("--record", *record,
               "Also write a recording for 'vmcs render' and 'vmcs replay' (recording.json, recording.bin, "
               "obstacles.bin; docs/recording.md)");
  app.add_option("--record-rate", *recordRate, "Recording frames per simulated second (Hz; rounded to whole steps)")
      ->capture_default_str();
  app.add_option("-o,--output", *output, "Output folder (replaced if it holds a previous run)")->capture_default_str();
  app.add_flag("-q,--quiet", *quiet, "Print nothing but errors");
  app.add_flag("--progress", *progress, "Show progress on stderr even when it is not a terminal");
  return [=]() -> int {
    return reportErrors("run", [&]() -> int {
      swarm::Mission mission(flags->resolve());
      swarm::Simulator& sim = mission.simulator();
      StopOnSignal stopOnSignal;
      catchStopSignals();
      sim.addObserver(stopOnSignal);
      const Scenario& s = mission.scenario();
      const mapping::Environment* env = &mission.environment();
      swarm::RunFolder out(*output, sim, *env, *record ? std::optional<double>(*recordRate) : std::nullopt,
                           "--record-rate");
      if (!*quiet) {
        // Decisions taken to fit defaults to the map (also at the top of scenario.yaml).
        for (const std::string& line : s.fitted) std::cerr << "vmcs run: fitted to the map: " << line << "\n";
        warnIfInfeasible(sim);
      }
      const bool showProgress = !*quiet && (*progress || ::isatty(STDERR_FILENO) == 1);
      std::function<void(const swarm::Simulator&)> report;
      if (showProgress) {
        report = [](const swarm::Simulator& sm) {
          const auto l = sm.ledger();
          std::cerr << "\r  t = " << fmt(sm.time(), 1) << " / " << fmt(sm.scenario().time.timeout, 1)
                    << " s, delivered " << fmt(l.delivered, 0) << " of " << fmt(l.spawned, 0) << "   " << std::flush;
        };
      }
      sim.run(report, 1.0);
      if (showProgress) std::cerr << "\r" << std::string(70, ' ') << "\r";
      out.commit();
      if (!*quiet) {
        printSummary(sim.summary(), env->describe(), *output);
        if (*record)
          std::cout << "  recording: " << out.frames() << " frames at " << fmt(*recordRate, 1) << " Hz ('vmcs render "
                    << *output << "', 'vmcs replay " << *output << "')\n";
      }
      return 0;
    });
  };
}

Command addScenarioCommand(CLI::App& app) {
  auto flags = std::make_shared<ScenarioFlags>();
  auto reference = std::make_shared<bool>(false);
  flags->add(app);
  app.add_flag("--reference", *reference,
               "Print the reference of every scenario key (Markdown: type, unit, default, allowed values; "
               "docs/scenario-reference.md)");
  return [=]() -> int {
    try {
      if (*reference) {
        std::cout << swarm::scenarioReference();
        return 0;
      }
      Scenario s = flags->resolve();
      // With a map: the scenario as a run would use it (fitted, world.bounds_m set).
      if (!s.world.map.empty()) (void)swarm::loadEnvironment(s);
      // Absolute paths: the output is read as a file, relative to wherever it is saved.
      std::cout << swarm::dumpScenario(swarm::withAbsoluteFilePaths(s));
      return 0;
    } catch (const std::exception& e) {
      std::cerr << "vmcs scenario: error: " << e.what() << "\n";
      return kExitBadInput;
    }
  };
}

}  // namespace vmcs::app
