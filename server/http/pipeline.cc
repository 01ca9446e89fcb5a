#include "server/http/pipeline.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <thread>

#include "server/http/errors.h"

namespace iom::http {
namespace {

constexpr char kRealm[] = "Bearer realm=\"iom\"";

size_t DefaultInflight(size_t configured) {
  if (configured > 0) return configured;
  return std::max<size_t>(2, 2 * std::thread::hardware_concurrency());
}

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  }
  return out;
}

// Paths and methods quoted in messages are the client's; keep them short.
std::string Quote(std::string_view s) {
  return std::string(s.substr(0, 200)) + (s.size() > 200 ? "..." : "");
}

// Every Content-Length header must be the same run of digits (RFC 9112
// 6.3): anything else is a framing attack or a broken client.
std::optional<std::optional<size_t>> ContentLength(const HttpRequest& req) {
  std::optional<size_t> length;
  auto range = req.headers.equal_range("Content-Length");
  for (auto it = range.first; it != range.second; ++it) {
    const std::string& v = it->second;
    if (v.empty() || v.size() > 18 ||
        !std::all_of(v.begin(), v.end(),
                     [](char c) { return c >= '0' && c <= '9'; })) {
      return std::nullopt;
    }
    size_t n = std::stoull(v);
    if (length && *length != n) return std::nullopt;
    length = n;
  }
  return length;
}

bool BodyMethod(std::string_view method) {
  return method == "POST" || method == "PUT" || method == "PATCH";
}

std::string MethodLabel(const std::string& method) {
  static const char* kKnown[] = {"GET",   "HEAD",   "POST",   "PUT",
                                 "PATCH", "DELETE", "OPTIONS"};
  for (const char* m : kKnown) {
    if (method == m) return method;
  }
  return "other";
}

// VmRSS from /proc/self/statm (pages), 0 when unreadable.
long ResidentBytes() {
  long size = 0, resident = 0;
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  if (std::fscanf(f, "%ld %ld", &size, &resident) != 2) resident = 0;
  std::fclose(f);
  return resident * ::sysconf(_SC_PAGESIZE);
}

}  // namespace

Pipeline::Pipeline(const ServerOptions& options, metrics::Registry* registry,
                   const TokenStore* tokens, const Clock* clock)
    : options_(options),
      tokens_(tokens),
      requests_(registry->AddCounter("iom_http_requests_total",
                                     "HTTP requests answered",
                                     {"route", "method", "status"})),
      duration_(registry->AddHistogram(
          "iom_http_request_duration_seconds",
          "Time from the first byte of a request to its response", {"route"},
          metrics::Registry::DefaultLatencyBuckets())),
      rejections_(registry->AddCounter(
          "iom_http_rejections_total",
          "Requests and connections the server refused itself", {"reason"})),
      connections_(
          registry->AddGauge("iom_http_connections", "Open client connections")
              .WithLabels({})),
      connections_total_(registry
                             ->AddCounter("iom_http_connections_total",
                                          "Client connections accepted")
                             .WithLabels({})),
      auth_limiter_(options.auth_failures_per_minute,
                    options.auth_limiter_max_addresses, clock),
      work_(DefaultInflight(options.max_inflight), options.max_queued,
            registry
                ->AddGauge("iom_http_inflight",
                           "Heavy requests running in a handler")
                .WithLabels({}),
            registry
                ->AddGauge("iom_http_queue_depth",
                           "Heavy requests waiting for a work slot")
                .WithLabels({})) {
  // The server bounds its memory (docs/security.md); this shows whether
  // it does, without access to the host.
  registry->AddCallbackGauge("iom_process_resident_memory_bytes",
                             "Resident set size of the process", [] {
                               return static_cast<double>(ResidentBytes());
                             });
}

HttpResponse Pipeline::Reject(RequestState* state, int http_status,
                              StatusCode code, const std::string& message,
                              const std::string& reason) {
  rejections_.WithLabels({reason})->Inc();
  return ErrorResponse(Status(code, message), state->request_id, http_status,
                       options_.retry_after_seconds);
}

void Pipeline::CountConnectionRejected(const std::string& reason) {
  rejections_.WithLabels({reason})->Inc();
}

