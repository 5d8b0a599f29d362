#include "http_server.hpp"

#include "vmcs/mapping/environment.hpp"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <limits>
#include <list>
#include <mutex>
#include <thread>
#include <vector>

namespace vmcs::service {

namespace {
namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

/// How long an answer to a client that does not read may take before its connection goes.
constexpr double kWriteTimeoutS = 10.0;
/// How long the answer to a refused connection (too many open) may take.
constexpr double kRefuseTimeoutS = 1.0;
/// How long a closing connection's remaining input is read and dropped.
constexpr double kLingerS = 2.0;
/// Connections refused (503, too many open) at once; beyond, they are closed unanswered.
constexpr int kMaxRefusals = 64;
}  // namespace

struct HttpServer::Impl {
  class Session;

  Router& router;
  ServerOptions opt;
  // Declared before the io_context: sessions its destructor still holds touch these.
  std::mutex sessionsMutex;
  std::condition_variable sessionsChanged;
  std::list<std::weak_ptr<Session>> sessions;
  int open = 0;                           // sessions alive (sessionsMutex)
  std::atomic<std::size_t> bodyBytes{0};  // bytes reserved by bodies being read or handled
  std::atomic<int> refusing{0};           // connections being answered 503 (too many open)
  std::atomic<bool> stopping{false};
  std::atomic<bool> finished{false};
  asio::io_context ioc;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  asio::strand<asio::io_context::executor_type> acceptStrand{asio::make_strand(ioc)};
  tcp::acceptor acceptor{acceptStrand};  // its handlers and its close() run on one strand
  asio::thread_pool handlers;
  std::vector<std::thread> io;

  Impl(Router& r, const ServerOptions& o)
      : router(r), opt(o), handlers(static_cast<std::size_t>(std::max(1, o.handlerThreads))) {}

  /// Reserves @p n body bytes of the in-flight budget (four uploads' worth, at least 256 MiB).
  bool reserve(std::size_t n) {
    const std::size_t budget = std::max<std::size_t>(256U << 20, 4 * opt.maxUploadBytes);
    std::size_t cur = bodyBytes.load();
    do {
      if (cur + n > budget) return false;
    } while (!bodyBytes.compare_exchange_weak(cur, cur + n));
    return true;
  }
  void release(std::size_t n) { bodyBytes.fetch_sub(n); }

