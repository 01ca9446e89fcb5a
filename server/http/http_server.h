// HttpServer: iomd's HTTP/1.1 server, an adapter over cpp-httplib 0.11.4
// that adds what the library leaves unbounded (see server_options.h):
// connection and work limits, head/body deadlines (slowloris), header
// limits, pre-body rejection with connection close, bearer auth with a
// failed-auth rate limit, JSON errors, X-Request-ID, access log, metrics.
//
//   HttpServer server(options, &registry, &tokens, &SystemClock::Get());
//   server.Route("GET", "/v1/instances/{id}", {.scope = Scope::kRead,
//                .heavy = false},
//                [&](const HttpRequest& req) {
//                  return HttpResponse::Json(200,
//                  Lookup(req.path_params.at("id")));
//                });
//   IOM_ASSIGN_OR_RETURN(int port, server.Start());
//   ...
//   server.Stop(std::chrono::seconds(10));
//
// Every request goes through these steps:
//  1. The event loop thread reads the head without blocking, under
//     header_timeout / max_header_bytes / max_header_count (else 408 / 431
//     and the connection closes) and the connection caps (fair_limits.h);
//     only a complete head takes a worker thread, where steps 2-5 run.
//  2. Pre-routing checks (pipeline.h) run before any body byte is read,
//     also for `Expect: 100-continue` (so the client never sends the body
//     of a refused request). A refused request's connection is closed after
//     the response: its unread body would otherwise be parsed as the next
//     request. The close is a lingering one (socket_io.h).
//  3. The body is read (Content-Length only) under body_timeout.
//  4. The handler runs (heavy routes need a work slot); a throw is a 500.
//  5. The response gets X-Request-ID (and Retry-After on 429/503); one
//     access-log line and the metrics are recorded.
//
// Metrics (registered in the registry given): iom_http_requests_total{route,
// method,status}, iom_http_request_duration_seconds{route},
// iom_http_rejections_total{reason}, iom_http_inflight,
// iom_http_queue_depth, iom_http_connections, iom_http_connections_total,
// iom_process_resident_memory_bytes.
//
// Ownership: borrows registry (null: metrics are kept privately), tokens
// (null: auth off, every request has Scope::kAdmin) and clock; all must
// outlive the server. Thread-safety: Route() only before Start(); Start(),
// Stop() and port() from one controlling thread; handlers run concurrently
// on up to worker_threads threads.
#ifndef IOM_SERVER_HTTP_HTTP_SERVER_H_
#define IOM_SERVER_HTTP_HTTP_SERVER_H_

#include <chrono>
#include <memory>
#include <string>

#include "proto/clock.h"
#include "proto/status.h"
#include "server/http/auth.h"
#include "server/http/message.h"
#include "server/http/server_options.h"
#include "server/metrics/metrics.h"

namespace iom::http {

class HttpServer {
 public:
  HttpServer(ServerOptions options, metrics::Registry* registry,
             const TokenStore* tokens, const Clock* clock);
  // Stops with no drain time if still running.
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Registers a handler. `pattern` is like "/v1/instances/{id}"; {name}
  // matches one segment of [A-Za-z0-9._-]+. A bad pattern, a duplicate, or
  // a call after Start() is a programming error: throws std::logic_error.
  void Route(std::string method, std::string pattern, RouteOptions options,
             Handler handler);

  // Binds host:port and starts accepting. Returns the bound port.
  StatusOr<int> Start();
  // Stops accepting, lets in-flight requests finish for up to `drain`
  // (responses then say Connection: close; idle keep-alive connections
  // close at once), then shuts down the sockets still open and joins every
  // thread. A handler that never returns blocks Stop().
  void Stop(std::chrono::milliseconds drain);

  int port() const;  // 0 before Start()

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_HTTP_SERVER_H_
