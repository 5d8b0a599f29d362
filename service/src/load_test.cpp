#include "vmcs/service/load_test.hpp"

#include "vmcs/baselines/path_planner.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/service/server.hpp"
#include "vmcs/swarm/types.hpp"

#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

namespace vmcs::service {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
using Pair = std::pair<mapping::Vec3, mapping::Vec3>;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

json arr(const mapping::Vec3& p) { return json::array({p.x(), p.y(), p.z()}); }

/// A keep-alive client for one thread.
std::unique_ptr<httplib::Client> client(const LoadOptions& o, int port) {
  auto c = std::make_unique<httplib::Client>(o.host, port);
  c->set_keep_alive(true);
  c->set_tcp_nodelay(true);
  c->set_read_timeout(120, 0);
  if (!o.token.empty()) c->set_bearer_token_auth(o.token);
  return c;
}

std::uint64_t serverRss(httplib::Client& c) {
  auto r = c.Get("/v1/metrics");
  if (!r || r->status != 200) return 0;
  std::istringstream in(r->body);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("process_resident_memory_bytes ", 0) == 0)
      return static_cast<std::uint64_t>(std::stod(line.substr(line.find(' ') + 1)));
  }
  return 0;
}

json planBody(const std::string& map, const LoadOptions& o, const Pair& q, std::uint64_t seed) {
  return json{{"map", map},          {"from", arr(q.first)},  {"to", arr(q.second)}, {"planner", o.planner},
              {"time_s", o.budgetS}, {"radius_m", o.radiusM}, {"seed", seed}};
}

/// Endpoint pairs valid for the body, drawn from stream (seed, kBenchQueries), as
/// `vmcs bench --planning` draws them.
std::vector<Pair> drawQueries(const mapping::OccupancyWorld& world, const LoadOptions& o) {
  baselines::PathPlanner checker(world, world.resolution(), o.seed);
  swarm::Rng rng = swarm::makeStream(o.seed, swarm::streams::kBenchQueries);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto b = world.bounds();
  auto sample = [&] {
    mapping::Vec3 p;
    do {
      const mapping::Vec3 f(u(rng), u(rng), u(rng));
      p = b.min + b.size().cwiseProduct(f);
    } while (!checker.valid(p, o.radiusM));
    return p;
  };
  std::vector<Pair> qs;
  for (int k = 0; k < o.distinctQueries; ++k) {
    const mapping::Vec3 a = sample();
    qs.emplace_back(a, sample());
  }
  return qs;
}

/// A point the body cannot be at (inside an obstacle, or outside the map when there is none).
mapping::Vec3 blockedPoint(const mapping::OccupancyWorld& world, const LoadOptions& o) {
  baselines::PathPlanner checker(world, world.resolution(), o.seed);
  swarm::Rng rng = swarm::makeStream(o.seed + 1, swarm::streams::kBenchQueries);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto b = world.bounds();
  for (int i = 0; i < 100000; ++i) {
    mapping::Vec3 p = b.min + b.size().cwiseProduct(mapping::Vec3(u(rng), u(rng), u(rng)));
    if (!checker.valid(p, o.radiusM)) return p;
  }
  return b.max + mapping::Vec3::Constant(10.0);
}

