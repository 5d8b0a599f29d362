#include "vmcs/service/router.hpp"

#include "job_queue.hpp"
#include "metrics.hpp"
#include "mission_store.hpp"

#include "vmcs/baselines/path_planner.hpp"
#include "vmcs/baselines/plan_request.hpp"
#include "vmcs/service/map_store.hpp"
#include "vmcs/swarm/map_info.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/schemes.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <future>
#include <list>
#include <sstream>
#include <thread>

namespace vmcs::service {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
namespace jf = baselines::json_fields;

constexpr const char* kVersion = "0.1.0";

bool isLoopback(const std::string& host) { return host == "127.0.0.1" || host == "::1" || host == "localhost"; }

char lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

bool equalNoCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) { return lower(x) == lower(y); });
}

/// A method for the metrics' labels: one of HTTP's own, anything else "OTHER" (a client
/// inventing methods must not grow the counters without bound).
std::string methodLabel(const std::string& m) {
  for (const char* known : {"GET", "POST", "PUT", "DELETE", "HEAD", "OPTIONS", "PATCH"})
    if (m == known) return m;
  return "OTHER";
}

int hexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/// %XX decoded (and '+' as a space in a query string); nullopt for a broken escape.
std::optional<std::string> percentDecode(std::string_view s, bool plusIsSpace) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%') {
      if (i + 2 >= s.size()) return std::nullopt;
      const int hi = hexDigit(s[i + 1]), lo = hexDigit(s[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else if (plusIsSpace && s[i] == '+') {
      out += ' ';
    } else {
      out += s[i];
    }
  }
  return out;
}

/// @p path's segments after the leading '/' ("/v1/maps/x": v1, maps, x).
std::vector<std::string> splitPath(const std::string& path) {
  std::vector<std::string> out;
  std::size_t i = 1;
  while (i <= path.size()) {
    const std::size_t slash = path.find('/', i);
    out.push_back(path.substr(i, slash == std::string::npos ? std::string::npos : slash - i));
    if (slash == std::string::npos) break;
    i = slash + 1;
  }
  return out;
}

/// A request target split into its decoded path and query parameters.
struct Target {
  std::string path;                   ///< decoded, for messages and the token's /v1/health
  std::vector<std::string> segments;  ///< split at the raw '/', then each decoded (%2F is no separator)
  std::vector<std::pair<std::string, std::string>> query;
};

Target splitTarget(const std::string& target) {
  if (target.empty() || target.front() != '/')
    throw RequestError(400, "path",
                       "path: expected a path starting with '/', got '" + mapping::quoteValue(target) + "'");
  const std::size_t q = target.find('?');
  Target t;
  const std::string_view raw = std::string_view(target).substr(0, q);
  const auto path = percentDecode(raw, false);
  if (!path) throw RequestError(400, "path", "path: a broken %-escape in '" + mapping::quoteValue(target) + "'");
  t.path = *path;
  for (const std::string& part : splitPath(std::string(raw)))
    t.segments.push_back(percentDecode(part, false).value_or(""));  // whole path decoded above: never empty here
  if (q == std::string::npos) return t;
  std::string_view rest = std::string_view(target).substr(q + 1);
  while (!rest.empty()) {
    const std::size_t amp = rest.find('&');
    const std::string_view part = rest.substr(0, amp);
    rest = amp == std::string_view::npos ? std::string_view() : rest.substr(amp + 1);
    if (part.empty()) continue;
    const std::size_t eq = part.find('=');
    const auto key = percentDecode(part.substr(0, eq), true);
    const auto value = percentDecode(eq == std::string_view::npos ? std::string_view() : part.substr(eq + 1), true);
    if (!key || !value)
      throw RequestError(400, "query", "query: a broken %-escape in '" + mapping::quoteValue(part) + "'");
    t.query.emplace_back(*key, *value);
  }
  return t;
}

/// The one error shape, and every JSON answer, written with invalid UTF-8 replaced (a name or
/// message holding such bytes still makes a 4xx, never an exception).
HttpResponse jsonAnswer(int status, const json& body) {
  HttpResponse r;
  r.status = status;
  r.body = body.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
  if (status == 503) r.headers.emplace_back("Retry-After", "1");
  return r;
}

json errorBody(int status, const std::string& field, const std::string& message) {
  return json{{"error", {{"status", status}, {"field", field}, {"message", message}}}};
}

