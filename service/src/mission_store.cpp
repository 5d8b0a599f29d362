#include "mission_store.hpp"

#include "vmcs/experiments/sqlite.hpp"

#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/metrics.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/run_output.hpp"
#include "vmcs/swarm/simulator.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace vmcs::service {

namespace fs = std::filesystem;
namespace sqlite = experiments::sqlite;
using sqlite::Database;
using sqlite::Statement;

namespace {

/// 'vmcs' as PRAGMA application_id: the database is ours (never touch another program's file).
constexpr int kApplicationId = 0x766d6373;
constexpr int kSchemaVersion = 1;

std::string nowUtc() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

/// Thrown from the step observer when a mission is cancelled.
struct Cancelled {};

class ProgressObserver final : public swarm::StepObserver {
 public:
  ProgressObserver(std::atomic<bool>& cancel, std::atomic<double>& simTime, std::atomic<double>& delivered,
                   std::atomic<double>& spawned)
      : cancel_(cancel), simTime_(simTime), delivered_(delivered), spawned_(spawned) {}
  void onStepped(const swarm::StepView& sim, double tAfter) override {
    if (cancel_.load()) throw Cancelled{};
    simTime_.store(tAfter);
    if ((steps_++ % 10) == 0) {
      const swarm::LoadLedger l = sim.ledger();
      delivered_.store(l.delivered);
      spawned_.store(l.spawned);
    }
  }

 private:
  std::atomic<bool>& cancel_;
  std::atomic<double>& simTime_;
  std::atomic<double>& delivered_;
  std::atomic<double>& spawned_;
  long long steps_ = 0;
};

std::string readWhole(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

/// The data folder's lock: `serve.lock` inside it, flocked for the server's life and naming
/// its holder. The folder is the thing locked (its file inside it), so every spelling of the
/// folder (a symlink, a relative path) meets the same lock. Returns the held descriptor.
int lockDataDir(const fs::path& dataDir) {
  const fs::path file = dataDir / "serve.lock";
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw mapping::InputError("--data-dir: cannot create " + file.string() + " (" + std::strerror(errno) + ")");
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    std::string holder(256, '\0');
    const ssize_t n = ::pread(fd, holder.data(), holder.size(), 0);
    holder.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    ::close(fd);
    throw mapping::InputError("--data-dir: " + dataDir.string() + " is in use by another vmcs serve (" +
                              (holder.empty() ? std::string("holder unknown") : mapping::quoteValue(holder, 120)) +
                              "); stop it, or give this server a folder of its own");
  }
  std::array<char, 256> host{};
  ::gethostname(host.data(), host.size() - 1);
  const std::string me = "pid " + std::to_string(::getpid()) + " on " + host.data();
  if (::ftruncate(fd, 0) == 0) (void)!::pwrite(fd, me.data(), me.size(), 0);
  return fd;
}

}  // namespace

MissionStore::MissionStore(const fs::path& dataDir, int runners, std::size_t queueCapacity) : dataDir_(dataDir) {
  std::error_code ec;
  if (!fs::is_directory(dataDir, ec))
    throw mapping::InputError("--data-dir: expected an existing folder, got '" + dataDir.string() + "'");
  lockFd_ = lockDataDir(dataDir);
  const fs::path file = dataDir / "missions.sqlite";
  const bool existed = fs::exists(file, ec);
  try {
    db_ = std::make_unique<Database>(file.string(), sqlite::Open::ReadWrite, "missions database", true);
  } catch (const sqlite::Error& e) {
    ::close(lockFd_);  // the data folder's lock goes with the store that failed
    throw mapping::InputError(e.what());
  }
  try {
    db_->busyTimeout(5000);
    if (existed) {
      Statement app(*db_, "PRAGMA application_id");
      const long long id = app.step() ? app.integer(0) : 0;
      if (id != kApplicationId)
        throw mapping::InputError(file.string() +
                                  ": not a vmcs missions database (PRAGMA application_id differs); "
                                  "give --data-dir a folder of its own");
    }
    db_->exec("PRAGMA journal_mode=WAL");
    db_->exec("PRAGMA application_id=" + std::to_string(kApplicationId));
    db_->exec("PRAGMA user_version=" + std::to_string(kSchemaVersion));
    db_->exec(
        "CREATE TABLE IF NOT EXISTS missions ("
        " seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT UNIQUE NOT NULL, state TEXT NOT NULL,"
        " scenario TEXT NOT NULL, submitted_at TEXT NOT NULL, started_at TEXT, finished_at TEXT,"
        " summary TEXT, timeseries TEXT, error TEXT)");
    // Metrics count missions by state on every scrape: from this index, not by sorting the
    // table (a scan of every row and a temporary B-tree as large as the table, which grew with
    // the missions on record: 7.5 ms a scrape at 2 200 missions, and the heap profile's growth).
    db_->exec("CREATE INDEX IF NOT EXISTS missions_by_state ON missions(state)");
    // What a previous server left unfinished did not finish: say so, never report it done.
    db_->exec(
        "UPDATE missions SET state='interrupted', finished_at=NULL,"
        " error='the server stopped before this mission finished' WHERE state IN ('queued','running')");
  } catch (const sqlite::Error& e) {
    db_.reset();
    ::close(lockFd_);
    throw mapping::InputError(file.string() + ": " + e.what());
  } catch (...) {
    db_.reset();
    ::close(lockFd_);
    throw;
  }
  queue_ = std::make_unique<JobQueue>(runners, queueCapacity);
}