json planPhase(const LoadOptions& o, int port, const std::string& map, const std::vector<Pair>& qs) {
  std::vector<std::vector<double>> lat(static_cast<std::size_t>(o.clients));
  std::atomic<long long> errors{0}, unsolved{0};
  std::mutex firstErrorMutex;
  std::string firstError;
  double slowest = 0.0;
  json slowestInfo;
  // Warm-up: a few requests per client, not measured (connections, first allocations).
  auto worker = [&](int c, int count, bool measure) {
    auto cli = client(o, port);
    for (int i = 0; i < count; ++i) {
      const Pair& q = qs[static_cast<std::size_t>((c * 7919 + i) % static_cast<int>(qs.size()))];
      const std::string body = planBody(map, o, q, o.seed + static_cast<std::uint64_t>(i)).dump();
      const auto t0 = Clock::now();
      auto r = cli->Post("/v1/plan", body, "application/json");
      const double dt = seconds(Clock::now() - t0);
      if (!measure) continue;
      lat[static_cast<std::size_t>(c)].push_back(dt);
      if (!r || r->status != 200) {
        ++errors;
        const std::lock_guard<std::mutex> lock(firstErrorMutex);
        if (firstError.empty())
          firstError = r ? std::to_string(r->status) + " " + r->body : httplib::to_string(r.error());
        continue;
      }
      const json res = json::parse(r->body);
      if (!res["solved"].get<bool>()) ++unsolved;
      const std::lock_guard<std::mutex> lock(firstErrorMutex);
      if (dt > slowest) {
        slowest = dt;
        slowestInfo = {{"latency_ms", 1e3 * dt},
                       {"planning_ms", 1e3 * res["planning_time_s"].get<double>()},
                       {"simplification_ms", 1e3 * res["simplification_time_s"].get<double>()}};
      }
    }
  };
  {
    std::vector<std::thread> ts;
    ts.reserve(static_cast<std::size_t>(o.clients));
    for (int c = 0; c < o.clients; ++c) ts.emplace_back(worker, c, 5, false);
    for (auto& t : ts) t.join();
  }
  const auto t0 = Clock::now();
  std::vector<std::thread> ts;
  ts.reserve(static_cast<std::size_t>(o.clients));
  for (int c = 0; c < o.clients; ++c) ts.emplace_back(worker, c, o.requestsPerClient, true);
  for (auto& t : ts) t.join();
  const double wall = seconds(Clock::now() - t0);
  std::vector<double> all;
  for (const auto& v : lat) all.insert(all.end(), v.begin(), v.end());
  json j{{"clients", o.clients},
         {"requests", all.size()},
         {"planner", o.planner},
         {"time_budget_s", o.budgetS},
         {"wall_s", wall},
         {"throughput_per_s", static_cast<double>(all.size()) / wall},
         {"latency_p50_ms", 1e3 * quantile(all, 0.5)},
         {"latency_p90_ms", 1e3 * quantile(all, 0.9)},
         {"latency_p99_ms", 1e3 * quantile(all, 0.99)},
         {"latency_max_ms", 1e3 * quantile(all, 1.0)},
         {"errors", errors.load()},
         {"unsolved", unsolved.load()}};
  if (!firstError.empty()) j["first_error"] = firstError;
  j["slowest"] = slowestInfo;  // where the worst latency went: planning, or waiting
  return j;
}

/// One PRM batch on a new roadmap (@p seed) or, with @p keep false, each query on a fresh
/// PRM; the per-query planning times, s.
std::vector<double> prmBatch(const LoadOptions& o, httplib::Client& cli, const std::string& map,
                             const std::vector<Pair>& qs, std::size_t offset, std::uint64_t seed, bool keep,
                             json& roadmap) {
  json queries = json::array();
  for (int i = 0; i < o.batchQueries; ++i) {
    const Pair& q = qs[(offset + static_cast<std::size_t>(i)) % qs.size()];
    queries.push_back({{"from", arr(q.first)}, {"to", arr(q.second)}});
  }
  const json body{{"map", map},   {"planner", "PRM"},     {"time_s", o.budgetS}, {"radius_m", o.radiusM},
                  {"seed", seed}, {"keep_roadmap", keep}, {"queries", queries}};
  auto r = cli.Post("/v1/plan/batch", body.dump(), "application/json");
  if (!r || r->status != 200)
    throw std::runtime_error("POST /v1/plan/batch: " +
                             (r ? std::to_string(r->status) + " " + r->body : httplib::to_string(r.error())));
  const json res = json::parse(r->body);
  roadmap = res["roadmap"];
  std::vector<double> t;
  for (const auto& q : res["results"]) t.push_back(q["planning_time_s"].get<double>());
  return t;
}

/// @p seconds in milliseconds.
std::vector<double> millis(std::vector<double> seconds) {
  for (double& t : seconds) t *= 1e3;
  return seconds;
}

