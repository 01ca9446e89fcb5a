// The cpp-httplib glue. How the library (0.11.4) is bent into shape:
//
// - The library only binds. Its accept loop (listen_after_bind, one
//   blocking thread per connection) is not used: our event loop
//   (event_loop.h) accepts, applies the connection caps, and reads each
//   request head without a thread; a complete head goes to our worker
//   pool (worker_pool.h) with the bytes read so far, where one ConnIo
//   (deadlines, header budget, those bytes first) serves that one request
//   (connections.h: the close decision, a lingering close when the client
//   may still be sending), and a kept-alive connection goes back to the
//   loop. Each request is handed to the library's protected
//   process_request() for parsing, through a Stream over the ConnIo.
// - The library's own parsing stops at the head: the pre-routing handler
//   (run after the head, before the library would read a body) does the
//   checks, reads the body itself from the ConnIo and calls the handler,
//   then returns Handled, so the library never reads a body (its readers
//   have no deadline, and read to EOF without Content-Length) and never
//   routes (std::regex). The Expect: 100-continue handler runs the same
//   checks before "100 Continue" would be sent.
// - The error handler gives library-made errors (bad request line, head
//   too large or too slow) a JSON body; the post-routing handler, which
//   runs just before the head is written, sets X-Request-ID and
//   Connection: close.
// Hooks find their request through a thread_local: process_request runs
// them all on the worker serving the request.
#include "server/http/http_server.h"

#include <httplib.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "server/http/connections.h"
#include "server/http/event_loop.h"
#include "server/http/errors.h"
#include "server/http/pipeline.h"
#include "server/http/request_id.h"
#include "server/http/worker_pool.h"

namespace iom::http {
namespace {

using Steady = std::chrono::steady_clock;
using LibRequest = httplib::Request;
using LibResponse = httplib::Response;
using HandlerResult = httplib::Server::HandlerResponse;

thread_local RequestCtx* t_request = nullptr;

bool PollNow(int fd, short events, std::chrono::milliseconds timeout) {
  pollfd p{fd, events, 0};
  return ::poll(&p, 1, int(timeout.count())) > 0;
}

// The library's view of a ConnIo.
class StreamAdapter final : public httplib::Stream {
 public:
  StreamAdapter(ConnIo* io, std::chrono::milliseconds read_timeout,
                std::chrono::milliseconds write_timeout)
      : io_(io), read_timeout_(read_timeout), write_timeout_(write_timeout) {}
  bool is_readable() const override {
    return io_->HasBuffered() || PollNow(io_->fd(), POLLIN, read_timeout_);
  }
  bool is_writable() const override {
    return PollNow(io_->fd(), POLLOUT, write_timeout_);
  }
  ssize_t read(char* ptr, size_t size) override { return io_->Read(ptr, size); }
  ssize_t write(const char* ptr, size_t size) override {
    return io_->Write(ptr, size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = io_->peer_ip();
    port = io_->peer_port();
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = io_->local_ip();
    port = io_->local_port();
  }
  socket_t socket() const override { return io_->fd(); }

 private:
  ConnIo* io_;
  std::chrono::milliseconds read_timeout_, write_timeout_;
};

// Headers the library adds to requests itself (and a client could forge).
bool IsPseudoHeader(const std::string& name) {
  return name == "REMOTE_ADDR" || name == "REMOTE_PORT" ||
         name == "LOCAL_ADDR" || name == "LOCAL_PORT";
}

// Response headers only the server may set.
bool IsReservedHeader(const std::string& name) {
  static const char* kReserved[] = {"Content-Length",    "Connection",
                                    "Transfer-Encoding", "Keep-Alive",
                                    "X-Request-ID",      "Content-Type"};
  for (const char* r : kReserved) {
    if (!CaseInsensitiveLess()(name, r) && !CaseInsensitiveLess()(r, name)) {
      return true;
    }
  }
  return false;
}

void ToLibResponse(const HttpResponse& in, LibResponse& res) {
  res.status = in.status;
  for (const auto& [name, value] : in.headers) {
    if (!IsReservedHeader(name)) res.set_header(name, value);
  }
  if (in.status == 204 || in.status == 304) {
    res.body.clear();
    return;
  }
  res.set_content(in.body, in.content_type);
}

std::string LibErrorMessage(int status) {
  switch (status) {
    case 400:
      return "malformed request";
    case 414:
      return "request target too long";
    case 416:
      return "invalid Range header";
    default:
      return "request refused";
  }
}

std::string Ms(std::chrono::milliseconds d) {
  return std::to_string(d.count()) + " ms";
}

}  // namespace

class HttpServer::Impl {
 public:
  Impl(ServerOptions options, metrics::Registry* registry,
       const TokenStore* tokens, const Clock* clock);
  ~Impl() { Stop(std::chrono::milliseconds(0)); }

