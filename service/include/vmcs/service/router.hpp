#pragma once
/// @file
/// The planning service's request router: one HTTP request in (method, target, headers,
/// body), one answer out, no sockets. The transport (http_server.cpp) reads requests within
/// its limits and deadlines and hands them here; tests and the HTTP fuzzer (fuzz/fuzz_http.cpp)
/// call it in-process. Routes, bodies and errors: docs/service.md, docs/service-openapi.yaml.
///
/// Thread-safety rule: admit() and handle() may be called from any number of threads at once;
/// loadMap() too. shutdown() from one controlling thread, after which handle() answers 503.

#include "vmcs/service/server.hpp"

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace vmcs::service {

/// A request as the transport read it.
struct HttpRequest {
  std::string method;                                        ///< "GET", "POST", "DELETE", ... (as sent)
  std::string target;                                        ///< path and query string as sent ("/v1/maps?name=x")
  std::vector<std::pair<std::string, std::string>> headers;  ///< as sent, in order
  std::string body;
  /// The value of header @p name (case-insensitive); "" when absent.
  [[nodiscard]] std::string header(std::string_view name) const;
};

/// An answer. JSON unless contentType says otherwise.
struct HttpResponse {
  int status = 200;
  std::string contentType = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  ///< besides Content-Type and Content-Length
};

/// What the transport does with a request whose head it has read.
struct Admission {
  std::size_t bodyLimit = 0;           ///< bytes the body may have (its route's limit)
  std::optional<HttpResponse> refuse;  ///< set: answer this at once, without reading the body
};

class Router {
 public:
  /// Validates @p o, takes the data folder's lock (a second server on it is refused, naming
  /// the first), opens the missions database and starts the planning workers and mission
  /// runners. Throws std::invalid_argument for bad options, mapping::InputError for an
  /// unusable folder, database or lock.
  explicit Router(ServerOptions o);
  ~Router();
  Router(const Router&) = delete;
  Router& operator=(const Router&) = delete;

  /// Decides on a request from its head alone (its body not read yet): the body limit of its
  /// route, or the answer that refuses it (401 without the token, 404 no route, 413 a
  /// Content-Length over the limit), so nothing unauthenticated or too large is read.
  [[nodiscard]] Admission admit(const HttpRequest& head) const;
  /// Answers @p req (its body read whole): admit() again, then the route. Never throws;
  /// every refusal is a 4xx in the one error shape naming the field.
  [[nodiscard]] HttpResponse handle(const HttpRequest& req);
  /// Counts an answer the transport gave itself (400 malformed, 408 too slow, 413, 431, 503
  /// too many connections) in /v1/metrics.
  void recordTransport(const std::string& method, int status) const;
  /// Loads map @p name from the map folder (as POST /v1/maps does); throws mapping::InputError
  /// naming the map when it cannot.
  void loadMap(const std::string& name);
  /// Stops missions (running ones are interrupted, never done) and lets plans in flight
  /// finish; later requests get 503. Idempotent.
  void shutdown();
  [[nodiscard]] const ServerOptions& options() const;

  /// An answer in the one error shape: {"error": {"status", "field", "message"}}.
  [[nodiscard]] static HttpResponse error(int status, const std::string& field, const std::string& message);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vmcs::service