/// A JSON request body: an object, nested at most @p maxDepth levels (checked while parsing,
/// before anything deeper is built), numbers within a double's range.
json parseJsonBody(const std::string& body, int maxDepth) {
  if (body.empty()) throw RequestError(400, "body", "body: expected a JSON object, got nothing");
  json j;
  try {
    j = json::parse(body, [maxDepth](int depth, json::parse_event_t event, json& /*value*/) {
      // depth counts the containers around this event: a container opening at depth d is
      // the (d+1)-th level.
      const bool opens = event == json::parse_event_t::object_start || event == json::parse_event_t::array_start;
      if (opens && depth >= maxDepth)
        throw RequestError(400, "body",
                           "body: expected JSON nested at most " + std::to_string(maxDepth) +
                               " levels deep (--max-json-depth), got deeper");
      return true;
    });
  } catch (const json::exception& e) {  // parse_error, out_of_range (a number like 1e400)
    throw RequestError(400, "body", "body: expected a JSON object; " + mapping::quoteValue(e.what(), 200));
  }
  if (!j.is_object()) throw RequestError(400, "body", "body: expected a JSON object, got " + jf::describe(j));
  return j;
}

/// A FieldError of the shared readers as the request's 400.
template <class Fn>
auto fields(Fn&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const baselines::FieldError& e) {
    throw RequestError(400, e.field(), e.what());
  }
}

/// Whether @p req's body is an uploaded map (Content-Type application/octet-stream, in any case).
bool isUpload(const HttpRequest& req) {
  const std::string type = req.header("Content-Type");
  constexpr std::string_view kOctets = "application/octet-stream";
  return type.size() >= kOctets.size() && equalNoCase(std::string_view(type).substr(0, kOctets.size()), kOctets);
}

/// A loaded map as GET and POST /v1/maps answer it: `vmcs map info --json` and how it was loaded.
json entryJson(const MapStore::Entry& e) {
  json j = swarm::mapInfoJson(*e.world);
  j["name"] = e.name;
  j["source"] = e.source;
  j["unknown"] = mapping::toString(e.world->unknownPolicy());
  j["load_time_s"] = e.loadSeconds;
  return j;
}

/// A refused start or goal is the client's error (422 naming the field); anything else is the answer.
std::optional<HttpResponse> endpointError(const baselines::PlanResult& r, const mapping::Environment& env,
                                          const baselines::Vec3& from, const baselines::Vec3& to, double radius,
                                          double snap, const std::string& prefix) {
  if (r.outcome != baselines::PlanStatus::InvalidStart && r.outcome != baselines::PlanStatus::InvalidGoal)
    return std::nullopt;
  const bool start = r.outcome == baselines::PlanStatus::InvalidStart;
  const std::string field = prefix + (start ? "from" : "to");
  return jsonAnswer(
      422, errorBody(422, field,
                     baselines::endpointMessage(env, start ? from : to, radius, field, "radius_m", snap, "snap_m")));
}

/// One route: METHOD and path segments ("{name}" matches one segment of [A-Za-z0-9_.-]).
struct Route {
  std::string method;
  std::string pattern;  ///< as in the docs and the metrics' labels
  std::vector<std::string> segments;
  /// The handler: the request, the path's {...} parts in order, the query parameters.
  std::function<HttpResponse(const HttpRequest&, const std::vector<std::string>&, const Target&)> fn;
};

bool segmentChars(const std::string& s) {
  return !s.empty() &&
         s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.-") == std::string::npos;
}

}  // namespace

std::string HttpRequest::header(std::string_view name) const {
  for (const auto& [k, v] : headers)
    if (equalNoCase(k, name)) return v;
  return {};
}

HttpResponse Router::error(int status, const std::string& field, const std::string& message) {
  return jsonAnswer(status, errorBody(status, field, message));
}

