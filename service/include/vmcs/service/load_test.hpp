#pragma once
/// @file
/// The service's load benchmark (`vmcs bench --service`): concurrent clients on loopback
/// against a running server or one started in this process. Plan latency and throughput,
/// a PRM roadmap kept across a batch, and a soak of mixed good and bad requests with the
/// server's memory before and after. Bounded in requests and time; never a pass/fail test.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace vmcs::service {

struct LoadOptions {
  std::filesystem::path mapFile;  ///< the map queries are drawn in (and an in-process server serves)
  std::string host = "127.0.0.1";
  int port = 0;       ///< 0: start a server in this process (map folder: mapFile's folder)
  std::string token;  ///< bearer token of the server, if it needs one
  int clients = 8;    ///< concurrent keep-alive clients
  int requestsPerClient = 250;
  std::string planner = "RRTConnect";
  double budgetS = 1.0;       ///< planning time budget per query, s
  double radiusM = 0.5;       ///< body radius, m
  int distinctQueries = 200;  ///< endpoint pairs drawn (seeded) and cycled through
  int batchQueries = 20;      ///< queries of each PRM batch (0: skip the batch phase)
  int batchRoadmaps = 5;      ///< PRM batches, each on a new roadmap
  double soakS = 0.0;         ///< length of the mixed soak, s (0: skip)
  std::uint64_t seed = 1;
  std::function<void(const std::string&)> progress;  ///< one line at a time (stderr in the CLI)
};

/// Runs the phases and returns their figures (docs/service.md, "Load benchmark").
/// Throws mapping::InputError for a map that cannot be read, std::runtime_error when the
/// server cannot be reached.
[[nodiscard]] nlohmann::json runLoadBenchmark(const LoadOptions& o);

}  // namespace vmcs::service
