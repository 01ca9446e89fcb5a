// Transport: the HTTP exchange under the VLM client, as an interface so the
// client's policy (retries, breaker, deadlines) is independent of libcurl.
// CurlTransport (curl_transport.h) is the production implementation.
//
// A transport does one attempt: no retries, no logging of headers or bodies
// (they carry the API key and images). It must never block past
// HttpRequest::timeout_ms.
//
// Thread-safety: implementations must allow concurrent Send() calls.
#ifndef IOM_SERVER_VLM_TRANSPORT_H_
#define IOM_SERVER_VLM_TRANSPORT_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace iom::vlm {

struct HttpRequest {
  enum class Method { kGet, kPost };
  Method method = Method::kPost;
  std::string url;
  std::vector<std::string> headers;  // "Name: value"
  std::string body;
  int64_t connect_timeout_ms = 3000;
  int64_t timeout_ms = 60000;  // whole attempt
  int64_t low_speed_limit_bytes = 1;
  int64_t low_speed_time_s = 0;  // 0: off
  size_t max_response_bytes = 1u << 20;
  std::optional<std::string> proxy;  // see VlmConfig::proxy
  std::string ca_file;
};

enum class TransportError {
  kNone,       // a complete HTTP response arrived (any status)
  kConnect,    // could not connect
  kTimeout,    // timeout_ms passed
  kStalled,    // below the low-speed limit
  kTruncated,  // connection broke mid-response, or not HTTP
  kTooLarge,   // body exceeded max_response_bytes (transfer aborted)
  kOther,      // anything else (TLS, bad URL)
};

struct HttpResult {
  TransportError error = TransportError::kNone;
  std::string error_message;  // set when error != kNone
  int status = 0;             // HTTP status when error == kNone
  std::string body;
  std::string retry_after;     // raw Retry-After header, if any
  std::string retry_after_ms;  // raw retry-after-ms header (OpenAI), if any
};

class Transport {
 public:
  virtual ~Transport() = default;
  virtual HttpResult Send(const HttpRequest& request) = 0;
};

}  // namespace iom::vlm

#endif  // IOM_SERVER_VLM_TRANSPORT_H_