void validate(const ServerOptions& o) {
  if (o.port < 0 || o.port > 65535)
    throw std::invalid_argument("--port: expected 0 to 65535, got " + std::to_string(o.port));
  if (!isLoopback(o.host) && o.token.empty())
    throw std::invalid_argument("--host: binding '" + o.host +
                                "' (not loopback) needs --token-file: a bearer token every request must carry");
  if (o.mapDir.empty()) throw std::invalid_argument("--map-dir: required (the folder maps are loaded from)");
  if (o.dataDir.empty()) throw std::invalid_argument("--data-dir: required (the folder missions are kept in)");
  auto atLeast = [](long long v, long long lo, const char* flag) {
    if (v < lo)
      throw std::invalid_argument(std::string(flag) + ": expected at least " + std::to_string(lo) + ", got " +
                                  std::to_string(v));
  };
  if (o.workers < 0)
    throw std::invalid_argument("--workers: expected 0 (the number of cores) or more, got " +
                                std::to_string(o.workers));
  atLeast(o.queueCapacity, 1, "--queue");
  atLeast(o.missionQueueCapacity, 1, "--mission-queue");
  atLeast(o.missionRunners, 1, "--mission-runners");
  atLeast(o.maxConnections, 1, "--connections");
  atLeast(o.handlerThreads, 1, "--handlers");
  atLeast(o.maxBatchQueries, 1, "--max-batch");
  atLeast(o.maxMaps, 1, "--max-maps");
  atLeast(o.maxJsonDepth, 2, "--max-json-depth");
  atLeast(static_cast<long long>(o.maxHeaderBytes), 256, "--max-header-bytes");
  atLeast(static_cast<long long>(o.maxBodyBytes), 1, "--max-body-bytes");
  atLeast(static_cast<long long>(o.maxUploadBytes), 1, "--max-upload-bytes");
  if (o.maxRoadmapVertices < 1) throw std::invalid_argument("--max-roadmap-vertices: expected at least 1");
  auto positiveTime = [](double v, const char* flag) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string(flag) + ": expected a time > 0 s, got " + mapping::formatNumber(v));
  };
  positiveTime(o.requestTimeoutS, "--request-timeout");
  positiveTime(o.readTimeoutS, "--read-timeout");
  positiveTime(o.idleTimeoutS, "--idle-timeout");
  positiveTime(o.maxMissionWallS, "--max-mission-wall-s");
  if (!(o.maxMissionSeriesMb > 0.0) || !std::isfinite(o.maxMissionSeriesMb))
    throw std::invalid_argument("--max-mission-series-mb: expected a size > 0 MB, got " +
                                mapping::formatNumber(o.maxMissionSeriesMb));
  if (!baselines::kTimeBudgetRange.contains(o.maxPlanTimeS))
    throw std::invalid_argument("--max-plan-time: expected 0.001 to 3600 s, got " +
                                mapping::formatNumber(o.maxPlanTimeS));
}

struct Router::Impl {
  struct RoadmapEntry {
    std::shared_ptr<const mapping::OccupancyWorld> world;  // the roadmap plans in it: keep it alive
    std::string map;
    std::unique_ptr<baselines::Roadmap> roadmap;
    std::mutex mutex;                      // one query at a time per roadmap
    std::atomic<std::size_t> vertices{0};  // after its last batch, for /v1/metrics (read without the mutex)
  };

  ServerOptions opt;
  MapStore maps;
  MissionStore missions;
  JobQueue plans;
  mutable Metrics metrics;
  Clock::time_point startTime = Clock::now();
  std::atomic<bool> stopping{false};
  std::vector<Route> table;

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

  json body(const HttpRequest& req) const { return parseJsonBody(req.body, opt.maxJsonDepth); }

