// HttpRequest, HttpResponse, Handler, RouteOptions: what route handlers see.
//
// Handlers never see cpp-httplib types. The server fills an HttpRequest once
// the pre-routing checks (route, size, encoding, auth, overload) passed and
// the whole body was read, calls the route's Handler on a connection thread,
// and writes the returned HttpResponse. The server consumes the
// Authorization header (handlers get the principal instead), so a handler
// that logs headers cannot leak a token.
//
// Thread-safety: value types. A Handler is called concurrently from many
// connection threads and must be thread-safe itself.
#ifndef IOM_SERVER_HTTP_MESSAGE_H_
#define IOM_SERVER_HTTP_MESSAGE_H_

#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "nlohmann/json.hpp"
#include "proto/status.h"
#include "server/http/multipart.h"
#include "server/http/scope.h"

namespace iom::http {

// ASCII case-insensitive ordering, for header names.
struct CaseInsensitiveLess {
  using is_transparent = void;
  bool operator()(std::string_view a, std::string_view b) const;
};

using HeaderMap = std::multimap<std::string, std::string, CaseInsensitiveLess>;

struct HttpRequest {
  std::string method;  // "GET", "POST", ...; HEAD is served by GET routes
  std::string path;    // URL-decoded path, no query
  std::string target;  // path and query as sent
  std::string route;   // the matched pattern, e.g. "/v1/instances/{id}"
  std::map<std::string, std::string> path_params;  // {"id": "42"}
  std::multimap<std::string, std::string> query;   // URL-decoded
  HeaderMap headers;                               // without Authorization
  std::string body;
  // Filled on routes with accept_multipart when the body is
  // multipart/form-data (already validated by ParseMultipart).
  std::vector<MultipartPart> parts;
  std::string request_id;   // also in the response's X-Request-ID
  std::string remote_addr;  // peer IP address
  std::string principal;    // token name; "" when auth is off or public
  // The principal's scope; kAdmin when auth is off, kNone on public probes.
  Scope scope = Scope::kNone;

  // The first value of a header / query parameter, if present.
  std::optional<std::string> header(std::string_view name) const;
  std::optional<std::string> query_param(std::string_view name) const;
  // The first multipart part with this form field name, or nullptr.
  const MultipartPart* part(std::string_view name) const;
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  // Extra headers (Location, Cache-Control, ...). Content-Type comes from
  // content_type; Content-Length, Connection, Keep-Alive, Transfer-Encoding
  // and X-Request-ID are the server's. Those are ignored here.
  std::vector<std::pair<std::string, std::string>> headers;

  // `json` serialised compactly; invalid UTF-8 in strings is replaced, not
  // thrown on.
  static HttpResponse Json(int status, const nlohmann::json& json);
  // The JSON error body for `status` with the HTTP status from errors.h.
  static HttpResponse Error(const Status& status,
                            const std::string& request_id);
};

using Handler = std::function<HttpResponse(const HttpRequest&)>;

struct RouteOptions {
  Scope scope = Scope::kRead;  // the least scope a token needs
  // Body cap for this route; 0 = ServerOptions::max_body_bytes. A larger
  // declared Content-Length is refused with 413 before the body is read.
  size_t max_body_bytes = 0;
  // Accept multipart/form-data bodies (parsed into HttpRequest::parts);
  // other routes refuse them with 415.
  bool accept_multipart = false;
  // /healthz, /readyz, /metrics: no auth, no rate or work limit.
  bool public_probe = false;
  // Counts against ServerOptions::max_inflight / max_queued.
  bool heavy = true;
};

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_MESSAGE_H_
