#pragma once
// Missions submitted to the server: a SQLite table in --data-dir (so a restart loses no
// finished mission and reports an interrupted one as such) and the runners that execute them.

#include "job_queue.hpp"

#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/scenario.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace vmcs::experiments::sqlite {
class Database;
}

namespace vmcs::service {

/// Thread-safety rule: every method may be called from any thread (one database connection
/// behind a mutex; progress of running missions in memory behind another).
class MissionStore {
 public:
  /// Locks @p dataDir (serve.lock: a second server on it is refused, naming the first), opens
  /// @p dataDir/missions.sqlite (created if absent; refused if it is not ours) and marks
  /// missions a previous server left queued or running as interrupted.
  MissionStore(const std::filesystem::path& dataDir, int runners, std::size_t queueCapacity);
  ~MissionStore();
  MissionStore(const MissionStore&) = delete;
  MissionStore& operator=(const MissionStore&) = delete;

  /// Queues @p scenario (validated; maps already resolved to files, or fitted to @p world, a
  /// loaded map the mission then runs in); @p text is what the client sent. Returns the id, or
  /// nullopt when the queue is full.
  [[nodiscard]] std::optional<std::string> submit(const swarm::Scenario& scenario, const std::string& text,
                                                  std::shared_ptr<const mapping::Environment> world = nullptr);
  /// The mission's record as JSON (state, times, progress, summary or error); nullopt if unknown.
  [[nodiscard]] std::optional<nlohmann::json> get(const std::string& id) const;
  /// timeseries.csv of a done mission; nullopt if unknown, "" when it is not done.
  [[nodiscard]] std::optional<std::string> timeseries(const std::string& id) const;
  /// Cancels a queued or running mission. Returns its state afterwards ("cancelled",
  /// "cancelling"), the finished state when it had already ended, nullopt if unknown.
  [[nodiscard]] std::optional<std::string> cancel(const std::string& id);
  /// Counts by state (for /v1/metrics and tests).
  [[nodiscard]] std::map<std::string, long long> counts() const;
  [[nodiscard]] std::size_t queueDepth() const { return queue_->depth(); }
  /// Ids and states, newest first (at most @p limit).
  [[nodiscard]] nlohmann::json list(int limit) const;
  /// Cancels what runs, marks what waits as interrupted, joins the runners. Idempotent.
  void shutdown();

 private:
  struct Running {
    std::atomic<bool> cancel{false};
    std::atomic<double> simTime{0.0};
    double timeout = 0.0;
    std::atomic<double> delivered{0.0};
    std::atomic<double> spawned{0.0};
  };
  void run(const std::string& id, const swarm::Scenario& scenario,
           const std::shared_ptr<const mapping::Environment>& world);
  void runRecorded(const std::string& id, const swarm::Scenario& scenario,
                   const std::shared_ptr<const mapping::Environment>& world);
  void setState(const std::string& id, const std::string& state, const std::string& column = {},
                const std::string& error = {});

  std::filesystem::path dataDir_;
  int lockFd_ = -1;  // serve.lock in dataDir_, flocked while this store lives
  std::unique_ptr<experiments::sqlite::Database> db_;
  mutable std::mutex dbMutex_;
  mutable std::mutex runningMutex_;
  std::map<std::string, std::shared_ptr<Running>> running_;  // queued and running missions
  std::atomic<bool> stopping_{false};
  std::unique_ptr<JobQueue> queue_;
};

}  // namespace vmcs::service
