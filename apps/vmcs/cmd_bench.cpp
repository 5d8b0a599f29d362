// vmcs bench: real-time factor of the simulator + VMCS controller for growing swarms.
#include "commands.hpp"

#include "vmcs/baselines/path_planner.hpp"
#include "vmcs/baselines/planner_benchmark.hpp"
#include "vmcs/experiments/results_db.hpp"
#include "vmcs/mapping/environment.hpp"
#include "vmcs/mapping/input_file.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/mapping/output_file.hpp"
#include "vmcs/mapping/sensed_map.hpp"
#include "vmcs/service/load_test.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <vector>

namespace vmcs::app {

namespace {

/// A point of the unit cube, one draw per statement (argument order is unspecified: GCC
/// evaluates right to left, clang left to right). z, y, x is GCC's order, kept so the
/// benchmark's rays stay the same.
template <class Dist, class Gen>
mapping::Vec3 uniformPoint(Dist& u, Gen& rng) {
  const double z = u(rng);
  const double y = u(rng);
  const double x = u(rng);
  return {x, y, z};
}

/// The paper's robustness mission (Sec. V-E) at a quarter of its rate (a new target
/// every 2 s per 20 UVs) scaled to @p n UVs at the density of 50 UVs in the paper's
/// 100 x 100 x 50 m world: every length of the world grows with (n / 50)^(1/3), UVs start
/// uniformly over the whole world, targets appear n / 20 times as often and are heard
/// within D_m, so the work per UV does not grow with n. Continuous targets keep the swarm
/// busy for the whole measured time. The swarm does not keep up even at this rate (it
/// stalls between targets, docs/model.md), so live targets accumulate and the cost per
/// step grows with the simulated time: compare runs of the same --sim-time only
/// (docs/performance.md has the curve).
swarm::Scenario benchScenario(int n, std::uint64_t seed, double simTime) {
  swarm::Scenario s;
  const double scale = std::cbrt(static_cast<double>(n) / 50.0);
  s.seed = seed;
  s.uvs.count = n;
  s.world.size = swarm::Vec3(100.0, 100.0, 50.0) * scale;
  s.uvs.startRadius = 0.5 * s.world.size.norm();  // the ball covers the box: uniform in the box
  s.mission.targetBroadcastRange = s.options<swarm::VmcsOptions>().potentials.missionRange;
  s.mission.schedule = swarm::TargetSchedule::Continuous;
  s.mission.interval = 2.0 * 20.0 / n;
  s.mission.spawnTime = std::min(2.0, 0.5 * simTime);
  s.time.timeout = simTime;
  s.time.sampleInterval = simTime;  // no per-step recording cost beyond the first row
  s.time.uvSampleInterval = simTime;
  return s;
}

/// The report of `vmcs bench --service` (service::runLoadBenchmark) as a table, one row per
/// phase that ran; --json writes the whole report.
void printServiceTable(std::ostream& os, const nlohmann::json& r) {
  // @p v x @p scale with @p digits decimals.
  auto fmt = [](const nlohmann::json& v, int digits = 1, double scale = 1.0) {
    std::ostringstream o;
    o << std::fixed << std::setprecision(digits) << scale * v.get<double>();
    return o.str();
  };
  os << "vmcs bench --service: " << r.value("map", std::string()) << ", "
     << (r.value("in_process_server", false) ? "a server in this process"
                                             : "the server at " + r.value("host", std::string()))
     << ", " << r.value("cores", 0U) << " cores\n";
  if (r.contains("plan")) {
    const auto& p = r["plan"];
    os << "  plan   " << p["clients"].get<int>() << " clients x " << p["planner"].get<std::string>() << ": "
       << p["requests"].get<long long>() << " requests, " << fmt(p["throughput_per_s"]) << " per s; latency p50 "
       << fmt(p["latency_p50_ms"]) << " ms, p90 " << fmt(p["latency_p90_ms"]) << " ms, p99 " << fmt(p["latency_p99_ms"])
       << " ms, max " << fmt(p["latency_max_ms"]) << " ms; errors " << p["errors"].get<long long>() << ", unsolved "
       << p["unsolved"].get<long long>() << "\n";
  }
  if (r.contains("batch")) {
    const auto& b = r["batch"];
    os << "  batch  " << b["roadmaps"].get<int>() << " PRM roadmaps x " << b["queries_per_roadmap"].get<int>()
       << " queries: planning median first " << fmt(b["first_planning_median_ms"]) << " ms, later "
       << fmt(b["later_planning_median_ms"]) << " ms (p90 " << fmt(b["later_planning_p90_ms"]) << "), cold "
       << fmt(b["cold_planning_median_ms"]) << " ms\n";
  }
  if (r.contains("soak")) {
    const auto& k = r["soak"];
    auto rss = [&](const char* key) { return fmt(k[key], 0, 1.0 / (1024.0 * 1024.0)); };  // MB
    os << "  soak   " << fmt(k["duration_s"]) << " s, " << k["requests"].get<long long>() << " requests from "
       << k["clients"].get<int>() << " clients: unexpected statuses " << k["unexpected_status"].get<long long>()
       << " (5xx " << k["unexpected_5xx"].get<long long>() << "), transport errors "
       << k["transport_errors"].get<long long>() << ", missions " << k["missions_accepted"].get<long long>()
       << (k["missions_accounted_for"].get<bool>() ? " all accounted for" : " NOT all accounted for") << "; RSS before "
       << rss("rss_before_bytes") << " MB, peak " << rss("rss_peak_bytes") << " MB, after " << rss("rss_after_bytes")
       << " MB\n";
  }
}

}  // namespace

/// Sensing benchmark: rays/s of the grid DDA and of OctoMap's castRay on the same rays,
/// then the real-time factor of a 50-UV mission with 64 rays at 20 Hz in the map.
int benchSensing(const std::string& map, double simTime, std::uint64_t seed, int uvs, nlohmann::json& out) {
  swarm::Scenario s;
  s.world.map = map;
  s.seed = seed;
  s.uvs.count = uvs;
  s.uvs.startRadius = 15.0;
  s.mission.targetCount = 10;
  s.time.timeout = simTime;
  s.time.sampleInterval = simTime;
  s.time.uvSampleInterval = simTime;
  if (map.empty()) throw mapping::InputError("--map: expected an OctoMap file (.bt/.ot), got nothing");
  const std::shared_ptr<const mapping::OccupancyWorld> world = mapping::OccupancyWorld::load(map);
  const mapping::Environment* env = world.get();
  s.world.size = world->bounds().size();
  const double range = swarm::sensorRange(s);
  // Rays from random free points in random directions, range D_c.
  swarm::Rng rng = swarm::makeStream(seed, swarm::streams::kBenchRays);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::pair<mapping::Vec3, mapping::Vec3>> rays;
  const auto b = env->bounds();
  while (rays.size() < 200000) {
    const mapping::Vec3 o = b.min + b.size().cwiseProduct(uniformPoint(u, rng));
    if (!env->isFree(o, 0.0)) continue;
    rays.emplace_back(o, (uniformPoint(u, rng) - mapping::Vec3::Constant(0.5)).normalized());
  }
  auto timeRays = [&](auto&& cast) {
    const auto t0 = std::chrono::steady_clock::now();
    std::size_t hits = 0;
    for (const auto& [o, d] : rays) hits += cast(o, d).has_value();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return std::make_pair(static_cast<double>(rays.size()) / wall, hits);
  };
  const auto [ddaRate, ddaHits] =
      timeRays([&](const mapping::Vec3& o, const mapping::Vec3& d) { return env->castRay(o, d, range); });
  const auto [octRate, octHits] =
      timeRays([&](const mapping::Vec3& o, const mapping::Vec3& d) { return world->castRayOctomap(o, d, range); });

  swarm::Mission mission(s, world);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = mission.run();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "vmcs bench --sensing: " << env->describe() << "\n"
            << "  ray casting, " << rays.size() << " random rays of " << range << " m from free points:\n"
            << "    grid DDA          " << std::fixed << std::setprecision(0) << ddaRate << " rays/s (" << ddaHits
            << " hits)\n"
            << "    OctoMap castRay   " << octRate << " rays/s (" << octHits << " hits)\n"
            << "    speed-up          " << std::setprecision(1) << ddaRate / octRate << "x\n"
            << "  mission: " << uvs << " UVs, " << s.sensor.rayCount() << " rays (" << s.sensor.pattern << ") at "
            << std::setprecision(0) << s.sensor.rateHz << " Hz, " << std::setprecision(1) << r.simTime
            << " s simulated in " << std::setprecision(3) << wall << " s: " << std::setprecision(0) << r.simTime / wall
            << "x real time, " << static_cast<double>(r.raysCast) / wall << " rays/s in the loop, " << r.collisions
            << " collisions\n"
            << std::defaultfloat;
  // The station's planning copy (routes.map: sensed): a 10-UV mission maps the world for at
  // most 10 s, then its station map is copied into a world five times (median).
  swarm::Scenario m = s;
  m.uvs.count = 10;
  m.mission.targetCount = 5;
  m.time.timeout = std::min(simTime, 10.0);
  m.world.sensingMap = true;
  swarm::Mission mapper(m, world);
  (void)mapper.run();
  const mapping::SensedMap& station = mapper.simulator().sensingMaps()->station();
  std::vector<double> copies;
  for (int k = 0; k < 5; ++k) {
    const auto c0 = std::chrono::steady_clock::now();
    const auto copy = station.snapshot(mapping::UnknownPolicy::Free, world->bounds());
    copies.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count());
  }
  std::sort(copies.begin(), copies.end());
  const double copyMs = 1e3 * copies[copies.size() / 2];
  std::cout << std::defaultfloat << std::setprecision(6) << "  planning copy of the station's sensed map (10 UVs, "
            << m.time.timeout << " s mapped, " << std::setprecision(0) << std::fixed << station.knownVolume()
            << " m^3 known): " << std::setprecision(1) << copyMs << " ms (median of 5)\n"
            << std::defaultfloat;
  out = {{"map", map},
         {"station_map_copy_ms", copyMs},
         {"station_map_known_m3", station.knownVolume()},
         {"dda_rays_per_s", ddaRate},
         {"octomap_rays_per_s", octRate},
         {"dda_hits", ddaHits},
         {"octomap_hits", octHits},
         {"num_uvs", uvs},
         {"rays_per_scan", s.sensor.rayCount()},
         {"rate_hz", s.sensor.rateHz},
         {"sim_time_s", r.simTime},
         {"wall_time_s", wall},
         {"real_time_factor", r.simTime / wall},
         {"rays_cast", r.raysCast},
         {"collisions", r.collisions}};
  return 0;
}

