// Connections: the server's connection lifecycle, apart from the HTTP
// library. It admits or refuses accepted sockets (max_connections; a
// canned 503 for the refused), runs the keep-alive loop of each served
// connection (first-request and keep-alive waits, per-request head budget
// and deadline, the close decision), closes connections (lingering when
// input may be unread), and drains on stop.
//
// The HTTP parsing of one request is the caller's ProcessFn; it receives
// the RequestCtx that the library hooks share for that request.
//
// Ownership: borrows the Pipeline, which must outlive it. Thread-safety:
// Admit() is called on the accepting thread only; Serve() on worker
// threads; BeginStop()/Drain() from the controlling thread; all may run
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

#include "proto/status.h"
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

class Connections {
 public:
  // Parses one request on ctx.io and answers it. `last` asks for
  // Connection: close; *client_closed is set when the client asked for it.
  // Returns false when the connection is unusable.
  using ProcessFn =
      std::function<bool(RequestCtx& ctx, bool last, bool* client_closed)>;

  Connections(const ServerOptions& options, Pipeline* pipeline);
  ~Connections();
  Connections(const Connections&) = delete;
  Connections& operator=(const Connections&) = delete;

  // Takes a slot for an accepted connection; false when it must be refused.
  bool Admit();
  // Answers a canned 503 without reading anything, then closes `fd`.
  void Refuse(int fd);
  // Serves an admitted connection until it is done, then closes `fd`.
  void Serve(int fd, const ProcessFn& process);

  // Stop: idle connections close now, busy ones after their response.
  void BeginStop();
  bool stopping() const { return stopping_; }
  // Waits up to `drain` for every connection to close, then shuts down the
  // sockets still open so their I/O fails at once.
  void Drain(std::chrono::milliseconds drain);

 private:
  // true: the client may still be sending; linger on close.
  bool ServeRequests(ConnIo& io, const ProcessFn& process);
  void Done();

  const ServerOptions options_;
  Pipeline* const pipeline_;
  LingerCloser closer_;
  const int stop_fd_;  // an eventfd, readable once stopping
  std::atomic<bool> stopping_{false};
  std::atomic<size_t> open_{0};     // admitted and not yet closed
  std::atomic<size_t> waiting_{0};  // admitted, waiting for a worker
  std::mutex mu_;
  std::condition_variable closed_;
  std::set<int> active_fds_;  // being served; guarded by mu_
};

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_CONNECTIONS_H_
