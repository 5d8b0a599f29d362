#pragma once
// What the service tests share: a scratch folder, a server on an ephemeral loopback port, and
// requests whose answers keep their status beside the body.
#include "vmcs/baselines/registry.hpp"
#include "vmcs/service/server.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <string>

namespace service_test {

namespace fs = std::filesystem;
using nlohmann::json;
using vmcs::service::Server;
using vmcs::service::ServerOptions;

inline const fs::path kMaps = fs::path(VMCS_SOURCE_DIR) / "maps";

/// A fresh folder under the temp dir, removed with everything in it when the test ends.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name) {
    std::string tmpl = (fs::temp_directory_path() / ("vmcs-service-" + name + "-XXXXXX")).string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp");
    path_ = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// A server on 127.0.0.1 and an ephemeral port, its missions in a scratch folder (or @p dataDir).
class Harness {
 public:
  explicit Harness(ServerOptions o = {}, const fs::path& dataDir = {}) : data_("data") {
    vmcs::baselines::registerSchemes();
    o.port = 0;
    if (o.mapDir.empty()) o.mapDir = kMaps;
    o.dataDir = dataDir.empty() ? data_.path() : dataDir;
    server_ = std::make_unique<Server>(o);
    server_->start();
  }
  [[nodiscard]] httplib::Client client() const {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(60, 0);
    return c;
  }
  Server& server() { return *server_; }
  void stop() { server_->stop(); }

 private:
  ScratchDir data_;
  std::unique_ptr<Server> server_;
};

inline json body(const httplib::Result& r) { return json::parse(r->body); }

inline json post(httplib::Client& c, const std::string& path, const json& j) {
  auto r = c.Post(path, j.dump(), "application/json");
  EXPECT_TRUE(r) << path;
  if (!r) return json{};
  json out = r->body.empty() ? json::object() : json::parse(r->body);
  out["_status"] = r->status;
  return out;
}

/// The error a 4xx names: its status and field.
inline void expectError(const json& j, int status, const std::string& field) {
  EXPECT_EQ(j["_status"], status) << j.dump();
  ASSERT_TRUE(j.contains("error")) << j.dump();
  EXPECT_EQ(j["error"]["field"], field) << j.dump();
  EXPECT_FALSE(j["error"]["message"].get<std::string>().empty());
}

}  // namespace service_test
