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
struct ServerOptions {
  std::string host = "127.0.0.1";          ///< address to bind; loopback unless told otherwise
  int port = 8080;                         ///< TCP port; 0 = any free port (see Server::port())
  std::filesystem::path mapDir;            ///< maps are loaded by name from here only (required)
  std::filesystem::path dataDir;           ///< missions' SQLite database and scratch space (required)
  std::string token;                       ///< bearer token every request but /v1/health needs (empty: none)
  int workers = 0;                         ///< planning and mission threads; 0 = the number of cores
  int queueCapacity = 64;                  ///< plan requests waiting for a worker before 503
  int missionQueueCapacity = 16;           ///< missions waiting to run before 503
  int missionRunners = 1;                  ///< missions run at once (each takes a core while it runs)
  int connectionThreads = 32;              ///< HTTP connections served at once (each keep-alive client holds one)
  std::size_t maxBodyBytes = 1U << 20;     ///< JSON/YAML request bodies, bytes
  std::size_t maxUploadBytes = 64U << 20;  ///< uploaded .bt maps, bytes
  double requestTimeoutS = 30.0;           ///< a plan request waiting longer answers 504
  double maxPlanTimeS = 10.0;              ///< largest planning budget a request may ask for, s
  int maxBatchQueries = 1000;              ///< queries in one /v1/plan/batch
  int maxMaps = 16;                        ///< maps loaded at once
  std::size_t maxRoadmaps = 8;             ///< roadmaps kept (least recently used dropped first)
  std::size_t maxRoadmapVertices = 20000;  ///< a roadmap grown past this is dropped after its request
};

/// Checks @p o (ranges, folders); throws std::invalid_argument naming the flag.
void validate(const ServerOptions& o);

class Server {
 public:
  /// Opens (or creates) the mission database in o.dataDir: missions a previous server left
  /// queued or running are marked interrupted. Throws mapping::InputError for an unusable
  /// folder or database, std::invalid_argument for bad options.
  explicit Server(ServerOptions o);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Binds the socket (throws std::runtime_error naming host and port when it cannot) and
  /// serves on a background thread until stop().
  void start();
  /// Stops accepting, lets plan requests in flight finish, cancels running missions (they are
  /// recorded as interrupted, never done) and joins every thread. Idempotent.
  void stop();
  /// Loads map @p name from the map folder (as POST /v1/maps does); throws mapping::InputError
  /// naming the map when it cannot.
  void loadMap(const std::string& name);
  /// The bound port (after start()).
  [[nodiscard]] int port() const;
  [[nodiscard]] const ServerOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vmcs::service
