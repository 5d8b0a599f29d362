// The service under the second adversarial audit (issue 32): each case here crashed the
// server, grew it without bound, locked other clients out or answered 500 / the wrong status
// before its fix. Raw sockets where a well-behaved client library cannot send the request.
#include "vmcs/service/router.hpp"

#include "service_harness.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sqlite3.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

namespace {

using namespace service_test;
using vmcs::service::HttpRequest;
using vmcs::service::Router;

/// The clients here write bodies the server refuses before reading them: a write may then
/// meet a closed socket, which must not kill the test.
const bool kNoSigpipe = [] {
  (void)std::signal(SIGPIPE, SIG_IGN);
  return true;
}();

/// A raw TCP connection to the server (no HTTP library in between).
class Raw {
 public:
  explicit Raw(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~Raw() { ::close(fd_); }
  Raw(const Raw&) = delete;
  Raw& operator=(const Raw&) = delete;
  [[nodiscard]] bool connected() const { return connected_; }
  /// Sends @p s; false once the server closed the connection.
  bool send(const std::string& s) {
    std::size_t off = 0;
    while (off < s.size()) {
      const ssize_t n = ::send(fd_, s.data() + off, s.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return false;
      off += static_cast<std::size_t>(n);
    }
    return true;
  }
  /// What the server sends until it closes the connection or @p seconds pass.
  std::string readAll(double seconds) {
    std::string out;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) break;
      char buf[4096];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) break;
      out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
};

/// The status of a raw HTTP answer ("HTTP/1.1 431 ..."), 0 when there is none.
int statusOf(const std::string& answer) {
  if (answer.rfind("HTTP/1.", 0) != 0 || answer.size() < 12) return 0;
  return std::stoi(answer.substr(9, 3));
}
/// The JSON body of a raw answer.
json bodyOf(const std::string& answer) {
  const std::size_t p = answer.find("\r\n\r\n");
  return p == std::string::npos ? json() : json::parse(answer.substr(p + 4), nullptr, false);
}

std::string plan(const std::string& fields) {
  return R"({"map": "forest", "from": [5, 5, 2], "to": [20, 20, 5])" + fields + "}";
}

json postRaw(httplib::Client& c, const std::string& path, const std::string& text,
             const std::string& type = "application/json") {
  auto r = c.Post(path, text, type);
  EXPECT_TRUE(r) << path;
  if (!r) return json{};
  json out = json::parse(r->body, nullptr, false);
  EXPECT_FALSE(out.is_discarded()) << "not JSON: " << r->body.substr(0, 200);
  if (!out.is_object()) out = json::object();
  out["_status"] = r->status;
  return out;
}

TEST(ServiceHardening, DeeplyNestedJsonIsRefusedNotACrash) {
  // 100 000 nested arrays in a field segfaulted the server (a stack overflow printing the
  // value in the error message).
  Harness h;
  auto c = h.client();
  const std::string deep = R"({"map": )" + std::string(100000, '[') + std::string(100000, ']') + "}";
  expectError(postRaw(c, "/v1/plan", deep), 400, "body");
  expectError(postRaw(c, "/v1/plan/batch", deep), 400, "body");
  expectError(postRaw(c, "/v1/maps", deep), 400, "body");
  // A mission's YAML/JSON nested as deep: refused by the scenario reader, named.
  const json m = postRaw(c, "/v1/missions", R"({"uvs": )" + std::string(50000, '[') + std::string(50000, ']') + "}");
  EXPECT_EQ(m["_status"], 400) << m.dump().substr(0, 300);
  EXPECT_EQ(c.Get("/v1/health")->status, 200);
  // Shallow nesting still parses: the limit is --max-json-depth (32).
  ASSERT_EQ(post(c, "/v1/maps", {{"name", "forest"}})["_status"], 201);
  expectError(postRaw(c, "/v1/plan", plan(R"(, "params": {"range": [[[[1]]]]})")), 400, "params.range");
}

TEST(ServiceHardening, HeaderFloodsAreCutAtTheLimit) {
  // Request headers had no size limit and were read before the token check: 400 MB of
  // headers took the server from 305 MB to 1 GB. Now 431 after --max-header-bytes, token or not.
  ServerOptions o;
  o.token = "s3cret";
  Harness h(o);
  for (const bool oneLine : {false, true}) {
    Raw r(h.server().port());
    ASSERT_TRUE(r.connected());
    std::string head = "GET /v1/maps HTTP/1.1\r\nHost: x\r\n";
    (void)r.send(head);
    const std::string line = oneLine ? std::string(1 << 20, 'a') : "X-Pad: " + std::string(1000, 'a') + "\r\n";
    for (int i = 0; i < 64 && r.send(line); ++i) {}
    const std::string answer = r.readAll(10);
    EXPECT_EQ(statusOf(answer), 431) << answer.substr(0, 200);
    EXPECT_EQ(bodyOf(answer)["error"]["field"], "headers");
  }
  auto c = h.client();
  c.set_bearer_token_auth("s3cret");
  EXPECT_EQ(c.Get("/v1/maps")->status, 200);
  EXPECT_NE(c.Get("/v1/metrics")->body.find("route=\"(transport)\",status=\"431\""), std::string::npos);
}

TEST(ServiceHardening, SlowClientsAreCutOffAndOthersAreServed) {
  // 40 clients trickling one header byte a second held all 32 connection threads; others
  // timed out. Now reads are asynchronous, and a request not read whole within
  // --read-timeout is answered 408 and closed.
  ServerOptions o;
  o.readTimeoutS = 1.0;
  Harness h(o);
  std::vector<std::unique_ptr<Raw>> slow;
  for (int i = 0; i < 40; ++i) {
    slow.push_back(std::make_unique<Raw>(h.server().port()));
    ASSERT_TRUE(slow.back()->connected());
    ASSERT_TRUE(slow.back()->send("G"));
  }
  std::atomic<bool> trickle{true};
  std::thread t([&] {
    for (int k = 0; k < 30 && trickle; ++k) {  // a byte per client every 100 ms
      for (auto& s : slow) (void)s->send("E");
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  // Others are answered while the 40 trickle (they would have waited for a thread before).
  auto c = h.client();
  for (int i = 0; i < 20; ++i) {
    auto r = c.Get("/v1/health");
    ASSERT_TRUE(r) << "request " << i << " while 40 clients trickle: " << httplib::to_string(r.error());
    EXPECT_EQ(r->status, 200);
  }
  // The trickling ones are cut off after --read-timeout, with 408.
  int cut = 0;
  for (auto& s : slow) {
    const std::string answer = s->readAll(10);
    cut += statusOf(answer) == 408 ? 1 : 0;
  }
  trickle = false;
  t.join();
  EXPECT_EQ(cut, 40);
}

TEST(ServiceHardening, BodiesWithoutAJsonContentTypeGetTheBodyLimit) {
  // `curl -d` (application/x-www-form-urlencoded, the docs' own style) got 413 for bodies over
  // 8 KB although --max-body-bytes is 1 MiB.
  Harness h;
  auto c = h.client();
  ASSERT_EQ(post(c, "/v1/maps", {{"name", "forest"}})["_status"], 201);
  const std::string padded = plan(std::string(20000, ' '));
  for (const char* type : {"application/x-www-form-urlencoded", "text/plain", ""}) {
    const json r = postRaw(c, "/v1/plan", padded, type);
    EXPECT_EQ(r["_status"], 200) << type << ": " << r.dump().substr(0, 300);
    EXPECT_TRUE(r.value("solved", false)) << type;
  }
}

TEST(ServiceHardening, HugeNumbersAndInvalidUtf8AreFourHundredsNamingTheField) {
  // 1e400 and invalid UTF-8 in a field, a map name, a mission's YAML or an uploaded map's
  // header gave 500 "internal error".
  Harness h;
  auto c = h.client();
  ASSERT_EQ(post(c, "/v1/maps", {{"name", "forest"}})["_status"], 201);
  expectError(postRaw(c, "/v1/plan", R"({"map": "forest", "from": [1e400, 5, 2], "to": [20, 20, 5]})"), 400, "body");
  expectError(postRaw(c, "/v1/plan",
                      "{\"map\": \"for\xff\xfe"
                      "est\", \"from\": [5, 5, 2], \"to\": [20, 20, 5]}"),
              400, "body");
  expectError(postRaw(c, "/v1/plan", plan(", \"planner\": \"RRT\xc3\x28\"")), 400, "body");
  expectError(postRaw(c, "/v1/maps", "{\"name\": \"\xe2\x82\"}"), 400, "body");
  {
    auto r = c.Delete("/v1/maps/for%ff%feest");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 404);
    EXPECT_FALSE(json::parse(r->body, nullptr, false).is_discarded());
  }
  const json y = postRaw(c, "/v1/missions", "uvs: {count: 4}\nscheme: \"v\xff\xfe\"\n", "application/yaml");
  EXPECT_EQ(y["_status"], 400) << y.dump();
  const json k = postRaw(c, "/v1/missions", "uvs: {c\xff\xfeunt: 4}\n", "application/yaml");
  EXPECT_EQ(k["_status"], 400) << k.dump();
  // An uploaded map whose header line holds invalid UTF-8.
  std::ifstream f(kMaps / "boxes.bt", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  bytes.replace(bytes.find("OcTree"), 6, "Oc\xff\xfe\xc3\x28");
  const json u = postRaw(c, "/v1/maps?name=odd", bytes, "application/octet-stream");
  EXPECT_EQ(u["_status"], 422) << u.dump();
  EXPECT_EQ(u["error"]["field"], "body");
  EXPECT_EQ(c.Get("/v1/health")->status, 200);
}

TEST(ServiceHardening, UnknownFieldsAndOutOfRangeParametersAreRefused) {
  // Unknown fields in /v1/plan were ignored ("zzz": 1) and params.range -5 accepted, unlike
  // the strict scenario YAML.
  Harness h;
  auto c = h.client();
  ASSERT_EQ(post(c, "/v1/maps", {{"name", "forest"}})["_status"], 201);
  expectError(postRaw(c, "/v1/plan", plan(R"(, "zzz": 1)")), 400, "zzz");
  expectError(postRaw(c, "/v1/plan", plan(R"(, "params": {"range": -5})")), 400, "params.range");
  expectError(postRaw(c, "/v1/plan", plan(R"(, "params": {"goal_bias": 2})")), 400, "params.goal_bias");
  expectError(postRaw(c, "/v1/plan", plan(R"(, "iteration_budget": -1)")), 400, "iteration_budget");
  const json ok = postRaw(c, "/v1/plan", plan(R"(, "params": {"range": 5}, "iteration_budget": 5000)"));
  EXPECT_EQ(ok["_status"], 200) << ok.dump();
  const std::string batch =
      R"({"map": "forest", "queries": [{"from": [5, 5, 2], "to": [20, 20, 5], "via": [1, 2, 3]}]})";
  expectError(postRaw(c, "/v1/plan/batch", batch), 400, "queries[0].via");
  expectError(postRaw(c, "/v1/plan/batch", R"({"map": "forest", "queries": [], "speed": 1})"), 400, "speed");
  std::ifstream f(kMaps / "boxes.bt", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  expectError(postRaw(c, "/v1/maps?name=b2&colour=red", bytes, "application/octet-stream"), 400, "query");
}

TEST(ServiceHardening, EchoedValuesAreCutAndEscaped) {
  // A 500 000-character map name was echoed in a 500 KB error body; a NUL cut a message.
  Harness h;
  auto c = h.client();
  const std::string name(500000, 'm');
  auto r = c.Post("/v1/maps", json{{"name", name}}.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_LT(r->body.size(), 1000u);
  EXPECT_NE(r->body.find("(500000 characters)"), std::string::npos) << r->body;
  const json nul = post(c, "/v1/maps", {{"name", std::string("a\0b", 3)}});
  EXPECT_EQ(nul["_status"], 400);
  EXPECT_NE(nul["error"]["message"].get<std::string>().find("a\\x00b"), std::string::npos) << nul.dump();
}

TEST(ServiceHardening, ConnectionsBeyondTheLimitGet503AndTheRestAreServed) {
  ServerOptions o;
  o.maxConnections = 4;
  Harness h(o);
  std::vector<std::unique_ptr<Raw>> held;
  for (int i = 0; i < 4; ++i) held.push_back(std::make_unique<Raw>(h.server().port()));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // accepted (the server counts them)
  Raw extra(h.server().port());
  const std::string answer = extra.readAll(5);
  EXPECT_EQ(statusOf(answer), 503) << answer.substr(0, 200);
  held.clear();  // closed: room again
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto c = h.client();
  EXPECT_EQ(c.Get("/v1/health")->status, 200);
}

TEST(ServiceHardening, MissionsAreBoundedInMemoryAndWallTime) {
  // A mission that passed validation grew the server from 0.7 to 4.3 GB in under a minute
  // (sample buffers doubling): a continuous mission of 10^6 s sampled every 10 ms.
  ServerOptions o;
  o.maxMissionWallS = 1.0;
  Harness h(o);
  auto c = h.client();
  const char* bomb =
      "mission: {schedule: continuous, interval_s: 10}\n"
      "time: {timeout_s: 1000000, sample_interval_s: 0.01, uv_sample_interval_s: 0.01}\n";
  const json r = postRaw(c, "/v1/missions", bomb, "application/yaml");
  EXPECT_EQ(r["_status"], 400) << r.dump();
  EXPECT_NE(r.dump().find("time series"), std::string::npos) << r.dump();
  // A long mission within the memory budget ends at the server's wall budget, recorded so.
  const json ok = postRaw(c, "/v1/missions",
                          "mission: {schedule: continuous, interval_s: 10}\n"
                          "time: {timeout_s: 1000000, sample_interval_s: 100, uv_sample_interval_s: 1000}\n",
                          "application/yaml");
  ASSERT_EQ(ok["_status"], 202) << ok.dump();
  const auto t0 = std::chrono::steady_clock::now();
  json m;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    m = json::parse(c.Get(("/v1/missions/" + ok["id"].get<std::string>()).c_str())->body);
    if (m["state"] == "done" || m["state"] == "failed") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(m["state"], "done") << m.dump();
  EXPECT_EQ(m["summary"]["end_reason"], "wall_budget");
  EXPECT_FALSE(m["summary"]["completed"].get<bool>());
}

TEST(ServiceHardening, ASecondServerOnTheDataFolderIsRefusedNamingTheFirst) {
  // A second server on the same --data-dir was not refused and marked the first one's running
  // mission interrupted.
  ScratchDir data("shared");
  Harness first({}, data.path());
  auto c = first.client();
  const json m = postRaw(c, "/v1/missions",
                         "mission: {schedule: continuous, interval_s: 2}\n"
                         "time: {timeout_s: 100000, sample_interval_s: 10, uv_sample_interval_s: 100}\n",
                         "application/yaml");
  ASSERT_EQ(m["_status"], 202);
  ServerOptions o;
  o.mapDir = kMaps;
  o.dataDir = data.path();
  try {
    Server second(o);
    ADD_FAILURE() << "a second server on the same data folder started";
  } catch (const vmcs::mapping::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("in use by another vmcs serve (pid " + std::to_string(::getpid())), std::string::npos) << what;
  }
  // Through a symlink to the folder: the same folder, the same lock.
  ScratchDir links("links");
  fs::create_directory_symlink(data.path(), links.path() / "alias");
  o.dataDir = links.path() / "alias";
  EXPECT_THROW(Server{o}, vmcs::mapping::InputError);
  const json state = json::parse(c.Get(("/v1/missions/" + m["id"].get<std::string>()).c_str())->body);
  EXPECT_NE(state["state"], "interrupted") << state.dump();
  EXPECT_EQ(c.Delete(("/v1/missions/" + m["id"].get<std::string>()).c_str())->status, 202);
}

TEST(ServiceHardening, MissionCountsByStateReadAnIndexNotTheTable) {
  // The metrics' count by state sorted the whole missions table on every scrape (a temporary
  // B-tree as large as the table): its time and memory grew with the missions on record.
  ScratchDir data("index");
  Harness h({}, data.path());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2((data.path() / "missions.sqlite").c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "EXPLAIN QUERY PLAN SELECT state, COUNT(*) FROM missions GROUP BY state", -1, &st,
                               nullptr),
            SQLITE_OK);
  std::string plan;
  while (sqlite3_step(st) == SQLITE_ROW)
    plan += std::string(reinterpret_cast<const char*>(sqlite3_column_text(st, 3))) + "\n";
  sqlite3_finalize(st);
  sqlite3_close(db);
  EXPECT_NE(plan.find("COVERING INDEX missions_by_state"), std::string::npos) << plan;
  EXPECT_EQ(plan.find("TEMP B-TREE"), std::string::npos) << plan;
  EXPECT_NE(h.client().Get("/v1/metrics")->body.find("vmcs_missions{state=\"done\"} 0"), std::string::npos);
}

TEST(ServiceHardening, TheRouterAnswersInProcessWithoutASocket) {
  // The HTTP fuzzer's way in (fuzz/fuzz_http.cpp): method, target, headers and body.
  ScratchDir data("router");
  ServerOptions o;
  o.mapDir = kMaps;
  o.dataDir = data.path();
  o.port = 0;
  vmcs::baselines::registerSchemes();
  Router router(o);
  HttpRequest health{"GET", "/v1/health", {}, ""};
  EXPECT_EQ(router.handle(health).status, 200);
  HttpRequest odd{"BREW", "/v1/health", {}, ""};
  EXPECT_EQ(router.handle(odd).status, 404);
  HttpRequest big{"POST", "/v1/plan", {{"Content-Length", "99999999999999999999"}}, ""};
  EXPECT_EQ(router.admit(big).refuse->status, 413);
  HttpRequest path{"GET", "no-slash", {}, ""};
  EXPECT_EQ(router.handle(path).status, 400);
  HttpRequest escape{"GET", "/v1/missions/%zz", {}, ""};
  EXPECT_EQ(router.handle(escape).status, 400);
  router.shutdown();
  EXPECT_EQ(router.handle(HttpRequest{"GET", "/v1/maps", {}, ""}).status, 503);
}

}  // namespace

namespace {
TEST(ServiceHardening, TheDocumentedLimitsAreTheDefaults) {
  // docs/service.md's flag table gives each bound's default; they must be ServerOptions'.
  std::ifstream f(std::string(VMCS_SOURCE_DIR) + "/docs/service.md");
  ASSERT_TRUE(f);
  std::map<std::string, std::string> documented;
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("| `--", 0) != 0) continue;
    const std::size_t a = line.find("`--") + 1, b = line.find('`', a);
    std::string flag = line.substr(a, b - a);
    flag = flag.substr(0, flag.find(' '));
    const std::size_t c = line.find("| `", b);
    if (c == std::string::npos) continue;
    const std::size_t d = line.find('`', c + 3);
    documented[flag] = line.substr(c + 3, d - c - 3);
  }
  const ServerOptions o;
  auto num = [](double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  };
  const std::map<std::string, std::string> enforced{
      {"--connections", std::to_string(o.maxConnections)},
      {"--handlers", std::to_string(o.handlerThreads)},
      {"--max-header-bytes", std::to_string(o.maxHeaderBytes)},
      {"--max-body-bytes", std::to_string(o.maxBodyBytes)},
      {"--max-upload-bytes", std::to_string(o.maxUploadBytes)},
      {"--max-json-depth", std::to_string(o.maxJsonDepth)},
      {"--read-timeout", num(o.readTimeoutS)},
      {"--idle-timeout", num(o.idleTimeoutS)},
      {"--request-timeout", num(o.requestTimeoutS)},
      {"--max-plan-time", num(o.maxPlanTimeS)},
      {"--max-mission-wall-s", num(o.maxMissionWallS)},
      {"--max-mission-series-mb", num(o.maxMissionSeriesMb)},
      {"--queue", std::to_string(o.queueCapacity)},
      {"--mission-queue", std::to_string(o.missionQueueCapacity)},
      {"--mission-runners", std::to_string(o.missionRunners)},
      {"--max-batch", std::to_string(o.maxBatchQueries)},
      {"--max-maps", std::to_string(o.maxMaps)},
      {"--max-roadmaps", std::to_string(o.maxRoadmaps)},
      {"--max-roadmap-vertices", std::to_string(o.maxRoadmapVertices)},
  };
  for (const auto& [flag, value] : enforced) {
    ASSERT_TRUE(documented.count(flag)) << flag << " is not in docs/service.md's table";
    EXPECT_EQ(documented[flag], value) << flag;
  }
}
}  // namespace