/// PRM batches on --batch-roadmaps new roadmaps (each its own seed and queries): the first
/// query of each grows its roadmap from nothing, the later ones reuse it. The same queries
/// each on a fresh PRM (keep_roadmap false) are the cold reference.
json batchPhase(const LoadOptions& o, int port, const std::string& map, const std::vector<Pair>& qs) {
  auto cli = client(o, port);
  std::vector<double> firsts, later, cold;
  json roadmaps = json::array();
  for (int b = 0; b < o.batchRoadmaps; ++b) {
    const std::size_t offset = static_cast<std::size_t>(b) * static_cast<std::size_t>(o.batchQueries);
    const std::uint64_t seed = o.seed + 7777 + static_cast<std::uint64_t>(b);  // seeds no other phase uses
    json rm;
    const std::vector<double> t = prmBatch(o, *cli, map, qs, offset, seed, true, rm);
    if (!rm.value("created", false) || rm.value("vertices_before", 0) != 0)
      throw std::runtime_error("the server already held the PRM roadmap of seed " + std::to_string(seed) +
                               ", so no first query was measured: use a fresh server or another --seed");
    firsts.push_back(t.front());
    later.insert(later.end(), t.begin() + 1, t.end());
    roadmaps.push_back(rm);
    json none;
    const std::vector<double> c = prmBatch(o, *cli, map, qs, offset, seed, false, none);
    cold.insert(cold.end(), c.begin() + 1, c.end());
  }
  const double first = quantile(firsts, 0.5), warm = quantile(later, 0.5), coldMed = quantile(cold, 0.5);
  return json{{"planner", "PRM"},
              {"roadmaps", o.batchRoadmaps},
              {"queries_per_roadmap", o.batchQueries},
              {"first_planning_median_ms", 1e3 * first},
              {"first_planning_ms", millis(firsts)},
              {"later_planning_median_ms", 1e3 * warm},
              {"later_planning_p90_ms", 1e3 * quantile(later, 0.9)},
              {"cold_planning_median_ms", 1e3 * coldMed},
              {"speedup_first_over_later", first / warm},
              {"speedup_cold_over_later", coldMed / warm},
              {"roadmap_after", roadmaps}};
}

/// What a soak request was and which statuses it may get.
struct Kind {
  const char* name;
  std::set<int> expected;
};

