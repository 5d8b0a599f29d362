#include "vmcs/experiments/results_db.hpp"
#include "vmcs/experiments/sqlite.hpp"

#include "vmcs/mapping/environment.hpp"
#include "vmcs/mapping/file_lock.hpp"
#include "vmcs/mapping/input_file.hpp"
#include "vmcs/mapping/output_file.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>

namespace vmcs::experiments {

namespace fs = std::filesystem;

namespace {
enum class FieldType { String, Boolean, Count, Number };
const char* fieldTypeName(FieldType t) {
  switch (t) {
    case FieldType::String:
      return "a string";
    case FieldType::Boolean:
      return "true or false";
    case FieldType::Count:
      return "a non-negative integer";
    case FieldType::Number:
      return "a number or null";
  }
  return "?";
}
/// Row fields writeResultsDb reads and the types it needs.
const std::vector<std::pair<std::string, FieldType>> kRowFieldTypes = {{"experiment", FieldType::String},
                                                                       {"experiment_fingerprint", FieldType::String},
                                                                       {"experiment_seed", FieldType::Count},
                                                                       {"completed", FieldType::Boolean},
                                                                       {"failed", FieldType::Boolean},
                                                                       {"error", FieldType::String},
                                                                       {"end_reason", FieldType::String},
                                                                       {"wall_time_s", FieldType::Number},
                                                                       {"sim_time_s", FieldType::Number},
                                                                       {"cpu_time_s", FieldType::Number},
                                                                       {"completion_time_s", FieldType::Number},
                                                                       {"targets_empty_time_s", FieldType::Number},
                                                                       {"total_load", FieldType::Number},
                                                                       {"delivered_load", FieldType::Number},
                                                                       {"min_uv_distance_m", FieldType::Number},
                                                                       {"connectivity_fraction", FieldType::Number},
                                                                       {"jain_fairness", FieldType::Number},
                                                                       {"min_obstacle_clearance_m", FieldType::Number},
                                                                       {"mean_distance_flown_m", FieldType::Number},
                                                                       {"seed", FieldType::Count},
                                                                       {"num_uvs", FieldType::Count},
                                                                       {"num_targets", FieldType::Count},
                                                                       {"collisions", FieldType::Count},
                                                                       {"topology_changes", FieldType::Count}};

/// The fields that differ between two executions of the same run (machine, load, clock).
nlohmann::json withoutTiming(nlohmann::json row) {
  for (const char* f : {"wall_time_s", "cpu_time_s", "real_time_factor"}) row.erase(f);
  return row;
}

/// What to do with @p row, met again for the run @p kept already stands for.
enum class Again { Skip, Replace, Differs };
/// A run that failed and was run again (--resume): the later row stands for it, and a
/// finished row is never replaced by a failed one; two finished rows must agree but for timing.
Again metAgain(const nlohmann::json& kept, const nlohmann::json& row) {
  const bool keptFailed = kept.value("failed", false), isFailed = row.value("failed", false);
  if (isFailed && !keptFailed) return Again::Skip;
  if (keptFailed) return Again::Replace;
  return withoutTiming(kept) == withoutTiming(row) ? Again::Skip : Again::Differs;
}
}  // namespace

std::vector<nlohmann::json> readResultRows(const std::vector<std::string>& paths) {
  std::vector<nlohmann::json> rows;
  // Run identity: (experiment, its fingerprint, run index). A run met twice is kept once if
  // both rows agree (a shard merged twice, a copy), and refused if they differ.
  struct Seen {
    std::string where;
    std::size_t row;
  };
  std::map<std::string, Seen> seen;
  std::map<std::string, std::string> fingerprintOf;  // experiment name -> fingerprint, first seen
  std::set<std::string> files;
  for (const auto& p : paths) {
    std::error_code ec;
    const std::string canonical = fs::weakly_canonical(p, ec).string();
    if (!files.insert(ec ? p : canonical).second)
      throw mapping::InputError(p + ": given twice; expected each results file once");
    mapping::checkInputFile(p, mapping::kMaxResultsFileBytes, "a JSONL file written by 'vmcs sweep'");
    std::ifstream f(p);
    if (!f) throw mapping::InputError(p + ": cannot open results file");
    int line = 0;
    for (std::string text; std::getline(f, text);) {
      ++line;
      if (text.empty()) continue;
      const std::string where = p + ": line " + std::to_string(line);
      nlohmann::json row;
      try {
        row = nlohmann::json::parse(text);
      } catch (const std::exception&) {
        throw mapping::InputError(where + ": expected a JSON result row");
      }
      if (!row.is_object() || !row.contains("run") || !row["run"].is_number_integer() || !row.contains("scheme") ||
          !row["scheme"].is_string())
        throw mapping::InputError(where + ": expected a vmcs sweep row (run, scheme, ...)");
      if (row.contains("params") && !row["params"].is_object())
        throw mapping::InputError(where + ": params: expected an object of scenario keys");
      // The fields the database reads, with their types (found by fuzz_results: a number
      // where a string belongs escaped as nlohmann's type_error, exit 1).
      for (const auto& [field, type] : kRowFieldTypes) {
        if (!row.contains(field)) continue;
        const nlohmann::json& v = row[field];
        const bool ok = type == FieldType::String    ? v.is_string()
                        : type == FieldType::Boolean ? v.is_boolean()
                        : type == FieldType::Count   ? v.is_number_unsigned() || (v.is_number_integer() && v >= 0)
                                                     : v.is_number() || v.is_null();
        if (!ok)
          throw mapping::InputError(where + ": " + field + ": expected " + fieldTypeName(type) + ", got " +
                                    std::string(v.type_name()));
      }
      const std::string name = row.value("experiment", std::string("vmcs"));
      const std::string fp = row.value("experiment_fingerprint", std::string("none"));
      const auto [known, fresh] = fingerprintOf.emplace(name, fp);
      if (!fresh && known->second != fp)
        throw mapping::InputError(where + ": experiment '" + name + "' with fingerprint " + fp +
                                  ", but earlier rows have " + known->second +
                                  "; expected results of one version of each experiment (rerun the changed one)");
      const std::string id = name + "\n" + fp + "\n" + std::to_string(row["run"].get<long long>());
      const auto it = seen.find(id);
      if (it != seen.end()) {
        const Again again = metAgain(rows[it->second.row], row);
        if (again == Again::Replace) {
          rows[it->second.row] = std::move(row);
          it->second.where = where;
        } else if (again == Again::Differs) {
          throw mapping::InputError(where + ": run " + std::to_string(row["run"].get<long long>()) + " of '" + name +
                                    "' differs from the same run at " + it->second.where +
                                    "; expected one result per run");
        }
        continue;  // the same result again: counted once
      }
      seen.emplace(id, Seen{where, rows.size()});
      rows.push_back(std::move(row));
    }
  }
  return rows;
}

namespace {
using sqlite::Database;
using SqliteError = sqlite::Error;

/// A prepared insert with values bound from JSON (null, bool, number, string); the new row's id.
long long insert(Database& db, const std::string& sql, const std::vector<nlohmann::json>& values) {
  sqlite::Statement st(db, sql);
  for (std::size_t k = 0; k < values.size(); ++k) st.bindJson(static_cast<int>(k) + 1, values[k]);
  st.run();
  return db.lastInsertRowid();
}

/// SQLite identifier, quoted (a column name is never SQL text).
std::string quoted(const std::string& name) {
  std::string q = "\"";
  for (char ch : name) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

/// The experiments-table column of a parameter key: dots become underscores
/// (network.range_m -> network_range_m), as Planner Arena shows them.
std::string column(const std::string& key) {
  std::string c;
  for (char ch : key) c += (ch == '.' ? '_' : ch);
  return c;
}

/// Marks a database this tool wrote (PRAGMA application_id), so `vmcs db -o FILE` replaces
/// only its own files: "vmcs" in ASCII.
constexpr int kApplicationId = 0x766D6373;

/// What is at @p path: nothing, a database vmcs wrote, or something else (refused).
bool isOurDatabase(const std::string& path) {
  try {
    Database db(path, sqlite::Open::ReadOnly, "results database");
    sqlite::Statement st(db, "PRAGMA application_id");
    return st.step() && st.integer(0) == kApplicationId;
  } catch (const SqliteError&) {
    return false;
  }
}

/// end_reason values (the `status` enum); "failed": the run threw (its row's `error`).
const std::vector<std::string> kStatus = {"completed", "timeout", "duration", "failed"};
/// The tables of OMPL's benchmark database (ompl_benchmark_statistics.py, OMPL 1.5.2).
void createTables(Database& db) {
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
}

void createViews(Database& db) {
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
}

/// A stored experiment parameter or run property column: OMPL's "name TYPE" split, spaces
/// in the name made underscores (as the statistics script does).
std::pair<std::string, std::string> propertyColumn(const std::string& key) {
  const auto sp = key.rfind(' ');
  if (sp == std::string::npos || sp == 0) return {key, "TEXT"};
  std::string name = key.substr(0, sp);
  std::replace(name.begin(), name.end(), ' ', '_');
  std::string type = key.substr(sp + 1);
  if (type == "DOUBLE" || type == "FLOAT") type = "REAL";  // some planners' progress says DOUBLE
  // The type reaches SQL as text: only OMPL's types pass.
  static const std::set<std::string> known{"INTEGER", "REAL", "TEXT", "BOOLEAN", "ENUM", "VARCHAR"};
  if (known.count(type) == 0)
    throw mapping::InputError("benchmark results: property '" + key.substr(0, 80) +
                              "': expected a type INTEGER, REAL, TEXT, BOOLEAN or ENUM");
  return {name, type};
}

/// OMPL's string value as the column type wants it (NULL when empty or unreadable).
nlohmann::json typedValue(const std::string& type, const std::string& v) {
  if (v.empty()) return nullptr;
  if (type == "TEXT" || type == "VARCHAR") return v;
  char* end = nullptr;
  if (type == "INTEGER" || type == "ENUM" || type == "BOOLEAN") {
    const long long i = std::strtoll(v.c_str(), &end, 10);
    return end != nullptr && *end == '\0' ? nlohmann::json(i) : nlohmann::json(nullptr);
  }
  const double d = std::strtod(v.c_str(), &end);
  if (end == nullptr || *end != '\0' || std::isnan(d)) return nullptr;
  return d;
}

std::string lowered(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return s;
}

std::string placeholders(std::size_t n) {
  std::string q;
  for (std::size_t k = 0; k < n; ++k) q += (k ? ",?" : "?");
  return q;
}
}  // namespace

namespace {
/// Builds a database beside @p dbPath under a hidden name (our application id, OMPL's
/// tables), lets @p fill add columns and rows (it begins the transaction), adds the views,
/// commits and renames it into place: readers see the old file or the whole new one, and a
/// failure leaves nothing behind.
void writeStaged(const std::string& dbPath, const std::function<void(Database&)>& fill) {
  mapping::StagedFile staged(dbPath);
  staged.alsoRemove("-journal");
  {
    Database db(staged.path().string(), sqlite::Open::ReadWrite, "results database");
    db.exec("PRAGMA application_id = " + std::to_string(kApplicationId));
    db.exec("PRAGMA FOREIGN_KEYS = ON");
    createTables(db);
    fill(db);
    createViews(db);
    db.exec("COMMIT");
  }
  if (const std::error_code ec = staged.commit())
    throw mapping::InputError(dbPath + ": cannot move the database into place (" + ec.message() + ")");
}

/// Parameter keys as they reach SQL: scenario keys only (letters, digits, '_', '.'), none that
/// would repeat a fixed column of `experiments` or another key once dots become underscores.
void checkParamKeys(const std::set<std::string>& keys) {
  static const std::set<std::string> fixed{"id",      "name",     "totaltime", "timelimit", "memorylimit", "runcount",
                                           "version", "hostname", "cpuinfo",   "date",      "seed",        "setup"};
  std::map<std::string, std::string> byColumn;
  for (const auto& k : keys) {
    const bool ok = !k.empty() && k.size() <= 200 && std::all_of(k.begin(), k.end(), [](char ch) {
      return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.';
    });
    if (!ok)
      throw mapping::InputError("params: key '" + k.substr(0, 60) +
                                "': expected a scenario key (letters, digits, '_' and '.', at most 200)");
    const std::string c = column(k);
    if (fixed.count(lowered(c)) != 0)
      throw mapping::InputError("params: key '" + k + "': expected a name other than the experiments columns");
    const auto [it, fresh] = byColumn.emplace(lowered(c), k);
    if (!fresh)
      throw mapping::InputError("params: keys '" + it->second + "' and '" + k + "' both become column '" + c +
                                "'; expected distinct names");
  }
}

/// The SQL type that holds every value of @p values (nulls aside): BOOLEAN, INTEGER, REAL
/// or TEXT (any string, or a mix no number type holds).
std::string sqlTypeOf(const std::vector<const nlohmann::json*>& values) {
  bool anyBool = false, anyInt = false, anyReal = false, anyText = false;
  for (const nlohmann::json* v : values) {
    if (v == nullptr || v->is_null()) continue;
    if (v->is_boolean())
      anyBool = true;
    else if (v->is_number_integer())
      anyInt = true;
    else if (v->is_number())
      anyReal = true;
    else
      anyText = true;
  }
  if (anyText || (anyBool && (anyInt || anyReal))) return "TEXT";
  if (anyBool) return "BOOLEAN";
  if (anyReal) return "REAL";
  return anyInt ? "INTEGER" : "REAL";
}

/// @p v as a column of type @p type stores it (TEXT: strings as they are, the rest as JSON).
nlohmann::json stored(const std::string& type, const nlohmann::json& v) {
  if (v.is_null() || type != "TEXT" || v.is_string()) return v;
  return v.dump();
}

/// The fields of a row that say which run it is or hold structure, not a run property.
const std::set<std::string> kNotRunColumns{
    "run",      "experiment", "experiment_fingerprint", "experiment_seed", "params", "scheme_settings",
    "progress", "scheme"};
/// OMPL's run columns, first in `runs`.
const std::vector<std::pair<std::string, std::string>> kOmplRunColumns = {
    {"time", "REAL"}, {"solved", "BOOLEAN"}, {"simplification_time", "REAL"}, {"status", "ENUM"}, {"memory", "REAL"}};

/// A run's identity in a database: (experiment, params, scheme, seed).
std::string identityOf(const nlohmann::json& r) {
  return r.value("experiment", std::string("vmcs")) + "\n" + (r.contains("params") ? r["params"].dump() : "{}") + "\n" +
         r["scheme"].get<std::string>() + "\n" + (r.contains("seed") ? r["seed"].dump() : "null");
}

/// The CPU as OMPL's cpuinfo column describes it: the model name(s) and the core count.
std::string cpuInfo() {
  std::ifstream f("/proc/cpuinfo");
  std::set<std::string> models;
  int cores = 0;
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("processor", 0) == 0) ++cores;
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) models.insert(line.substr(line.find_first_not_of(' ', colon + 1)));
    }
  }
  std::string out;
  for (const auto& m : models) out += (out.empty() ? "" : "; ") + m;
  if (out.empty()) out = "unknown CPU";
  return out + " (" + std::to_string(cores) + " logical cores)";
}