MissionStore::~MissionStore() {
  shutdown();
  db_.reset();
  ::close(lockFd_);  // releases the data folder's lock, after the database is closed
}

std::optional<std::string> MissionStore::submit(const swarm::Scenario& scenario, const std::string& text,
                                                std::shared_ptr<const mapping::Environment> world) {
  if (stopping_) return std::nullopt;
  std::string id;
  {
    const std::lock_guard<std::mutex> lock(dbMutex_);
    // Ids go on from the largest ever given, so a restarted server never reuses one.
    Statement next(*db_, "SELECT COALESCE(MAX(seq), 0) + 1 FROM missions");
    const long long seq = next.step() ? next.integer(0) : 1;
    id = "m";  // appended piece by piece: GCC 12's false -Wrestrict on "m" + string (GCC bug 105329)
    id += std::to_string(seq);
    Statement ins(*db_, "INSERT INTO missions (id, state, scenario, submitted_at) VALUES (?, 'queued', ?, ?)");
    ins.bind(1, id).bind(2, text).bind(3, nowUtc());
    ins.run();
  }
  auto r = std::make_shared<Running>();
  r->timeout = scenario.time.timeout;
  {
    const std::lock_guard<std::mutex> lock(runningMutex_);
    running_[id] = r;
  }
  if (!queue_->trySubmit([this, id, scenario, world = std::move(world)] { run(id, scenario, world); })) {
    {
      const std::lock_guard<std::mutex> lock(runningMutex_);
      running_.erase(id);
    }
    const std::lock_guard<std::mutex> lock(dbMutex_);
    Statement del(*db_, "DELETE FROM missions WHERE id = ?");  // never accepted: no record
    del.bind(1, id);
    del.run();
    return std::nullopt;
  }
  return id;
}

void MissionStore::setState(const std::string& id, const std::string& state, const std::string& column,
                            const std::string& error) {
  const std::lock_guard<std::mutex> lock(dbMutex_);
  std::string sql = "UPDATE missions SET state = ?";
  if (!column.empty()) sql += ", " + column + " = ?";
  sql += ", error = ? WHERE id = ?";
  Statement st(*db_, sql);
  int i = 1;
  st.bind(i++, state);
  if (!column.empty()) st.bind(i++, nowUtc());
  if (error.empty())
    st.bindNull(i++);
  else
    st.bind(i++, error);
  st.bind(i, id);
  st.run();
}

void MissionStore::run(const std::string& id, const swarm::Scenario& scenario,
                       const std::shared_ptr<const mapping::Environment>& world) {
  // A job must not throw (JobQueue): what the database refuses here (a full disk) is logged,
  // and the mission stays as last recorded; a restart reports it interrupted.
  try {
    runRecorded(id, scenario, world);
  } catch (const std::exception& e) {
    std::cerr << "vmcs serve: mission " << id << ": cannot record its end: " << e.what() << std::endl;
    const std::lock_guard<std::mutex> lock(runningMutex_);
    running_.erase(id);
  }
}

