#pragma once
/// @file
/// The project's one SQLite wrapper: a connection and its prepared statements, each released
/// by its destructor, and every refusal an Error that keeps SQLite's result code (a full disk
/// is SQLITE_FULL, not a message to match). The results database (results_db.hpp) and the
/// service's missions database use it.
///
/// Thread-safety rule: SQLite's. A Database opened with `serialized` may be shared by threads
/// (SQLITE_OPEN_FULLMUTEX), each statement stepped by one thread at a time; otherwise a
/// Database and its statements are used from one thread at a time.

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

struct sqlite3;
struct sqlite3_stmt;

namespace vmcs::experiments::sqlite {

/// What SQLite refused, with its primary result code (SQLITE_FULL, SQLITE_IOERR, ...).
class Error : public std::runtime_error {
 public:
  Error(int code, const std::string& message) : std::runtime_error(message), code_(code & 0xff) {}
  [[nodiscard]] int code() const { return code_; }

 private:
  int code_;
};

/// How a database is opened.
enum class Open : std::uint8_t {
  ReadOnly,   ///< an existing file, never written
  ReadWrite,  ///< read and written; created if absent
};

class Statement;

/// One connection. Messages start with @p label ("missions database", "sqlite").
class Database {
 public:
  Database(const std::string& path, Open mode, std::string label, bool serialized = false);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  /// Runs @p sql (one or more statements without results).
  void exec(const std::string& sql);
  /// Waits up to @p ms for a lock another connection holds (sqlite3_busy_timeout).
  void busyTimeout(int ms);
  /// The rowid of the last row inserted on this connection.
  [[nodiscard]] long long lastInsertRowid() const;
  /// What SQLite said of the last call on this connection, as an Error with @p code.
  [[nodiscard]] Error error(int code) const;
  [[nodiscard]] const std::string& label() const { return label_; }

 private:
  friend class Statement;
  sqlite3* db_ = nullptr;
  std::string label_;
};

/// One prepared statement; parameters count from 1, result columns from 0.
class Statement {
 public:
  Statement(Database& db, const std::string& sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, const std::string& v);
  Statement& bind(int i, long long v);
  Statement& bind(int i, double v);
  Statement& bindNull(int i);
  /// A JSON value: null, a boolean (0/1), an integer, a number, a string; anything else as its
  /// JSON text.
  Statement& bindJson(int i, const nlohmann::json& v);
  /// Steps once: true while there is a row, false when done.
  bool step();
  /// Steps to the end, for a statement that returns no rows.
  void run();
  /// Column @p col of the current row as text, or nullopt for NULL.
  [[nodiscard]] std::optional<std::string> text(int col) const;
  [[nodiscard]] long long integer(int col) const;

 private:
  Database& db_;
  sqlite3_stmt* st_ = nullptr;
};

}  // namespace vmcs::experiments::sqlite
