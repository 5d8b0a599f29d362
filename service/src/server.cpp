#include "vmcs/service/server.hpp"

#include "job_queue.hpp"
#include "metrics.hpp"
#include "mission_store.hpp"

#include "vmcs/baselines/path_planner.hpp"
#include "vmcs/service/map_store.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/schemes.hpp"

#include <httplib.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <future>
#include <list>
#include <sstream>
#include <thread>

namespace vmcs::service {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kVersion = "0.1.0";

bool isLoopback(const std::string& host) { return host == "127.0.0.1" || host == "::1" || host == "localhost"; }

std::string describe(const json& v) {
  std::string s = v.dump();
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

/// What a worker hands back to the waiting connection thread.
struct Outcome {
  Outcome() = default;
  Outcome(int s, json b) : status(s), body(std::move(b)) {}
  /// A text answer (metrics, CSV) of content type @p ty.
  Outcome(int s, std::nullptr_t /*no body*/, std::string t, std::string ty)
      : status(s), text(std::move(t)), type(std::move(ty)) {}
  int status = 200;
  json body;
  std::string text;  ///< answered instead of body when type is set
  std::string type;
};

json errorBody(int status, const std::string& field, const std::string& message) {
  return json{{"error", {{"status", status}, {"field", field}, {"message", message}}}};
}

void sendJson(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump() + "\n", "application/json");
}

// ---- reading request bodies: every failure names the field, the value and what was expected

json parseBody(const httplib::Request& req, std::size_t maxBytes) {
  if (req.body.size() > maxBytes)
    throw RequestError(413, "body",
                       "body: " + std::to_string(req.body.size()) + " bytes, expected at most " +
                           std::to_string(maxBytes) + " (--max-body-bytes)");
  json j = json::parse(req.body, nullptr, false);
  if (j.is_discarded()) {
    // Parse again for the position of the error (nlohmann's message names the byte).
    try {
      const json again = json::parse(req.body);
      (void)again;
    } catch (const json::parse_error& e) {
      throw RequestError(400, "body", std::string("body: expected a JSON object; ") + e.what());
    }
    throw RequestError(400, "body", "body: expected a JSON object");
  }
  if (!j.is_object()) throw RequestError(400, "body", "body: expected a JSON object, got " + describe(j));
  return j;
}

double number(const json& j, const std::string& field, double def, baselines::ValueRange range,
              const std::string& unit) {
  if (!j.contains(field)) return def;
  const json& v = j.at(field);
  std::ostringstream expected;
  expected << "a number in [" << range.min << ", " << range.max << "] " << unit;
  if (!v.is_number()) throw RequestError(400, field, field + ": expected " + expected.str() + ", got " + describe(v));
  const double x = v.get<double>();
  if (!std::isfinite(x) || !range.contains(x))
    throw RequestError(400, field, field + ": expected " + expected.str() + ", got " + describe(v));
  return x;
}

std::string text(const json& j, const std::string& field, const std::string& def, bool required = false) {
  if (!j.contains(field)) {
    if (required) throw RequestError(400, field, field + ": required (a string)");
    return def;
  }
  const json& v = j.at(field);
  if (!v.is_string()) throw RequestError(400, field, field + ": expected a string, got " + describe(v));
  return v.get<std::string>();
}

bool flag(const json& j, const std::string& field, bool def) {
  if (!j.contains(field)) return def;
  const json& v = j.at(field);
  if (!v.is_boolean()) throw RequestError(400, field, field + ": expected true or false, got " + describe(v));
  return v.get<bool>();
}

std::uint64_t seedOf(const json& j, const std::string& field) {
  if (!j.contains(field)) return 1;
  const json& v = j.at(field);
  if (!v.is_number_integer() || (v.is_number_integer() && !v.is_number_unsigned() && v.get<long long>() < 0) ||
      (v.is_number_unsigned() && v.get<std::uint64_t>() > 0x7FFFFFFFFFFFFFFFULL))
    throw RequestError(400, field, field + ": expected an integer in [0, 2^63 - 1], got " + describe(v));
  return v.get<std::uint64_t>();
}

baselines::Vec3 point(const json& j, const std::string& field) {
  if (!j.contains(field)) throw RequestError(400, field, field + ": required ([x, y, z] in m, map frame)");
  const json& v = j.at(field);
  bool ok = v.is_array() && v.size() == 3;
  baselines::Vec3 p = baselines::Vec3::Zero();
  for (std::size_t k = 0; ok && k < 3; ++k) {
    ok = v[k].is_number() && std::isfinite(v[k].get<double>());
    if (ok) p[static_cast<int>(k)] = v[k].get<double>();
  }
  if (!ok)
    throw RequestError(400, field, field + ": expected [x, y, z], three finite numbers in m, got " + describe(v));
  return p;
}

std::map<std::string, std::string> params(const json& j) {
  std::map<std::string, std::string> out;
  if (!j.contains("params")) return out;
  const json& v = j.at("params");
  if (!v.is_object())
    throw RequestError(400, "params", "params: expected an object of OMPL parameter names, got " + describe(v));
  for (const auto& [k, x] : v.items()) {
    if (x.is_string())
      out[k] = x.get<std::string>();
    else if (x.is_number() || x.is_boolean())
      out[k] = x.is_number_integer() ? std::to_string(x.get<long long>()) : x.dump();
    else
      throw RequestError(400, "params." + k, "params." + k + ": expected a number or a string, got " + describe(x));
  }
  return out;
}

/// A loaded map as GET and POST /v1/maps answer it: `vmcs map info --json` and how it was loaded.
json entryJson(const MapStore::Entry& e) {
  json j = mapInfoJson(*e.world);
  j["name"] = e.name;
  j["source"] = e.source;
  j["unknown"] = mapping::toString(e.world->unknownPolicy());
  j["load_time_s"] = e.loadSeconds;
  return j;
}

void checkPlanner(const std::string& planner) {
  const auto names = baselines::plannerNames();
  if (std::find(names.begin(), names.end(), planner) != names.end()) return;
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw RequestError(400, "planner", "planner: expected one of " + known + ", got '" + planner + "'");
}

/// A refused start or goal is the client's error (422 naming the field); anything else is the answer.
std::optional<Outcome> endpointError(const baselines::PlanResult& r, const mapping::Environment& env, double radius,
                                     const std::string& prefix) {
  const bool start = r.status.rfind("invalid start", 0) == 0;
  if (!start && r.status.rfind("invalid goal", 0) != 0) return std::nullopt;
  const std::string field = prefix + (start ? "from" : "to");
  return Outcome{422, errorBody(422, field, baselines::endpointMessage(env, radius, field, "radius_m"))};
}

}  // namespace

