#include "server/http/connections.h"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <string_view>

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
      limits_(options.max_connections_per_address,
              options.max_pending_heads_per_address, options.trusted_proxies),
      closer_(options.linger_timeout, options.max_lingering) {}

std::unique_ptr<PendingConn> Connections::Admit(int fd,
                                                const std::string& peer) {
  // Only the event loop thread increments, so check-then-add cannot race
  // past the limit.
  std::string reason;
  if (stopping_) {
    reason = "shutting_down";
  } else if (open_.load() >= options_.max_connections) {
    reason = "connection_limit";
  } else if (!limits_.AdmitConnection(peer, &reason)) {
    // reason set by the per-address cap
  }
  if (!reason.empty()) {
    Refuse(fd, reason);
    return nullptr;
  }
  ++open_;
  pipeline_->connections_gauge()->Inc();
  pipeline_->connections_total()->Inc();
  int yes = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof(yes));
  auto conn = std::make_unique<PendingConn>();
  conn->fd = fd;
  conn->peer = peer;
  conn->client = peer;
  conn->in_head = true;  // AdmitConnection charged the head
  return conn;
}

void Connections::BeginHead(PendingConn& conn) {
  if (conn.in_head) return;
  conn.in_head = true;
  limits_.BeginHead(conn.peer);
}

void Connections::EndHead(PendingConn& conn) {
  if (!conn.in_head) return;
  conn.in_head = false;
  limits_.EndHead(conn.peer);
}

bool Connections::Forward(std::unique_ptr<PendingConn>& conn) {
  conn->client = conn->peer;
  if (!limits_.IsTrustedProxy(conn->peer)) return true;
  conn->client = limits_.ClientAddress(conn->peer, conn->buffered);
  if (limits_.AdmitForwarded(conn->client)) {
    conn->forwarded = true;
    return true;
  }
  const int fd = conn->fd;
  limits_.ReleaseConnection(conn->peer);
  conn.reset();
  Refuse(fd, "forwarded_address_limit");
  Done();
  return false;
}

void Connections::Refuse(int fd, const std::string& reason) {
  pipeline_->CountConnectionRejected(reason);
  const std::string id = GenerateRequestId();
  const bool stopping = reason == "shutting_down";
  const std::string body = ErrorBody(
      StatusCode::kUnavailable,
      stopping ? "server is shutting down"
               : "too many connections (" + reason + "); retry later",
      id);
  const std::string response =
      "HTTP/1.1 503 Service Unavailable\r\n"
      "Content-Type: application/json\r\n"
      "Content-Length: " +
      std::to_string(body.size()) + "\r\n" +
      "Retry-After: " + std::to_string(options_.retry_after_seconds) + "\r\n" +
      "X-Request-ID: " + id + "\r\n" + "Connection: close\r\n\r\n" + body;
  // Never block the event loop: what does not fit is dropped.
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

void Connections::Close(std::unique_ptr<PendingConn> conn, bool linger) {
  EndHead(*conn);
  if (conn->forwarded) limits_.ReleaseForwarded(conn->client);
  limits_.ReleaseConnection(conn->peer);
  if (linger) {
    closer_.Close(conn->fd);
  } else {
    ::shutdown(conn->fd, SHUT_RDWR);
    ::close(conn->fd);
  }
  Done();
}

void Connections::ServeOne(std::unique_ptr<PendingConn> conn,
                           const ProcessFn& process, const ResumeFn& resume) {
  if (stopping_ && conn->served == 0) {
    // Waited for a worker past the stop: refused, like a new connection.
    const int fd = conn->fd;
    conn->fd = -1;
    Refuse(fd, "shutting_down");
    if (conn->forwarded) limits_.ReleaseForwarded(conn->client);
    limits_.ReleaseConnection(conn->peer);
    Done();
    return;
  }
  {
    std::lock_guard lock(mu_);
    active_fds_.insert(conn->fd);
  }
  After after;
  {
    ConnIo io(conn->fd, options_.read_timeout, options_.write_timeout);
    io.Preload(conn->buffered);
    conn->buffered.clear();
    after = ServeRequest(io, *conn, process);
    if (after == After::kKeep) conn->buffered = io.TakeBuffered();
  }
  {
    std::lock_guard lock(mu_);
    active_fds_.erase(conn->fd);
  }
  if (conn->forwarded) {
    limits_.ReleaseForwarded(conn->client);
    conn->forwarded = false;
  }
  if (after == After::kKeep) {
    resume(std::move(conn));
  } else {
    Close(std::move(conn), after == After::kLinger);
  }
}

Connections::After Connections::ServeRequest(ConnIo& io, PendingConn& conn,
                                             const ProcessFn& process) {
  const size_t max_requests =
      std::max<size_t>(1, options_.keep_alive_max_count);
  RequestCtx ctx(&io);
  ctx.state.start = conn.head_start;
  ctx.state.remote_addr = conn.client;
  const uint64_t in0 = io.bytes_read(), out0 = io.bytes_written();
  io.BeginHead(conn.deadline, options_.max_header_bytes,
               options_.max_header_count + 2);  // + request + blank line
  const bool last = ++conn.served >= max_requests || stopping_;
  bool client_closed = false;
  const bool ok = process(ctx, last, &client_closed);
  if (ctx.state.responded) {
    pipeline_->Finish(ctx.state, io.bytes_read() - in0,
                      io.bytes_written() - out0);
  }
  if (ctx.state.unread_input) return After::kLinger;
  if (!ok || client_closed || last || ctx.state.close || stopping_) {
    return After::kClose;
  }
  return After::kKeep;
}

void Connections::BeginStop() { stopping_ = true; }

void Connections::Drain(milliseconds drain) {
  std::unique_lock lock(mu_);
  closed_.wait_for(lock, drain, [&] { return open_ == 0; });
  // Past the drain time: fail the I/O of whatever is still open, so
  // requests blocked on a slow client end now.
  for (int fd : active_fds_) ::shutdown(fd, SHUT_RDWR);
}

}  // namespace iom::http