/// What `vmcs bench --planning` runs (flags).
struct PlanningBench {
  std::vector<std::string> maps{"forest", "urban", "boxes"};  ///< files or shipped names
  std::vector<std::string> planners = baselines::plannerNames();
  std::vector<std::string> params;  ///< PLANNER:NAME=VALUE
  std::string queryFile;            ///< "x y z x y z" per line; empty: draw --queries
  int queries = 20;
  int runs = 1;
  double budget = 0.5;
  double memoryMb = 4096.0;
  double radius = 0.5;
  bool noSimplify = false;
  std::string logDir, db, json;
};

/// Queries of a query file: one "x y z x y z" (m; commas or spaces) per line, '#' comments.
std::vector<std::pair<mapping::Vec3, mapping::Vec3>> readQueryFile(const std::string& path) {
  std::istringstream in(mapping::readInputFile(path, 16 << 20, "a query file (x y z x y z per line)"));
  std::vector<std::pair<mapping::Vec3, mapping::Vec3>> qs;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    std::vector<double> v;
    std::string word;
    while (ls >> word) {
      char* end = nullptr;
      const double x = std::strtod(word.c_str(), &end);
      if (end == word.c_str() || *end != '\0' || !std::isfinite(x))
        throw mapping::InputError(path + ":" + std::to_string(n) + ": expected a number, got '" + word + "'");
      v.push_back(x);
    }
    if (v.empty()) continue;
    if (v.size() != 6)
      throw mapping::InputError(path + ":" + std::to_string(n) + ": expected 6 numbers (from x y z, to x y z), got " +
                                std::to_string(v.size()));
    qs.emplace_back(mapping::Vec3(v[0], v[1], v[2]), mapping::Vec3(v[3], v[4], v[5]));
  }
  if (qs.empty()) throw mapping::InputError(path + ": expected at least one query (x y z x y z per line)");
  return qs;
}