void validate(const ServerOptions& o) {
  if (o.port < 0 || o.port > 65535)
    throw std::invalid_argument("--port: expected 0 to 65535, got " + std::to_string(o.port));
  if (!isLoopback(o.host) && o.token.empty())
    throw std::invalid_argument("--host: binding '" + o.host +
                                "' (not loopback) needs --token-file: a bearer token every request must carry");
  if (o.mapDir.empty()) throw std::invalid_argument("--map-dir: required (the folder maps are loaded from)");
  if (o.dataDir.empty()) throw std::invalid_argument("--data-dir: required (the folder missions are kept in)");
  auto positive = [](int v, const char* flag) {
    if (v < 1) throw std::invalid_argument(std::string(flag) + ": expected at least 1, got " + std::to_string(v));
  };
  if (o.workers < 0)
    throw std::invalid_argument("--workers: expected 0 (the number of cores) or more, got " +
                                std::to_string(o.workers));
  positive(o.queueCapacity, "--queue");
  positive(o.missionQueueCapacity, "--mission-queue");
  positive(o.missionRunners, "--mission-runners");
  positive(o.connectionThreads, "--connections");
  positive(o.maxBatchQueries, "--max-batch");
  positive(o.maxMaps, "--max-maps");
  if (o.maxRoadmapVertices < 1) throw std::invalid_argument("--max-roadmap-vertices: expected at least 1");
  if (!(o.requestTimeoutS > 0.0) || !std::isfinite(o.requestTimeoutS))
    throw std::invalid_argument("--request-timeout: expected a time > 0 s");
  if (!baselines::kTimeBudgetRange.contains(o.maxPlanTimeS))
    throw std::invalid_argument("--max-plan-time: expected 0.001 to 3600 s");
}

struct Server::Impl {
  struct RoadmapEntry {
    std::shared_ptr<const mapping::OccupancyWorld> world;  // the roadmap plans in it: keep it alive
    std::string map;
    std::unique_ptr<baselines::Roadmap> roadmap;
    std::mutex mutex;  // one query at a time per roadmap
  };

