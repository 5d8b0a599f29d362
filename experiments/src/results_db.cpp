#include "vmcs/experiments/results_db.hpp"

#include "vmcs/mapping/environment.hpp"
#include "vmcs/mapping/input_file.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <cctype>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace vmcs::experiments {

namespace fs = std::filesystem;

std::vector<nlohmann::json> readResultRows(const std::vector<std::string>& paths) {
  std::vector<nlohmann::json> rows;
  for (const auto& p : paths) {
    mapping::checkInputFile(p, mapping::kMaxResultsFileBytes, "a JSONL file written by 'vmcs sweep'");
    std::ifstream f(p);
    if (!f) throw mapping::InputError(p + ": cannot open results file");
    int line = 0;
    for (std::string text; std::getline(f, text);) {
      ++line;
      if (text.empty()) continue;
      try {
        rows.push_back(nlohmann::json::parse(text));
      } catch (const std::exception&) {
        throw mapping::InputError(p + ": line " + std::to_string(line) + ": expected a JSON result row");
      }
      if (!rows.back().contains("run") || !rows.back().contains("scheme"))
        throw mapping::InputError(p + ": line " + std::to_string(line) +
                                  ": expected a vmcs sweep row (run, scheme, ...)");
    }
  }
  return rows;
}

namespace {
class Db {
 public:
  explicit Db(const std::string& path) {
    if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) throw mapping::InputError(path + ": cannot create database");
  }
  ~Db() { sqlite3_close(db_); }
  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : "?";
      sqlite3_free(err);
      throw std::runtime_error("sqlite: " + msg + " in: " + sql.substr(0, 200));
    }
  }
  /// Prepared insert with values bound from JSON (null, bool, number, string).
  long long insert(const std::string& sql, const std::vector<nlohmann::json>& values) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("sqlite: ") + sqlite3_errmsg(db_));
    for (std::size_t k = 0; k < values.size(); ++k) {
      const auto& v = values[k];
      const int i = static_cast<int>(k) + 1;
      if (v.is_null())
        sqlite3_bind_null(st, i);
      else if (v.is_boolean())
        sqlite3_bind_int(st, i, v.get<bool>() ? 1 : 0);
      else if (v.is_number_integer())
        sqlite3_bind_int64(st, i, v.get<long long>());
      else if (v.is_number())
        sqlite3_bind_double(st, i, v.get<double>());
      else {
        const std::string s = v.is_string() ? v.get<std::string>() : v.dump();
        sqlite3_bind_text(st, i, s.c_str(), -1, SQLITE_TRANSIENT);
      }
    }
    const int rc = sqlite3_step(st);
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE) throw std::runtime_error(std::string("sqlite: ") + sqlite3_errmsg(db_));
    return sqlite3_last_insert_rowid(db_);
  }

 private:
  sqlite3* db_ = nullptr;
};

std::string column(const std::string& key) {
  std::string c;
  for (char ch : key) c += (std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_');
  return c;
}

// Run properties: our metrics with OMPL's column types (REAL, INTEGER, BOOLEAN, ENUM).
const std::vector<std::pair<std::string, std::string>> kRunColumns = {{"time", "REAL"},
                                                                      {"solved", "BOOLEAN"},
                                                                      {"simplification_time", "REAL"},
                                                                      {"status", "ENUM"},
                                                                      {"memory", "REAL"},
                                                                      {"seed", "INTEGER"},
                                                                      {"num_uvs", "INTEGER"},
                                                                      {"num_targets", "INTEGER"},
                                                                      {"completion_time", "REAL"},
                                                                      {"targets_empty_time", "REAL"},
                                                                      {"total_load", "REAL"},
                                                                      {"delivered_load", "REAL"},
                                                                      {"min_uv_distance", "REAL"},
                                                                      {"connectivity_fraction", "REAL"},
                                                                      {"jain_fairness", "REAL"},
                                                                      {"sim_time", "REAL"},
                                                                      {"wall_time", "REAL"},
                                                                      {"cpu_time", "REAL"},
                                                                      {"collisions", "INTEGER"},
                                                                      {"min_obstacle_clearance", "REAL"},
                                                                      {"mean_distance_flown", "REAL"},
                                                                      {"topology_changes", "INTEGER"}};
const std::vector<std::string> kStatus = {"completed", "timeout", "duration"};
}  // namespace