void MissionStore::runRecorded(const std::string& id, const swarm::Scenario& scenario,
                               const std::shared_ptr<const mapping::Environment>& world) {
  std::shared_ptr<Running> r;
  {
    const std::lock_guard<std::mutex> lock(runningMutex_);
    r = running_.at(id);
  }
  auto finish = [&](const std::string& state, const std::string& error) {
    setState(id, state, "finished_at", error);
    const std::lock_guard<std::mutex> lock(runningMutex_);
    running_.erase(id);
  };
  if (stopping_) return finish("interrupted", "the server stopped before this mission started");
  if (r->cancel) return finish("cancelled", "cancelled while queued");
  setState(id, "running", "started_at");
  const fs::path scratch = dataDir_ / "scratch" / id;
  try {
    swarm::Mission mission(scenario, world);  // null: made from world.map
    swarm::Simulator& sim = mission.simulator();
    ProgressObserver progress(r->cancel, r->simTime, r->delivered, r->spawned);
    sim.addObserver(progress);
    sim.run({}, 1.0);
    sim.removeObserver(progress);
    fs::create_directories(scratch);
    swarm::writeRunOutputs(sim, scratch);
    const std::string summary = readWhole(scratch / "summary.json");
    const std::string series = readWhole(scratch / "timeseries.csv");
    fs::remove_all(scratch);  // our own scratch folder, written just above
    {
      const std::lock_guard<std::mutex> lock(dbMutex_);
      Statement st(*db_,
                   "UPDATE missions SET state = 'done', finished_at = ?, summary = ?, timeseries = ?, error = NULL "
                   "WHERE id = ?");
      st.bind(1, nowUtc()).bind(2, summary).bind(3, series).bind(4, id);
      st.run();
    }
    const std::lock_guard<std::mutex> lock(runningMutex_);
    running_.erase(id);
  } catch (const Cancelled&) {
    if (stopping_)
      finish("interrupted", "the server stopped while this mission ran");
    else
      finish("cancelled", "cancelled while running");
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove_all(scratch, ec);
    finish("failed", e.what());
  }
}

std::optional<nlohmann::json> MissionStore::get(const std::string& id) const {
  nlohmann::json j;
  {
    const std::lock_guard<std::mutex> lock(dbMutex_);
    Statement st(*db_,
                 "SELECT state, submitted_at, started_at, finished_at, summary, error FROM missions WHERE id = ?");
    st.bind(1, id);
    if (!st.step()) return std::nullopt;
    j["id"] = id;
    j["state"] = *st.text(0);
    j["submitted_at"] = *st.text(1);
    j["started_at"] = st.text(2) ? nlohmann::json(*st.text(2)) : nlohmann::json(nullptr);
    j["finished_at"] = st.text(3) ? nlohmann::json(*st.text(3)) : nlohmann::json(nullptr);
    if (const auto s = st.text(4)) j["summary"] = nlohmann::json::parse(*s);
    if (const auto e = st.text(5)) j["error"] = *e;
  }
  const std::lock_guard<std::mutex> lock(runningMutex_);
  if (auto it = running_.find(id); it != running_.end()) {
    const Running& r = *it->second;
    const double t = r.simTime.load();
    j["progress"] = {{"sim_time_s", t},
                     {"timeout_s", r.timeout},
                     {"fraction", r.timeout > 0 ? std::min(1.0, t / r.timeout) : 0.0},
                     {"delivered_load", r.delivered.load()},
                     {"spawned_load", r.spawned.load()}};
    if (r.cancel.load() && j["state"] == "running") j["state"] = "cancelling";
  }
  return j;
}

std::optional<std::string> MissionStore::timeseries(const std::string& id) const {
  const std::lock_guard<std::mutex> lock(dbMutex_);
  Statement st(*db_, "SELECT state, timeseries FROM missions WHERE id = ?");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  if (*st.text(0) != "done") return std::string();
  return st.text(1).value_or("");
}

std::optional<std::string> MissionStore::cancel(const std::string& id) {
  {
    const std::lock_guard<std::mutex> lock(runningMutex_);
    if (auto it = running_.find(id); it != running_.end()) {
      it->second->cancel = true;
      // A queued mission is cancelled when a runner picks it up (at once); a running one at its next step.
      return std::string("cancelling");
    }
  }
  const auto j = get(id);
  if (!j) return std::nullopt;
  return (*j)["state"].get<std::string>();
}

std::map<std::string, long long> MissionStore::counts() const {
  std::map<std::string, long long> out;
  for (const char* s : {"queued", "running", "done", "failed", "cancelled", "interrupted"}) out[s] = 0;
  const std::lock_guard<std::mutex> lock(dbMutex_);
  Statement st(*db_, "SELECT state, COUNT(*) FROM missions GROUP BY state");
  while (st.step()) out[*st.text(0)] = st.integer(1);
  return out;
}

nlohmann::json MissionStore::list(int limit) const {
  nlohmann::json out = nlohmann::json::array();
  const std::lock_guard<std::mutex> lock(dbMutex_);
  Statement st(*db_, "SELECT id, state, submitted_at FROM missions ORDER BY seq DESC LIMIT " + std::to_string(limit));
  while (st.step()) out.push_back({{"id", *st.text(0)}, {"state", *st.text(1)}, {"submitted_at", *st.text(2)}});
  return out;
}

void MissionStore::shutdown() {
  if (stopping_.exchange(true)) {
    if (queue_) queue_->shutdown();
    return;
  }
  {
    const std::lock_guard<std::mutex> lock(runningMutex_);
    for (auto& [id, r] : running_) r->cancel = true;
  }
  if (queue_) queue_->shutdown();  // queued ones run(): they see stopping_ and are marked interrupted
}

}  // namespace vmcs::service