  /// Runs @p job on a planning worker and waits for it: 503 when --queue jobs already wait,
  /// 504 past the request time limit (the job then finishes unobserved; it ends within its
  /// planning budget).
  HttpResponse onWorker(std::function<HttpResponse()> job) {
    auto promise = std::make_shared<std::promise<HttpResponse>>();
    std::future<HttpResponse> done = promise->get_future();
    const bool queued = plans.trySubmit([promise, job = std::move(job)] {
      try {
        promise->set_value(job());
      } catch (const RequestError& e) {
        promise->set_value(error(e.status(), e.field(), e.what()));
      } catch (const std::exception& e) {
        promise->set_value(error(500, "", std::string("planning failed: ") + e.what()));
      }
    });
    if (!queued) {
      return error(503, "",
                   "the planning queue is full (" + std::to_string(plans.capacity()) +
                       " waiting, --queue) or the server is stopping; retry after the Retry-After seconds");
    }
    if (done.wait_for(std::chrono::duration<double>(opt.requestTimeoutS)) != std::future_status::ready) {
      return error(504, "",
                   "no answer within the request time limit of " + mapping::formatNumber(opt.requestTimeoutS) +
                       " s (--request-timeout)");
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

  baselines::PlanRequest planFields(const json& j) const {
    return fields([&] { return baselines::readPlanFields(j, {opt.maxPlanTimeS}); });
  }

  HttpResponse plan(const json& j) {
    baselines::PlanRequest q;
    std::string mapName;
    std::uint64_t seed = 1;
    fields([&] {
      jf::refuseUnknown(j, baselines::planFieldsAnd({"map", "from", "to", "seed"}));
      q = baselines::readPlanFields(j, {opt.maxPlanTimeS});
      mapName = jf::text(j, "map", "", true);
      q.from = jf::point(j, "from");
      q.to = jf::point(j, "to");
      seed = jf::seed(j, "seed");
      return 0;
    });
    const MapStore::Entry map = maps.get(mapName, "map");
    return onWorker([this, q, seed, map]() -> HttpResponse {
      const auto& world = *map.world;
      const baselines::PlanResult r = plannerFor(map, seed).plan(q);
      if (auto bad = endpointError(r, world, q.from, q.to, q.bodyRadius, q.snapRadius, "")) return *bad;
      metrics.recordPlan(q.planner, r.solved);
      json out = baselines::planResultJson(r);
      out["planner"] = q.planner;
      out["map"] = map.name;
      out["seed"] = seed;
      out["time_budget_s"] = q.timeBudget;
      return jsonAnswer(200, out);
    });
  }

  std::shared_ptr<RoadmapEntry> roadmapFor(const MapStore::Entry& map, const baselines::PlanRequest& q,
                                           std::uint64_t seed, bool& created) {
    std::ostringstream key;
    key.precision(17);
    key << map.name << '|' << map.world.get() << '|' << q.planner << '|' << q.bodyRadius << '|' << q.resolutionFactor
        << '|' << seed;
    for (const auto& [k, v] : q.params) key << '|' << k << '=' << v;
    auto find = [&]() -> std::shared_ptr<RoadmapEntry> {
      for (auto it = roadmaps.begin(); it != roadmaps.end(); ++it) {
        if (it->first != key.str()) continue;
        roadmaps.splice(roadmaps.begin(), roadmaps, it);  // most recently used first
        return roadmaps.front().second;
      }
      return nullptr;
    };
    {
      const std::lock_guard<std::mutex> lock(roadmapsMutex);
      if (auto e = find()) {
        created = false;
        return e;
      }
    }
    // Made outside the list's lock: a Roadmap's OMPL objects wait for OMPL's process-wide lock,
    // which another roadmap's long batch may hold, and /v1/metrics or DELETE must not wait too.
    auto e = std::make_shared<RoadmapEntry>();
    e->world = map.world;
    e->map = map.name;
    e->roadmap = std::make_unique<baselines::Roadmap>(*map.world, map.world->resolution(), q.planner, q.bodyRadius,
                                                      q.resolutionFactor, q.params, seed);
    std::vector<std::shared_ptr<RoadmapEntry>> evicted;  // destroyed after the lock (OMPL's lock again)
    {
      const std::lock_guard<std::mutex> lock(roadmapsMutex);
      if (auto other = find()) {  // another request made the same one meanwhile: use it
        created = false;
        evicted.push_back(std::move(e));
        return other;
      }
      roadmaps.emplace_front(key.str(), e);
      while (roadmaps.size() > opt.maxRoadmaps) {  // a holder keeps its entry alive
        evicted.push_back(std::move(roadmaps.back().second));
        roadmaps.pop_back();
      }
    }
    created = true;
    return e;
  }

  HttpResponse batch(const json& j) {
    baselines::PlanRequest q;
    std::string mapName;
    std::uint64_t seed = 1;
    bool reuse = true;
    std::vector<std::pair<baselines::Vec3, baselines::Vec3>> ends;
    fields([&] {
      jf::refuseUnknown(j, baselines::planFieldsAnd({"map", "seed", "keep_roadmap", "queries"}));
      q = baselines::readPlanFields(j, {opt.maxPlanTimeS});
      mapName = jf::text(j, "map", "", true);
      seed = jf::seed(j, "seed");
      reuse = jf::flag(j, "keep_roadmap", true);
      if (!j.contains("queries") || !j.at("queries").is_array() || j.at("queries").empty())
        throw baselines::FieldError("queries",
                                    "queries: expected a non-empty array of {\"from\": [x,y,z], \"to\": [x,y,z]}");
      const json& qs = j.at("queries");
      if (qs.size() > static_cast<std::size_t>(opt.maxBatchQueries))
        throw baselines::FieldError("queries", "queries: " + std::to_string(qs.size()) + " queries, expected at most " +
                                                   std::to_string(opt.maxBatchQueries) + " (--max-batch)");
      // The worst case must fit the request time limit: the answer comes in one piece.
      if (static_cast<double>(qs.size()) * q.timeBudget > opt.requestTimeoutS)
        throw baselines::FieldError(
            "queries", "queries: " + std::to_string(qs.size()) + " x time_s " + mapping::formatNumber(q.timeBudget) +
                           " s could take longer than the request time limit of " +
                           mapping::formatNumber(opt.requestTimeoutS) + " s (--request-timeout); send fewer queries");
      for (std::size_t i = 0; i < qs.size(); ++i) {
        const std::string prefix = "queries[" + std::to_string(i) + "].";
        if (!qs[i].is_object())
          throw baselines::FieldError(prefix.substr(0, prefix.size() - 1),
                                      prefix.substr(0, prefix.size() - 1) +
                                          ": expected {\"from\": [x,y,z], \"to\": [x,y,z]}, got " +
                                          jf::describe(qs[i]));
        jf::refuseUnknown(qs[i], {"from", "to"}, prefix);
        ends.emplace_back(jf::point(qs[i], "from", prefix), jf::point(qs[i], "to", prefix));
      }
      return 0;
    });
    const MapStore::Entry map = maps.get(mapName, "map");
    return onWorker([this, q, seed, map, ends, reuse]() -> HttpResponse {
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
          const baselines::PlanResult r =
              entry->roadmap->plan(ends[i].first, ends[i].second, q.timeBudget, q.simplify, q.snapRadius);
          entry->vertices = entry->roadmap->vertices();  // also when a refused end ends the batch below
          if (auto bad = endpointError(r, world, ends[i].first, ends[i].second, q.bodyRadius, q.snapRadius,
                                       "queries[" + std::to_string(i) + "]."))
            return *bad;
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
          if (auto bad = endpointError(r, world, one.from, one.to, q.bodyRadius, q.snapRadius,
                                       "queries[" + std::to_string(i) + "]."))
            return *bad;
          metrics.recordPlan(q.planner, r.solved);
          results.push_back(baselines::planResultJson(r));
        }
      }
      std::size_t solved = 0;
      for (const auto& r : results) solved += r["solved"].get<bool>() ? 1 : 0;
      return jsonAnswer(200, json{{"map", map.name},
                                  {"planner", q.planner},
                                  {"seed", seed},
                                  {"solved", solved},
                                  {"queries", results.size()},
                                  {"total_time_s", std::chrono::duration<double>(Clock::now() - t0).count()},
                                  {"roadmap", roadmapInfo},
                                  {"results", results}});
    });
  }

