// Connections: the server's connection lifecycle, apart from the HTTP
// library and the event loop (event_loop.h). It admits or refuses accepted
// sockets (max_connections and the per-address caps of fair_limits.h; a
// canned 503 + Retry-After for the refused), serves one request of a
// connection whose head is complete on a worker thread (per-request head
// budget and deadline, the close decision), closes connections (lingering
// when input may be unread), and drains on stop.
//
// The HTTP parsing of one request is the caller's ProcessFn; it receives
// the RequestCtx that the library hooks share for that request.
//
// Ownership: borrows the Pipeline, which must outlive it. Thread-safety:
// Admit(), BeginHead()/EndHead() and Forward() on the event loop thread;
// ServeOne() on worker threads; Close()/Refuse() on either;
// BeginStop()/Drain() from the controlling thread; all may run
// concurrently.
#ifndef IOM_SERVER_HTTP_CONNECTIONS_H_
#define IOM_SERVER_HTTP_CONNECTIONS_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "proto/status.h"
#include "server/http/fair_limits.h"
#include "server/http/message.h"
#include "server/http/pipeline.h"
#include "server/http/server_options.h"
#include "server/http/socket_io.h"

namespace iom::http {

// What the hooks of one request share.
struct RequestCtx {
  explicit RequestCtx(ConnIo* conn) : io(conn) {}
  ConnIo* io;
  RequestState state;
  HttpRequest req;
  bool head_done = false;  // the library parsed the head
};

// An admitted connection between requests: owned by the event loop while
// its head arrives, by a worker while a request is served.
struct PendingConn {
  int fd = -1;
  std::string peer;      // the socket's peer address
  std::string client;    // whom the current request speaks for
  bool forwarded = false;  // `client` is charged in FairLimits::forwarded
  bool in_head = false;    // charged as an incomplete head
  std::string buffered;  // read, not yet consumed
  size_t served = 0;     // requests answered on it
  SteadyTime head_start{}, deadline{};
};

class Connections {
 public:
  // Parses one request on ctx.io and answers it. `last` asks for
  // Connection: close; *client_closed is set when the client asked for it.
  // Returns false when the connection is unusable.
  using ProcessFn =
      std::function<bool(RequestCtx& ctx, bool last, bool* client_closed)>;
  using ResumeFn = std::function<void(std::unique_ptr<PendingConn>)>;

  Connections(const ServerOptions& options, Pipeline* pipeline);
  Connections(const Connections&) = delete;
  Connections& operator=(const Connections&) = delete;

  // An accepted socket: a PendingConn when admitted; nullptr when refused
  // (a canned 503 was written and the socket is closed).
  std::unique_ptr<PendingConn> Admit(int fd, const std::string& peer);
  void BeginHead(PendingConn& conn);
  void EndHead(PendingConn& conn);
  // A complete head: picks the client address (trusted proxies) and checks
  // its cap. false: the connection was refused with a 503 and closed.
  bool Forward(std::unique_ptr<PendingConn>& conn);
  // Serves the request whose head `conn` holds, then either hands the
  // connection to `resume` (keep-alive) or closes it.
  void ServeOne(std::unique_ptr<PendingConn> conn, const ProcessFn& process,
                const ResumeFn& resume);
  // Closes an admitted connection and releases its slot.
  void Close(std::unique_ptr<PendingConn> conn, bool linger);

  // Stop: idle connections close now, busy ones after their response.
  void BeginStop();
  bool stopping() const { return stopping_; }
  // Waits up to `drain` for every connection to close, then shuts down the
  // sockets still served so their I/O fails at once.
  void Drain(std::chrono::milliseconds drain);

 private:
  enum class After { kKeep, kClose, kLinger };
  After ServeRequest(ConnIo& io, PendingConn& conn, const ProcessFn& process);
  // Answers a canned 503 without reading anything, then closes `fd`.
  void Refuse(int fd, const std::string& reason);
  void Done();

  const ServerOptions options_;
  Pipeline* const pipeline_;
  FairLimits limits_;
  LingerCloser closer_;
  std::atomic<bool> stopping_{false};
  std::atomic<size_t> open_{0};  // admitted and not yet closed
  std::mutex mu_;
  std::condition_variable closed_;
  std::set<int> active_fds_;  // being served; guarded by mu_
};

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_CONNECTIONS_H_
