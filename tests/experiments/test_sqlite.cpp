// The one SQLite wrapper: values go in and come out as bound, and every refusal is an Error
// with SQLite's result code and the database's label (never a message to match).
#include "vmcs/experiments/sqlite.hpp"

#include <sqlite3.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

using namespace vmcs::experiments::sqlite;
namespace fs = std::filesystem;

namespace {
fs::path freshFile(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("vmcs_sqlite_" + std::to_string(::getpid()));
  fs::create_directories(d);
  fs::remove(d / name);
  return d / name;
}
}  // namespace

TEST(Sqlite, ValuesComeBackAsTheyWereBound) {
  const fs::path f = freshFile("values.db");
  Database db(f.string(), Open::ReadWrite, "test database");
  db.exec("CREATE TABLE t (id INTEGER PRIMARY KEY, a, b, c, d, e)");
  Statement ins(db, "INSERT INTO t (a, b, c, d, e) VALUES (?, ?, ?, ?, ?)");
  ins.bindJson(1, nullptr).bindJson(2, true).bindJson(3, 42).bindJson(4, "text").bindJson(5, nlohmann::json{{"k", 1}});
  ins.run();
  EXPECT_EQ(db.lastInsertRowid(), 1);
  Statement q(db, "SELECT a, b, c, d, e, typeof(c) FROM t");
  ASSERT_TRUE(q.step());
  EXPECT_FALSE(q.text(0).has_value());
  EXPECT_EQ(q.integer(1), 1);
  EXPECT_EQ(q.integer(2), 42);
  EXPECT_EQ(*q.text(3), "text");
  EXPECT_EQ(*q.text(4), R"({"k":1})");
  EXPECT_EQ(*q.text(5), "integer");
  EXPECT_FALSE(q.step());
  Statement bin(db, "SELECT ?, ?, length(CAST(? AS BLOB))");
  bin.bind(1, 2.5).bind(2, 7LL).bind(3, std::string("a\0b", 3));
  ASSERT_TRUE(bin.step());
  EXPECT_EQ(*bin.text(0), "2.5");
  EXPECT_EQ(bin.integer(1), 7);
  EXPECT_EQ(bin.integer(2), 3);  // std::string binds with its length
}

TEST(Sqlite, ARefusalKeepsItsResultCodeAndTheDatabasesLabel) {
  const fs::path f = freshFile("refusals.db");
  Database db(f.string(), Open::ReadWrite, "test database");
  db.exec("CREATE TABLE t (id TEXT UNIQUE NOT NULL)");
  Statement ins(db, "INSERT INTO t VALUES (?)");
  ins.bind(1, std::string("a")).run();
  Statement again(db, "INSERT INTO t VALUES (?)");
  again.bind(1, std::string("a"));
  try {
    again.run();
    FAIL() << "a repeated unique value was stored";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), SQLITE_CONSTRAINT);
    EXPECT_EQ(std::string(e.what()).rfind("test database: ", 0), 0U) << e.what();
  }
  try {
    Statement bad(db, "SELECT a FROM nowhere");
    FAIL() << "a statement on a missing table was prepared";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), SQLITE_ERROR);
    EXPECT_NE(std::string(e.what()).find("nowhere"), std::string::npos) << e.what();
  }
  try {
    db.exec("DROP TABLE nowhere");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("in: DROP TABLE nowhere"), std::string::npos) << e.what();
  }
}

TEST(Sqlite, ReadOnlyNeitherCreatesNorWrites) {
  const fs::path f = freshFile("absent.db");
  try {
    Database db(f.string(), Open::ReadOnly, "test database");
    FAIL() << "a missing database opened read-only";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), SQLITE_CANTOPEN);
    EXPECT_EQ(std::string(e.what()).rfind(f.string() + ": cannot open the test database (", 0), 0U) << e.what();
  }
  EXPECT_FALSE(fs::exists(f));
  { Database(f.string(), Open::ReadWrite, "test database").exec("CREATE TABLE t (a)"); }
  Database ro(f.string(), Open::ReadOnly, "test database");
  try {
    ro.exec("INSERT INTO t VALUES (1)");
    FAIL() << "a read-only database was written";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), SQLITE_READONLY);
  }
}