  ServerOptions opt;
  MapStore maps;
  MissionStore missions;
  JobQueue plans;
  Metrics metrics;
  httplib::Server http;
  std::thread listener;
  int boundPort = 0;
  bool started = false, stopped = false;
  int listenSocket = -1;  // the last socket httplib made (the listening one, once bound)
  Clock::time_point startTime = Clock::now();

  mutable std::mutex roadmapsMutex;
  std::list<std::pair<std::string, std::shared_ptr<RoadmapEntry>>> roadmaps;  // most recently used first

  static int workerCount(const ServerOptions& o) {
    if (o.workers > 0) return o.workers;
    return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  }

  explicit Impl(ServerOptions o)
      : opt((validate(o), std::move(o))),
        maps(opt.mapDir, opt.maxMaps),
        missions(opt.dataDir, opt.missionRunners, static_cast<std::size_t>(opt.missionQueueCapacity)),
        plans(workerCount(opt), static_cast<std::size_t>(opt.queueCapacity)) {
    routes();
  }

  /// Runs @p job on a planning worker and waits for it: 503 when --queue jobs already wait,
  /// 504 past the request time limit (the job then finishes unobserved; it ends within its
  /// planning budget). Workers plan back to back while connection threads read and write.
  Outcome onWorker(std::function<Outcome()> job) {
    auto promise = std::make_shared<std::promise<Outcome>>();
    std::future<Outcome> done = promise->get_future();
    const bool queued = plans.trySubmit([promise, job = std::move(job)] {
      try {
        promise->set_value(job());
      } catch (const RequestError& e) {
        promise->set_value(Outcome{e.status(), errorBody(e.status(), e.field(), e.what())});
      } catch (const std::invalid_argument& e) {  // an OMPL parameter PathPlanner refused
        const std::string what = e.what();
        const std::string field = what.rfind("planner parameter '", 0) == 0 ? "params" : "request";
        promise->set_value(Outcome{400, errorBody(400, field, what)});
      } catch (const std::exception& e) {
        promise->set_value(Outcome{500, errorBody(500, "", std::string("planning failed: ") + e.what())});
      }
    });
    if (!queued) {
      return Outcome{503, errorBody(503, "",
                                    "the planning queue is full (" + std::to_string(plans.capacity()) +
                                        " waiting, --queue) or the server is stopping; retry after the "
                                        "Retry-After seconds")};
    }
    if (done.wait_for(std::chrono::duration<double>(opt.requestTimeoutS)) != std::future_status::ready) {
      return Outcome{504, errorBody(504, "",
                                    "no answer within the request time limit of " +
                                        std::to_string(opt.requestTimeoutS) + " s (--request-timeout)")};
    }
    return done.get();
  }

  /// This thread's planner for @p map, seeded for query 0 of @p seed. One per thread and map,
  /// so the FCL body checker is made once, not per request (FCL objects are per thread).
  static baselines::PathPlanner& plannerFor(const MapStore::Entry& map, std::uint64_t seed) {
    struct Cached {
      std::weak_ptr<const mapping::OccupancyWorld> world;
      std::unique_ptr<baselines::PathPlanner> planner;
    };
    thread_local std::vector<Cached> cache;
    std::erase_if(cache, [](const Cached& c) { return c.world.expired(); });  // unloaded maps
    for (Cached& c : cache) {
      if (c.world.lock() == map.world) {
        c.planner->reseed(seed);
        return *c.planner;
      }
    }
    cache.push_back({map.world, std::make_unique<baselines::PathPlanner>(*map.world, map.world->resolution(), seed)});
    return *cache.back().planner;
  }

  /// The request's planning fields, checked (a shared part of /v1/plan and /v1/plan/batch).
  baselines::PlanRequest planFields(const json& j) const {
    baselines::PlanRequest q;
    q.planner = text(j, "planner", q.planner);
    checkPlanner(q.planner);
    q.timeBudget = number(j, "time_s", q.timeBudget, {baselines::kTimeBudgetRange.min, opt.maxPlanTimeS}, "s");
    q.bodyRadius = number(j, "radius_m", q.bodyRadius, baselines::kBodyRadiusRange, "m");
    q.resolutionFactor = number(j, "resolution_factor", q.resolutionFactor, baselines::kResolutionFactorRange,
                                "(fraction of the map resolution)");
    q.simplify = flag(j, "simplify", q.simplify);
    q.params = params(j);
    return q;
  }