/// Why a database cannot be appended to: it lacks the rows an append rebuilds from.
constexpr const char* kNoStoredRows =
    "holds no vmcs_rows table (written by 'vmcs bench' or an older vmcs); expected a database 'vmcs db' "
    "wrote, or rebuild it from the JSONL files without --append";

/// Whether @p dbPath has the `vmcs_rows` table an append needs (checked without reading it).
bool holdsRows(const std::string& dbPath) {
  try {
    Database db(dbPath, sqlite::Open::ReadOnly, "results database");
    sqlite::Statement st(db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'vmcs_rows'");
    return st.step();
  } catch (const SqliteError&) {
    return false;
  }
}

/// The rows stored in a database writeResultsDb made (its `vmcs_rows`), for an append.
std::vector<nlohmann::json> storedRows(const std::string& dbPath) {
  std::vector<nlohmann::json> out;
  std::optional<Database> db;
  try {
    db.emplace(dbPath, sqlite::Open::ReadOnly, "results database");
  } catch (const SqliteError&) {
    throw mapping::InputError(dbPath + ": cannot open the database to append to it");
  }
  std::optional<sqlite::Statement> st;
  try {
    st.emplace(*db, "SELECT row FROM vmcs_rows ORDER BY id");
  } catch (const SqliteError&) {
    throw mapping::InputError(dbPath + ": " + kNoStoredRows);
  }
  while (st->step()) {
    try {
      out.push_back(nlohmann::json::parse(st->text(0).value_or("")));
    } catch (const std::exception&) {
      throw mapping::InputError(dbPath +
                                ": vmcs_rows holds a row that is not JSON; expected a database 'vmcs db' wrote");
    }
  }
  return out;
}

/// The run-property column of a row field: a trailing unit "_s" or "_m" dropped (as the
/// earlier fixed columns were named), unless that would meet another field or OMPL's columns.
/// SQLite column names ignore case: a field that would repeat one is refused.
std::map<std::string, std::string> runColumnNames(const std::vector<std::string>& fields) {
  if (fields.size() > 1900)
    throw mapping::InputError("rows: " + std::to_string(fields.size()) +
                              " distinct fields; expected at most 1900 (SQLite's column limit)");
  std::set<std::string> reserved{"id", "experimentid", "plannerid"};
  for (const auto& [name, type] : kOmplRunColumns) reserved.insert(name);
  std::set<std::string> taken = reserved;
  for (const auto& f : fields) taken.insert(lowered(f));
  std::map<std::string, std::string> out, byColumn;  // field -> column; lowered column -> field
  for (const auto& f : fields) {
    if (reserved.count(lowered(f)) != 0)
      throw mapping::InputError("row field '" + f + "': expected a name other than the runs table's own columns");
    std::string c = f;
    for (const char* unit : {"_s", "_m"}) {
      const std::string u(unit);
      if (f.size() > u.size() + 1 && f.compare(f.size() - u.size(), u.size(), u) == 0) {
        const std::string shorter = f.substr(0, f.size() - u.size());
        if (taken.count(lowered(shorter)) == 0) c = shorter;
      }
    }
    const auto [it, fresh] = byColumn.emplace(lowered(c), f);
    if (!fresh)
      throw mapping::InputError("row fields '" + it->second + "' and '" + f + "' both become column '" + c +
                                "' (SQLite ignores case); expected distinct names");
    out[f] = c;
  }
  return out;
}

/// @p key of row @p r as a number, @p otherwise when absent or not a number (null included).
double numberOr(const nlohmann::json& r, const char* key, double otherwise) {
  const auto it = r.find(key);
  return it != r.end() && it->is_number() ? it->get<double>() : otherwise;
}
}  // namespace