std::optional<HttpResponse> Pipeline::Precheck(RequestState* state,
                                               HttpRequest* req) {
  // Whatever is refused here leaves the body unread on the socket.
  auto refuse = [&](HttpResponse response) {
    state->close = state->unread_input = true;
    return std::optional<HttpResponse>(std::move(response));
  };
  Router::Match match = router_.Lookup(req->method, req->path);
  if (match.outcome == Router::Outcome::kNotFound) {
    return refuse(Reject(state, 404, StatusCode::kNotFound,
                         "no route for " + Quote(req->path), "not_found"));
  }
  if (match.outcome == Router::Outcome::kMethodNotAllowed) {
    HttpResponse r =
        Reject(state, 405, StatusCode::kNotFound,
               "method " + Quote(req->method) + " is not allowed on " +
                   Quote(req->path) + "; allowed: " + match.allow,
               "method_not_allowed");
    r.headers.emplace_back("Allow", match.allow);
    return refuse(std::move(r));
  }
  state->route = match.route;
  req->route = match.route->pattern;
  req->path_params = std::move(match.params);
  if (auto rejected = CheckFraming(state, *req)) return refuse(*rejected);
  if (!match.route->options.public_probe) {
    if (auto rejected = Authenticate(state, req)) return refuse(*rejected);
    if (match.route->options.heavy && !work_.WouldAdmit()) {
      return refuse(Reject(state, 503, StatusCode::kResourceExhausted,
                           "server is overloaded; retry later", "overloaded"));
    }
  }
  req->headers.erase("Authorization");
  state->prechecked = true;
  return std::nullopt;
}

std::optional<HttpResponse> Pipeline::CheckFraming(RequestState* state,
                                                   const HttpRequest& req) {
  const RouteOptions& route = state->route->options;
  if (req.headers.count("Transfer-Encoding")) {
    return Reject(state, 411, StatusCode::kLengthRequired,
                  "Transfer-Encoding is not accepted; send the body with a "
                  "Content-Length",
                  "length_required");
  }
  if (auto enc = req.header("Content-Encoding");
      enc && Lower(*enc) != "identity") {
    return Reject(state, 415, StatusCode::kUnsupportedMedia,
                  "Content-Encoding " + Quote(*enc) +
                      " is not accepted; send the body uncompressed",
                  "unsupported_encoding");
  }
  auto length = ContentLength(req);
  if (!length) {
    return Reject(state, 400, StatusCode::kInvalidArgument,
                  "malformed or conflicting Content-Length", "bad_request");
  }
  if (!*length && BodyMethod(req.method)) {
    return Reject(state, 411, StatusCode::kLengthRequired,
                  req.method + " needs a Content-Length", "length_required");
  }
  const size_t cap =
      route.max_body_bytes ? route.max_body_bytes : options_.max_body_bytes;
  if (length->value_or(0) > cap) {
    return Reject(state, 413, StatusCode::kPayloadTooLarge,
                  "body of " + std::to_string(**length) +
                      " bytes exceeds the limit of " + std::to_string(cap) +
                      " bytes for " + state->route->pattern,
                  "too_large");
  }
  auto type = req.header("Content-Type");
  if (type && !route.accept_multipart &&
      Lower(*type).rfind("multipart/", 0) == 0) {
    return Reject(state, 415, StatusCode::kUnsupportedMedia,
                  state->route->pattern + " does not accept multipart bodies",
                  "unsupported_media");
  }
  state->content_length = length->value_or(0);
  return std::nullopt;
}

std::optional<HttpResponse> Pipeline::Authenticate(RequestState* state,
                                                   HttpRequest* req) {
  if (!tokens_) {
    req->scope = Scope::kAdmin;  // auth off: a single trusted deployment
    return std::nullopt;
  }
  if (int wait = auth_limiter_.RetryAfterSeconds(req->remote_addr)) {
    HttpResponse r = Reject(state, 429, StatusCode::kResourceExhausted,
                            "too many failed authentications from this "
                            "address; retry later",
                            "auth_rate_limited");
    r.headers.assign({{"Retry-After", std::to_string(wait)}});
    return r;
  }
  auto header = req->header("Authorization");
  if (!header) {
    HttpResponse r = Reject(state, 401, StatusCode::kUnauthenticated,
                            "missing bearer token", "unauthenticated");
    r.headers.emplace_back("WWW-Authenticate", kRealm);
    return r;
  }
  auto token = ParseBearer(*header);
  auto principal = token ? tokens_->Authenticate(*token) : std::nullopt;
  if (!principal) {
    auth_limiter_.RecordFailure(req->remote_addr);
    HttpResponse r = Reject(state, 401, StatusCode::kUnauthenticated,
                            "invalid bearer token", "unauthenticated");
    r.headers.emplace_back("WWW-Authenticate",
                           std::string(kRealm) + ", error=\"invalid_token\"");
    return r;
  }
  state->principal = principal->name;
  const Scope needed = state->route->options.scope;
  if (!ScopeAllows(principal->scope, needed)) {
    HttpResponse r = Reject(state, 403, StatusCode::kPermissionDenied,
                            "token '" + principal->name + "' has scope " +
                                std::string(ScopeName(principal->scope)) +
                                "; " + state->route->pattern + " needs " +
                                std::string(ScopeName(needed)),
                            "forbidden");
    r.headers.emplace_back(
        "WWW-Authenticate",
        std::string(kRealm) + ", error=\"insufficient_scope\"");
    return r;
  }
  req->principal = principal->name;
  req->scope = principal->scope;
  return std::nullopt;
}