  Outcome plan(const json& j) {
    baselines::PlanRequest q = planFields(j);
    const std::string mapName = text(j, "map", "", true);
    q.from = point(j, "from");
    q.to = point(j, "to");
    const std::uint64_t seed = seedOf(j, "seed");
    const MapStore::Entry map = maps.get(mapName, "map");
    return onWorker([this, q, seed, map]() -> Outcome {
      const auto& world = *map.world;
      const baselines::PlanResult r = plannerFor(map, seed).plan(q);
      if (auto bad = endpointError(r, world, q.bodyRadius, "")) return *bad;
      metrics.recordPlan(q.planner, r.solved);
      json body = baselines::planResultJson(r);
      body["planner"] = q.planner;
      body["map"] = map.name;
      body["seed"] = seed;
      body["time_budget_s"] = q.timeBudget;
      return Outcome{200, body};
    });
  }

  std::shared_ptr<RoadmapEntry> roadmapFor(const MapStore::Entry& map, const baselines::PlanRequest& q,
                                           std::uint64_t seed, bool& created) {
    std::ostringstream key;
    key.precision(17);
    key << map.name << '|' << map.world.get() << '|' << q.planner << '|' << q.bodyRadius << '|' << q.resolutionFactor
        << '|' << seed;
    for (const auto& [k, v] : q.params) key << '|' << k << '=' << v;
    const std::lock_guard<std::mutex> lock(roadmapsMutex);
    for (auto it = roadmaps.begin(); it != roadmaps.end(); ++it) {
      if (it->first != key.str()) continue;
      roadmaps.splice(roadmaps.begin(), roadmaps, it);  // most recently used first
      created = false;
      return roadmaps.front().second;
    }
    auto e = std::make_shared<RoadmapEntry>();
    e->world = map.world;
    e->map = map.name;
    e->roadmap = std::make_unique<baselines::Roadmap>(*map.world, map.world->resolution(), q.planner, q.bodyRadius,
                                                      q.resolutionFactor, q.params, seed);
    roadmaps.emplace_front(key.str(), e);
    while (roadmaps.size() > opt.maxRoadmaps) roadmaps.pop_back();  // a holder keeps its entry alive
    created = true;
    return e;
  }