void writeResultsDb(const std::vector<nlohmann::json>& rows, const std::string& dbPath) {
  const fs::path tmp = dbPath + ".partial";
  std::error_code ec;
  fs::remove(tmp, ec);
  {
    Db db(tmp.string());
    db.exec("PRAGMA FOREIGN_KEYS = ON");
    db.exec(R"(CREATE TABLE experiments
        (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512),
        totaltime REAL, timelimit REAL, memorylimit REAL, runcount INTEGER,
        version VARCHAR(128), hostname VARCHAR(1024), cpuinfo TEXT,
        date DATETIME, seed VARCHAR(24), setup TEXT);
        CREATE TABLE plannerConfigs
        (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL, settings TEXT);
        CREATE TABLE enums
        (name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY (name, value));
        CREATE TABLE runs
        (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER,
        FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
        FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);
        CREATE TABLE progress
        (runid INTEGER, time REAL, PRIMARY KEY (runid, time),
        FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE))");
    for (const auto& [name, type] : kRunColumns) db.exec("ALTER TABLE runs ADD " + name + " " + type);
    for (std::size_t k = 0; k < kStatus.size(); ++k) {
      db.insert("INSERT INTO enums VALUES (?,?,?)", {"status", static_cast<long long>(k), kStatus[k]});
    }
    // Parameter columns of the experiments table.
    std::set<std::string> paramKeys;
    for (const auto& r : rows) {
      if (r.contains("params")) {
        for (const auto& [k, v] : r["params"].items()) paramKeys.insert(k);
      }
    }
    for (const auto& k : paramKeys) db.exec("ALTER TABLE experiments ADD " + column(k) + " REAL");

    char host[256] = "unknown";
    ::gethostname(host, sizeof host - 1);
    const std::time_t now = std::time(nullptr);
    char date[64];
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S", std::localtime(&now));

    db.exec("BEGIN");
    std::map<std::string, long long> experimentIds, plannerIds;
    // One experiment per (experiment name, parameter combination).
    std::map<std::string, std::vector<const nlohmann::json*>> groups;
    for (const auto& r : rows) {
      const std::string key =
          r.value("experiment", std::string("vmcs")) + " " + (r.contains("params") ? r["params"].dump() : "{}");
      groups[key].push_back(&r);
    }
    for (const auto& [key, members] : groups) {
      double total = 0.0, limit = 0.0;
      std::map<std::string, int> perScheme;
      for (const auto* r : members) {
        total += r->value("wall_time_s", 0.0);
        limit = std::max(limit, r->value("sim_time_s", 0.0));
        ++perScheme[(*r)["scheme"].get<std::string>()];
      }
      const auto& first = *members.front();
      std::string sql =
          "INSERT INTO experiments (name, totaltime, timelimit, memorylimit, runcount, version, hostname, cpuinfo, "
          "date, seed, setup";
      std::vector<nlohmann::json> vals{key,
                                       total,
                                       limit,
                                       0.0,
                                       perScheme.begin()->second,
                                       "vmcs 0.1.0",
                                       host,
                                       nullptr,
                                       date,
                                       std::to_string(first.value("experiment_seed", 0ULL)),
                                       first.contains("params") ? first["params"].dump() : "{}"};
      for (const auto& k : paramKeys) {
        sql += ", " + column(k);
        vals.push_back(first.contains("params") && first["params"].contains(k) ? first["params"][k]
                                                                               : nlohmann::json(nullptr));
      }
      std::string qs;
      for (std::size_t k = 0; k < vals.size(); ++k) qs += (k ? ",?" : "?");
      sql += ") VALUES (" + qs + ")";
      experimentIds[key] = db.insert(sql, vals);
    }
    for (const auto& r : rows) {
      const std::string scheme = r["scheme"].get<std::string>();
      if (!plannerIds.count(scheme))
        plannerIds[scheme] = db.insert("INSERT INTO plannerConfigs VALUES (?,?,?)", {nullptr, scheme, ""});
    }
    for (const auto& [key, members] : groups) {
      for (const auto* r : members) {
        const bool done = r->value("completed", false);
        const auto num = [&](const char* f) { return r->contains(f) ? (*r)[f] : nlohmann::json(nullptr); };
        const std::string reason = r->value("end_reason", std::string("timeout"));
        long long status = 1;
        for (std::size_t k = 0; k < kStatus.size(); ++k)
          if (kStatus[k] == reason) status = static_cast<long long>(k);
        std::vector<nlohmann::json> vals{experimentIds[key],
                                         plannerIds[(*r)["scheme"].get<std::string>()],
                                         done ? num("completion_time_s") : num("sim_time_s"),
                                         done,
                                         0.0,
                                         status,
                                         0.0,
                                         num("seed"),
                                         num("num_uvs"),
                                         num("num_targets"),
                                         num("completion_time_s"),
                                         num("targets_empty_time_s"),
                                         num("total_load"),
                                         num("delivered_load"),
                                         num("min_uv_distance_m"),
                                         num("connectivity_fraction"),
                                         num("jain_fairness"),
                                         num("sim_time_s"),
                                         num("wall_time_s"),
                                         num("cpu_time_s"),
                                         num("collisions"),
                                         num("min_obstacle_clearance_m"),
                                         num("mean_distance_flown_m"),
                                         num("topology_changes")};
        std::string cols = "experimentid, plannerid", qs = "?,?";
        for (const auto& [name, type] : kRunColumns) {
          cols += ", " + name;
          qs += ",?";
        }
        db.insert("INSERT INTO runs (" + cols + ") VALUES (" + qs + ")", vals);
      }
    }
    // The views OMPL's script creates (ranking by success, then time + simplification).
    const std::string s0 =
        "SELECT plannerid, plannerConfigs.name AS plannerName, experimentid, solved, "
        "time + simplification_time AS total_time FROM plannerConfigs INNER JOIN experiments INNER JOIN runs "
        "ON plannerConfigs.id=runs.plannerid AND experiments.id=runs.experimentid";
    db.exec(
        "CREATE VIEW bestPlannerConfigsPerExperiment AS SELECT plannerid, experimentid, MIN(avg_solved) AS avg_solved, "
        "avg_total_time FROM (SELECT plannerid, plannerName, experimentid, AVG(solved) AS avg_solved, "
        "AVG(total_time) AS avg_total_time FROM (" +
        s0 +
        ") GROUP BY plannerid, experimentid) "
        "GROUP BY plannerName, experimentid ORDER BY avg_solved DESC, avg_total_time ASC");
    db.exec(
        "CREATE VIEW bestPlannerConfigs AS SELECT plannerid, MIN(avg_solved) AS avg_solved, avg_total_time FROM "
        "(SELECT plannerid, plannerName, AVG(solved) AS avg_solved, AVG(total_time) AS avg_total_time FROM (" +
        s0 + ") GROUP BY plannerid) GROUP BY plannerName ORDER BY avg_solved DESC, avg_total_time ASC");
    db.exec("COMMIT");
  }
  fs::rename(tmp, dbPath, ec);
  if (ec) throw mapping::InputError(dbPath + ": cannot move the database into place (" + ec.message() + ")");
}

}  // namespace vmcs::experiments