  void accept();
  void refuseConnection(tcp::socket socket);
};

/// One connection: read a request (within the limits and its deadline), hand it to the
/// router on a handler thread, write the answer, and again while the client keeps it alive.
class HttpServer::Impl::Session : public std::enable_shared_from_this<Session> {
 public:
  Session(Impl* server, tcp::socket socket)
      : server_(server),
        stream_(std::move(socket)),
        timer_(stream_.get_executor()),
        buffer_(server_->opt.maxHeaderBytes + 65536) {}
  ~Session() {
    if (reserved_ > 0) server_->release(reserved_);
    const std::lock_guard<std::mutex> lock(server_->sessionsMutex);
    --server_->open;
    server_->sessionsChanged.notify_all();
  }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  void run() {
    asio::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->waitForRequest(); });
  }
  /// From stop(): an idle connection, or one still sending its request, closes now; one whose
  /// request is being answered closes after the answer.
  void stop() {
    asio::post(stream_.get_executor(), [self = shared_from_this()] {
      if (self->answering_) return;
      self->timer_.cancel();
      self->close();
    });
  }

 private:
  /// Between requests: wait (idle timeout) for the first byte of the next one.
  void waitForRequest() {
    if (server_->stopping) return close();
    if (buffer_.size() > 0) return readHeader();
    stream_.expires_after(seconds(server_->opt.idleTimeoutS));
    stream_.async_read_some(buffer_.prepare(4096), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      if (ec) return self->close();  // idle too long, closed by the client, or stopping
      self->buffer_.commit(n);
      self->readHeader();
    });
  }

  void readHeader() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(std::min<std::size_t>(server_->opt.maxHeaderBytes, UINT32_MAX)));
    // No body limit while the head is read: Beast would compare a Content-Length with it as the
    // head completes, before admit() has chosen the route's limit (and its message). (Not
    // boost::none: Beast 1.74 compares lengths with the empty optional and refuses every body.)
    parser_->body_limit(std::numeric_limits<std::uint64_t>::max());
    limit_ = 0;
    method_.clear();
    // The whole request, head and body, by one deadline. A timer of our own, not the stream's
    // expiry: that closes the socket, and the client is owed a 408 first.
    deadline_ = Clock::now() + seconds(server_->opt.readTimeoutS);
    stream_.expires_never();
    timedOut_ = false;
    timer_.expires_at(deadline_);
    timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (ec) return;  // cancelled: the request was read in time
      self->timedOut_ = true;
      // Shutting the read side ends the pending read and any read Beast starts after it (a
      // cancel alone would miss one started between two reads); the 408 still goes out.
      beast::error_code ignored;
      self->stream_.socket().shutdown(tcp::socket::shutdown_receive, ignored);
      self->stream_.socket().cancel(ignored);
    });
    http::async_read_header(stream_, buffer_, *parser_,
                            [self = shared_from_this()](beast::error_code ec, std::size_t) { self->onHeader(ec); });
  }

  /// The answer to a request the transport could not read, then the connection closes.
  void failRead(beast::error_code ec) {
    timer_.cancel();
    if (!timedOut_ &&
        (ec == http::error::end_of_stream || ec == http::error::partial_message || ec == asio::error::eof ||
         ec == asio::error::connection_reset || ec == asio::error::operation_aborted))
      return close();  // the client went away: nobody to answer
    if (server_->stopping && !timedOut_) return close();
    int status = 400;
    std::string field = "request";
    std::string message;
    if (timedOut_) {
      status = 408;
      message = "request: not read whole within " + mapping::formatNumber(server_->opt.readTimeoutS) +
                " s (--read-timeout); connection closed";
    } else if (ec == http::error::header_limit || (ec == http::error::buffer_overflow && !parser_->is_header_done())) {
      status = 431;
      field = "headers";
      message = "headers: request line and headers larger than " + std::to_string(server_->opt.maxHeaderBytes) +
                " bytes (--max-header-bytes)";
    } else if (ec == http::error::body_limit) {
      status = 413;
      field = "body";
      message = "body: larger than " + std::to_string(limit_) + " bytes (" +
                (limit_ == server_->opt.maxUploadBytes && limit_ != server_->opt.maxBodyBytes ? "--max-upload-bytes"
                                                                                              : "--max-body-bytes") +
                ")";
    } else {
      message = "request: not HTTP/1.1 this server can read (" + ec.message() + ")";
    }
    server_->router.recordTransport(method_, status);
    answer(Router::error(status, field, message), true, kWriteTimeoutS);
  }

  void onHeader(beast::error_code ec) {
    if (ec) return failRead(ec);
    auto& msg = parser_->get();
    HttpRequest head;
    head.method = std::string(msg.method_string());
    head.target = std::string(msg.target());
    for (const auto& f : msg) head.headers.emplace_back(std::string(f.name_string()), std::string(f.value()));
    method_ = head.method;
    Admission a = server_->router.admit(head);
    if (a.refuse) return answer(std::move(*a.refuse), true, kWriteTimeoutS);  // its body is never read
    limit_ = a.bodyLimit;
    parser_->body_limit(limit_);
    head_ = std::move(head);
    if (msg.version() >= 11 && beast::iequals(msg[http::field::expect], "100-continue")) {
      auto cont = std::make_shared<http::response<http::empty_body>>(http::status::continue_, msg.version());
      http::async_write(stream_, *cont, [self = shared_from_this(), cont](beast::error_code wec, std::size_t) {
        if (wec) return self->close();
        self->readBody();
      });
      return;
    }
    readBody();
  }

  /// Reads the body piece by piece, reserving what has arrived from the budget of body bytes
  /// all requests may hold at once: a client that declares a large body and sends little
  /// holds little.
  void readBody() {
    if (parser_->is_done()) return onBody({});
    http::async_read_some(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->failRead(ec);
      const std::size_t have = self->parser_->get().body().size();
      if (have > self->reserved_) {
        if (!self->server_->reserve(have - self->reserved_)) {
          self->timer_.cancel();
          self->server_->router.recordTransport(self->method_, 503);
          return self->answer(Router::error(503, "",
                                            "the server is holding as many request bodies as it may; retry after "
                                            "the Retry-After seconds"),
                              true, kWriteTimeoutS);
        }
        self->reserved_ = have;
      }
      self->readBody();
    });
  }

  void onBody(beast::error_code ec) {
    if (ec) return failRead(ec);
    timer_.cancel();
    auto& msg = parser_->get();
    head_.body = std::move(msg.body());
    keepAlive_ = msg.keep_alive();
    version_ = msg.version();
    parser_.reset();
    stream_.expires_never();
    answering_ = true;
    // The router's work (a plan waits for its worker) runs on a handler thread, never here.
    asio::post(server_->handlers, [self = shared_from_this()] {
      HttpResponse r;
      try {
        r = self->server_->router.handle(self->head_);
      } catch (const std::exception& e) {
        r = Router::error(500, "", std::string("internal error: ") + e.what());
      } catch (...) {
        r = Router::error(500, "", "internal error");
      }
      self->head_ = HttpRequest{};
      if (self->reserved_ > 0) {
        self->server_->release(self->reserved_);
        self->reserved_ = 0;
      }
      asio::post(self->stream_.get_executor(), [self, r = std::move(r)]() mutable {
        self->answer(std::move(r), !self->keepAlive_ || self->server_->stopping, kWriteTimeoutS);
      });
    });
  }

  /// Writes @p r; the write may take @p timeoutS plus a second per MB of it (a large time series
  /// to a slow client is not cut off, a client that reads nothing is).
  void answer(HttpResponse r, bool closeAfter, double timeoutS) {
    answering_ = true;
    timer_.cancel();                    // the request's read deadline: the answer is on its way (or the refusal)
    if (reserved_ > 0 && closeAfter) {  // a refused body is not held while the answer goes out
      server_->release(reserved_);
      reserved_ = 0;
    }
    auto res = std::make_shared<http::response<http::string_body>>();
    res->version(version_);
    res->result(static_cast<unsigned>(r.status));
    res->set(http::field::server, "vmcs");
    res->set(http::field::content_type, r.contentType);
    for (const auto& [k, v] : r.headers) res->set(k, v);
    res->body() = std::move(r.body);
    res->keep_alive(!closeAfter);
    res->prepare_payload();
    stream_.expires_after(seconds(timeoutS + static_cast<double>(res->body().size()) / 1e6));
    http::async_write(stream_, *res, [self = shared_from_this(), res, closeAfter](beast::error_code ec, std::size_t) {
      self->answering_ = false;
      if (ec) return self->close();
      if (closeAfter || self->server_->stopping) return self->lingerClose();
      self->waitForRequest();
    });
  }

  /// Closes after an answer: our side first, then what the client still sends (the rest of a
  /// body refused before it was read) is read and dropped for a moment, so the client gets to
  /// read the answer instead of a reset (nginx's lingering close).
  void lingerClose() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    if (ec) return close();
    stream_.expires_after(seconds(kLingerS));
    drain();
  }
  void drain() {
    stream_.async_read_some(asio::buffer(scratch_), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->close();  // the client is done (EOF), too slow, or stopping
      self->drain();
    });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
    stream_.socket().close(ec);
  }

  Impl* server_;  // outlives every session (HttpServer::finish, the member order of Impl)
  beast::tcp_stream stream_;
  asio::steady_timer timer_;  // the request's read deadline
  bool timedOut_ = false;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  HttpRequest head_;
  std::string method_;
  std::size_t limit_ = 0;
  std::size_t reserved_ = 0;
  Clock::time_point deadline_;
  std::array<char, 16384> scratch_{};  // what lingerClose() drops
  unsigned version_ = 11;
  bool keepAlive_ = true;
  bool answering_ = false;
};