double medianOf(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

/// Planning benchmark: ompl::tools::Benchmark on each map (one problem: the map and its
/// queries), OMPL's log and the database written when asked, a table on stdout.
int benchPlanning(const PlanningBench& pb, std::uint64_t seed, nlohmann::json& out) {
  baselines::PlannerBenchmarkOptions o;
  o.planners = pb.planners;
  o.timeS = pb.budget;
  o.memoryMb = pb.memoryMb;
  o.runsPerQuery = pb.runs;
  o.bodyRadius = pb.radius;
  o.simplify = !pb.noSimplify;
  o.seed = seed;
  o.progress = [](const std::string& line) { std::cerr << "vmcs bench --planning: " << line << std::endl; };
  for (const std::string& p : pb.params) {
    const auto colon = p.find(':'), eq = p.find('=');
    if (colon == std::string::npos || eq == std::string::npos || colon == 0 || eq < colon + 2)
      throw mapping::InputError("--param: expected PLANNER:NAME=VALUE, got '" + p + "'");
    o.params[p.substr(0, colon)][p.substr(colon + 1, eq - colon - 1)] = p.substr(eq + 1);
  }
  if (!pb.logDir.empty() && !std::filesystem::is_directory(pb.logDir))
    throw mapping::InputError("--log-dir: " + pb.logDir + " is not a folder");
  if (!pb.db.empty())
    experiments::checkResultsDbTarget(pb.db, experiments::DbWrite::ReplaceOurs);  // before the work, not after
  const auto fileQueries =
      pb.queryFile.empty() ? std::vector<std::pair<mapping::Vec3, mapping::Vec3>>() : readQueryFile(pb.queryFile);
  std::cout << "vmcs bench --planning: ompl::tools::Benchmark, "
            << (fileQueries.empty() ? std::to_string(pb.queries) + " random queries per map (seeded)"
                                    : std::to_string(fileQueries.size()) + " queries from " + pb.queryFile)
            << " x " << pb.runs << " run(s), limit " << pb.budget << " s, body " << pb.radius << " m, simplification "
            << (pb.noSimplify ? "off" : "on") << "\n";
  // Before the work: how much there is, and an upper bound of its time (a run ends at the limit).
  const std::size_t perMap = fileQueries.empty() ? static_cast<std::size_t>(pb.queries) : fileQueries.size();
  const std::size_t total = pb.maps.size() * pb.planners.size() * perMap * static_cast<std::size_t>(pb.runs);
  std::cerr << "vmcs bench --planning: " << total << " runs (" << pb.maps.size() << " map(s) x " << pb.planners.size()
            << " planner(s) x " << perMap << " queries x " << pb.runs << "), at most about "
            << mapping::formatNumber(std::ceil(static_cast<double>(total) * pb.budget)) << " s" << std::endl;
  std::cout << std::left << std::setw(18) << "map" << std::setw(17) << "planner" << std::right << std::setw(10)
            << "solved" << std::setw(14) << "median ms" << std::setw(16) << "median len m" << std::setw(16)
            << "clearance m"
            << "\n";
  out = nlohmann::json::array();
  for (const std::string& given : pb.maps) {
    const std::string map = resolveShipped(given, Shipped::Map);
    const auto world = mapping::OccupancyWorld::load(map);
    baselines::BenchmarkProblem problem;
    problem.name = std::filesystem::path(map).stem().string();
    problem.env = world.get();
    problem.mapResolution = world->resolution();
    problem.parameters["map_file TEXT"] = map;
    if (!fileQueries.empty()) {
      problem.queries = fileQueries;
    } else {
      baselines::PathPlanner checker(*world, world->resolution(), seed);
      swarm::Rng rng = swarm::makeStream(seed, swarm::streams::kBenchQueries);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      const auto b = world->bounds();
      auto sample = [&] {
        for (int attempt = 0; attempt < 1000000; ++attempt) {
          mapping::Vec3 p = b.min + b.size().cwiseProduct(uniformPoint(u, rng));
          if (checker.valid(p, pb.radius)) return p;
        }
        throw mapping::InputError(map + ": no valid point for a body of --radius " + std::to_string(pb.radius) +
                                  " m in 1000000 draws; expected a smaller radius or a map with free space");
      };
      for (int k = 0; k < pb.queries; ++k) {
        const mapping::Vec3 a = sample();
        problem.queries.emplace_back(a, sample());
      }
    }
    o.logPath =
        pb.logDir.empty() ? std::string() : (std::filesystem::path(pb.logDir) / (problem.name + ".log")).string();
    const baselines::BenchmarkExperiment e = baselines::runPlannerBenchmark(problem, o);
    for (const auto& p : e.planners) {
      std::vector<double> times, lengths, clearances;
      int solved = 0;
      for (const auto& r : p.runs) {
        const auto num = [&](const char* key) {
          const auto it = r.find(key);
          return it == r.end() || it->second.empty() ? std::nan("") : std::strtod(it->second.c_str(), nullptr);
        };
        const double simp = num("simplification time REAL");
        times.push_back(num("time REAL") + (std::isnan(simp) ? 0.0 : simp));
        if (num("solved BOOLEAN") == 1.0 && num("approximate solution BOOLEAN") != 1.0) {
          ++solved;  // the path `vmcs plan` returns: the simplified one when simplifying
          const double sl = num("simplified solution length REAL"), sc = num("simplified solution clearance REAL");
          lengths.push_back(std::isnan(sl) ? num("solution length REAL") : sl);
          clearances.push_back(std::isnan(sc) ? num("solution clearance REAL") : sc);
        }
      }
      // The name --planners takes (OMPL records its own, e.g. geometric_kBITstar, in the database).
      std::cout << std::left << std::setw(18) << problem.name << std::setw(17) << p.given << std::right << std::setw(6)
                << solved << "/" << std::setw(3) << p.runs.size() << std::fixed << std::setprecision(1) << std::setw(14)
                << medianOf(times) * 1e3 << std::setw(16) << medianOf(lengths) << std::setprecision(2) << std::setw(16)
                << medianOf(clearances) << "\n"
                << std::defaultfloat;
    }
    out.push_back(baselines::toJson(e));
  }
  if (!pb.logDir.empty()) std::cout << "OMPL logs: " << pb.logDir << "/MAP.log\n";
  return 0;
}

Command addBenchCommand(CLI::App& app) {
  auto planning = std::make_shared<bool>(false);
  auto budget = std::make_shared<double>(0.5);
  auto pb = std::make_shared<PlanningBench>();
  app.add_flag(
      "--planning", *planning,
      "Compare OMPL planners with ompl::tools::Benchmark on maps and query sets instead (docs/benchmarking.md)");
  app.add_option("--budget", *budget, "--planning, --service: time budget per query, s")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 60.0));
  app.add_option("--queries", pb->queries, "--planning: random valid queries per map (seeded by --seed)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--maps", pb->maps, "--planning: maps, files or shipped names")->delimiter(',')->capture_default_str();
  app.add_option("--query-file", pb->queryFile,
                 "--planning: queries instead of random ones, 'x y z x y z' (m) per line, for every map");
  app.add_option("--planners", pb->planners, "--planning: OMPL planners to compare")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--param", pb->params, "--planning: a planner parameter, PLANNER:NAME=VALUE (OMPL's names)");
  app.add_option("--runs", pb->runs, "--planning: runs of each planner on each query")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  app.add_option("--memory-mb", pb->memoryMb, "--planning: OMPL's memory limit per run, MB")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e6));
  app.add_option("--radius", pb->radius, "--planning: UV body radius, m")
      ->capture_default_str()
      ->check(CLI::Range(baselines::kBodyRadiusRange.min, baselines::kBodyRadiusRange.max));
  app.add_flag("--no-simplify", pb->noSimplify, "--planning: record the raw planner paths");
  app.add_option("--log-dir", pb->logDir, "--planning: write OMPL's benchmark log of each map here (MAP.log)");
  app.add_option("--db", pb->db,
                 "--planning: write the results to this SQLite file in OMPL's layout (Planner Arena reads it)");
  auto sensing = std::make_shared<bool>(false);
  auto map = std::make_shared<std::string>("forest");
  app.add_flag("--sensing", *sensing, "Benchmark ray-cast sensing in a map instead (rays/s, RTF of 50 UVs)");
  app.add_option("--map", *map, "Map for --sensing and --service: a file, or a shipped map by name")
      ->capture_default_str();
  auto sizes = std::make_shared<std::vector<int>>(std::vector<int>{10, 50, 200, 1000});
  auto simTime = std::make_shared<double>(10.0);
  auto repeat = std::make_shared<int>(3);
  auto seed = std::make_shared<std::uint64_t>(1);
  auto json = std::make_shared<std::string>();
  app.add_option("--uvs", *sizes, "Swarm sizes to measure")
      ->capture_default_str()
      ->delimiter(',')
      ->check(CLI::Range(1, 100000));
  app.add_option("--sim-time", *simTime, "Simulated seconds per size")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 3600.0));
  app.add_option("--repeat", *repeat, "Runs per size (the same simulation each time); the table shows the median")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--seed", *seed, "Scenario seed")->capture_default_str();
  auto scheme = std::make_shared<std::string>("vmcs");
  app.add_option("--scheme", *scheme,
                 "Scheme to time in the swarm-size benchmark: " + swarm::SchemeRegistry::global().names())
      ->capture_default_str();
  app.add_option("--json", *json, "Also write the results as JSON to this file");
  auto svc = std::make_shared<service::LoadOptions>();
  auto serviceMode = std::make_shared<bool>(false);
  auto tokenFile = std::make_shared<std::string>();
  app.add_flag("--service", *serviceMode,
               "Load-test the planning service instead (loopback; a server in this process unless --port): "
               "plan latency and throughput from --clients, a PRM batch, an optional --soak (docs/service.md)");
  app.add_option("--clients", svc->clients, "--service: concurrent keep-alive clients")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  app.add_option("--requests", svc->requestsPerClient, "--service: plan requests per client")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app.add_option("--planner", svc->planner, "--service: planner of the plan requests")->capture_default_str();
  app.add_option("--batch", svc->batchQueries, "--service: queries of each PRM batch (0: no batch phase)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--batch-roadmaps", svc->batchRoadmaps, "--service: PRM batches, each on a new roadmap")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  app.add_option("--soak", svc->soakS, "--service: seconds of mixed good and bad requests after (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  app.add_option("--host", svc->host, "--service: server address (with --port)")->capture_default_str();
  app.add_option("--port", svc->port, "--service: port of a running 'vmcs serve' (0: start one in this process)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  app.add_option("--token-file", *tokenFile, "--service: the server's bearer token file");
  return [=]() -> int {
    if (*serviceMode) {
      return reportErrors("bench", [&]() -> int {
        service::LoadOptions o = *svc;
        o.mapFile = resolveShipped(*map, Shipped::Map);
        o.seed = *seed;
        o.budgetS = *budget;
        if (!tokenFile->empty()) o.token = readTokenFile(*tokenFile);
        o.progress = [](const std::string& line) { std::cerr << "vmcs bench --service: " << line << std::endl; };
        const nlohmann::json out = service::runLoadBenchmark(o);
        printServiceTable(std::cout, out);
        if (!json->empty()) mapping::writeWholeFile<mapping::InputError>(*json, out.dump(2) + "\n");
        return 0;
      });
    }
    if (!swarm::SchemeRegistry::global().contains(*scheme)) {
      std::cerr << "vmcs bench: error: --scheme: expected one of " << swarm::SchemeRegistry::global().names()
                << ", got '" << *scheme << "'\n";
      return kExitBadInput;
    }
    if (*planning) {
      return reportErrors("bench", [&]() -> int {
        PlanningBench b = *pb;
        b.budget = *budget;
        if (!json->empty()) {
          const std::filesystem::path folder = std::filesystem::path(*json).parent_path();
          if (!folder.empty() && !std::filesystem::is_directory(folder))
            throw mapping::InputError("--json: " + *json + ": folder " + folder.string() + " does not exist");
        }
        nlohmann::json out;
        benchPlanning(b, *seed, out);
        // first: a database that cannot be written must not lose the results
        if (!json->empty()) mapping::writeWholeFile<mapping::InputError>(*json, out.dump(2) + "\n");
        if (!b.db.empty()) {
          experiments::writeBenchmarkDb(std::vector<nlohmann::json>(out.begin(), out.end()), b.db);
          std::cout << "database: " << b.db
                    << " (OMPL's layout; Planner Arena and ompl_benchmark_statistics.py read it)\n";
        }
        return 0;
      });
    }
    if (*sensing) {
      nlohmann::json out;
      try {
        benchSensing(resolveShipped(*map, Shipped::Map), *simTime, *seed, sizes->size() == 1 ? sizes->front() : 50,
                     out);
      } catch (const std::exception& e) {
        std::cerr << "vmcs bench: error: " << e.what() << "\n";
        return kExitBadInput;
      }
      if (!json->empty())
        return reportErrors("bench", [&]() -> int {
          mapping::writeWholeFile<mapping::InputError>(*json, out.dump(2) + "\n");
          return 0;
        });
      return 0;
    }
    std::cout << "vmcs bench: " << *scheme << " in open space at constant UV density (50 UVs per 100x100x50 m), "
              << "a target every 2 s x 20/N, " << *simTime
              << " s simulated per size, 10 ms steps, one thread, median of " << *repeat
              << (*repeat == 1 ? " run\n" : " runs\n");
    std::cout << std::setw(7) << "UVs" << std::setw(12) << "steps" << std::setw(12) << "wall s" << std::setw(12)
              << "RTF" << std::setw(16) << "RTF min-max" << std::setw(14) << "us/step" << std::setw(16)
              << "ns/(UV-step)" << std::setw(10) << "slope" << std::setw(12) << "neighbors"
              << "\n";
    nlohmann::json out = nlohmann::json::array();
    double prevN = 0, prevCost = 0;
    for (int n : *sizes) {
      swarm::Scenario s = benchScenario(n, *seed, *simTime);
      s.scheme = *scheme;
      const auto env = std::make_shared<const mapping::OpenSpace>(s.world.size);
      // The same seeded simulation each time, so the runs differ only in the machine's noise.
      std::vector<double> walls;
      double simulated = 0.0, steps = 0.0, nb = 0.0;
      for (int r = 0; r < *repeat; ++r) {
        swarm::Mission mission(s, env);
        const swarm::Simulator& sim = mission.simulator();
        const auto t0 = std::chrono::steady_clock::now();
        (void)mission.run();
        walls.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        simulated = sim.time();
        steps = static_cast<double>(sim.summary().steps);
        nb = sim.summary().meanNeighbors;
      }
      std::sort(walls.begin(), walls.end());
      const std::size_t mid = walls.size() / 2;
      const double wall = walls.size() % 2 == 1 ? walls[mid] : 0.5 * (walls[mid - 1] + walls[mid]);
      const double perStep = wall / steps;
      const double rtf = simulated / wall;
      const double rtfMin = simulated / walls.back(), rtfMax = simulated / walls.front();
      // Growth exponent of the step cost between consecutive sizes: 1 = linear.
      const double slope = prevN > 0 ? std::log(perStep / prevCost) / std::log(n / prevN) : std::nan("");
      std::ostringstream range;
      range << std::fixed << std::setprecision(0) << rtfMin << "-" << rtfMax;
      std::cout << std::setw(7) << n << std::setw(12) << static_cast<long long>(steps) << std::setw(12) << std::fixed
                << std::setprecision(3) << wall << std::setw(12) << std::setprecision(0) << rtf << std::setw(16)
                << range.str() << std::setw(14) << std::setprecision(1) << perStep * 1e6 << std::setw(16)
                << std::setprecision(0) << perStep * 1e9 / n << std::setw(10) << std::setprecision(2);
      if (std::isnan(slope))
        std::cout << "-";
      else
        std::cout << slope;
      std::cout << std::setw(12) << std::setprecision(1) << nb << "\n" << std::defaultfloat;
      out.push_back({{"scheme", *scheme},
                     {"num_uvs", n},
                     {"steps", steps},
                     {"sim_time_s", simulated},
                     {"repeats", *repeat},
                     {"wall_time_s", wall},
                     {"real_time_factor", rtf},
                     {"real_time_factor_min", rtfMin},
                     {"real_time_factor_max", rtfMax},
                     {"step_cost_us", perStep * 1e6},
                     {"cost_per_uv_step_ns", perStep * 1e9 / n},
                     {"mean_neighbors", nb},
                     {"growth_exponent", std::isnan(slope) ? nlohmann::json(nullptr) : nlohmann::json(slope)}});
      prevN = n;
      prevCost = perStep;
    }
    if (!json->empty())
      return reportErrors("bench", [&]() -> int {
        mapping::writeWholeFile<mapping::InputError>(*json, out.dump(2) + "\n");
        return 0;
      });
    return 0;
  };
}

}  // namespace vmcs::app
