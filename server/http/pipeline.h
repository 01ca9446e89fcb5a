// Pipeline: what the server does with a request, apart from the HTTP
// library's framing. Kept out of http_server.cc so that file is only glue.
//
//   Precheck()  runs on the request head, before any body byte is read:
//               route (404/405), Transfer-Encoding (411), Content-Encoding
//               (415), Content-Length (400/411/413), multipart on a route
//               that takes none (415), failed-auth rate limit (429), bearer
//               token (401) and scope (403), overload (503).
//   Dispatch()  runs once the body is read: multipart parsing, a work slot
//               for heavy routes, the handler (exceptions become 500).
//   Finish()    records metrics and writes the access log line.
//
// Ownership: borrows the registry (not null), token store (null = auth off)
// and clock, which must outlive it. Thread-safety: Add() before serving;
// everything else is safe to call concurrently.
#ifndef IOM_SERVER_HTTP_PIPELINE_H_
#define IOM_SERVER_HTTP_PIPELINE_H_

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "proto/clock.h"
#include "server/http/auth.h"
#include "server/http/limits.h"
#include "server/http/message.h"
#include "server/http/router.h"
#include "server/http/server_options.h"
#include "server/metrics/metrics.h"

namespace iom::http {

// One request's bookkeeping, shared by the hooks that handle it.
struct RequestState {
  std::chrono::steady_clock::time_point start;
  std::string request_id;
  std::string method;
  std::string remote_addr;
  const Route* route = nullptr;
  std::string principal;
  size_t content_length = 0;
  bool prechecked = false;    // Precheck() passed
  bool close = false;         // close the connection after the response
  bool unread_input = false;  // ... and the client may still be sending
  bool responded = false;
  int status = 0;
};

class Pipeline {
 public:
  Pipeline(const ServerOptions& options, metrics::Registry* registry,
           const TokenStore* tokens, const Clock* clock);

  Router& router() { return router_; }

  // nullopt: go on and read the body. Otherwise the response to send; the
  // connection must then be closed (state->close/unread_input are set).
  // Fills req->route, path_params, principal and scope, and removes the
  // Authorization header.
  std::optional<HttpResponse> Precheck(RequestState* state, HttpRequest* req);
  HttpResponse Dispatch(RequestState* state, HttpRequest* req);
  // A response the server makes itself (counted as a rejection `reason`).
  HttpResponse Reject(RequestState* state, int http_status, StatusCode code,
                      const std::string& message, const std::string& reason);
  void Finish(const RequestState& state, uint64_t bytes_in, uint64_t bytes_out);

  // Counts a connection refused before any request was read.
  void CountConnectionRejected(const std::string& reason);
  metrics::Gauge* connections_gauge() { return connections_; }
  metrics::Counter* connections_total() { return connections_total_; }
  const WorkLimiter& work() const { return work_; }

 private:
  std::optional<HttpResponse> CheckFraming(RequestState* state,
                                           const HttpRequest& req);
  std::optional<HttpResponse> Authenticate(RequestState* state,
                                           HttpRequest* req);
  HttpResponse CallHandler(const RequestState& state, const HttpRequest& req);

  const ServerOptions options_;
  const TokenStore* const tokens_;
  Router router_;
  metrics::Family<metrics::Counter>& requests_;
  metrics::Family<metrics::Histogram>& duration_;
  metrics::Family<metrics::Counter>& rejections_;
  metrics::Gauge* connections_;
  metrics::Counter* connections_total_;
  AuthFailureLimiter auth_limiter_;
  WorkLimiter work_;
};

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_PIPELINE_H_