void checkResultsDbTarget(const std::string& dbPath, DbWrite mode) {
  const fs::path target(dbPath);
  if (target.filename().empty() || target.filename() == "." || target.filename() == "..")
    throw mapping::InputError(dbPath + ": expected a file name for the database");
  std::error_code ec;
  const auto st = fs::symlink_status(target, ec);
  if (!ec && fs::exists(st)) {
    if (mode == DbWrite::New)
      throw mapping::InputError(dbPath +
                                ": exists; pass --append (vmcs sweep: --db-append) to add these runs to it, or "
                                "choose a new file name (nothing was changed)");
    if (!fs::is_regular_file(st) || !isOurDatabase(dbPath))
      throw mapping::InputError(dbPath +
                                ": exists and is not a database vmcs wrote; expected a new file name "
                                "(nothing was changed)");
    if (mode == DbWrite::Append && !holdsRows(dbPath)) throw mapping::InputError(dbPath + ": " + kNoStoredRows);
  }
  const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(folder, ec))
    throw mapping::InputError(dbPath + ": folder " + folder.string() + " does not exist");
}

namespace {
/// One writer of a database at a time: the folder it is written into, locked until the new
/// file is in place. A second writer waits (a job array's shards appending at once all land),
/// then reads what the first stored.
mapping::FileLock lockDbFolder(const std::string& dbPath) {
  const fs::path folder = fs::path(dbPath).parent_path().empty() ? fs::path(".") : fs::path(dbPath).parent_path();
  return mapping::FileLock::onFolder(folder.string(), "another vmcs database writer", mapping::FileLock::Wait::Yes);
}
}  // namespace