void HttpServer::Impl::accept() {
  acceptor.async_accept(asio::make_strand(ioc), [self = this](beast::error_code ec, tcp::socket s) {
    if (ec) {
      if (self->stopping || ec == asio::error::operation_aborted) return;
      // Out of descriptors (EMFILE) or another transient failure: try again shortly.
      auto timer = std::make_shared<asio::steady_timer>(self->acceptStrand, std::chrono::milliseconds(10));
      timer->async_wait([self, timer](beast::error_code) { self->accept(); });
      return;
    }
    if (self->stopping) return;
    beast::error_code ignored;
    s.set_option(tcp::no_delay(true), ignored);  // small JSON answers must not wait for delayed ACKs
    bool admitted = false;
    {
      const std::lock_guard<std::mutex> lock(self->sessionsMutex);
      admitted = self->open < self->opt.maxConnections;
      if (admitted) ++self->open;  // the Session's destructor gives it back
    }
    if (!admitted) {
      self->refuseConnection(std::move(s));
      self->accept();
      return;
    }
    auto session = std::make_shared<Session>(self, std::move(s));
    {
      const std::lock_guard<std::mutex> lock(self->sessionsMutex);
      self->sessions.remove_if([](const std::weak_ptr<Session>& w) { return w.expired(); });
      self->sessions.push_back(session);
    }
    session->run();
    self->accept();
  });
}