  void Route(std::string method, std::string pattern, RouteOptions options,
             Handler handler);
  StatusOr<int> Start();
  void Stop(std::chrono::milliseconds drain);
  int port() const { return port_; }

 private:
  class LibServer;
  void Configure(httplib::Server& server);
  // On a worker: one request of a connection whose head is complete.
  void Serve(std::unique_ptr<PendingConn> conn);
  // Library hooks.
  void OnHeadParsed(LibRequest& r);
  bool Precheck(const LibRequest& r, LibResponse& res);
  HandlerResult OnRequest(const LibRequest& r, LibResponse& res);
  HandlerResult OnError(LibResponse& res);
  void OnResponse(LibResponse& res);
  void OnException(LibResponse& res, std::exception_ptr ep);

  const ServerOptions options_;
  std::unique_ptr<metrics::Registry> own_registry_;
  Pipeline pipeline_;
  std::unique_ptr<LibServer> lib_;
  std::unique_ptr<Connections> conns_;  // from Start() until Stop() ends
  std::unique_ptr<WorkerPool> pool_;
  std::unique_ptr<EventLoop> loop_;
  const std::function<void(LibRequest&)> setup_;
  std::atomic<bool> started_{false};
  int port_ = 0;
};

class HttpServer::Impl::LibServer final : public httplib::Server {
 public:
  explicit LibServer(Impl* impl) : impl_(impl) {}
  int listen_fd() const { return svr_sock_; }

  // Parses and answers one request (library hooks included) on ctx.io.
  bool Process(RequestCtx& ctx, bool last, bool* closed) {
    StreamAdapter stream(ctx.io, impl_->options_.read_timeout,
                         impl_->options_.write_timeout);
    t_request = &ctx;
    const bool ok = process_request(stream, last, *closed, impl_->setup_);
    t_request = nullptr;
    return ok;
  }

