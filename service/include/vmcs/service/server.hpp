#pragma once
/// @file
/// The planning service (`vmcs serve`): an HTTP/JSON server (cpp-httplib) that keeps maps
/// loaded and answers plan and mission requests. Routes, bodies and errors: docs/service.md
/// and docs/service-openapi.yaml.
///
/// Thread-safety rule: one Server per process (it serves from many threads itself); start()
/// and stop() from one controlling thread.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace vmcs::service {

/// Server settings (each one a `vmcs serve` flag of the same meaning; units in the names).
/// Every bound on what one client can make the server hold or do is here, declared once.
struct ServerOptions {
  std::string host = "127.0.0.1";          ///< address to bind; loopback unless told otherwise
  int port = 8080;                         ///< TCP port; 0 = any free port (see Server::port())
  std::filesystem::path mapDir;            ///< maps are loaded by name from here only (required)
  std::filesystem::path dataDir;           ///< missions' SQLite database and scratch space (required)
  std::string token;                       ///< bearer token every request but /v1/health needs (empty: none)
  int workers = 0;                         ///< planning threads; 0 = the number of cores
  int queueCapacity = 64;                  ///< plan requests waiting for a worker before 503
  int missionQueueCapacity = 16;           ///< missions waiting to run before 503
  int missionRunners = 1;                  ///< missions run at once (each takes a core while it runs)
  int maxConnections = 256;                ///< connections open at once; one more gets 503 and is closed
  int handlerThreads = 32;                 ///< requests answered at once (a plan request waits for its worker)
  std::size_t maxHeaderBytes = 16384;      ///< request line and headers, bytes; larger: 431
  std::size_t maxBodyBytes = 1U << 20;     ///< JSON/YAML request bodies, bytes; larger: 413
  std::size_t maxUploadBytes = 64U << 20;  ///< uploaded .bt maps, bytes; larger: 413
  int maxJsonDepth = 32;                   ///< nesting of a JSON body; deeper: 400 before it is built
  double readTimeoutS = 10.0;              ///< a request not read whole by then: 408, connection closed
  double idleTimeoutS = 2.0;               ///< an idle keep-alive connection is closed after this, s
  double requestTimeoutS = 30.0;           ///< a plan request waiting longer answers 504
  double maxPlanTimeS = 10.0;              ///< largest planning budget a request may ask for, s
  double maxMissionWallS = 600.0;          ///< a mission ends after this much wall time (end_reason wall_budget), s
  double maxMissionSeriesMb = 256.0;       ///< a mission whose time series would need more is refused, MB
  int maxBatchQueries = 1000;              ///< queries in one /v1/plan/batch
  int maxMaps = 16;                        ///< maps loaded at once
  std::size_t maxRoadmaps = 8;             ///< roadmaps kept (least recently used dropped first)
  std::size_t maxRoadmapVertices = 20000;  ///< a roadmap grown past this is dropped after its request
};

/// Checks @p o (ranges, folders); throws std::invalid_argument naming the flag.
void validate(const ServerOptions& o);

class Router;

class Server {
 public:
  /// Makes the router (Router's constructor: options checked, the data folder locked, the
  /// missions database opened, missions a previous server left queued or running marked
  /// interrupted). Throws mapping::InputError for an unusable folder, database or a folder
  /// another server holds, std::invalid_argument for bad options.
  explicit Server(ServerOptions o);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Binds the socket (throws std::runtime_error naming host and port when it cannot) and
  /// serves on background threads until stop().
  void start();
  /// Stops accepting, closes idle connections, lets requests in flight finish, cancels
  /// running missions (they are recorded as interrupted, never done) and joins every
  /// thread. Idempotent.
  void stop();
  /// Loads map @p name from the map folder (as POST /v1/maps does); throws mapping::InputError
  /// naming the map when it cannot.
  void loadMap(const std::string& name);
  /// The bound port (after start()).
  [[nodiscard]] int port() const;
  [[nodiscard]] const ServerOptions& options() const;
  /// The request router behind the socket (for in-process callers).
  [[nodiscard]] Router& router();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vmcs::service