  Outcome batch(const json& j) {
    const baselines::PlanRequest q = planFields(j);
    const std::string mapName = text(j, "map", "", true);
    const std::uint64_t seed = seedOf(j, "seed");
    const bool reuse = flag(j, "keep_roadmap", true);
    if (!j.contains("queries") || !j.at("queries").is_array() || j.at("queries").empty())
      throw RequestError(400, "queries", "queries: expected a non-empty array of {\"from\": [x,y,z], \"to\": [x,y,z]}");
    const json& qs = j.at("queries");
    if (qs.size() > static_cast<std::size_t>(opt.maxBatchQueries))
      throw RequestError(400, "queries",
                         "queries: " + std::to_string(qs.size()) + " queries, expected at most " +
                             std::to_string(opt.maxBatchQueries) + " (--max-batch)");
    // The worst case must fit the request time limit: the answer comes in one piece.
    if (static_cast<double>(qs.size()) * q.timeBudget > opt.requestTimeoutS)
      throw RequestError(400, "queries",
                         "queries: " + std::to_string(qs.size()) + " x time_s " + std::to_string(q.timeBudget) +
                             " s could take longer than the request time limit of " +
                             std::to_string(opt.requestTimeoutS) + " s (--request-timeout); send fewer queries");
    std::vector<std::pair<baselines::Vec3, baselines::Vec3>> ends;
    for (std::size_t i = 0; i < qs.size(); ++i) {
      const std::string prefix = "queries[" + std::to_string(i) + "].";
      if (!qs[i].is_object())
        throw RequestError(400, prefix,
                           prefix + ": expected {\"from\": [x,y,z], \"to\": [x,y,z]}, got " + describe(qs[i]));
      try {
        ends.emplace_back(point(qs[i], "from"), point(qs[i], "to"));
      } catch (const RequestError& e) {
        throw RequestError(400, prefix + e.field(), prefix + e.what());
      }
    }
    const MapStore::Entry map = maps.get(mapName, "map");
    return onWorker([this, q, seed, map, ends, reuse]() -> Outcome {
      const auto& world = *map.world;
      json results = json::array();
      json roadmapInfo = nullptr;
      const auto t0 = Clock::now();
      if (reuse && baselines::keepsRoadmap(q.planner)) {
        bool created = false;
        const auto entry = roadmapFor(map, q, seed, created);
        const std::lock_guard<std::mutex> lock(entry->mutex);
        const std::size_t before = entry->roadmap->vertices();
        for (std::size_t i = 0; i < ends.size(); ++i) {
          const baselines::PlanResult r = entry->roadmap->plan(ends[i].first, ends[i].second, q.timeBudget, q.simplify);
          if (auto bad = endpointError(r, world, q.bodyRadius, "queries[" + std::to_string(i) + "].")) return *bad;
          metrics.recordPlan(q.planner, r.solved);
          results.push_back(baselines::planResultJson(r));
        }
        // PRM grows its roadmap on every query: past the cap it goes (the next request grows
        // a new one), so a busy roadmap cannot take the memory without bound.
        const bool drop = entry->roadmap->vertices() > opt.maxRoadmapVertices;
        roadmapInfo = {{"kept", !drop},
                       {"created", created},
                       {"vertices_before", before},
                       {"vertices", entry->roadmap->vertices()},
                       {"edges", entry->roadmap->edges()},
                       {"queries_served", entry->roadmap->queries()},
                       {"dropped", drop}};
        if (drop) {
          const std::lock_guard<std::mutex> listLock(roadmapsMutex);
          roadmaps.remove_if([&](const auto& r) { return r.second == entry; });
        }
      } else {
        baselines::PathPlanner& planner = plannerFor(map, seed);
        for (std::size_t i = 0; i < ends.size(); ++i) {
          baselines::PlanRequest one = q;
          one.from = ends[i].first;
          one.to = ends[i].second;
          const baselines::PlanResult r = planner.plan(one);
          if (auto bad = endpointError(r, world, q.bodyRadius, "queries[" + std::to_string(i) + "].")) return *bad;
          metrics.recordPlan(q.planner, r.solved);
          results.push_back(baselines::planResultJson(r));
        }
      }
      std::size_t solved = 0;
      for (const auto& r : results) solved += r["solved"].get<bool>() ? 1 : 0;
      return Outcome{200, json{{"map", map.name},
                               {"planner", q.planner},
                               {"seed", seed},
                               {"solved", solved},
                               {"queries", results.size()},
                               {"total_time_s", std::chrono::duration<double>(Clock::now() - t0).count()},
                               {"roadmap", roadmapInfo},
                               {"results", results}}};
    });
  }

  Outcome submitMission(const httplib::Request& req) {
    if (req.body.size() > opt.maxBodyBytes)
      throw RequestError(413, "body",
                         "body: " + std::to_string(req.body.size()) + " bytes, expected at most " +
                             std::to_string(opt.maxBodyBytes) + " (--max-body-bytes)");
    if (req.body.empty())
      throw RequestError(400, "body",
                         "body: expected a scenario (YAML or JSON, the schema of docs/scenario-reference.md)");
    swarm::Scenario s;
    try {
      s = swarm::parseScenario(req.body, "scenario");
    } catch (const mapping::InputError& e) {
      throw RequestError(400, "scenario", e.what());
    }
    // Maps a scenario names are map names in --map-dir, never paths (nothing outside it is read).
    if (!s.world.map.empty()) s.world.map = maps.resolve(s.world.map, "world.map").string();
    if (!s.world.sensingPrior.empty())
      s.world.sensingPrior = maps.resolve(s.world.sensingPrior, "world.sensing_prior").string();
    try {
      s.validate();
    } catch (const std::invalid_argument& e) {
      throw RequestError(400, "scenario", std::string("scenario: ") + e.what());
    }
    if (!swarm::SchemeRegistry::global().contains(s.scheme))
      throw RequestError(
          400, "scheme",
          "scenario: scheme: expected one of " + swarm::SchemeRegistry::global().names() + ", got '" + s.scheme + "'");
    const auto id = missions.submit(s, req.body);
    if (!id)
      return Outcome{503, errorBody(503, "",
                                    "the mission queue is full (--mission-queue) or the server is stopping; "
                                    "retry after the Retry-After seconds")};
    return Outcome{202, json{{"id", *id}, {"state", "queued"}, {"href", "/v1/missions/" + *id}}};
  }