void HttpServer::Impl::refuseConnection(tcp::socket socket) {
  router.recordTransport("", 503);
  // Refusals in flight are bounded too (each holds a descriptor for up to a second): beyond
  // kMaxRefusals the connection is closed at once.
  if (refusing.fetch_add(1) >= kMaxRefusals) {
    refusing.fetch_sub(1);
    beast::error_code ec;
    socket.close(ec);
    return;
  }
  const HttpResponse r = Router::error(503, "",
                                       "the server has " + std::to_string(opt.maxConnections) +
                                           " connections open (--connections); retry after the Retry-After seconds");
  auto text = std::make_shared<std::string>(
      "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\n"
      "Retry-After: 1\r\nConnection: close\r\nContent-Length: " +
      std::to_string(r.body.size()) + "\r\n\r\n" + r.body);
  auto stream = std::make_shared<beast::tcp_stream>(std::move(socket));
  stream->expires_after(seconds(kRefuseTimeoutS));
  // Our side closed after the answer, the client's request read and dropped until it closes
  // (or the second is up): closing with its request unread would reset the connection and
  // lose the 503.
  auto scratch = std::make_shared<std::array<char, 4096>>();
  auto drain = std::make_shared<std::function<void()>>();
  *drain = [this, stream, scratch, drain] {
    stream->async_read_some(asio::buffer(*scratch), [this, stream, drain](beast::error_code ec, std::size_t) {
      if (!ec) return (*drain)();
      beast::error_code ignored;
      stream->socket().close(ignored);
      *drain = nullptr;  // breaks the cycle drain -> lambda -> drain
      refusing.fetch_sub(1);
    });
  };
  asio::async_write(*stream, asio::buffer(*text), [stream, text, drain, this](beast::error_code ec, std::size_t) {
    beast::error_code ignored;
    if (!ec) stream->socket().shutdown(tcp::socket::shutdown_send, ignored);
    if (ec) {
      stream->socket().close(ignored);
      *drain = nullptr;
      refusing.fetch_sub(1);
      return;
    }
    (*drain)();
  });
}

HttpServer::HttpServer(Router& router, const ServerOptions& o) : impl_(std::make_unique<Impl>(router, o)) {}

HttpServer::~HttpServer() { finish(0.0); }

int HttpServer::start() {
  Impl& m = *impl_;
  beast::error_code ec;
  tcp::endpoint endpoint;
  const std::string host = m.opt.host == "localhost" ? "127.0.0.1" : m.opt.host;
  const auto address = asio::ip::make_address(host, ec);
  const std::string where = m.opt.host + ":" + std::to_string(m.opt.port);
  if (ec) throw std::runtime_error("cannot bind " + where + " (not an IP address of this machine)");
  endpoint = tcp::endpoint(address, static_cast<unsigned short>(m.opt.port));
  m.acceptor.open(endpoint.protocol(), ec);
  if (!ec) m.acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) m.acceptor.bind(endpoint, ec);
  if (!ec) m.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("cannot bind " + where + " (" + ec.message() +
                             "; in use, or not an address of this machine); try --port 0 for any free port");
  const int port = m.acceptor.local_endpoint().port();
  m.work.emplace(m.ioc.get_executor());
  m.accept();
  const unsigned n = std::clamp(std::thread::hardware_concurrency(), 1U, 4U);
  for (unsigned i = 0; i < n; ++i) m.io.emplace_back([&m] { m.ioc.run(); });
  return port;
}

void HttpServer::stopAccepting() {
  Impl& m = *impl_;
  if (m.stopping.exchange(true)) return;
  asio::post(m.acceptStrand, [&m] {
    beast::error_code ec;
    m.acceptor.close(ec);
  });
  std::vector<std::shared_ptr<Impl::Session>> live;
  {
    const std::lock_guard<std::mutex> lock(m.sessionsMutex);
    for (const auto& w : m.sessions)
      if (auto s = w.lock()) live.push_back(std::move(s));
  }
  for (const auto& s : live) s->stop();
}

void HttpServer::finish(double secondsToWait) {
  Impl& m = *impl_;
  if (m.finished.exchange(true)) return;
  stopAccepting();
  {
    std::unique_lock<std::mutex> lock(m.sessionsMutex);
    m.sessionsChanged.wait_for(lock, seconds(secondsToWait), [&m] { return m.open == 0; });
  }
  m.handlers.join();  // answers still being made finish; their writes then fail or complete
  {
    // What the handlers posted last is written (or fails) before the I/O threads stop.
    std::unique_lock<std::mutex> lock(m.sessionsMutex);
    m.sessionsChanged.wait_for(lock, std::chrono::seconds(2), [&m] { return m.open == 0; });
  }
  m.work.reset();
  m.ioc.stop();
  for (auto& t : m.io)
    if (t.joinable()) t.join();
}

}  // namespace vmcs::service