  HttpResponse submitMission(const HttpRequest& req) {
    if (req.body.empty())
      throw RequestError(400, "body",
                         "body: expected a scenario (YAML or JSON, the schema of docs/scenario-reference.md)");
    swarm::Scenario s;
    try {
      s = swarm::parseScenario(req.body, "scenario");
    } catch (const mapping::InputError& e) {
      throw RequestError(400, "scenario", e.what());
    }
    // A map a scenario names is a loaded map (uploaded or from --map-dir: the mission runs in
    // that very world, fitted here, so what cannot work is refused now) or else a map name in
    // --map-dir, never a path (nothing outside it is read; the mission loads and fits it).
    std::shared_ptr<const mapping::OccupancyWorld> world;
    if (!s.world.map.empty()) {
      const std::optional<MapStore::Entry> loaded = maps.find(s.world.map);
      if (loaded && s.world.bounds && loaded->source != "map-dir")
        throw RequestError(400, "world.bounds_m",
                           "scenario: world.bounds_m: the uploaded map '" + mapping::quoteValue(s.world.map) +
                               "' is used as uploaded; expected no world.bounds_m (crop the map before uploading)");
      if (loaded && !s.world.bounds) {
        const bool occupied = loaded->world->unknownPolicy() == mapping::UnknownPolicy::Occupied;
        if (occupied != s.world.unknownIsOccupied)
          throw RequestError(400, "world.unknown",
                             "scenario: world.unknown: map '" + mapping::quoteValue(s.world.map) +
                                 "' is loaded with unknown = " + mapping::toString(loaded->world->unknownPolicy()) +
                                 "; expected world.unknown: " + mapping::toString(loaded->world->unknownPolicy()) +
                                 " (or load the map again under another name with the other policy)");
        world = loaded->world;
      } else {
        s.world.map = maps.resolve(s.world.map, "world.map").string();
      }
    }
    if (!s.world.sensingPrior.empty())
      s.world.sensingPrior = maps.resolve(s.world.sensingPrior, "world.sensing_prior").string();
    // The server's budgets for one mission: its wall time (the mission ends there, end_reason
    // wall_budget) and the memory of its time series.
    if (s.time.maxWall == 0.0 || s.time.maxWall > opt.maxMissionWallS) s.time.maxWall = opt.maxMissionWallS;
    try {
      if (world)
        swarm::fitToWorld(s, *world);  // validates too
      else
        s.validate();
    } catch (const std::invalid_argument& e) {
      throw RequestError(400, "scenario", std::string("scenario: ") + e.what());
    } catch (const mapping::InputError& e) {  // the fit's ScenarioError: the field, then the map
      throw RequestError(400, "scenario", std::string("scenario: ") + e.what());
    }
    const double seriesMb = static_cast<double>(swarm::estimatedSeriesBytes(s)) / 1048576.0;
    if (seriesMb > opt.maxMissionSeriesMb)
      throw RequestError(400, "scenario",
                         "scenario: time: the time series would take about " + mapping::formatNumber(seriesMb) +
                             " MB, expected at most " + mapping::formatNumber(opt.maxMissionSeriesMb) +
                             " MB (--max-mission-series-mb); raise time.sample_interval_s or "
                             "time.uv_sample_interval_s, or shorten time.timeout_s");
    if (!swarm::SchemeRegistry::global().contains(s.scheme))
      throw RequestError(400, "scheme",
                         "scenario: scheme: expected one of " + swarm::SchemeRegistry::global().names() + ", got '" +
                             mapping::quoteValue(s.scheme) + "'");
    const auto id = missions.submit(s, req.body, world);
    if (!id)
      return error(503, "",
                   "the mission queue is full (--mission-queue) or the server is stopping; retry after the "
                   "Retry-After seconds");
    return jsonAnswer(202, json{{"id", *id}, {"state", "queued"}, {"href", "/v1/missions/" + *id}});
  }