json soakPhase(const LoadOptions& o, int port, const std::string& map, const std::vector<Pair>& qs,
               const mapping::Vec3& blocked) {
  auto control = client(o, port);
  const std::uint64_t rssBefore = serverRss(*control);
  std::mutex m;
  std::map<std::string, std::map<int, long long>> statuses;  // kind -> status -> count
  long long unexpected = 0, unexpected5xx = 0, transportErrors = 0;
  std::vector<std::string> examples;
  std::vector<std::string> missionIds;
  std::atomic<bool> stop{false};
  std::uint64_t rssPeak = rssBefore;
  const std::string mission =
      "uvs: {count: 4}\nmission: {targets: 3}\ntime: {timeout_s: 8}\nseed: 5\n";  // open space, ~0.1 s of CPU
  auto worker = [&](int c) {
    auto cli = client(o, port);
    swarm::Rng rng = swarm::makeStream(o.seed, swarm::streams::kBenchQueries, 100 + static_cast<std::uint64_t>(c));
    std::uniform_int_distribution<int> pick(0, 99);
    long long i = 0;
    while (!stop.load()) {
      const int k = pick(rng);
      const Pair& q =
          qs[static_cast<std::size_t>((static_cast<long long>(c) * 7919 + i++) % static_cast<long long>(qs.size()))];
      Kind kind{"plan", {200}};
      std::string id;
      auto send = [&]() -> httplib::Result {
        if (k < 60) {
          return cli->Post("/v1/plan", planBody(map, o, q, static_cast<std::uint64_t>(i)).dump(), "application/json");
        } else if (k < 68) {
          kind = {"batch", {200}};
          json b{{"map", map}, {"planner", "PRM"}, {"time_s", o.budgetS}, {"seed", 4242}, {"queries", json::array()}};
          for (int j = 0; j < 3; ++j) {
            const Pair& p = qs[static_cast<std::size_t>((i + j) % static_cast<long long>(qs.size()))];
            b["queries"].push_back({{"from", arr(p.first)}, {"to", arr(p.second)}});
          }
          return cli->Post("/v1/plan/batch", b.dump(), "application/json");
        } else if (k < 72) {
          kind = {"mission", {202, 503}};  // 503: the mission queue is full, by design
          return cli->Post("/v1/missions", mission, "application/yaml");
        } else if (k < 80) {
          kind = {"read", {200}};
          const char* paths[] = {"/v1/health", "/v1/maps", "/v1/metrics", "/v1/missions"};
          return cli->Get(paths[k % 4]);
        } else if (k < 84) {
          kind = {"malformed json", {400}};
          return cli->Post("/v1/plan", "{\"map\": \"" + map + "\", \"from\": [1, 2,", "application/json");
        } else if (k < 88) {
          kind = {"unknown planner", {400}};
          json b = planBody(map, o, q, 1);
          b["planner"] = "NoSuchPlanner";
          return cli->Post("/v1/plan", b.dump(), "application/json");
        } else if (k < 92) {
          kind = {"point in obstacle", {422}};
          return cli->Post("/v1/plan", planBody(map, o, {blocked, q.second}, 1).dump(), "application/json");
        } else if (k < 95) {
          kind = {"unknown map", {404}};
          return cli->Post("/v1/plan", planBody("no-such-map", o, q, 1).dump(), "application/json");
        } else if (k < 97) {
          kind = {"unknown route", {404}};
          return cli->Get("/v1/nothing-here");
        } else {
          kind = {"wrong type", {400}};
          json b = planBody(map, o, q, 1);
          b["time_s"] = "fast";
          return cli->Post("/v1/plan", b.dump(), "application/json");
        }
      };
      httplib::Result r = send();
      if (r && r->status == 202 && std::string(kind.name) == "mission")
        id = json::parse(r->body)["id"].get<std::string>();
      const std::lock_guard<std::mutex> lock(m);
      if (!r) {
        ++transportErrors;
        if (examples.size() < 5) examples.push_back(std::string(kind.name) + ": " + httplib::to_string(r.error()));
        continue;
      }
      ++statuses[kind.name][r->status];
      if (kind.expected.count(r->status) == 0) {
        ++unexpected;
        if (examples.size() < 5)
          examples.push_back(std::string(kind.name) + ": " + std::to_string(r->status) + " " + r->body);
      }
      if (r->status >= 500 && kind.expected.count(r->status) == 0) ++unexpected5xx;
      if (!id.empty()) {
        missionIds.push_back(id);
        // Every fourth mission is cancelled at once (202 cancelling, or 409 when it already ended).
        if (missionIds.size() % 4 == 0) {
          auto d = cli->Delete(("/v1/missions/" + id).c_str());
          const int st = d ? d->status : -1;
          ++statuses["cancel"][st];
          if (st != 202 && st != 409) {
            ++unexpected;
            if (st >= 500) ++unexpected5xx;
          }
        }
      }
    }
  };
  const auto t0 = Clock::now();
  std::vector<std::thread> ts;
  ts.reserve(static_cast<std::size_t>(o.clients));
  for (int c = 0; c < o.clients; ++c) ts.emplace_back(worker, c);
  long long lastReport = -1;
  // Memory is judged from the end of a warm-up (a fifth of the soak, at least 10 s, at most
  // half): roadmaps and allocator arenas fill first; growth after that is what leaks.
  const double warmS = std::min(0.5 * o.soakS, std::max(10.0, 0.2 * o.soakS));
  std::uint64_t rssWarm = 0;
  while (seconds(Clock::now() - t0) < o.soakS) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const std::uint64_t now = serverRss(*control);
    rssPeak = std::max(rssPeak, now);
    if (rssWarm == 0 && seconds(Clock::now() - t0) >= warmS) rssWarm = now;
    const auto s = static_cast<long long>(seconds(Clock::now() - t0));
    if (o.progress && s / 10 != lastReport) {
      lastReport = s / 10;
      o.progress("soak: " + std::to_string(s) + " / " + std::to_string(static_cast<int>(o.soakS)) + " s");
    }
  }
  stop = true;
  for (auto& t : ts) t.join();
  const double wall = seconds(Clock::now() - t0);
  // Every accepted mission must end (done or cancelled), none lost or left running.
  std::map<std::string, long long> missionStates;
  const auto deadline = Clock::now() + std::chrono::seconds(300);
  for (const std::string& id : missionIds) {
    std::string state = "unknown";
    for (;;) {
      auto r = control->Get(("/v1/missions/" + id).c_str());
      if (r && r->status == 200) state = json::parse(r->body)["state"].get<std::string>();
      if (state == "done" || state == "cancelled" || state == "failed" || state == "interrupted" ||
          Clock::now() > deadline)
        break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ++missionStates[state];
  }
  const std::uint64_t rssAfter = serverRss(*control);
  long long requests = 0;
  json byKind = json::object();
  for (const auto& [kind, st] : statuses) {
    json s = json::object();
    for (const auto& [code, n] : st) {
      s[std::to_string(code)] = n;
      requests += n;
    }
    byKind[kind] = s;
  }
  const long long accounted = missionStates["done"] + missionStates["cancelled"];
  auto growth = [&](std::uint64_t from) {
    return from > 0 ? (static_cast<double>(rssAfter) - static_cast<double>(from)) / static_cast<double>(from) : 0.0;
  };
  return json{{"duration_s", wall},
              {"clients", o.clients},
              {"requests", requests},
              {"by_kind_and_status", byKind},
              {"unexpected_status", unexpected},
              {"unexpected_5xx", unexpected5xx},
              {"transport_errors", transportErrors},
              {"examples", examples},
              {"missions_accepted", missionIds.size()},
              {"mission_states", missionStates},
              {"missions_accounted_for", accounted == static_cast<long long>(missionIds.size())},
              {"rss_before_bytes", rssBefore},
              {"warm_up_s", warmS},
              {"rss_warm_bytes", rssWarm},
              {"rss_peak_bytes", rssPeak},
              {"rss_after_bytes", rssAfter},
              {"rss_growth_fraction_since_start", growth(rssBefore)},
              {"rss_growth_fraction_since_warm_up", growth(rssWarm)}};
}

}  // namespace