 private:
  Impl* const impl_;
};

HttpServer::Impl::Impl(ServerOptions options, metrics::Registry* registry,
                       const TokenStore* tokens, const Clock* clock)
    : options_(std::move(options)),
      own_registry_(registry ? nullptr : new metrics::Registry()),
      pipeline_(options_, registry ? registry : own_registry_.get(), tokens,
                clock),
      setup_([this](LibRequest& r) { OnHeadParsed(r); }) {}

void HttpServer::Impl::Route(std::string method, std::string pattern,
                             RouteOptions options, Handler handler) {
  if (started_) throw std::logic_error("http: Route() after Start()");
  Status status = pipeline_.router().Add(
      {std::move(method), std::move(pattern), options, std::move(handler)});
  if (!status.ok()) throw std::logic_error(status.ToString());
}

void HttpServer::Impl::Configure(httplib::Server& s) {
  s.set_tcp_nodelay(true);
  // Only SO_REUSEADDR: the library's default also sets SO_REUSEPORT, which
  // would let a second iomd bind the same port and steal half the traffic.
  s.set_socket_options([](socket_t fd) {
    int yes = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  s.set_keep_alive_max_count(options_.keep_alive_max_count);
  s.set_keep_alive_timeout(
      std::max<time_t>(1, std::chrono::duration_cast<std::chrono::seconds>(
                              options_.keep_alive_timeout)
                              .count()));
  s.set_read_timeout(options_.read_timeout);
  s.set_write_timeout(options_.write_timeout);
  s.set_pre_routing_handler([this](const LibRequest& r, LibResponse& res) {
    return OnRequest(r, res);
  });
  s.set_expect_100_continue_handler(
      [this](const LibRequest& r, LibResponse& res) {
        return Precheck(r, res) ? 100 : res.status;
      });
  s.set_error_handler(httplib::Server::HandlerWithResponse(
      [this](const LibRequest&, LibResponse& res) { return OnError(res); }));
  s.set_post_routing_handler(
      [this](const LibRequest&, LibResponse& res) { OnResponse(res); });
  s.set_exception_handler(
      [this](const LibRequest&, LibResponse& res, std::exception_ptr ep) {
        OnException(res, ep);
      });
}

StatusOr<int> HttpServer::Impl::Start() {
  if (started_) return FailedPrecondition("http: already started");
  lib_ = std::make_unique<LibServer>(this);
  Configure(*lib_);
  errno = 0;
  int port =
      options_.port == 0
          ? lib_->bind_to_any_port(options_.host)
          : (lib_->bind_to_port(options_.host, options_.port) ? options_.port
                                                              : -1);
  if (port <= 0) {
    const int err = errno;
    lib_.reset();
    return Unavailable("http: cannot listen on " + options_.host + ":" +
                       std::to_string(options_.port) + ": " +
                       (err ? std::strerror(err) : "bind failed"));
  }
  // The library listens with a backlog of 5; a fleet reconnecting at once
  // would see SYNs dropped. listen() again only raises the backlog.
  ::listen(lib_->listen_fd(), options_.listen_backlog);
  conns_ = std::make_unique<Connections>(options_, &pipeline_);
  pool_ = std::make_unique<WorkerPool>(options_.worker_threads);
  loop_ = std::make_unique<EventLoop>(
      options_, conns_.get(), [this](std::unique_ptr<PendingConn> conn) {
        // std::function needs a copyable job: the connection rides in a
        // shared_ptr until the worker takes it.
        auto held = std::make_shared<std::unique_ptr<PendingConn>>(
            std::move(conn));
        pool_->Submit([this, held] { Serve(std::move(*held)); });
      });
  if (Status st = loop_->Start(lib_->listen_fd()); !st.ok()) {
    loop_.reset();
    pool_.reset();
    conns_.reset();
    lib_.reset();
    return st;
  }
  started_ = true;
  port_ = port;
  spdlog::info("http: listening on {}:{}", options_.host, port);
  return port;
}

void HttpServer::Impl::Stop(std::chrono::milliseconds drain) {
  if (!started_ || !conns_ || conns_->stopping()) return;
  conns_->BeginStop();
  loop_->BeginStop();  // closes the listener and idle connections
  conns_->Drain(drain);
  loop_->Stop();
  pool_->Shutdown();  // queued connections are refused, workers joined
  loop_.reset();
  pool_.reset();
  conns_.reset();  // closes lingering sockets
  spdlog::info("http: stopped");
}

void HttpServer::Impl::Serve(std::unique_ptr<PendingConn> conn) {
  conns_->ServeOne(
      std::move(conn),
      [this](RequestCtx& ctx, bool last, bool* closed) {
        return lib_->Process(ctx, last, closed);
      },
      [this](std::unique_ptr<PendingConn> c) { loop_->Resume(std::move(c)); });
}

void HttpServer::Impl::OnHeadParsed(LibRequest& r) {
  RequestCtx* ctx = t_request;
  ctx->head_done = true;
  ctx->io->BeginBody(Steady::now() + options_.body_timeout);
  ctx->state.method = r.method;
  ctx->state.request_id = ChooseRequestId(
      r.has_header("X-Request-ID")
          ? std::optional<std::string>(r.get_header_value("X-Request-ID"))
          : std::nullopt);
  r.ranges.clear();  // handlers answer whole bodies; no multi-range work
}

bool HttpServer::Impl::Precheck(const LibRequest& r, LibResponse& res) {
  RequestCtx* ctx = t_request;
  if (ctx->state.prechecked) return true;
  HttpRequest& req = ctx->req;
  req.method = r.method;
  req.path = r.path;
  req.target = r.target;
  req.query.insert(r.params.begin(), r.params.end());
  for (const auto& [name, value] : r.headers) {
    if (!IsPseudoHeader(name)) req.headers.emplace(name, value);
  }
  req.remote_addr = ctx->state.remote_addr;  // the forwarded client, if any
  req.request_id = ctx->state.request_id;
  auto rejected = pipeline_.Precheck(&ctx->state, &req);
  if (!rejected) return true;
  ToLibResponse(*rejected, res);
  return false;
}

HandlerResult HttpServer::Impl::OnRequest(const LibRequest& r,
                                          LibResponse& res) {
  RequestCtx* ctx = t_request;
  if (!Precheck(r, res)) return HandlerResult::Handled;
  RequestState& st = ctx->state;
  if (st.content_length > 0 &&
      !ctx->io->ReadBody(st.content_length, &ctx->req.body)) {
    st.close = st.unread_input = true;
    const bool slow = ctx->io->failure() == ConnIo::Failure::kTimeout;
    ToLibResponse(
        slow ? pipeline_.Reject(&st, 408, StatusCode::kDeadlineExceeded,
                                "request body not received within " +
                                    Ms(options_.body_timeout),
                                "body_timeout")
             : pipeline_.Reject(&st, 400, StatusCode::kInvalidArgument,
                                "connection ended inside the body",
                                "incomplete_body"),
        res);
    return HandlerResult::Handled;
  }
  ToLibResponse(pipeline_.Dispatch(&st, &ctx->req), res);
  return HandlerResult::Handled;
}

HandlerResult HttpServer::Impl::OnError(LibResponse& res) {
  RequestCtx* ctx = t_request;
  if (!ctx) return HandlerResult::Unhandled;
  RequestState& st = ctx->state;
  if (st.request_id.empty()) st.request_id = GenerateRequestId();
  if (!ctx->head_done) {
    // The library could not take the head; the rest of it is unread.
    st.close = st.unread_input = true;
    std::string message = LibErrorMessage(res.status), reason = "bad_request";
    if (ctx->io->failure() == ConnIo::Failure::kTimeout) {
      res.status = 408;
      message =
          "request head not received within " + Ms(options_.header_timeout);
      reason = "header_timeout";
    } else if (ctx->io->failure() == ConnIo::Failure::kTooLarge) {
      res.status = 431;
      message = "request head exceeds " +
                std::to_string(options_.max_header_bytes) + " bytes or " +
                std::to_string(options_.max_header_count) + " headers";
      reason = "header_too_large";
    }
    res.set_content(pipeline_
                        .Reject(&st, res.status, CodeForHttpStatus(res.status),
                                message, reason)
                        .body,
                    "application/json");
  } else if (res.body.empty()) {
    // An error response without a body (a handler's bare 404): add one.
    res.set_content(ErrorBody(CodeForHttpStatus(res.status),
                              LibErrorMessage(res.status), st.request_id),
                    "application/json");
  }
  return HandlerResult::Handled;
}

void HttpServer::Impl::OnResponse(LibResponse& res) {
  RequestCtx* ctx = t_request;
  if (!ctx) return;
  RequestState& st = ctx->state;
  // The head and body are written right after this hook returns.
  ctx->io->BeginResponse(Steady::now() + options_.body_timeout);
  if (st.request_id.empty()) st.request_id = GenerateRequestId();
  res.headers.erase("X-Request-ID");
  res.set_header("X-Request-ID", st.request_id);
  if (conns_->stopping()) st.close = true;
  if (st.close) {
    res.headers.erase("Keep-Alive");
    res.headers.erase("Connection");
    res.set_header("Connection", "close");
  }
  if (NeedsRetryAfter(res.status) && !res.has_header("Retry-After")) {
    res.set_header("Retry-After", std::to_string(options_.retry_after_seconds));
  }
  st.responded = true;
  st.status = res.status;
}

void HttpServer::Impl::OnException(LibResponse& res, std::exception_ptr ep) {
  RequestCtx* ctx = t_request;
  std::string what = "unknown exception";
  try {
    std::rethrow_exception(ep);
  } catch (const std::exception& e) {
    what = e.what();
  } catch (...) {
  }
  std::string id = ctx ? ctx->state.request_id : "";
  spdlog::error("http request_id={} unhandled exception: {}", id, what);
  if (ctx) ctx->state.close = ctx->state.unread_input = true;
  res.status = 500;
  res.set_content(ErrorBody(StatusCode::kInternal, "internal error", id),
                  "application/json");
}

HttpServer::HttpServer(ServerOptions options, metrics::Registry* registry,
                       const TokenStore* tokens, const Clock* clock)
    : impl_(std::make_unique<Impl>(std::move(options), registry, tokens,
                                   clock)) {}

HttpServer::~HttpServer() = default;

void HttpServer::Route(std::string method, std::string pattern,
                       RouteOptions options, Handler handler) {
  impl_->Route(std::move(method), std::move(pattern), options,
               std::move(handler));
}

StatusOr<int> HttpServer::Start() { return impl_->Start(); }

void HttpServer::Stop(std::chrono::milliseconds drain) { impl_->Stop(drain); }

int HttpServer::port() const { return impl_->port(); }

}  // namespace iom::http