  HttpResponse loadOrUpload(const HttpRequest& req, const Target& t) {
    MapStore::Entry e;
    auto unknownPolicy = [](const std::string& unknown) {
      if (unknown != "occupied" && unknown != "free")
        throw RequestError(400, "unknown",
                           "unknown: expected 'occupied' or 'free', got '" + mapping::quoteValue(unknown) + "'");
      return mapping::parseUnknownPolicy(unknown);
    };
    if (isUpload(req)) {
      // An uploaded .bt/.ot: its name and policy in the query string.
      std::optional<std::string> name;
      std::string unknown = "occupied";
      for (const auto& [k, v] : t.query) {
        if (k == "name" && !name)
          name = v;
        else if (k == "unknown")
          unknown = v;
        else
          throw RequestError(400, k == "name" ? "name" : "query",
                             k == "name" ? "name: given twice in the query string"
                                         : "query: unknown parameter '" + mapping::quoteValue(k) +
                                               "' (expected name and unknown: POST /v1/maps?name=NAME&unknown=free)");
      }
      if (!name) throw RequestError(400, "name", "name: required in the query string (POST /v1/maps?name=NAME)");
      e = maps.upload(*name, req.body, unknownPolicy(unknown));
    } else {
      const json j = body(req);
      std::string name, unknown;
      fields([&] {
        jf::refuseUnknown(j, {"name", "unknown"});
        name = jf::text(j, "name", "", true);
        unknown = jf::text(j, "unknown", "occupied");
        return 0;
      });
      e = maps.load(name, unknownPolicy(unknown));
    }
    return jsonAnswer(201, entryJson(e));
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
      for (const auto& [k, e] : roadmaps) vertices += e->vertices.load();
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

  using Handler = std::function<HttpResponse(const HttpRequest&, const std::vector<std::string>&, const Target&)>;
  void on(const std::string& method, const std::string& pattern, Handler fn) {
    table.push_back({method, pattern, splitPath(pattern), std::move(fn)});
  }

  void routes() {
    using Args = const std::vector<std::string>&;
    on("GET", "/v1/health", [this](const HttpRequest&, Args, const Target&) {
      return jsonAnswer(200, json{{"status", "ok"},
                                  {"version", kVersion},
                                  {"uptime_s", std::chrono::duration<double>(Clock::now() - startTime).count()},
                                  {"maps_loaded", maps.size()},
                                  {"workers", plans.workers()},
                                  {"queue_depth", plans.depth()}});
    });
    on("GET", "/v1/maps", [this](const HttpRequest&, Args, const Target&) {
      json list = json::array();
      for (const auto& e : maps.list()) list.push_back(entryJson(e));
      return jsonAnswer(200, json{{"maps", list}});
    });
    on("POST", "/v1/maps", [this](const HttpRequest& req, Args, const Target& t) { return loadOrUpload(req, t); });
    on("DELETE", "/v1/maps/{name}", [this](const HttpRequest&, Args a, const Target&) {
      // The name as held first (an upload may be called "x.bt"), then without the extension
      // (a map loaded as "forest.bt" is held as "forest").
      std::string name = a[0];
      const std::string ext = name.size() > 3 ? name.substr(name.size() - 3) : "";
      if (!maps.remove(name)) {
        if (ext == ".bt" || ext == ".ot") name.resize(name.size() - 3);
        if (!maps.remove(name)) (void)maps.get(a[0], "name");  // throws the 404 listing what is loaded
      }
      std::vector<std::shared_ptr<RoadmapEntry>> gone;  // destroyed after the lock (they take OMPL's)
      {
        const std::lock_guard<std::mutex> lock(roadmapsMutex);
        for (auto it = roadmaps.begin(); it != roadmaps.end();) {
          if (it->second->map != name) {
            ++it;
            continue;
          }
          gone.push_back(std::move(it->second));
          it = roadmaps.erase(it);
        }
      }
      return jsonAnswer(200, json{{"name", name}, {"unloaded", true}});
    });
    on("POST", "/v1/maps/{name}/query", [this](const HttpRequest& req, Args a, const Target&) {
      // `vmcs map query --json` of a loaded map: does a body fit at the point, and if not why.
      const json j = body(req);
      baselines::Vec3 p = baselines::Vec3::Zero();
      double radius = 0.5;
      fields([&] {
        jf::refuseUnknown(j, {"point", "radius_m"});
        p = jf::point(j, "point");
        radius = jf::number(j, "radius_m", 0.5, baselines::kBodyRadiusRange, "m");
        return 0;
      });
      const MapStore::Entry map = maps.get(a[0], "name");
      json out = swarm::pointQueryJson(*map.world, p, radius);
      out["map"] = a[0];
      return jsonAnswer(200, out);
    });
    on("POST", "/v1/plan", [this](const HttpRequest& req, Args, const Target&) { return plan(body(req)); });
    on("POST", "/v1/plan/batch", [this](const HttpRequest& req, Args, const Target&) { return batch(body(req)); });
    on("POST", "/v1/missions", [this](const HttpRequest& req, Args, const Target&) { return submitMission(req); });
    on("GET", "/v1/missions", [this](const HttpRequest&, Args, const Target&) {
      return jsonAnswer(200, json{{"missions", missions.list(100)}});
    });
    on("GET", "/v1/missions/{id}", [this](const HttpRequest&, Args a, const Target&) {
      auto j = missions.get(a[0]);
      if (!j)
        throw RequestError(404, "id",
                           "id: no mission '" + mapping::quoteValue(a[0]) + "' (GET /v1/missions lists them)");
      return jsonAnswer(200, *j);
    });
    on("GET", "/v1/missions/{id}/timeseries", [this](const HttpRequest&, Args a, const Target&) {
      auto csv = missions.timeseries(a[0]);
      if (!csv)
        throw RequestError(404, "id",
                           "id: no mission '" + mapping::quoteValue(a[0]) + "' (GET /v1/missions lists them)");
      if (csv->empty())
        throw RequestError(
            409, "id", "id: mission '" + mapping::quoteValue(a[0]) + "' is not done; its time series comes when it is");
      HttpResponse r;
      r.contentType = "text/csv";
      r.body = std::move(*csv);
      return r;
    });
    on("DELETE", "/v1/missions/{id}", [this](const HttpRequest&, Args a, const Target&) {
      auto state = missions.cancel(a[0]);
      if (!state)
        throw RequestError(404, "id",
                           "id: no mission '" + mapping::quoteValue(a[0]) + "' (GET /v1/missions lists them)");
      if (*state != "cancelling")
        throw RequestError(
            409, "id",
            "id: mission '" + mapping::quoteValue(a[0]) + "' has already ended (" + *state + "); nothing to cancel");
      return jsonAnswer(202, json{{"id", a[0]}, {"state", "cancelling"}});
    });
    on("GET", "/v1/metrics", [this](const HttpRequest&, Args, const Target&) {
      HttpResponse r;
      r.contentType = "text/plain; version=0.0.4";
      r.body = metricsText();
      return r;
    });
  }

  /// The route @p t names and its {...} parts; nullptr when none does.
  const Route* match(const std::string& method, const Target& t, std::vector<std::string>& args) const {
    const std::vector<std::string>& parts = t.segments;
    for (const Route& r : table) {
      if (r.method != method || r.segments.size() != parts.size()) continue;
      args.clear();
      bool ok = true;
      for (std::size_t i = 0; ok && i < parts.size(); ++i) {
        if (!r.segments[i].empty() && r.segments[i].front() == '{') {
          ok = segmentChars(parts[i]);
          args.push_back(parts[i]);
        } else {
          ok = r.segments[i] == parts[i];
        }
      }
      if (ok) return &r;
    }
    return nullptr;
  }

  /// The token check, the route and the body limit: nullopt when the request may go on.
  std::optional<HttpResponse> refuse(const HttpRequest& req, const Target& t, const Route*& route,
                                     std::vector<std::string>& args, std::size_t& limit) const {
    if (!opt.token.empty() && t.path != "/v1/health") {
      const std::string got = req.header("Authorization");
      const std::string want = "Bearer " + opt.token;
      unsigned diff = got.size() == want.size() ? 0U : 1U;  // compare in constant time
      for (std::size_t i = 0; i < std::min(got.size(), want.size()); ++i)
        diff |= static_cast<unsigned>(got[i] ^ want[i]);
      if (diff != 0) {
        HttpResponse r = error(401, "Authorization", "Authorization: expected 'Bearer <token>' (--token-file)");
        r.headers.emplace_back("WWW-Authenticate", "Bearer");
        return r;
      }
    }
    route = match(req.method, t, args);
    if (route == nullptr)
      return error(404, "path",
                   "no route " + mapping::quoteValue(req.method, 16) + " " + mapping::quoteValue(t.path, 80) +
                       " (docs/service.md lists them)");
    const bool upload = route->pattern == "/v1/maps" && isUpload(req);
    // Query parameters only where a route takes them (an upload's name and unknown).
    if (!upload && !t.query.empty())
      return error(400, "query",
                   "query: unknown parameter '" + mapping::quoteValue(t.query.front().first) + "' (" + route->pattern +
                       " takes none)");
    limit = upload ? opt.maxUploadBytes : opt.maxBodyBytes;
    const char* flag = upload ? "--max-upload-bytes" : "--max-body-bytes";
    const std::string length = req.header("Content-Length");
    std::size_t declared = req.body.size();
    if (!length.empty()) {
      try {
        std::size_t used = 0;
        declared = std::max<std::size_t>(declared, std::stoull(length, &used));
        if (used != length.size()) declared = limit + 1;
      } catch (const std::exception&) {
        declared = limit + 1;
      }
    }
    if (declared > limit)
      return error(413, "body",
                   "body: " + (length.empty() ? std::to_string(req.body.size()) : mapping::quoteValue(length, 24)) +
                       " bytes, expected at most " + std::to_string(limit) + " (" + flag + ")");
    return std::nullopt;
  }
};

Router::Router(ServerOptions o) : impl_(std::make_unique<Impl>(std::move(o))) {}

Router::~Router() { shutdown(); }

namespace {
/// The route label of an answer in /v1/metrics.
std::string labelOf(const Route* route, int status) {
  if (status == 401) return "(unauthorized)";
  return route != nullptr ? route->pattern : "(unmatched)";
}
}  // namespace

Admission Router::admit(const HttpRequest& head) const {
  Admission a;
  const Route* route = nullptr;
  try {
    const Target t = splitTarget(head.target);
    std::vector<std::string> args;
    a.refuse = impl_->refuse(head, t, route, args, a.bodyLimit);
  } catch (const RequestError& e) {
    a.refuse = error(e.status(), e.field(), e.what());
  }
  if (a.refuse)
    impl_->metrics.record(methodLabel(head.method), labelOf(route, a.refuse->status), a.refuse->status, 0.0);
  return a;
}

HttpResponse Router::handle(const HttpRequest& req) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  const Route* route = nullptr;
  HttpResponse out;
  try {
    const Target t = splitTarget(req.target);
    std::vector<std::string> args;
    std::size_t limit = 0;
    if (auto refused = m.refuse(req, t, route, args, limit)) {
      out = std::move(*refused);
    } else {
      if (m.stopping)
        out = error(503, "", "the server is stopping; retry after the Retry-After seconds");
      else
        out = route->fn(req, args, t);
    }
  } catch (const RequestError& e) {
    out = error(e.status(), e.field(), e.what());
  } catch (const baselines::FieldError& e) {
    out = error(400, e.field(), e.what());
  } catch (const std::exception& e) {
    out = error(500, "", std::string("internal error: ") + e.what());
  } catch (...) {
    out = error(500, "", "internal error");
  }
  m.metrics.record(methodLabel(req.method), labelOf(route, out.status), out.status,
                   std::chrono::duration<double>(Clock::now() - t0).count());
  return out;
}

void Router::recordTransport(const std::string& method, int status) const {
  impl_->metrics.record(methodLabel(method), "(transport)", status, 0.0);
}

void Router::loadMap(const std::string& name) {
  try {
    (void)impl_->maps.load(name, mapping::UnknownPolicy::Occupied);
  } catch (const RequestError& e) {
    throw mapping::InputError(std::string("--preload: ") + e.what());
  }
}

void Router::shutdown() {
  Impl& m = *impl_;
  if (m.stopping.exchange(true)) return;
  m.missions.shutdown();  // new ones are refused, running ones are interrupted and recorded as such
  m.plans.shutdown();     // what is queued still runs: its connections get their answers
}

const ServerOptions& Router::options() const { return impl_->opt; }

}  // namespace vmcs::service
