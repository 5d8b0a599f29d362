#include "vmcs/service/server.hpp"

#include "http_server.hpp"

#include "vmcs/service/router.hpp"

namespace vmcs::service {

struct Server::Impl {
  Router router;
  HttpServer http;
  int boundPort = 0;
  bool started = false, stopped = false;

  explicit Impl(ServerOptions o) : router(std::move(o)), http(router, router.options()) {}
};

Server::Server(ServerOptions o) : impl_(std::make_unique<Impl>(std::move(o))) {}

Server::~Server() { stop(); }

void Server::start() {
  Impl& m = *impl_;
  if (m.started) return;
  m.boundPort = m.http.start();
  m.started = true;
}

void Server::stop() {
  Impl& m = *impl_;
  if (m.stopped) return;
  m.stopped = true;
  // No new connections and no new requests read; missions interrupted (recorded as such);
  // plans already queued still run, so the requests in flight get their answers; then the
  // transport waits for those answers and joins its threads.
  m.http.stopAccepting();
  m.router.shutdown();
  m.http.finish(m.router.options().requestTimeoutS + 5.0);
}

void Server::loadMap(const std::string& name) { impl_->router.loadMap(name); }

int Server::port() const { return impl_->boundPort; }

const ServerOptions& Server::options() const { return impl_->router.options(); }

Router& Server::router() { return impl_->router; }

}  // namespace vmcs::service