json runLoadBenchmark(const LoadOptions& o) {
  if (o.clients < 1 || o.requestsPerClient < 1 || o.distinctQueries < 1)
    throw std::invalid_argument("--clients, --requests, --distinct: expected at least 1");
  auto say = [&](const std::string& s) {
    if (o.progress) o.progress(s);
  };
  const auto world = mapping::OccupancyWorld::load(o.mapFile.string());
  const std::string map = o.mapFile.stem().string();
  say("drawing " + std::to_string(o.distinctQueries) + " valid query pairs in " + o.mapFile.string());
  const std::vector<Pair> qs = drawQueries(*world, o);
  const mapping::Vec3 blocked = blockedPoint(*world, o);

  std::unique_ptr<Server> server;
  std::filesystem::path scratch;
  int port = o.port;
  if (port == 0) {
    // A server of our own on loopback, its missions in a scratch folder made (and removed) here.
    std::string tmpl = (std::filesystem::temp_directory_path() / "vmcs-bench-service-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("cannot make a scratch folder in " + tmpl);
    scratch = tmpl;
    ServerOptions so;
    so.port = 0;
    so.mapDir = o.mapFile.parent_path().empty() ? "." : o.mapFile.parent_path();
    so.dataDir = scratch;
    so.token = o.token;
    server = std::make_unique<Server>(so);
    server->loadMap(o.mapFile.filename().string());
    server->start();
    port = server->port();
    say("server in this process on 127.0.0.1:" + std::to_string(port));
  } else {
    auto cli = client(o, port);
    json body{{"name", o.mapFile.filename().string()}};
    auto r = cli->Post("/v1/maps", body.dump(), "application/json");
    if (!r)
      throw std::runtime_error("cannot reach " + o.host + ":" + std::to_string(port) + " (" +
                               httplib::to_string(r.error()) + ")");
    if (r->status != 201) throw std::runtime_error("POST /v1/maps: " + std::to_string(r->status) + " " + r->body);
  }
  json out{{"map", o.mapFile.string()},
           {"host", o.host},
           {"in_process_server", server != nullptr},
           {"cores", std::thread::hardware_concurrency()}};
  say("plan: " + std::to_string(o.clients) + " clients x " + std::to_string(o.requestsPerClient) + " " + o.planner +
      " requests");
  out["plan"] = planPhase(o, port, map, qs);
  if (o.batchQueries > 0) {
    say("batch: " + std::to_string(o.batchRoadmaps) + " new PRM roadmaps x " + std::to_string(o.batchQueries) +
        " queries, and the same queries cold");
    out["batch"] = batchPhase(o, port, map, qs);
  }
  if (o.soakS > 0.0) {
    say("soak: " + mapping::formatNumber(o.soakS) + " s of mixed requests from " + std::to_string(o.clients) +
        " clients");
    out["soak"] = soakPhase(o, port, map, qs, blocked);
  }
  if (server) {
    server->stop();
    server.reset();
    std::error_code ec;
    std::filesystem::remove_all(scratch, ec);  // made above, holds only the bench's missions
  }
  return out;
}

}  // namespace vmcs::service
