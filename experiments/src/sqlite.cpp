#include "vmcs/experiments/sqlite.hpp"

#include <sqlite3.h>
#include <nlohmann/json.hpp>

#include <utility>

namespace vmcs::experiments::sqlite {

Database::Database(const std::string& path, Open mode, std::string label, bool serialized) : label_(std::move(label)) {
  int flags = mode == Open::ReadOnly ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  if (serialized) flags |= SQLITE_OPEN_FULLMUTEX;
  if (const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr); rc != SQLITE_OK) {
    const std::string msg = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(rc, path + ": cannot open the " + label_ + " (" + msg + ")");
  }
}

Database::~Database() { sqlite3_close(db_); }

void Database::exec(const std::string& sql) {
  char* err = nullptr;
  if (const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err); rc != SQLITE_OK) {
    const std::string msg = err != nullptr ? err : sqlite3_errstr(rc);
    sqlite3_free(err);
    throw Error(rc, label_ + ": " + msg + " in: " + sql.substr(0, 200));
  }
}

void Database::busyTimeout(int ms) { sqlite3_busy_timeout(db_, ms); }

long long Database::lastInsertRowid() const { return sqlite3_last_insert_rowid(db_); }

Error Database::error(int code) const { return {code, label_ + ": " + sqlite3_errmsg(db_)}; }

Statement::Statement(Database& db, const std::string& sql) : db_(db) {
  if (const int rc = sqlite3_prepare_v2(db.db_, sql.c_str(), -1, &st_, nullptr); rc != SQLITE_OK) {
    sqlite3_finalize(st_);
    throw db.error(rc);
  }
}

Statement::~Statement() { sqlite3_finalize(st_); }

Statement& Statement::bind(int i, const std::string& v) {
  sqlite3_bind_text(st_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  return *this;
}

Statement& Statement::bind(int i, long long v) {
  sqlite3_bind_int64(st_, i, v);
  return *this;
}

Statement& Statement::bind(int i, double v) {
  sqlite3_bind_double(st_, i, v);
  return *this;
}

Statement& Statement::bindNull(int i) {
  sqlite3_bind_null(st_, i);
  return *this;
}

Statement& Statement::bindJson(int i, const nlohmann::json& v) {
  if (v.is_null()) return bindNull(i);
  if (v.is_boolean()) return bind(i, v.get<bool>() ? 1LL : 0LL);
  if (v.is_number_integer()) return bind(i, v.get<long long>());
  if (v.is_number()) return bind(i, v.get<double>());
  return bind(i, v.is_string() ? v.get<std::string>() : v.dump());
}

bool Statement::step() {
  const int rc = sqlite3_step(st_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  throw db_.error(rc);
}

void Statement::run() {
  while (step()) {}
}

std::optional<std::string> Statement::text(int col) const {
  if (sqlite3_column_type(st_, col) == SQLITE_NULL) return std::nullopt;
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(st_, col));
  return std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(st_, col)));
}

long long Statement::integer(int col) const { return sqlite3_column_int64(st_, col); }

}  // namespace vmcs::experiments::sqlite
