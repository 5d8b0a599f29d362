// vmcs serve: the planning service over HTTP/JSON (docs/service.md).
#include "commands.hpp"

#include "vmcs/mapping/environment.hpp"
#include "vmcs/mapping/output_file.hpp"
#include "vmcs/service/server.hpp"

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <thread>

namespace vmcs::app {

Command addServeCommand(CLI::App& app) {
  auto o = std::make_shared<service::ServerOptions>();
  auto tokenFile = std::make_shared<std::string>();
  auto portFile = std::make_shared<std::string>();
  auto preload = std::make_shared<std::vector<std::string>>();
  auto mapDir = std::make_shared<std::string>();
  auto dataDir = std::make_shared<std::string>("vmcs-serve");
  app.add_option("--map-dir", *mapDir,
                 "Folder maps are loaded from by name (nothing outside it is read); default: the shipped maps "
                 "(forest, urban, boxes: share/vmcs/maps, or $VMCS_DATA_DIR/maps)");
  app.add_option("--data-dir", *dataDir,
                 "Folder for the missions database (missions.sqlite); created if absent (relative: to the working "
                 "folder)")
      ->capture_default_str();
  app.add_option("--host", o->host, "Address to bind (not loopback: needs --token-file)")->capture_default_str();
  app.add_option("--port", o->port, "TCP port (0: any free port, see --port-file)")->capture_default_str();
  app.add_option("--port-file", *portFile, "Write the bound port to this file once listening");
  app.add_option("--token-file", *tokenFile, "File holding a bearer token every request but /v1/health must carry");
  app.add_option("--preload", *preload, "Load these maps (names in --map-dir) before serving");
  app.add_option("--workers", o->workers, "Planning threads (0: one per core)")->capture_default_str();
  app.add_option("--queue", o->queueCapacity, "Plan requests that may wait for a worker before 503")
      ->capture_default_str();
  app.add_option("--mission-runners", o->missionRunners, "Missions run at once")->capture_default_str();
  app.add_option("--mission-queue", o->missionQueueCapacity, "Missions that may wait before 503")
      ->capture_default_str();
  app.add_option("--connections", o->maxConnections, "HTTP connections open at once (one more gets 503 and is closed)")
      ->capture_default_str();
  app.add_option("--handlers", o->handlerThreads,
                 "Requests answered at once (a plan request waits for its worker); more wait their turn")
      ->capture_default_str();
  app.add_option("--max-header-bytes", o->maxHeaderBytes, "Largest request line and headers, bytes (larger: 431)")
      ->capture_default_str();
  app.add_option("--max-body-bytes", o->maxBodyBytes, "Largest JSON/YAML request body, bytes")->capture_default_str();
  app.add_option("--max-upload-bytes", o->maxUploadBytes, "Largest uploaded map, bytes")->capture_default_str();
  app.add_option("--max-json-depth", o->maxJsonDepth, "Deepest nesting of a JSON body (deeper: 400)")
      ->capture_default_str();
  app.add_option("--read-timeout", o->readTimeoutS,
                 "A request (line, headers, body) not read whole this long after it began gets 408, s")
      ->capture_default_str();
  app.add_option("--idle-timeout", o->idleTimeoutS, "An idle keep-alive connection is closed after this, s")
      ->capture_default_str();
  app.add_option("--request-timeout", o->requestTimeoutS, "A plan request unanswered this long gets 504, s")
      ->capture_default_str();
  app.add_option("--max-mission-wall-s", o->maxMissionWallS,
                 "A mission ends after this much wall-clock time (end_reason wall_budget), s")
      ->capture_default_str();
  app.add_option("--max-mission-series-mb", o->maxMissionSeriesMb,
                 "A mission whose time series would need more memory is refused (400), MB")
      ->capture_default_str();
  app.add_option("--max-plan-time", o->maxPlanTimeS, "Largest planning budget (time_s) a request may ask, s")
      ->capture_default_str();
  app.add_option("--max-batch", o->maxBatchQueries, "Queries in one /v1/plan/batch at most")->capture_default_str();
  app.add_option("--max-maps", o->maxMaps, "Maps loaded at once at most")->capture_default_str();
  app.add_option("--max-roadmaps", o->maxRoadmaps, "Roadmaps kept (least recently used dropped first)")
      ->capture_default_str();
  app.add_option("--max-roadmap-vertices", o->maxRoadmapVertices,
                 "A roadmap grown past this many milestones is dropped after its request (about 1.5 KB each)")
      ->capture_default_str();
  return [=]() -> int {
    return reportErrors("serve", [&]() -> int {
      service::ServerOptions opt = *o;
      // No --map-dir: the shipped maps, as `vmcs run forest` finds them.
      opt.mapDir = mapDir->empty() ? vmcs::app::dataDir() / "maps" : std::filesystem::path(*mapDir);
      if (mapDir->empty() && !std::filesystem::is_directory(opt.mapDir))
        throw std::invalid_argument("--map-dir: not given, and the shipped maps are not at " + opt.mapDir.string() +
                                    " (build the project, set VMCS_DATA_DIR, or give --map-dir FOLDER)");
      opt.dataDir = *dataDir;
      if (!tokenFile->empty()) opt.token = readTokenFile(*tokenFile);
      if (!std::filesystem::exists(opt.dataDir)) std::filesystem::create_directories(opt.dataDir);
      catchStopSignals();
      // One malloc arena per core (glibc's default allows eight per core): each connection and
      // worker thread would otherwise get an arena of its own and keep what it freed there, and
      // RSS crept up by 0.5-1 MB a minute under the soak (docs/performance.md). The
      // MALLOC_ARENA_MAX environment variable, when set, decides instead.
      if (std::getenv("MALLOC_ARENA_MAX") == nullptr)
        (void)mallopt(M_ARENA_MAX, static_cast<int>(std::max(1U, std::thread::hardware_concurrency())));
      service::Server server(opt);
      for (const auto& name : *preload) {
        std::cerr << "vmcs serve: loading map " << name << std::endl;
        server.loadMap(name);
      }
      server.start();
      if (!portFile->empty()) {
        // readers never see a half-written file
        mapping::writeWholeFile<mapping::InputError>(*portFile, std::to_string(server.port()) + "\n");
      }
      std::cerr << "vmcs serve: listening on http://" << opt.host << ":" << server.port() << " (maps from "
                << opt.mapDir.string() << ", missions in " << std::filesystem::absolute(opt.dataDir).string() << ")"
                << std::endl;
      while (stopRequested() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      std::cerr << "vmcs serve: stopping (requests in flight finish, running missions are interrupted)" << std::endl;
      server.stop();
      std::cerr << "vmcs serve: stopped" << std::endl;
      return 0;
    });
  };
}

}  // namespace vmcs::app