std::size_t writeResultsDb(const std::vector<nlohmann::json>& newRows, const std::string& dbPath, DbWrite mode) {
  if (mode == DbWrite::ReplaceOurs) mode = DbWrite::New;  // sweep databases are appended to, never replaced
  const mapping::FileLock writer = lockDbFolder(dbPath);  // before the check: two appends must not race
  checkResultsDbTarget(dbPath, mode);
  // Stored rows first, then the new ones; one row per run identity.
  std::vector<nlohmann::json> rows;
  std::map<std::string, std::size_t> byIdentity;
  const bool appending = mode == DbWrite::Append && fs::exists(dbPath);
  const std::size_t storedCount = [&] {
    if (appending)
      for (auto& r : storedRows(dbPath)) rows.push_back(std::move(r));
    return rows.size();
  }();
  std::vector<nlohmann::json> all = std::move(rows);
  rows.clear();
  for (const auto& r : newRows) all.push_back(r);
  {
    // One version of each experiment, as readResultRows asks of files: stored and new rows alike.
    std::map<std::string, std::pair<std::string, bool>> fingerprintOf;  // name -> (fingerprint, stored)
    for (std::size_t k = 0; k < all.size(); ++k) {
      const nlohmann::json& r = all[k];
      if (!r.is_object()) continue;
      const auto name = r.find("experiment"), fp = r.find("experiment_fingerprint");
      if (name == r.end() || fp == r.end() || !name->is_string() || !fp->is_string()) continue;
      const auto [it, fresh] =
          fingerprintOf.emplace(name->get<std::string>(), std::make_pair(fp->get<std::string>(), k < storedCount));
      if (!fresh && it->second.first != fp->get<std::string>())
        throw mapping::InputError(
            dbPath + ": experiment '" + it->first + "' with fingerprint " + fp->get<std::string>() + ", but " +
            (it->second.second ? "the database holds " : "earlier rows have ") + it->second.first +
            "; expected one version of each experiment (write a new database)");
    }
  }
  for (std::size_t k = 0; k < all.size(); ++k) {
    nlohmann::json& r = all[k];
    if (!r.is_object() || !r.contains("scheme") || !r["scheme"].is_string())
      throw mapping::InputError(dbPath + ": a row without its scheme; expected vmcs sweep rows");
    const std::string id = identityOf(r);
    const auto [it, fresh] = byIdentity.emplace(id, rows.size());
    if (fresh) {
      rows.push_back(std::move(r));
      continue;
    }
    const Again again = metAgain(rows[it->second], r);
    if (again == Again::Replace) {
      rows[it->second] = std::move(r);
    } else if (again == Again::Differs) {
      throw mapping::InputError(dbPath + ": run " + (r.contains("run") ? r["run"].dump() : "?") + " of '" +
                                r.value("experiment", std::string("vmcs")) + "' (scheme " +
                                r["scheme"].get<std::string>() + ", seed " + r.value("seed", nlohmann::json()).dump() +
                                ") differs from the one " +
                                (k < storedCount || it->second < storedCount ? "stored" : "given earlier") +
                                "; expected one result per run (nothing was changed)");
    }
  }

  // Swept keys that are settings of a row's scheme belong to its planner configuration.
  std::set<std::string> plannerKeys, problemKeys;
  for (const auto& r : rows) {
    if (!r.contains("params")) continue;
    for (const auto& [k, v] : r["params"].items())
      if (r.contains("scheme_settings") && r["scheme_settings"].is_object() && r["scheme_settings"].contains(k))
        plannerKeys.insert(k);
  }
  for (const auto& r : rows)
    if (r.contains("params"))
      for (const auto& [k, v] : r["params"].items())
        if (plannerKeys.count(k) == 0) problemKeys.insert(k);
  checkParamKeys(problemKeys);
  std::map<std::string, std::string> paramType;
  for (const auto& k : problemKeys) {
    std::vector<const nlohmann::json*> values;
    for (const auto& r : rows)
      if (r.contains("params") && r["params"].contains(k)) values.push_back(&r["params"][k]);
    paramType[k] = sqlTypeOf(values);
  }
  // Run properties: every scalar field of any row, sorted by name.
  std::set<std::string> fieldSet;
  for (const auto& r : rows)
    for (const auto& [k, v] : r.items())
      if (kNotRunColumns.count(k) == 0 && (v.is_primitive() || v.is_null())) fieldSet.insert(k);
  const std::vector<std::string> fields(fieldSet.begin(), fieldSet.end());
  const auto columnOf = runColumnNames(fields);
  for (const auto& f : fields) {
    const std::string& c = columnOf.at(f);
    const bool ok = !c.empty() && c.size() <= 200 && std::all_of(c.begin(), c.end(), [](char ch) {
      return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_';
    });
    if (!ok) throw mapping::InputError("row field '" + f.substr(0, 60) + "': expected letters, digits and '_'");
  }
  std::map<std::string, std::string> fieldType;
  for (const auto& f : fields) {
    std::vector<const nlohmann::json*> values;
    for (const auto& r : rows)
      if (r.contains(f)) values.push_back(&r[f]);
    fieldType[f] = sqlTypeOf(values);
  }
  // The status enum: OMPL-like names of end_reason, the usual ones first.
  std::vector<std::string> statuses = kStatus;
  for (const auto& r : rows) {
    const std::string reason = r.value("end_reason", std::string("timeout"));
    if (std::find(statuses.begin(), statuses.end(), reason) == statuses.end()) statuses.push_back(reason);
  }
  // Progress columns: every key of any row's progress but its time.
  std::set<std::string> progressKeys;
  for (const auto& r : rows)
    if (r.contains("progress") && r["progress"].is_object())
      for (const auto& [k, v] : r["progress"].items())
        if (k != "time_s") progressKeys.insert(k);
  std::set<std::string> progressColumns;
  for (const auto& k : progressKeys) {
    const bool ok = !k.empty() && k.size() <= 200 && lowered(k) != "time" && lowered(k) != "runid" &&
                    std::all_of(k.begin(), k.end(),
                                [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; });
    if (!ok || !progressColumns.insert(lowered(k)).second)
      throw mapping::InputError("progress: key '" + k.substr(0, 60) +
                                "': expected letters, digits and '_', distinct ignoring case, not time or runid");
  }
  if (progressKeys.size() > 1900)
    throw mapping::InputError("progress: " + std::to_string(progressKeys.size()) + " keys; expected at most 1900");

  try {
    writeStaged(dbPath, [&](Database& db) {
      for (const auto& [name, type] : kOmplRunColumns) db.exec("ALTER TABLE runs ADD " + name + " " + type);
      for (const auto& f : fields) db.exec("ALTER TABLE runs ADD " + quoted(columnOf.at(f)) + " " + fieldType.at(f));
      for (std::size_t k = 0; k < statuses.size(); ++k)
        insert(db, "INSERT INTO enums VALUES (?,?,?)", {"status", static_cast<long long>(k), statuses[k]});
      for (const auto& k : problemKeys)
        db.exec("ALTER TABLE experiments ADD " + quoted(column(k)) + " " + paramType.at(k));
      for (const auto& k : progressKeys) db.exec("ALTER TABLE progress ADD " + quoted(k) + " REAL");
      db.exec("CREATE TABLE vmcs_rows (id INTEGER PRIMARY KEY AUTOINCREMENT, identity TEXT UNIQUE, row TEXT)");

      char host[256] = "unknown";
      ::gethostname(host, sizeof host - 1);
      const std::time_t now = std::time(nullptr);
      char date[64];
      std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
      const std::string cpu = cpuInfo();

      db.exec("BEGIN");
      // Experiments: (name, the values of the problem keys).
      std::map<std::string, std::vector<const nlohmann::json*>> groups;
      auto problemOf = [&](const nlohmann::json& r) {
        nlohmann::json p = nlohmann::json::object();
        if (r.contains("params"))
          for (const auto& [k, v] : r["params"].items())
            if (problemKeys.count(k) != 0) p[k] = v;
        return p;
      };
      for (const auto& r : rows)
        groups[r.value("experiment", std::string("vmcs")) + "\n" + problemOf(r).dump()].push_back(&r);
      // Planner configurations: (scheme, values of its swept settings), with all its settings.
      auto plannerOf = [&](const nlohmann::json& r) {
        std::string name = r["scheme"].get<std::string>(), swept;
        if (r.contains("params"))
          for (const auto& [k, v] : r["params"].items())
            if (plannerKeys.count(k) != 0 && r.contains("scheme_settings") && r["scheme_settings"].contains(k))
              swept += (swept.empty() ? "" : ", ") + k + "=" + (v.is_string() ? v.get<std::string>() : v.dump());
        if (!swept.empty()) name += " [" + swept + "]";
        std::string settings;
        if (r.contains("scheme_settings") && r["scheme_settings"].is_object())
          for (const auto& [k, v] : r["scheme_settings"].items())
            settings += k + " = " + (v.is_string() ? v.get<std::string>() : v.dump()) + "\n";
        return std::make_pair(name, settings);
      };
      std::map<std::string, long long> experimentIds;
      std::map<std::pair<std::string, std::string>, long long> plannerIds;
      for (const auto& [key, members] : groups) {
        double total = 0.0, limit = 0.0;
        std::map<std::pair<std::string, std::string>, int> perPlanner;
        for (const auto* r : members) {
          total += numberOr(*r, "wall_time_s", 0.0);
          limit = std::max(limit, numberOr(*r, "sim_time_s", 0.0));
          ++perPlanner[plannerOf(*r)];
        }
        int runcount = 0;
        for (const auto& [p, n] : perPlanner) runcount = std::max(runcount, n);
        const auto& first = *members.front();
        const nlohmann::json problem = problemOf(first);
        std::string sql =
            "INSERT INTO experiments (name, totaltime, timelimit, memorylimit, runcount, version, hostname, cpuinfo, "
            "date, seed, setup";
        std::vector<nlohmann::json> vals{first.value("experiment", std::string("vmcs")),
                                         total,
                                         limit,
                                         0.0,
                                         runcount,
                                         "vmcs 0.1.0",
                                         host,
                                         cpu,
                                         date,
                                         std::to_string(first.value("experiment_seed", 0ULL)),
                                         problem.dump()};
        for (const auto& k : problemKeys) {
          sql += ", " + quoted(column(k));
          vals.push_back(problem.contains(k) ? stored(paramType.at(k), problem[k]) : nlohmann::json(nullptr));
        }
        sql += ") VALUES (" + placeholders(vals.size()) + ")";
        experimentIds[key] = insert(db, sql, vals);
      }
      std::string cols = "experimentid, plannerid";
      for (const auto& [name, type] : kOmplRunColumns) cols += ", " + name;
      for (const auto& f : fields) cols += ", " + quoted(columnOf.at(f));
      const std::string runSql =
          "INSERT INTO runs (" + cols + ") VALUES (" + placeholders(2 + kOmplRunColumns.size() + fields.size()) + ")";
      std::string progressSql = "INSERT OR REPLACE INTO progress (runid, time";
      for (const auto& k : progressKeys) progressSql += ", " + quoted(k);
      progressSql += ") VALUES (" + placeholders(2 + progressKeys.size()) + ")";
      for (const auto& [key, members] : groups) {
        for (const auto* r : members) {
          const auto planner = plannerOf(*r);
          if (plannerIds.count(planner) == 0)
            plannerIds[planner] =
                insert(db, "INSERT INTO plannerConfigs VALUES (?,?,?)", {nullptr, planner.first, planner.second});
          const bool done = r->value("completed", false);
          const auto num = [&](const char* f) { return r->contains(f) ? (*r)[f] : nlohmann::json(nullptr); };
          const std::string reason = r->value("end_reason", std::string("timeout"));
          const auto status =
              static_cast<long long>(std::find(statuses.begin(), statuses.end(), reason) - statuses.begin());
          std::vector<nlohmann::json> vals{experimentIds[key],
                                           plannerIds[planner],
                                           done ? num("completion_time_s") : num("sim_time_s"),
                                           done,
                                           0.0,
                                           status,
                                           0.0};
          for (const auto& f : fields)
            vals.push_back(r->contains(f) ? stored(fieldType.at(f), (*r)[f]) : nlohmann::json(nullptr));
          const long long runId = insert(db, runSql, vals);
          if (r->contains("progress") && (*r)["progress"].is_object() && (*r)["progress"].contains("time_s")) {
            const nlohmann::json& pr = (*r)["progress"];
            const nlohmann::json& times = pr["time_s"];
            for (std::size_t i = 0; times.is_array() && i < times.size(); ++i) {
              if (!times[i].is_number()) continue;
              std::vector<nlohmann::json> pv{runId, times[i]};
              for (const auto& k : progressKeys) {
                const bool has = pr.contains(k) && pr[k].is_array() && i < pr[k].size() && pr[k][i].is_number();
                pv.push_back(has ? pr[k][i] : nlohmann::json(nullptr));
              }
              insert(db, progressSql, pv);
            }
          }
          insert(db, "INSERT INTO vmcs_rows (identity, row) VALUES (?,?)", {identityOf(*r), r->dump()});
        }
      }
    });
  } catch (const mapping::InputError&) {
    throw;
  } catch (const SqliteError& ex) {  // SQLite refused something: the old file (or none) stays
    const std::string message = dbPath + ": cannot write the database (" + ex.what() + "; nothing was changed)";
    if (ex.code() == SQLITE_FULL || ex.code() == SQLITE_IOERR) throw mapping::WriteError(message);  // the machine's
    throw mapping::InputError(message);
  } catch (const mapping::WriteError&) {
    throw;
  } catch (const std::exception& ex) {
    throw mapping::InputError(dbPath + ": cannot write the database (" + ex.what() + "; nothing was changed)");
  }
  return rows.size();
}

