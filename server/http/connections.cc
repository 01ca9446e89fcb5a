#include "server/http/connections.h"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>

#include "server/http/errors.h"
#include "server/http/request_id.h"

namespace iom::http {
namespace {

using Steady = std::chrono::steady_clock;
using std::chrono::milliseconds;

}  // namespace

Connections::Connections(const ServerOptions& options, Pipeline* pipeline)
    : options_(options),
      pipeline_(pipeline),
      closer_(options.linger_timeout, options.max_lingering),
      stop_fd_(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK)) {}

Connections::~Connections() {
  if (stop_fd_ >= 0) ::close(stop_fd_);
}

bool Connections::Admit() {
  // Only the accepting thread increments, so check-then-add cannot race
  // past the limit.
  if (stopping_ || open_.load() >= options_.max_connections) return false;
  ++open_;
  ++waiting_;
  pipeline_->connections_gauge()->Inc();
  pipeline_->connections_total()->Inc();
  return true;
}

void Connections::Refuse(int fd) {
  const bool stopping = stopping_;
  pipeline_->CountConnectionRejected(stopping ? "shutting_down"
                                              : "connection_limit");
  const std::string id = GenerateRequestId();
  const std::string body = ErrorBody(StatusCode::kUnavailable,
                                     stopping ? "server is shutting down"
                                              : "too many connections; retry "
                                                "later",
                                     id);
  const std::string response =
      "HTTP/1.1 503 Service Unavailable\r\n"
      "Content-Type: application/json\r\n"
      "Content-Length: " +
      std::to_string(body.size()) + "\r\n" +
      "Retry-After: " + std::to_string(options_.retry_after_seconds) + "\r\n" +
      "X-Request-ID: " + id + "\r\n" + "Connection: close\r\n\r\n" + body;
  // Never block the accepting thread: what does not fit is dropped.
  WriteNonBlocking(fd, response);
  closer_.Close(fd);
}

void Connections::Done() {
  {
    std::lock_guard lock(mu_);
    --open_;
  }
  pipeline_->connections_gauge()->Dec();
  closed_.notify_all();
}

void Connections::Serve(int fd, const ProcessFn& process) {
  --waiting_;
  if (stopping_) {
    Refuse(fd);
    Done();
    return;
  }
  int yes = 1;  // accepted sockets inherit it on Linux; be explicit anyway
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof(yes));
  {
    std::lock_guard lock(mu_);
    active_fds_.insert(fd);
  }
  bool linger;
  {
    ConnIo io(fd, options_.read_timeout, options_.write_timeout);
    linger = ServeRequests(io, process);
  }
  {
    std::lock_guard lock(mu_);
    active_fds_.erase(fd);
  }
  if (linger) {
    closer_.Close(fd);
  } else {
    ::shutdown(fd, SHUT_RDWR);
    ::close(fd);
  }
  Done();
}

bool Connections::ServeRequests(ConnIo& io, const ProcessFn& process) {
  const size_t max_requests =
      std::max<size_t>(1, options_.keep_alive_max_count);
  for (size_t n = 0; n < max_requests; ++n) {
    // A new connection gets header_timeout for its first byte; an idle
    // keep-alive one gives its worker up as soon as a connection waits.
    const auto wait =
        n == 0 ? options_.header_timeout : options_.keep_alive_timeout;
    if (!io.WaitForRequest(wait, stop_fd_, milliseconds(100),
                           [&] { return n > 0 && waiting_.load() > 0; })) {
      return false;
    }
    RequestCtx ctx(&io);
    ctx.state.start = Steady::now();
    ctx.state.remote_addr = io.peer_ip();
    const uint64_t in0 = io.bytes_read(), out0 = io.bytes_written();
    io.BeginHead(ctx.state.start + options_.header_timeout,
                 options_.max_header_bytes,
                 options_.max_header_count + 2);  // + request + blank line
    const bool last = n + 1 == max_requests || stopping_;
    bool client_closed = false;
    const bool ok = process(ctx, last, &client_closed);
    if (ctx.state.responded) {
      pipeline_->Finish(ctx.state, io.bytes_read() - in0,
                        io.bytes_written() - out0);
    }
    if (ctx.state.unread_input) return true;
    if (!ok || client_closed || last || ctx.state.close || stopping_) {
      return false;
    }
  }
  return false;
}

void Connections::BeginStop() {
  stopping_ = true;
  uint64_t one = 1;
  (void)!::write(stop_fd_, &one, sizeof(one));  // wakes keep-alive waits
}

void Connections::Drain(milliseconds drain) {
  std::unique_lock lock(mu_);
  closed_.wait_for(lock, drain, [&] { return open_ == 0; });
  // Past the drain time: fail the I/O of whatever is still open, so
  // requests blocked on a slow client end now.
  for (int fd : active_fds_) ::shutdown(fd, SHUT_RDWR);
}

}  // namespace iom::http
