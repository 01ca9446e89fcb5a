// CurlTransport: the libcurl adapter, the only code in IOM that includes
// <curl/curl.h>.
//
// It keeps a small pool of easy handles so that consecutive requests reuse
// their keep-alive connections (and TLS sessions) instead of reconnecting;
// TCP_NODELAY is on (docs/design.md#connections-and-nagle). The response body
// is capped both by Content-Length and while streaming, so an oversized
// answer aborts the transfer instead of filling memory.
//
// Thread-safety: Send() may be called concurrently; each call borrows its
// own handle. The object must outlive all calls.
#ifndef IOM_SERVER_VLM_CURL_TRANSPORT_H_
#define IOM_SERVER_VLM_CURL_TRANSPORT_H_

#include <memory>

#include "server/vlm/transport.h"

namespace iom::vlm {

class CurlTransport final : public Transport {
 public:
  // `max_idle_handles` bounds the pool of reusable handles (and therefore of
  // idle keep-alive connections).
  explicit CurlTransport(int max_idle_handles = 8);
  ~CurlTransport() override;
  CurlTransport(const CurlTransport&) = delete;
  CurlTransport& operator=(const CurlTransport&) = delete;

  HttpResult Send(const HttpRequest& request) override;

 private:
  struct Pool;
  std::unique_ptr<Pool> pool_;
};

}  // namespace iom::vlm

#endif  // IOM_SERVER_VLM_CURL_TRANSPORT_H_