  std::string metricsText() const {
    using Gauge = std::tuple<std::string, std::string, std::vector<std::pair<std::string, double>>>;
    std::vector<Gauge> g;
    g.push_back(
        {"vmcs_plan_queue_depth", "Plan requests waiting for a worker.", {{"", static_cast<double>(plans.depth())}}});
    g.push_back({"vmcs_plan_workers_busy",
                 "Planning workers running a request.",
                 {{"", static_cast<double>(plans.running())}}});
    g.push_back({"vmcs_plan_workers", "Planning workers.", {{"", static_cast<double>(plans.workers())}}});
    g.push_back({"vmcs_mission_queue_depth",
                 "Missions waiting for a runner.",
                 {{"", static_cast<double>(missions.queueDepth())}}});
    std::vector<std::pair<std::string, double>> states;
    for (const auto& [k, v] : missions.counts()) states.emplace_back("{state=\"" + k + "\"}", static_cast<double>(v));
    g.emplace_back("vmcs_missions", "Missions on record, by state.", states);
    std::size_t held = 0;
    std::size_t vertices = 0;
    {
      const std::lock_guard<std::mutex> lock(roadmapsMutex);
      held = roadmaps.size();
      for (const auto& [k, e] : roadmaps) vertices += e->roadmap->vertices();
    }
    g.push_back({"vmcs_roadmaps", "Roadmaps kept for multi-query planners.", {{"", static_cast<double>(held)}}});
    g.push_back({"vmcs_roadmap_vertices", "Milestones in all kept roadmaps.", {{"", static_cast<double>(vertices)}}});
    g.push_back({"vmcs_maps_loaded", "Maps loaded.", {{"", static_cast<double>(maps.size())}}});
    g.push_back({"process_resident_memory_bytes",
                 "Resident memory of the server process.",
                 {{"", static_cast<double>(residentBytes())}}});
    g.push_back({"vmcs_uptime_seconds",
                 "Seconds since the server started.",
                 {{"", std::chrono::duration<double>(Clock::now() - startTime).count()}}});
    return metrics.exposition(g);
  }

  using Handler = std::function<Outcome(const httplib::Request&)>;

  /// Registers @p fn for (@p method, @p route): errors become JSON 4xx/5xx, every answer is counted.
  void on(const std::string& method, const std::string& route, const Handler& fn) {
    auto wrapped = [this, method, route, fn](const httplib::Request& req, httplib::Response& res) {
      const auto t0 = Clock::now();
      Outcome o;
      try {
        o = fn(req);
      } catch (const RequestError& e) {
        o = Outcome{e.status(), errorBody(e.status(), e.field(), e.what())};
      } catch (const std::exception& e) {
        o = Outcome{500, errorBody(500, "", std::string("internal error: ") + e.what())};
      }
      if (o.type.empty()) {
        sendJson(res, o.status, o.body);
      } else {
        res.status = o.status;
        res.set_content(o.text, o.type);
      }
      if (o.status == 503) res.set_header("Retry-After", "1");
      metrics.record(method, route, res.status, std::chrono::duration<double>(Clock::now() - t0).count());
    };
    // httplib matches regular expressions; our routes name {id} parts, turned into groups here.
    std::string pattern = route;
    for (std::size_t p; (p = pattern.find('{')) != std::string::npos;)
      pattern.replace(p, pattern.find('}', p) - p + 1, "([A-Za-z0-9_.-]+)");
    if (method == "GET") http.Get(pattern, wrapped);
    if (method == "POST") http.Post(pattern, wrapped);
    if (method == "DELETE") http.Delete(pattern, wrapped);
  }

