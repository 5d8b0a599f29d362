// The planning service against a real server on an ephemeral loopback port: every endpoint,
// bad requests, concurrent clients (their answers held to a serial PathPlanner, the oracle),
// a full queue, cancellation, a restart with persisted results and a shutdown while busy.
#include "vmcs/baselines/path_planner.hpp"
#include "vmcs/baselines/registry.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/service/server.hpp"
#include "vmcs/swarm/map_info.hpp"
#include "vmcs/swarm/mission.hpp"

#include "service_harness.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <sqlite3.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <thread>

namespace {

using namespace service_test;

json waitMission(httplib::Client& c, const std::string& id, const std::set<std::string>& until, double maxS = 120) {
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    auto r = c.Get(("/v1/missions/" + id).c_str());
    EXPECT_TRUE(r && r->status == 200);
    const json j = body(r);
    if (until.count(j["state"].get<std::string>()) != 0) return j;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > maxS) return j;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

const char* kSmallMission = "uvs: {count: 4}\nmission: {targets: 3}\ntime: {timeout_s: 30}\nseed: 7\n";
// Targets keep coming until the time limit: runs for minutes unless cancelled.
// (Sampled sparsely: its time series must fit the server's --max-mission-series-mb.)
const char* kLongMission =
    "uvs: {count: 20}\nmission: {schedule: continuous, interval_s: 2}\n"
    "time: {timeout_s: 100000, sample_interval_s: 10, uv_sample_interval_s: 100}\n";

TEST(Service, HealthAndMapsLoadListAndUnload) {
  Harness h;
  auto c = h.client();
  auto health = c.Get("/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(body(health)["status"], "ok");
  const json loaded = post(c, "/v1/maps", {{"name", "boxes"}});
  EXPECT_EQ(loaded["_status"], 201);
  EXPECT_EQ(loaded["name"], "boxes");
  EXPECT_DOUBLE_EQ(loaded["resolution_m"].get<double>(),
                   vmcs::mapping::OccupancyWorld::load((kMaps / "boxes.bt").string())->resolution());
  EXPECT_EQ(post(c, "/v1/maps", {{"name", "boxes.bt"}})["_status"], 201);  // the same map: returned again
  const json list = body(c.Get("/v1/maps"));
  ASSERT_EQ(list["maps"].size(), 1U);
  EXPECT_EQ(list["maps"][0]["name"], "boxes");
  expectError(post(c, "/v1/maps", {{"name", "boxes"}, {"unknown", "free"}}), 409, "unknown");
  EXPECT_EQ(c.Delete("/v1/maps/boxes.bt")->status, 200);  // the name it was loaded by
  EXPECT_EQ(c.Delete("/v1/maps/boxes")->status, 404);
  EXPECT_TRUE(body(c.Get("/v1/maps"))["maps"].empty());
}

TEST(Service, MapNamesNeverLeaveTheMapFolder) {
  ScratchDir maps("maps");
  fs::copy_file(kMaps / "boxes.bt", maps.path() / "boxes.bt");
  ScratchDir outside("outside");
  fs::copy_file(kMaps / "urban.bt", outside.path() / "urban.bt");
  fs::create_symlink(outside.path() / "urban.bt", maps.path() / "escape.bt");  // leads out
  ServerOptions o;
  o.mapDir = maps.path();
  Harness h(o);
  auto c = h.client();
  for (const std::string bad : {"../outside/urban", "/etc/hostname", "a/b", "..", ".hidden", ""})
    expectError(post(c, "/v1/maps", {{"name", bad}}), 400, "name");
  expectError(post(c, "/v1/maps", {{"name", "escape"}}), 400, "name");
  expectError(post(c, "/v1/maps", {{"name", "missing"}}), 404, "name");
  EXPECT_EQ(post(c, "/v1/maps", {{"name", "boxes"}})["_status"], 201);
  expectError(post(c, "/v1/maps", json::object()), 400, "name");       // required field
  expectError(post(c, "/v1/maps", {{"nome", "boxes"}}), 400, "nome");  // unknown fields are refused, named
  expectError(post(c, "/v1/maps", {{"name", 3}}), 400, "name");
}

TEST(Service, UploadedMapsAreCheckedLikeFiles) {
  ServerOptions o;
  o.maxUploadBytes = 4U << 20;
  Harness h(o);
  auto c = h.client();
  std::ifstream f(kMaps / "boxes.bt", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  auto r = c.Post("/v1/maps?name=mine", bytes, "application/octet-stream");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 201) << r->body;
  EXPECT_EQ(body(r)["source"], "upload");
  r = c.Post("/v1/maps?name=mine", bytes, "application/octet-stream");
  EXPECT_EQ(r->status, 409);
  r = c.Post("/v1/maps?name=junk", std::string("# Octomap OcTree binary file\nnot a tree"), "application/octet-stream");
  EXPECT_EQ(r->status, 422);
  EXPECT_EQ(body(r)["error"]["field"], "body");
  r = c.Post("/v1/maps?name=big", std::string(5U << 20, 'x'), "application/octet-stream");
  EXPECT_EQ(r->status, 413);
  EXPECT_EQ(c.Get("/v1/health")->status, 200);
}

TEST(Service, PlanAnswersWhatPathPlannerAnswersAndNamesEveryBadField) {
  Harness h;
  auto c = h.client();
  ASSERT_EQ(post(c, "/v1/maps", {{"name", "forest"}})["_status"], 201);
  const json q{{"map", "forest"}, {"from", {5, 5, 2}}, {"to", {90, 90, 5}}, {"seed", 3}};
  const json r = post(c, "/v1/plan", q);
  ASSERT_EQ(r["_status"], 200) << r.dump();
  ASSERT_TRUE(r["solved"].get<bool>());
  // The oracle: the library called directly with the same request and seed.
  const auto world = vmcs::mapping::OccupancyWorld::load((kMaps / "forest.bt").string());
  vmcs::baselines::PathPlanner planner(*world, world->resolution(), 3);
  vmcs::baselines::PlanRequest pq;
  pq.from = {5, 5, 2};
  pq.to = {90, 90, 5};
  const auto want = planner.plan(pq);
  ASSERT_EQ(r["waypoints_m"].size(), want.waypoints.size());
  for (std::size_t i = 0; i < want.waypoints.size(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r["waypoints_m"][i][k].get<double>(), want.waypoints[i][k]);
  EXPECT_EQ(r["path_length_m"].get<double>(), want.length);

  auto bad = [&](json j, const std::string& key, const json& value) {
    j[key] = value;
    return post(c, "/v1/plan", j);
  };
  expectError(bad(q, "from", {5, "x", 2}), 400, "from");
  expectError(bad(q, "from", {5, 5}), 400, "from");
  expectError(bad(q, "to", {1e308, 5, 5}), 422, "to");  // finite, but outside the map
  expectError(bad(q, "from", {-50, 5, 2}), 422, "from");
  expectError(bad(q, "planner", "RRTNope"), 400, "planner");
  expectError(bad(q, "time_s", "fast"), 400, "time_s");
  expectError(bad(q, "time_s", 0), 400, "time_s");
  expectError(bad(q, "time_s", 99), 400, "time_s");  // above --max-plan-time
  expectError(bad(q, "radius_m", -1), 400, "radius_m");
  expectError(bad(q, "seed", -1), 400, "seed");
  expectError(bad(q, "map", "nowhere"), 404, "map");
  expectError(bad(q, "params", {{"no_such_param", 1}}), 400, "params.no_such_param");
  expectError(bad(q, "params", {{"range", "wide"}}), 400, "params.range");
  expectError(bad(q, "simplify", "yes"), 400, "simplify");
  expectError(bad(q, "snap_m", -1), 400, "snap_m");
  expectError(bad(q, "snap_m", 11), 400, "snap_m");
  // A start just outside the box: refused with the point that would work, or snapped to it.
  json outside = q;
  outside["from"] = {-0.3, 5, 2};
  const json refused = post(c, "/v1/plan", outside);
  expectError(refused, 422, "from");
  EXPECT_NE(refused["error"]["message"].get<std::string>().find("; the nearest valid point is "), std::string::npos)
      << refused.dump();
  outside["snap_m"] = 2.0;
  const json snapped = post(c, "/v1/plan", outside);
  ASSERT_EQ(snapped["_status"], 200) << snapped.dump();
  ASSERT_TRUE(snapped["solved"].get<bool>());
  ASSERT_TRUE(snapped["snapped_from_m"].is_array()) << snapped.dump();
  EXPECT_EQ(snapped["waypoints_m"][0], snapped["snapped_from_m"]);
  EXPECT_TRUE(snapped["snapped_to_m"].is_null());
  outside["snap_m"] = 0.1;
  const json tooFar = post(c, "/v1/plan", outside);
  expectError(tooFar, 422, "from");
  EXPECT_NE(tooFar["error"]["message"].get<std::string>().find("; no valid point within 0.1 m (snap_m)"),
            std::string::npos)
      << tooFar.dump();
  json noTo = q;
  noTo.erase("to");
  expectError(post(c, "/v1/plan", noTo), 400, "to");
  auto malformed = c.Post("/v1/plan", "{\"map\": \"forest\", \"from\": [1, 2,", "application/json");
  EXPECT_EQ(malformed->status, 400);
  EXPECT_EQ(body(malformed)["error"]["field"], "body");
  EXPECT_EQ(c.Post("/v1/plan", "[1, 2]", "application/json")->status, 400);
  EXPECT_EQ(c.Post("/v1/plan", "{\"x\": NaN}", "application/json")->status, 400);
  EXPECT_EQ(c.Get("/v1/no/such/route")->status, 404);
  // Still serving, and the same answer again for the same seed.
  const json again = post(c, "/v1/plan", q);
  EXPECT_EQ(again["waypoints_m"], r["waypoints_m"]);
}

TEST(Service, APointQueryAnswersWhatTheLibraryAnswers) {
  Harness h;
  auto c = h.client();
  ASSERT_EQ(post(c, "/v1/maps", {{"name", "forest"}})["_status"], 201);
  const auto world = vmcs::mapping::OccupancyWorld::load((kMaps / "forest.bt").string());
  for (const auto& [p, r] : std::vector<std::pair<vmcs::mapping::Vec3, double>>{
           {{50, 50, 25}, 0.5}, {{-3, 50, 25}, 0.5}, {{50, 50, 49.8}, 0.5}, {{5, 5, 2}, 2.0}}) {
    json got = post(c, "/v1/maps/forest/query", {{"point", {p.x(), p.y(), p.z()}}, {"radius_m", r}});
    ASSERT_EQ(got["_status"], 200) << got.dump();
    EXPECT_EQ(got["map"], "forest");
    got.erase("_status");
    got.erase("map");
    EXPECT_EQ(got, vmcs::swarm::pointQueryJson(*world, p, r));
  }
  const json outside = post(c, "/v1/maps/forest/query", {{"point", {-3, 50, 25}}});
  EXPECT_EQ(outside["reason"], "3 m outside the map's box on x") << outside.dump();
  expectError(post(c, "/v1/maps/forest/query", {{"point", {1, 2}}}), 400, "point");
  expectError(post(c, "/v1/maps/forest/query", {{"point", {1, 2, 3}}, {"radius_m", -1}}), 400, "radius_m");
  expectError(post(c, "/v1/maps/forest/query", {{"point", {1, 2, 3}}, {"zzz", 1}}), 400, "zzz");
  expectError(post(c, "/v1/maps/nosuch/query", {{"point", {1, 2, 3}}}), 404, "name");
}

TEST(Service, ConcurrentClientsGetTheSerialAnswers) {
  ServerOptions o;
  o.workers = 2;
  Harness h(o);
  auto c0 = h.client();
  ASSERT_EQ(post(c0, "/v1/maps", {{"name", "forest"}})["_status"], 201);
  const auto world = vmcs::mapping::OccupancyWorld::load((kMaps / "forest.bt").string());
  // Endpoints valid for the body, and what a serial PathPlanner answers for each (seed k).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  vmcs::baselines::PathPlanner checker(*world, world->resolution(), 1);
  auto sample = [&] {
    vmcs::mapping::Vec3 p;
    do p = world->bounds().min + world->bounds().size().cwiseProduct(vmcs::mapping::Vec3(u(rng), u(rng), u(rng)));
    while (!checker.valid(p, 0.5));
    return p;
  };
  constexpr int kQueries = 48;
  std::vector<json> requests;
  std::vector<std::vector<vmcs::mapping::Vec3>> expected;
  for (int k = 0; k < kQueries; ++k) {
    vmcs::baselines::PlanRequest q;
    q.from = sample();
    q.to = sample();
    vmcs::baselines::PathPlanner serial(*world, world->resolution(), static_cast<std::uint64_t>(k));
    expected.push_back(serial.plan(q).waypoints);
    requests.push_back({{"map", "forest"},
                        {"from", {q.from.x(), q.from.y(), q.from.z()}},
                        {"to", {q.to.x(), q.to.y(), q.to.z()}},
                        {"seed", k}});
  }
  std::vector<json> answers(kQueries);
  std::vector<std::thread> clients;
  for (int t = 0; t < 6; ++t) {
    clients.emplace_back([&, t] {
      auto c = h.client();
      c.set_keep_alive(true);
      for (int k = t; k < kQueries; k += 6)
        answers[static_cast<std::size_t>(k)] = post(c, "/v1/plan", requests[static_cast<std::size_t>(k)]);
    });
  }
  for (auto& t : clients) t.join();
  for (int k = 0; k < kQueries; ++k) {
    const json& a = answers[static_cast<std::size_t>(k)];
    ASSERT_EQ(a["_status"], 200) << a.dump();
    ASSERT_EQ(a["waypoints_m"].size(), expected[static_cast<std::size_t>(k)].size()) << "query " << k;
    for (std::size_t i = 0; i < expected[static_cast<std::size_t>(k)].size(); ++i)
      for (int d = 0; d < 3; ++d)
        EXPECT_EQ(a["waypoints_m"][i][d].get<double>(), expected[static_cast<std::size_t>(k)][i][d]) << "query " << k;
  }
}

TEST(Service, BatchKeepsAPrmRoadmapAcrossRequestsUntilTheMapGoes) {
  Harness h;
  auto c = h.client();
  ASSERT_EQ(post(c, "/v1/maps", {{"name", "boxes"}})["_status"], 201);
  const json queries =
      json::array({json{{"from", {5, 5, 3}}, {"to", {90, 90, 5}}}, json{{"from", {90, 10, 3}}, {"to", {10, 90, 5}}}});
  const json b{{"map", "boxes"}, {"planner", "PRM"}, {"time_s", 2.0}, {"queries", queries}};
  const json first = post(c, "/v1/plan/batch", b);
  ASSERT_EQ(first["_status"], 200) << first.dump();
  EXPECT_EQ(first["queries"], 2);
  EXPECT_TRUE(first["roadmap"]["created"].get<bool>());
  EXPECT_EQ(first["roadmap"]["vertices_before"], 0);
  const json second = post(c, "/v1/plan/batch", b);
  EXPECT_FALSE(second["roadmap"]["created"].get<bool>());
  EXPECT_EQ(second["roadmap"]["vertices_before"], first["roadmap"]["vertices"]);
  EXPECT_EQ(second["roadmap"]["queries_served"], 4);
  EXPECT_NE(c.Get("/v1/metrics")->body.find("vmcs_roadmaps 1\n"), std::string::npos);
  // Another radius is another roadmap; a one-shot planner keeps none.
  json other = b;
  other["radius_m"] = 0.4;
  EXPECT_TRUE(post(c, "/v1/plan/batch", other)["roadmap"]["created"].get<bool>());
  other["planner"] = "RRTConnect";
  EXPECT_TRUE(post(c, "/v1/plan/batch", other)["roadmap"].is_null());
  // Bad queries name their index.
  json badq = b;
  badq["queries"][1]["to"] = {1, 2};
  expectError(post(c, "/v1/plan/batch", badq), 400, "queries[1].to");
  badq["queries"] = json::array();
  expectError(post(c, "/v1/plan/batch", badq), 400, "queries");
  badq = b;
  badq["queries"][0]["from"] = {-5, 5, 3};
  expectError(post(c, "/v1/plan/batch", badq), 422, "queries[0].from");
  badq["queries"][0]["from"] = {-1, 5, 3};
  badq["snap_m"] = 2.0;  // snapped on the kept roadmap
  const json snapped = post(c, "/v1/plan/batch", badq);
  ASSERT_EQ(snapped["_status"], 200) << snapped.dump();
  EXPECT_TRUE(snapped["results"][0]["snapped_from_m"].is_array()) << snapped.dump();
  EXPECT_TRUE(snapped["results"][1]["snapped_from_m"].is_null()) << snapped.dump();
  EXPECT_EQ(c.Delete("/v1/maps/boxes")->status, 200);
  EXPECT_NE(c.Get("/v1/metrics")->body.find("vmcs_roadmaps 0\n"), std::string::npos);
}

TEST(Service, AFullQueueAnswers503WithRetryAfterAndKeepsServing) {
  ServerOptions o;
  o.workers = 1;
  o.queueCapacity = 1;
  Harness h(o);
  auto c0 = h.client();
  ASSERT_EQ(post(c0, "/v1/maps", {{"name", "boxes"}})["_status"], 201);
  // PRMstar uses its whole budget: one runs, one waits, the rest are refused at once.
  const json slow{{"map", "boxes"}, {"from", {5, 5, 3}}, {"to", {90, 90, 5}}, {"planner", "PRMstar"}, {"time_s", 1.0}};
  std::atomic<int> ok{0}, refused{0}, other{0};
  std::mutex seenMutex;
  std::string seen;
  std::atomic<bool> retryAfter{true};
  std::vector<std::thread> ts;
  for (int t = 0; t < 5; ++t) {
    ts.emplace_back([&] {
      auto c = h.client();
      auto r = c.Post("/v1/plan", slow.dump(), "application/json");
      if (r && r->status == 200) {
        ++ok;
      } else if (r && r->status == 503) {
        ++refused;
        if (r->get_header_value("Retry-After").empty()) retryAfter = false;
      } else {
        ++other;
      }
      const std::lock_guard<std::mutex> lock(seenMutex);
      seen += (r ? std::to_string(r->status) : httplib::to_string(r.error())) + " ";
    });
  }
  for (auto& t : ts) t.join();
  EXPECT_GE(ok.load(), 1) << seen;  // the running one (and the waiting one)
  EXPECT_GE(refused.load(), 1) << seen;
  EXPECT_EQ(other.load(), 0) << seen;
  EXPECT_TRUE(retryAfter.load());
  EXPECT_EQ(c0.Get("/v1/health")->status, 200);
  EXPECT_NE(c0.Get("/v1/metrics")->body.find("route=\"/v1/plan\",status=\"503\""), std::string::npos);
}

TEST(Service, MissionsRunToTheirSummaryAndBadScenariosNameTheField) {
  Harness h;
  auto c = h.client();
  auto r = c.Post("/v1/missions", kSmallMission, "application/yaml");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string id = body(r)["id"];
  const json done = waitMission(c, id, {"done", "failed"});
  ASSERT_EQ(done["state"], "done") << done.dump();
  EXPECT_TRUE(done["summary"]["completed"].get<bool>());
  EXPECT_EQ(done["summary"]["num_uvs"], 4);
  auto ts = c.Get(("/v1/missions/" + id + "/timeseries").c_str());
  EXPECT_EQ(ts->status, 200);
  EXPECT_EQ(ts->body.rfind("time_s,", 0), 0U);
  // JSON is a scenario too (the same schema).
  r = c.Post("/v1/missions", R"({"uvs": {"count": 3}, "time": {"timeout_s": 5}})", "application/json");
  EXPECT_EQ(r->status, 202) << r->body;
  // Bad scenarios: 400 naming the key; maps are names in --map-dir, never paths.
  r = c.Post("/v1/missions", "uvs: {cuont: 4}\n", "application/yaml");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(body(r)["error"]["message"].get<std::string>().find("cuont"), std::string::npos);
  r = c.Post("/v1/missions", "uvs: {count: -4}\n", "application/yaml");
  EXPECT_EQ(r->status, 400);
  r = c.Post("/v1/missions", "world: {map: ../../etc/passwd}\n", "application/yaml");
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(body(r)["error"]["field"], "world.map");
  r = c.Post("/v1/missions", "scheme: nope\n", "application/yaml");
  EXPECT_EQ(r->status, 400);
  r = c.Post("/v1/missions", "", "application/yaml");
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(c.Get("/v1/missions/m999")->status, 404);
  EXPECT_EQ(c.Delete("/v1/missions/m999")->status, 404);
  EXPECT_EQ(c.Delete(("/v1/missions/" + id).c_str())->status, 409);  // already done
  // A mission on a map of the folder, by name.
  r = c.Post("/v1/missions", "world: {map: boxes}\nuvs: {count: 3}\ntime: {timeout_s: 3}\n", "application/yaml");
  ASSERT_EQ(r->status, 202) << r->body;
  EXPECT_EQ(waitMission(c, body(r)["id"], {"done", "failed"})["state"], "done");
}

TEST(Service, AMissionRunsOnAnUploadedRealMapFittedAtSubmission) {
  // The real map users bring (../shared/maps), uploaded: a mission names it by its name.
  const fs::path real = fs::path(VMCS_SOURCE_DIR) / ".." / "shared" / "maps" / "ecmrv4_withfree.ot";
  if (!fs::exists(real)) GTEST_SKIP() << real << " not found";
  Harness h;
  auto c = h.client();
  std::ifstream f(real, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  auto r = c.Post("/v1/maps?name=indoor", bytes, "application/octet-stream");
  ASSERT_EQ(r->status, 201) << r->body;
  r = c.Post("/v1/missions", "world: {map: indoor}\nuvs: {count: 4}\ntime: {timeout_s: 8}\nseed: 2\n",
             "application/yaml");
  ASSERT_EQ(r->status, 202) << r->body;
  const json done = waitMission(c, body(r)["id"], {"done", "failed"});
  ASSERT_EQ(done["state"], "done") << done.dump();
  EXPECT_EQ(done["summary"]["num_uvs"], 4);
  EXPECT_EQ(done["summary"]["collisions"], 0) << done.dump();
  // The same mission as `vmcs run --map` runs it (one fit): the oracle, in the library.
  vmcs::swarm::Scenario s;
  s.world.map = real.string();
  s.uvs.count = 4;
  s.time.timeout = 8;
  s.seed = 2;
  const vmcs::swarm::RunSummary want = vmcs::swarm::runMission(s);
  EXPECT_EQ(done["summary"]["steps"], want.steps);
  EXPECT_EQ(done["summary"]["delivered_load"].get<double>(), want.deliveredLoad);
  // What cannot work in that map is refused at submission, naming the field.
  r = c.Post("/v1/missions", "world: {map: indoor}\nuvs: {body_radius_m: 3}\n", "application/yaml");
  EXPECT_EQ(r->status, 400) << r->body;
  EXPECT_NE(body(r)["error"]["message"].get<std::string>().find("uvs.body_radius_m"), std::string::npos) << r->body;
  EXPECT_NE(body(r)["error"]["message"].get<std::string>().find("(in the world of map indoor)"), std::string::npos)
      << r->body;
  r = c.Post("/v1/missions", "world: {map: indoor, unknown: free}\n", "application/yaml");
  EXPECT_EQ(r->status, 400) << r->body;
  EXPECT_EQ(body(r)["error"]["field"], "world.unknown");
  r = c.Post("/v1/missions", "world: {map: indoor, bounds_m: [[0, 0, 0], [5, 5, 2]]}\n", "application/yaml");
  EXPECT_EQ(r->status, 400) << r->body;
  EXPECT_EQ(body(r)["error"]["field"], "world.bounds_m");
  // A mission keeps its world even when the map is unloaded meanwhile.
  r = c.Post("/v1/missions", "world: {map: indoor}\nuvs: {count: 3}\ntime: {timeout_s: 4}\n", "application/yaml");
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string id = body(r)["id"];
  EXPECT_EQ(c.Delete("/v1/maps/indoor")->status, 200);
  EXPECT_EQ(waitMission(c, id, {"done", "failed"})["state"], "done");
  // Unloaded, the name is a --map-dir name again: none such here.
  r = c.Post("/v1/missions", "world: {map: indoor}\n", "application/yaml");
  EXPECT_EQ(r->status, 404) << r->body;
}

TEST(Service, CancellingARunningMissionStopsIt) {
  Harness h;
  auto c = h.client();
  auto r = c.Post("/v1/missions", kLongMission, "application/yaml");
  ASSERT_EQ(r->status, 202);
  const std::string id = body(r)["id"];
  const json running = waitMission(c, id, {"running"});
  ASSERT_EQ(running["state"], "running");
  // A second one waits in the queue (one runner): cancelled before it starts.
  r = c.Post("/v1/missions", kLongMission, "application/yaml");
  const std::string queued = body(r)["id"];
  EXPECT_EQ(c.Delete(("/v1/missions/" + queued).c_str())->status, 202);
  EXPECT_EQ(c.Delete(("/v1/missions/" + id).c_str())->status, 202);
  EXPECT_EQ(waitMission(c, id, {"cancelled"}, 30)["state"], "cancelled");
  EXPECT_EQ(waitMission(c, queued, {"cancelled"}, 30)["state"], "cancelled");
  EXPECT_EQ(c.Get(("/v1/missions/" + id + "/timeseries").c_str())->status, 409);
}

TEST(Service, ARestartKeepsFinishedMissionsAndReportsInterruptedOnes) {
  ScratchDir data("persist");
  std::string done, interrupted;
  {
    Harness h({}, data.path());
    auto c = h.client();
    auto r = c.Post("/v1/missions", kSmallMission, "application/yaml");
    done = body(r)["id"];
    ASSERT_EQ(waitMission(c, done, {"done"})["state"], "done");
    r = c.Post("/v1/missions", kLongMission, "application/yaml");
    interrupted = body(r)["id"];
    ASSERT_EQ(waitMission(c, interrupted, {"running"})["state"], "running");
    h.stop();  // shutdown while busy: the running mission is interrupted, never done
  }
  Harness again({}, data.path());
  auto c = again.client();
  const json d = body(c.Get(("/v1/missions/" + done).c_str()));
  EXPECT_EQ(d["state"], "done");
  EXPECT_TRUE(d["summary"]["completed"].get<bool>());
  const json i = body(c.Get(("/v1/missions/" + interrupted).c_str()));
  EXPECT_EQ(i["state"], "interrupted");
  EXPECT_FALSE(i.contains("summary"));
  // New ids go on from the old ones.
  auto r = c.Post("/v1/missions", kSmallMission, "application/yaml");
  EXPECT_NE(body(r)["id"], done);
  EXPECT_NE(body(r)["id"], interrupted);
}

TEST(Service, AForeignDatabaseIsRefusedAndLeftAlone) {
  ScratchDir data("foreign");
  const fs::path file = data.path() / "missions.sqlite";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(
      sqlite3_exec(db, "CREATE TABLE theirs (x INTEGER); INSERT INTO theirs VALUES (42);", nullptr, nullptr, nullptr),
      SQLITE_OK);
  sqlite3_close(db);
  const auto size = fs::file_size(file);
  ServerOptions o;
  o.port = 0;
  o.mapDir = kMaps;
  o.dataDir = data.path();
  EXPECT_THROW(Server{o}, vmcs::mapping::InputError);
  EXPECT_EQ(fs::file_size(file), size);
}

TEST(Service, ABearerTokenGuardsEveryRouteButHealth) {
  ServerOptions o;
  o.token = "s3cret";
  Harness h(o);
  auto c = h.client();
  EXPECT_EQ(c.Get("/v1/health")->status, 200);
  auto r = c.Get("/v1/maps");
  EXPECT_EQ(r->status, 401);
  EXPECT_EQ(r->get_header_value("WWW-Authenticate"), "Bearer");
  c.set_bearer_token_auth("wrong");
  EXPECT_EQ(c.Get("/v1/maps")->status, 401);
  c.set_bearer_token_auth("s3cret");
  EXPECT_EQ(c.Get("/v1/maps")->status, 200);
  // Not loopback without a token: refused before binding.
  ServerOptions open;
  open.host = "0.0.0.0";
  open.mapDir = kMaps;
  open.dataDir = "/tmp";
  EXPECT_THROW(vmcs::service::validate(open), std::invalid_argument);
}

TEST(Service, MetricsCountRequestsByRouteAndStatus) {
  ServerOptions o;
  o.maxBodyBytes = 1000;
  Harness h(o);
  auto c = h.client();
  (void)c.Get("/v1/health");
  (void)c.Post("/v1/plan", "{", "application/json");
  EXPECT_EQ(c.Post("/v1/plan", std::string(2000, ' '), "application/json")->status, 413);
  const std::string m = c.Get("/v1/metrics")->body;
  EXPECT_NE(m.find("vmcs_http_requests_total{method=\"GET\",route=\"/v1/health\",status=\"200\"} 1"), std::string::npos)
      << m;
  EXPECT_NE(m.find("vmcs_http_requests_total{method=\"POST\",route=\"/v1/plan\",status=\"400\"} 1"), std::string::npos);
  EXPECT_NE(m.find("vmcs_http_requests_total{method=\"POST\",route=\"/v1/plan\",status=\"413\"} 1"), std::string::npos);
  EXPECT_NE(m.find("vmcs_http_request_duration_seconds_bucket{route=\"/v1/health\",le=\"0.005\"} 1"),
            std::string::npos);
  EXPECT_NE(m.find("# TYPE vmcs_http_request_duration_seconds histogram"), std::string::npos);
  EXPECT_NE(m.find("process_resident_memory_bytes "), std::string::npos);
  EXPECT_NE(m.find("vmcs_missions{state=\"done\"} 0"), std::string::npos);
}

}  // namespace