HttpResponse Pipeline::Dispatch(RequestState* state, HttpRequest* req) {
  const RouteOptions& route = state->route->options;
  auto type = req->header("Content-Type");
  if (route.accept_multipart && type && IsMultipartFormData(*type)) {
    auto parts = ParseMultipart(*type, req->body,
                                {.max_parts = options_.max_multipart_parts});
    if (!parts.ok()) {
      return Reject(state, 0, parts.status().code(), parts.status().message(),
                    "bad_multipart");
    }
    req->parts = std::move(parts).value();
  }
  const bool limited = route.heavy && !route.public_probe;
  if (limited) {
    WorkLimiter::Result r = work_.Acquire(options_.queue_timeout);
    if (r != WorkLimiter::Result::kAdmitted) {
      return Reject(state, 503, StatusCode::kResourceExhausted,
                    "server is overloaded; retry later",
                    r == WorkLimiter::Result::kQueueFull ? "overloaded"
                                                         : "queue_timeout");
    }
  }
  HttpResponse response = CallHandler(*state, *req);
  if (limited) work_.Release();
  if (NeedsRetryAfter(response.status)) {
    bool has = std::any_of(
        response.headers.begin(), response.headers.end(),
        [](const auto& h) { return Lower(h.first) == "retry-after"; });
    if (!has) {
      response.headers.emplace_back(
          "Retry-After", std::to_string(options_.retry_after_seconds));
    }
  }
  return response;
}

HttpResponse Pipeline::CallHandler(const RequestState& state,
                                   const HttpRequest& req) {
  const char* what = "unknown exception";
  try {
    HttpResponse response = state.route->handler(req);
    if (response.status < 200 || response.status > 599) {
      spdlog::error("http request_id={} route={} handler returned status {}",
                    state.request_id, state.route->pattern, response.status);
      return ErrorResponse(Internal("internal error"), state.request_id);
    }
    return response;
  } catch (const std::exception& e) {
    what = e.what();
    spdlog::error("http request_id={} route={} handler threw: {}",
                  state.request_id, state.route->pattern, what);
  } catch (...) {
    spdlog::error("http request_id={} route={} handler threw: {}",
                  state.request_id, state.route->pattern, what);
  }
  return ErrorResponse(Internal("internal error"), state.request_id);
}

void Pipeline::Finish(const RequestState& state, uint64_t bytes_in,
                      uint64_t bytes_out) {
  const std::string route = state.route ? state.route->pattern : "unmatched";
  const std::string method = MethodLabel(state.method);
  const double seconds = std::chrono::duration<double>(
                             std::chrono::steady_clock::now() - state.start)
                             .count();
  requests_.WithLabels({route, method, std::to_string(state.status)})->Inc();
  duration_.WithLabels({route})->Observe(seconds);
  if (!options_.access_log) return;
  // Everything logged is server-chosen or validated: the method is from a
  // fixed set, the route a pattern, ids and names [A-Za-z0-9._-], the
  // address from getpeername().
  spdlog::info(
      "http request_id={} method={} route={} status={} latency_ms={:.3f} "
      "bytes_in={} bytes_out={} principal={} remote={}",
      state.request_id, method, route, state.status, seconds * 1000.0, bytes_in,
      bytes_out, state.principal.empty() ? "-" : state.principal,
      state.remote_addr.empty() ? "-" : state.remote_addr);
}

}  // namespace iom::http
