#include "server/http/errors.h"

#include "nlohmann/json.hpp"

namespace iom::http {

int HttpStatusFor(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return 200;
    case StatusCode::kInvalidArgument:
      return 400;
    case StatusCode::kUnauthenticated:
      return 401;
    case StatusCode::kPermissionDenied:
      return 403;
    case StatusCode::kNotFound:
      return 404;
    case StatusCode::kConflict:
    case StatusCode::kFailedPrecondition:
      return 409;
    case StatusCode::kLengthRequired:
      return 411;
    case StatusCode::kPayloadTooLarge:
      return 413;
    case StatusCode::kUnsupportedMedia:
      return 415;
    case StatusCode::kUnprocessable:
      return 422;
    case StatusCode::kResourceExhausted:
    case StatusCode::kUnavailable:
      return 503;
    case StatusCode::kDeadlineExceeded:
      return 504;
    case StatusCode::kStorageFull:
      return 507;
    case StatusCode::kDataLoss:
    case StatusCode::kInternal:
      return 500;
  }
  return 500;
}

StatusCode CodeForHttpStatus(int http_status) {
  switch (http_status) {
    case 401:
      return StatusCode::kUnauthenticated;
    case 403:
      return StatusCode::kPermissionDenied;
    case 404:
    case 405:  // the route exists, but not for this method
      return StatusCode::kNotFound;
    case 408:
    case 504:
      return StatusCode::kDeadlineExceeded;
    case 409:
      return StatusCode::kConflict;
    case 411:
      return StatusCode::kLengthRequired;
    case 413:
    case 414:
    case 431:
      return StatusCode::kPayloadTooLarge;
    case 415:
      return StatusCode::kUnsupportedMedia;
    case 422:
      return StatusCode::kUnprocessable;
    case 429:
      return StatusCode::kResourceExhausted;
    case 503:
      return StatusCode::kUnavailable;
    case 507:
      return StatusCode::kStorageFull;
    default:
      return http_status >= 500 ? StatusCode::kInternal
                                : StatusCode::kInvalidArgument;
  }
}

bool NeedsRetryAfter(int http_status) {
  return http_status == 429 || http_status == 503;
}

std::string ErrorBody(StatusCode code, std::string_view message,
                      std::string_view request_id) {
  nlohmann::json body = {{"error",
                          {{"code", std::string(StatusCodeName(code))},
                           {"message", std::string(message)},
                           {"request_id", std::string(request_id)}}}};
  // Messages may quote client input; never throw on invalid UTF-8.
  return body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

HttpResponse ErrorResponse(const Status& status, std::string_view request_id,
                           int http_status, int retry_after_seconds) {
  HttpResponse response;
  response.status = http_status ? http_status : HttpStatusFor(status.code());
  response.content_type = "application/json";
  response.body = ErrorBody(status.code(), status.message(), request_id);
  if (retry_after_seconds > 0 && NeedsRetryAfter(response.status)) {
    response.headers.emplace_back("Retry-After",
                                  std::to_string(retry_after_seconds));
  }
  return response;
}

}  // namespace iom::http