void writeBenchmarkDb(const std::vector<nlohmann::json>& experiments, const std::string& dbPath) {
  const mapping::FileLock writer = lockDbFolder(dbPath);
  checkResultsDbTarget(dbPath, DbWrite::ReplaceOurs);
  static const std::set<std::string> fixedExperimentColumns{"id",          "name",     "totaltime", "timelimit",
                                                            "memorylimit", "runcount", "version",   "hostname",
                                                            "cpuinfo",     "date",     "seed",      "setup"};
  static const std::set<std::string> fixedRunColumns{"id", "experimentid", "plannerid"};
  // Columns: the union over problems and planners, in first-seen order; one type each.
  std::vector<std::pair<std::string, std::string>> expCols, runCols, progCols;
  std::map<std::string, std::string> typeOf;
  auto addColumn = [&](std::vector<std::pair<std::string, std::string>>& cols, const std::string& table,
                       const std::string& key, const std::set<std::string>& fixed) {
    auto [name, type] = propertyColumn(key);
    const std::string lower = lowered(name);  // SQLite column names ignore case
    if (fixed.count(lower) != 0) return;
    const auto [it, fresh] = typeOf.emplace(table + "." + lower, type);
    if (fresh)
      cols.emplace_back(name, type);
    else if (it->second != type)
      throw mapping::InputError("benchmark results: property '" + name + "' is both " + it->second + " and " + type);
  };
  for (const auto& e : experiments) {
    if (!e.is_object() || !e.contains("planners") || !e["planners"].is_array())
      throw mapping::InputError("benchmark results: expected objects with a planners array");
    const nlohmann::json parameters = e.value("parameters", nlohmann::json::object());
    for (const auto& [k, v] : parameters.items()) addColumn(expCols, "experiments", k, fixedExperimentColumns);
    for (const auto& p : e["planners"]) {
      const nlohmann::json runs = p.value("runs", nlohmann::json::array());
      for (const auto& r : runs)
        for (const auto& [k, v] : r.items()) addColumn(runCols, "runs", k, fixedRunColumns);
      const nlohmann::json progressNames = p.value("progress_names", nlohmann::json::array());
      for (const auto& n : progressNames) addColumn(progCols, "progress", n.get<std::string>(), {"runid", "time"});
    }
  }
  writeStaged(dbPath, [&](Database& db) {
    for (const auto& [name, type] : expCols) db.exec("ALTER TABLE experiments ADD " + quoted(name) + " " + type);
    for (const auto& [name, type] : runCols) db.exec("ALTER TABLE runs ADD " + quoted(name) + " " + type);
    for (const char* needed : {"time", "solved", "simplification_time"})  // the views read them
      if (typeOf.count(std::string("runs.") + needed) == 0)
        db.exec(std::string("ALTER TABLE runs ADD ") + needed +
                (std::string(needed) == "solved" ? " BOOLEAN" : " REAL"));
    for (const auto& [name, type] : progCols) db.exec("ALTER TABLE progress ADD " + quoted(name) + " " + type);
    db.exec("BEGIN");
    std::set<std::string> enumsWritten;
    std::map<std::pair<std::string, std::string>, long long> plannerIds;  // (name, settings)
    for (const auto& e : experiments) {
      const nlohmann::json enums = e.value("enums", nlohmann::json::object());
      for (const auto& [name, values] : enums.items()) {
        if (!enumsWritten.insert(name).second) continue;
        for (std::size_t k = 0; k < values.size(); ++k)
          insert(db, "INSERT INTO enums VALUES (?,?,?)", {name, static_cast<long long>(k), values[k]});
      }
      std::string sql =
          "INSERT INTO experiments (name, totaltime, timelimit, memorylimit, runcount, version, hostname, cpuinfo, "
          "date, seed, setup";
      std::vector<nlohmann::json> vals{e.value("name", std::string()),
                                       e.value("total_duration_s", 0.0),
                                       e.value("max_time_s", 0.0),
                                       e.value("max_mem_mb", 0.0),
                                       e.value("run_count", 0),
                                       e.value("version", std::string()),
                                       e.value("host", std::string()),
                                       e.value("cpuinfo", std::string()),
                                       e.value("start_time", std::string()),
                                       std::to_string(e.value("seed", 0ULL)),
                                       e.value("setup", std::string())};
      const nlohmann::json parameters = e.value("parameters", nlohmann::json::object());
      for (const auto& [k, v] : parameters.items()) {
        const auto [name, type] = propertyColumn(k);
        if (fixedExperimentColumns.count(lowered(name)) != 0) continue;
        sql += ", " + quoted(name);
        vals.push_back(typedValue(type, v.is_string() ? v.get<std::string>() : v.dump()));
      }
      sql += ") VALUES (" + placeholders(vals.size()) + ")";
      const long long experimentId = insert(db, sql, vals);
      for (const auto& p : e["planners"]) {
        std::string settings;  // the statistics script's form: "name = value\n;" per setting
        const nlohmann::json plannerSettings = p.value("settings", nlohmann::json::object());
        for (const auto& [k, v] : plannerSettings.items())
          settings += k + " = " + (v.is_string() ? v.get<std::string>() : v.dump()) + "\n;";
        const std::string plannerName = p.value("name", std::string());
        auto [it, fresh] = plannerIds.emplace(std::make_pair(plannerName, settings), 0);
        if (fresh)
          it->second = insert(db, "INSERT INTO plannerConfigs VALUES (?,?,?)", {nullptr, plannerName, settings});
        const nlohmann::json runs = p.value("runs", nlohmann::json::array());
        const nlohmann::json progress = p.value("progress", nlohmann::json::array());
        for (std::size_t r = 0; r < runs.size(); ++r) {
          std::string cols = "experimentid, plannerid";
          std::vector<nlohmann::json> rv{experimentId, it->second};
          for (const auto& [k, v] : runs[r].items()) {
            const auto [name, type] = propertyColumn(k);
            if (fixedRunColumns.count(lowered(name)) != 0) continue;
            cols += ", " + quoted(name);
            rv.push_back(typedValue(type, v.is_string() ? v.get<std::string>() : v.dump()));
          }
          const long long runId =
              insert(db, "INSERT INTO runs (" + cols + ") VALUES (" + placeholders(rv.size()) + ")", rv);
          if (r >= progress.size()) continue;
          for (const auto& sample : progress[r]) {
            std::string pc = "runid";
            std::vector<nlohmann::json> pv{runId};
            for (const auto& [k, v] : sample.items()) {
              const auto [name, type] = propertyColumn(k);
              pc += ", " + quoted(name);
              pv.push_back(typedValue(type, v.is_string() ? v.get<std::string>() : v.dump()));
            }
            insert(db, "INSERT OR IGNORE INTO progress (" + pc + ") VALUES (" + placeholders(pv.size()) + ")", pv);
          }
        }
      }
    }
  });
}

}  // namespace vmcs::experiments
