// Errors: the one place where iom::StatusCode meets HTTP.
//
// Every error response has the JSON body
//   {"error": {"code": "invalid_argument", "message": "...",
//              "request_id": "..."}}
// where code is StatusCodeName(). Mapping (docs/api.md repeats it):
//   invalid_argument 400, unauthenticated 401, permission_denied 403,
//   not_found 404, conflict 409, failed_precondition 409 (the server is not
//   in a state to do this, e.g. the database is newer: a conflict with the
//   server's state, not an HTTP conditional request, so not 412),
//   length_required 411, payload_too_large 413, unsupported_media_type 415,
//   unprocessable 422, resource_exhausted 503, unavailable 503,
//   deadline_exceeded 504, insufficient_storage 507, data_loss and
//   internal 500.
// The server itself answers a few HTTP-level conditions that have no
// StatusCode of their own; CodeForHttpStatus names the code used for them
// (405 not_found, 408 deadline_exceeded, 429 resource_exhausted for the
// failed-auth rate limit, 431 payload_too_large, ...).
//
// Thread-safety: pure functions.
#ifndef IOM_SERVER_HTTP_ERRORS_H_
#define IOM_SERVER_HTTP_ERRORS_H_

#include <string>
#include <string_view>

#include "proto/status.h"
#include "server/http/message.h"

namespace iom::http {

// The HTTP status for a non-OK code (200 for kOk).
int HttpStatusFor(StatusCode code);

// The code reported in the body of a response the server produced for an
// HTTP-level condition (unknown route, bad request line, ...).
StatusCode CodeForHttpStatus(int http_status);

// 429 and 503 tell the client when to retry.
bool NeedsRetryAfter(int http_status);

// The serialized JSON error body.
std::string ErrorBody(StatusCode code, std::string_view message,
                      std::string_view request_id);

// An error response for `status`; http_status 0 means HttpStatusFor(code).
// retry_after_seconds > 0 adds Retry-After when NeedsRetryAfter(). The server
// adds its configured Retry-After to 429/503 responses that lack one.
HttpResponse ErrorResponse(const Status& status, std::string_view request_id,
                           int http_status = 0, int retry_after_seconds = 0);

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_ERRORS_H_
