#pragma once
// The planning service's HTTP/1.1 transport on Boost.Beast: reads each request within the
// server's limits and deadlines (header size, body size by route, a read deadline per
// request, an idle deadline between requests, connections open at once, body bytes held at
// once) and hands it to the Router, whose answer it writes back. No socket is ever held by
// a thread while its client is slow: reads and writes are asynchronous on a few I/O threads,
// and only the Router's work runs on the handler threads.
//
// Debian 12's cpp-httplib (0.11.4) was the transport before: it has no limit on the number or
// total size of header lines (its reader grows a line until a newline comes) and no
// deadline per request (a client sending one byte a second before its 5-s read timeout held
// a connection thread for ever), so one client could take the memory or every thread.

#include "vmcs/service/router.hpp"

#include <memory>

namespace vmcs::service {

/// Thread-safety rule: start() and stop() from one controlling thread; everything else runs
/// on the transport's own threads.
class HttpServer {
 public:
  HttpServer(Router& router, const ServerOptions& o);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// Binds host:port (port 0: any free one) and starts accepting; returns the bound port.
  /// Throws std::runtime_error naming host and port when it cannot bind.
  int start();
  /// Stops accepting and closes idle connections; requests in flight are answered (each
  /// connection closes after its answer). Returns once no request is being read.
  void stopAccepting();
  /// Waits for the answers in flight (at most @p seconds), then closes what is left and
  /// joins every thread. Idempotent.
  void finish(double seconds);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vmcs::service
