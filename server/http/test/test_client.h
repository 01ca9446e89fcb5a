// Test helpers: a server fixture on loopback and raw-socket clients.
#ifndef IOM_SERVER_HTTP_TEST_TEST_CLIENT_H_
#define IOM_SERVER_HTTP_TEST_TEST_CLIENT_H_

#include <atomic>
#include <chrono>
#include <latch>
#include <map>
#include <memory>
#include <string>

#include "proto/clock.h"
#include "server/http/auth.h"
#include "server/http/http_server.h"
#include "server/metrics/metrics.h"

namespace iom::http::testing {

// A connected loopback TCP socket, closed on destruction.
class RawSocket {
 public:
  explicit RawSocket(int port);
  ~RawSocket();
  RawSocket(const RawSocket&) = delete;
  RawSocket& operator=(const RawSocket&) = delete;

  bool connected() const { return fd_ >= 0; }
  bool Send(const std::string& data);
  // Reads until the peer closes or `timeout` passes; *eof says which.
  std::string ReadUntilClose(std::chrono::milliseconds timeout, bool* eof);
  // Reads until `needle` has arrived (or close/timeout); returns all read.
  std::string ReadUntil(const std::string& needle,
                        std::chrono::milliseconds timeout);
  // Waits up to `timeout` for input; true when readable or closed.
  bool WaitReadable(std::chrono::milliseconds timeout);
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

// Counts "HTTP/1.1 " status lines in raw response text.
int CountResponses(const std::string& raw);
// The status code of the first response in raw text, or 0.
int FirstStatus(const std::string& raw);
// True when the raw response text has this header line (case-sensitive
// name, exact value prefix).
bool HasHeader(const std::string& raw, const std::string& name,
               const std::string& value_prefix = "");

// The value of one sample in Prometheus text, or -1 when absent.
// `series` is the full sample name with labels, e.g. `x_total{a="b"}`.
double MetricValue(const std::string& text, const std::string& series);

// The routes every server test uses. /v1/block handlers wait for `gate`;
// the first one to start counts down `entered`.
struct TestRoutes {
  std::latch entered{1};
  std::latch gate{1};
  std::atomic<bool> first{true};
};
void AddTestRoutes(HttpServer* server, TestRoutes* routes);

// "r" (read), "w" (write) and "a" (admin) tokens: read-token, ...
TokenStore TestTokens();

}  // namespace iom::http::testing

#endif  // IOM_SERVER_HTTP_TEST_TEST_CLIENT_H_