  void routes() {
    on("GET", "/v1/health", [this](const httplib::Request&) {
      return Outcome{200, json{{"status", "ok"},
                               {"version", kVersion},
                               {"uptime_s", std::chrono::duration<double>(Clock::now() - startTime).count()},
                               {"maps_loaded", maps.size()},
                               {"workers", plans.workers()},
                               {"queue_depth", plans.depth()}}};
    });
    on("GET", "/v1/maps", [this](const httplib::Request&) {
      json list = json::array();
      for (const auto& e : maps.list()) list.push_back(entryJson(e));
      return Outcome{200, json{{"maps", list}}};
    });
    on("POST", "/v1/maps", [this](const httplib::Request& req) {
      const std::string type = req.get_header_value("Content-Type");
      MapStore::Entry e;
      if (type.rfind("application/octet-stream", 0) == 0) {
        // An uploaded .bt/.ot: its name and policy in the query string.
        if (req.body.size() > opt.maxUploadBytes)
          throw RequestError(413, "body",
                             "body: " + std::to_string(req.body.size()) + " bytes, expected at most " +
                                 std::to_string(opt.maxUploadBytes) + " (--max-upload-bytes)");
        if (!req.has_param("name"))
          throw RequestError(400, "name", "name: required in the query string (POST /v1/maps?name=NAME)");
        const std::string unknown = req.has_param("unknown") ? req.get_param_value("unknown") : "occupied";
        if (unknown != "occupied" && unknown != "free")
          throw RequestError(400, "unknown", "unknown: expected 'occupied' or 'free', got '" + unknown + "'");
        e = maps.upload(req.get_param_value("name"), req.body, mapping::parseUnknownPolicy(unknown));
      } else {
        const json j = parseBody(req, opt.maxBodyBytes);
        const std::string unknown = text(j, "unknown", "occupied");
        if (unknown != "occupied" && unknown != "free")
          throw RequestError(400, "unknown", "unknown: expected 'occupied' or 'free', got '" + unknown + "'");
        e = maps.load(text(j, "name", "", true), mapping::parseUnknownPolicy(unknown));
      }
      return Outcome{201, entryJson(e)};
    });
    on("DELETE", "/v1/maps/{name}", [this](const httplib::Request& req) {
      std::string name = req.matches[1];
      const std::string ext = name.size() > 3 ? name.substr(name.size() - 3) : "";
      if (ext == ".bt" || ext == ".ot") name.resize(name.size() - 3);  // loaded as "forest.bt", held as "forest"
      if (!maps.remove(name)) (void)maps.get(name, "name");            // throws the 404 listing what is loaded
      const std::lock_guard<std::mutex> lock(roadmapsMutex);
      roadmaps.remove_if([&](const auto& r) { return r.second->map == name; });
      return Outcome{200, json{{"name", name}, {"unloaded", true}}};
    });
    on("POST", "/v1/plan", [this](const httplib::Request& req) { return plan(parseBody(req, opt.maxBodyBytes)); });
    on("POST", "/v1/plan/batch",
       [this](const httplib::Request& req) { return batch(parseBody(req, opt.maxBodyBytes)); });
    on("POST", "/v1/missions", [this](const httplib::Request& req) { return submitMission(req); });
    on("GET", "/v1/missions", [this](const httplib::Request&) {
      return Outcome{200, json{{"missions", missions.list(100)}}};
    });
    on("GET", "/v1/missions/{id}", [this](const httplib::Request& req) {
      const std::string id = req.matches[1];
      auto j = missions.get(id);
      if (!j) throw RequestError(404, "id", "id: no mission '" + id + "' (GET /v1/missions lists them)");
      return Outcome{200, *j};
    });
    on("GET", "/v1/missions/{id}/timeseries", [this](const httplib::Request& req) {
      const std::string id = req.matches[1];
      auto csv = missions.timeseries(id);
      if (!csv) throw RequestError(404, "id", "id: no mission '" + id + "' (GET /v1/missions lists them)");
      if (csv->empty())
        throw RequestError(409, "id", "id: mission '" + id + "' is not done; its time series comes when it is");
      return Outcome{200, nullptr, *csv, "text/csv"};
    });
    on("DELETE", "/v1/missions/{id}", [this](const httplib::Request& req) {
      const std::string id = req.matches[1];
      auto state = missions.cancel(id);
      if (!state) throw RequestError(404, "id", "id: no mission '" + id + "' (GET /v1/missions lists them)");
      if (*state != "cancelling")
        throw RequestError(409, "id", "id: mission '" + id + "' has already ended (" + *state + "); nothing to cancel");
      return Outcome{202, json{{"id", id}, {"state", "cancelling"}}};
    });
    on("GET", "/v1/metrics", [this](const httplib::Request&) {
      return Outcome{200, nullptr, metricsText(), "text/plain; version=0.0.4"};
    });

    // Bearer token: every route but health needs it when one is set.
    http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (opt.token.empty() || req.path == "/v1/health") return httplib::Server::HandlerResponse::Unhandled;
      const std::string got = req.get_header_value("Authorization");
      const std::string want = "Bearer " + opt.token;
      unsigned diff = got.size() == want.size() ? 0U : 1U;  // compare in constant time
      for (std::size_t i = 0; i < std::min(got.size(), want.size()); ++i)
        diff |= static_cast<unsigned>(got[i] ^ want[i]);
      if (diff == 0) return httplib::Server::HandlerResponse::Unhandled;
      sendJson(res, 401, errorBody(401, "Authorization", "Authorization: expected 'Bearer <token>' (--token-file)"));
      res.set_header("WWW-Authenticate", "Bearer");
      metrics.record(req.method, "(unauthorized)", 401, 0.0);
      return httplib::Server::HandlerResponse::Handled;
    });
    // What no route answered (unknown path, a body over the limit httplib itself refused).
    http.set_error_handler(
        httplib::Server::HandlerWithResponse([this](const httplib::Request& req, httplib::Response& res) {
          if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;  // ours, already JSON
          const std::string msg = res.status == 404
                                      ? "no route " + req.method + " " + req.path + " (docs/service.md lists them)"
                                  : res.status == 413 ? "body: larger than the server accepts (--max-upload-bytes)"
                                                      : "bad request";
          sendJson(res, res.status, errorBody(res.status, res.status == 413 ? "body" : "path", msg));
          metrics.record(req.method, "(unmatched)", res.status, 0.0);
          return httplib::Server::HandlerResponse::Handled;
        }));
    http.set_exception_handler(
        [this](const httplib::Request& req, httplib::Response& res, const std::exception_ptr& /*what*/) {
          sendJson(res, 500, errorBody(500, "", "internal error"));
          metrics.record(req.method, "(exception)", 500, 0.0);
        });
    http.set_payload_max_length(std::max(opt.maxBodyBytes, opt.maxUploadBytes));
    http.set_keep_alive_max_count(100000);
    http.set_keep_alive_timeout(2);  // an idle keep-alive connection holds a thread (and delays a stop) this long
    http.set_tcp_nodelay(true);
    // Debian's cpp-httplib 0.11 listens with a backlog of 5: a burst of new connections beyond
    // it has its SYNs dropped and retried after 1 s. Keep the listening socket's descriptor
    // (this callback replaces httplib's default options, so SO_REUSEADDR is set here) and
    // raise the backlog after binding (listen() again on a listening socket sets it, Linux).
    http.set_socket_options([this](socket_t sock) {
      int yes = 1;
      (void)::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
      listenSocket = sock;
    });  // small JSON answers must not wait for delayed ACKs (Nagle: +40 ms each)
    const int threads = opt.connectionThreads;
    http.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  }
};

