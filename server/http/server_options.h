// ServerOptions: every limit of the HTTP server, with production defaults
// (the operator-facing list for docs/operations.md; iomd maps its config
// onto this struct).
#ifndef IOM_SERVER_HTTP_SERVER_OPTIONS_H_
#define IOM_SERVER_HTTP_SERVER_OPTIONS_H_

#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

namespace iom::http {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0 = any free port (Start() returns it)

  // Connections. An event loop thread (event_loop.h) accepts connections
  // and reads request heads without blocking; a connection takes one of
  // worker_threads only while a complete request is answered, so slow
  // heads and idle keep-alive connections cost a descriptor, not a thread.
  // Beyond max_connections, or beyond a per-address cap, a canned 503 +
  // Retry-After is written straight to the socket, with no request read.
  size_t worker_threads = 32;
  size_t max_connections = 512;
  // Per remote address (0 = no cap): open connections, and connections
  // still sending a request head. A robot needs a few; one host cannot
  // take the slots of the others. Addresses in trusted_proxies are exempt
  // (they speak for many clients): for them the per-address connection cap
  // applies to the forwarded client (X-Forwarded-For, else X-Real-IP),
  // counting its requests in a worker. Headers naming a client are ignored
  // on connections from any other address.
  size_t max_connections_per_address = 32;
  size_t max_pending_heads_per_address = 8;
  std::vector<std::string> trusted_proxies;
  int listen_backlog = 512;  // the library's own backlog is 5

  // Work. At most max_inflight heavy handlers run at once (0 = twice the
  // hardware threads, at least 2); up to max_queued more wait at most
  // queue_timeout for a slot; beyond that: 503 + Retry-After.
  size_t max_inflight = 0;
  size_t max_queued = 64;
  std::chrono::milliseconds queue_timeout{10'000};
  int retry_after_seconds = 2;  // on every 503 that lacks one

  // Request size. Bodies need Content-Length (chunked gets 411).
  size_t max_body_bytes = 32 * 1024 * 1024;  // routes may set lower caps
  size_t max_header_count = 100;
  size_t max_header_bytes = 16 * 1024;  // request line and all headers
  size_t max_multipart_parts = 16;

  // Time. header_timeout bounds the whole request head from its first byte
  // (and the wait for the first request on a new connection): a client
  // trickling a byte every few seconds is cut off after it (slowloris).
  // body_timeout bounds the whole request body, and the whole response
  // (a client reading a byte now and then); read/write_timeout each socket
  // operation.
  std::chrono::milliseconds header_timeout{10'000};
  std::chrono::milliseconds body_timeout{60'000};
  std::chrono::milliseconds read_timeout{10'000};
  std::chrono::milliseconds write_timeout{10'000};

  // Keep-alive (the library defaults, 5 requests, cost ~40 ms per request
  // with Nagle; TCP_NODELAY is always on and not an option).
  size_t keep_alive_max_count = 1000;
  std::chrono::milliseconds keep_alive_timeout{10'000};

  // Failed authentications allowed per remote address per minute (0 = no
  // limit); beyond: 429 + Retry-After. At most auth_limiter_max_addresses
  // addresses are tracked.
  int auth_failures_per_minute = 10;
  size_t auth_limiter_max_addresses = 10'000;

  // Refused connections with unread input linger (input discarded) this
  // long before close, so the client reads the response instead of a reset.
  std::chrono::milliseconds linger_timeout{2'000};
  size_t max_lingering = 256;

  // After a burst of requests, once none has arrived for 2 s, the event
  // loop returns the allocator's free memory to the system (malloc_trim):
  // glibc keeps what each worker thread's arena freed (large request
  // bodies, decoded images) mapped otherwise, and RSS stays at its peak.
  bool trim_memory_when_idle = true;

  bool access_log = true;  // one spdlog info line per request
};

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_SERVER_OPTIONS_H_
