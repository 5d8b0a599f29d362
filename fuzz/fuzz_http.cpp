// The planning service's request router in-process (issue 32): an input is a raw request,
//   METHOD TARGET\n
//   Name: value\n ... (headers)
//   \n
//   body
// admitted from its head as the transport does, then answered. What counts as a finding:
// a crash, a sanitizer report, a leak or a hang (libFuzzer), an exception out of the router,
// a 500 (an internal error: the router failed to name what was wrong), a status outside
// 200-599, or a JSON answer that is not JSON in the one error shape.
#include "fuzz_common.hpp"
#include "vmcs/baselines/registry.hpp"
#include "vmcs/mapping/generators.hpp"
#include "vmcs/service/router.hpp"

#include <octomap/OcTree.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

namespace {

namespace fs = std::filesystem;
using vmcs::service::HttpRequest;
using vmcs::service::Router;

/// One router for the whole run, over a map folder holding one small generated world
/// ("tiny", 20 x 20 x 10 m at 1 m) and budgets small enough that no input runs for long.
Router& router() {
  static std::unique_ptr<Router> r = [] {
    vmcs::baselines::registerSchemes();
    const fs::path maps = vmcs::fuzz::scratch() / "maps", data = vmcs::fuzz::scratch() / "data";
    fs::create_directories(maps);
    fs::create_directories(data);
    vmcs::mapping::GeneratorOptions g;
    g.kind = vmcs::mapping::WorldKind::Boxes;
    g.size = vmcs::mapping::Vec3(20, 20, 10);
    g.resolution = 1.0;
    g.density = 0.02;
    g.clearRadius = 3.0;
    vmcs::mapping::writeBinaryTree(*vmcs::mapping::generateWorld(g), (maps / "tiny.bt").string());
    vmcs::service::ServerOptions o;
    o.mapDir = maps;
    o.dataDir = data;
    o.port = 0;
    o.workers = 1;
    o.queueCapacity = 2;
    o.missionQueueCapacity = 2;
    o.maxPlanTimeS = 0.05;
    o.requestTimeoutS = 2.0;
    o.maxMissionWallS = 0.2;
    o.maxMissionSeriesMb = 16;
    o.maxBatchQueries = 4;
    o.maxMaps = 4;
    o.maxBodyBytes = 64U << 10;
    o.maxUploadBytes = 1U << 20;
    return std::make_unique<Router>(o);
  }();
  return *r;
}

HttpRequest parse(const std::string& in) {
  HttpRequest req;
  std::size_t pos = in.find('\n');
  const std::string first = in.substr(0, pos);
  const std::size_t space = first.find(' ');
  req.method = first.substr(0, space);
  req.target = space == std::string::npos ? "/" : first.substr(space + 1);
  while (pos != std::string::npos) {
    const std::size_t next = in.find('\n', pos + 1);
    const std::string line = in.substr(pos + 1, next == std::string::npos ? std::string::npos : next - pos - 1);
    pos = next;
    if (line.empty()) break;
    const std::size_t colon = line.find(':');
    req.headers.emplace_back(line.substr(0, colon),
                             colon == std::string::npos
                                 ? std::string()
                                 : line.substr(colon + 1 + (colon + 1 < line.size() && line[colon + 1] == ' ')));
  }
  if (pos != std::string::npos) req.body = in.substr(pos + 1);
  return req;
}

[[noreturn]] void finding(const std::string& what, const vmcs::service::HttpResponse& r) {
  std::fprintf(stderr, "fuzz_http: %s: status %d, body %.400s\n", what.c_str(), r.status, r.body.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const HttpRequest req = parse(vmcs::fuzz::text(data, size));
  Router& r = router();
  HttpRequest head = req;
  head.body.clear();
  const vmcs::service::Admission a = r.admit(head);
  const vmcs::service::HttpResponse out =
      a.refuse ? *a.refuse : (req.body.size() > a.bodyLimit ? Router::error(413, "body", "too large") : r.handle(req));
  if (out.status < 200 || out.status > 599) finding("a status outside 200-599", out);
  if (out.status == 500) finding("an internal error", out);
  if (out.contentType == "application/json") {
    const auto j = nlohmann::json::parse(out.body, nullptr, false);
    if (j.is_discarded()) finding("an answer that is not JSON", out);
    if (out.status >= 400) {
      const bool shaped = j.is_object() && j.contains("error") && j["error"].is_object() &&
                          j["error"].value("status", 0) == out.status && j["error"].contains("field") &&
                          j["error"].contains("message") && j["error"]["message"].is_string() &&
                          !j["error"]["message"].get<std::string>().empty();
      if (!shaped) finding("an error not in the one error shape", out);
    }
  }
  return 0;
}