Server::Server(ServerOptions o) : impl_(std::make_unique<Impl>(std::move(o))) {}

Server::~Server() { stop(); }

void Server::start() {
  Impl& m = *impl_;
  if (m.started) return;
  if (m.opt.port == 0) {
    m.boundPort = m.http.bind_to_any_port(m.opt.host);
    if (m.boundPort <= 0) throw std::runtime_error("cannot bind " + m.opt.host + " on any port");
  } else {
    if (!m.http.bind_to_port(m.opt.host, m.opt.port))
      throw std::runtime_error("cannot bind " + m.opt.host + ":" + std::to_string(m.opt.port) +
                               " (in use, or not an address of this machine); try --port 0 for any free port");
    m.boundPort = m.opt.port;
  }
  if (m.listenSocket >= 0) (void)::listen(m.listenSocket, SOMAXCONN);
  m.started = true;
  m.listener = std::thread([&m] { m.http.listen_after_bind(); });
}

void Server::stop() {
  Impl& m = *impl_;
  if (m.stopped) return;
  m.stopped = true;
  // Missions first (new ones are refused, running ones are interrupted and recorded as such),
  // then the listener: it stops accepting and waits for the connections, whose plans finish.
  m.missions.shutdown();
  if (m.started) {
    m.http.stop();
    if (m.listener.joinable()) m.listener.join();
  }
  m.plans.shutdown();
}

void Server::loadMap(const std::string& name) {
  try {
    (void)impl_->maps.load(name, mapping::UnknownPolicy::Occupied);
  } catch (const RequestError& e) {
    throw mapping::InputError(std::string("--preload: ") + e.what());
  }
}

int Server::port() const { return impl_->boundPort; }

const ServerOptions& Server::options() const { return impl_->opt; }

}  // namespace vmcs::service
