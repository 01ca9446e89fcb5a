// Fair limits and the event loop: slow heads hold no worker, per-address
// caps refuse one host's excess with a canned 503 while others are served,
// and a forwarded client address is believed only from a trusted proxy.
// Clients bind to 127.0.0.x to act as several hosts. No timing assertions:
// waits are generous bounds, the assertions are on the answers.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "nlohmann/json.hpp"
#include "server/http/test/server_fixture.h"
#include "tests/support/loopback.h"

namespace iom::http::testing {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr auto kGenerous = seconds(10);

// A loopback connection from source address `from` (127.0.0.x).
class FromSocket {
 public:
  FromSocket(const char* from, int port)
      : fd_(iom::testing::ConnectLoopback(port, from)) {}
  ~FromSocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool Send(const std::string& s) {
    return fd_ >= 0 && ::send(fd_, s.data(), s.size(), MSG_NOSIGNAL) ==
                           ssize_t(s.size());
  }
  // Reads until `needle` arrives, the peer closes, or kGenerous passes.
  std::string ReadUntil(const std::string& needle) {
    std::string out;
    const auto end = std::chrono::steady_clock::now() + kGenerous;
    timeval tv{0, 100'000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    while (std::chrono::steady_clock::now() < end &&
           out.find(needle) == std::string::npos) {
      char buf[4096];
      ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
      if (n == 0) break;
      if (n > 0) out.append(buf, size_t(n));
    }
    return out;
  }
  bool connected() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

std::string BodyOf(const std::string& raw) {
  size_t start = raw.find("\r\n\r\n");
  return start == std::string::npos ? "" : raw.substr(start + 4);
}

// A complete response: the head and a JSON body that parses.
nlohmann::json Answer(FromSocket& s, const std::string& request) {
  EXPECT_TRUE(s.Send(request));
  std::string raw = s.ReadUntil("}");
  EXPECT_EQ(FirstStatus(raw), 200) << raw;
  return nlohmann::json::parse(BodyOf(raw), nullptr, false);
}

class FairnessTest : public ServerTest {
 protected:
  void WaitForConnections(double n) {
    for (int i = 0; i < 2000 && Metric("iom_http_connections") < n; ++i) {
      std::this_thread::sleep_for(milliseconds(5));
    }
  }
};

TEST_F(FairnessTest, SlowHeadFloodHoldsNoWorker) {
  ServerOptions options = TestOptions();
  options.worker_threads = 2;
  options.max_pending_heads_per_address = 0;  // let the flood in
  options.max_connections_per_address = 0;
  options.header_timeout = seconds(60);  // the flood outlives the test
  StartServer(options);
  std::vector<std::unique_ptr<FromSocket>> flood;
  for (int i = 0; i < 64; ++i) {
    flood.push_back(std::make_unique<FromSocket>("127.0.0.2", port_));
    ASSERT_TRUE(flood.back()->Send("GET /v1/echo/a HTTP/1.1\r\nX-Slow: "));
  }
  WaitForConnections(64);
  ASSERT_EQ(Metric("iom_http_connections"), 64);
  // 64 heads under way and 2 workers: a normal request is still answered.
  FromSocket normal("127.0.0.1", port_);
  nlohmann::json body =
      Answer(normal, "GET /v1/echo/n HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(body["id"], "n");
  // And a slow head that completes is answered too.
  ASSERT_TRUE(flood[0]->Send("v\r\n\r\n"));
  EXPECT_EQ(FirstStatus(flood[0]->ReadUntil("}")), 200);
}

TEST_F(FairnessTest, IdleKeepAliveConnectionsHoldNoWorker) {
  ServerOptions options = TestOptions();
  options.worker_threads = 1;
  StartServer(options);
  std::vector<std::unique_ptr<FromSocket>> idle;
  for (int i = 0; i < 4; ++i) {
    idle.push_back(std::make_unique<FromSocket>("127.0.0.7", port_));
    Answer(*idle.back(), "GET /v1/echo/k HTTP/1.1\r\nHost: x\r\n\r\n");
  }
  // Four idle keep-alive connections, one worker: all still usable.
  for (auto& s : idle) {
    EXPECT_EQ(Answer(*s, "GET /v1/echo/k2 HTTP/1.1\r\nHost: x\r\n\r\n")["id"],
              "k2");
  }
}

TEST_F(FairnessTest, PendingHeadCapRefusesTheExcessWithACanned503) {
  ServerOptions options = TestOptions();
  options.max_pending_heads_per_address = 3;
  StartServer(options);
  std::vector<std::unique_ptr<FromSocket>> slow;
  for (int i = 0; i < 3; ++i) {
    slow.push_back(std::make_unique<FromSocket>("127.0.0.3", port_));
    ASSERT_TRUE(slow.back()->Send("GET /v1/echo/a HTTP/1.1\r\n"));
  }
  WaitForConnections(3);
  FromSocket excess("127.0.0.3", port_);
  std::string raw = excess.ReadUntil("}");
  EXPECT_EQ(FirstStatus(raw), 503) << raw;
  EXPECT_TRUE(HasHeader(raw, "Retry-After", "2")) << raw;
  EXPECT_TRUE(HasHeader(raw, "Connection", "close")) << raw;
  EXPECT_EQ(nlohmann::json::parse(BodyOf(raw))["error"]["code"],
            "unavailable");
  EXPECT_EQ(Metric("iom_http_rejections_total{reason=\"address_pending_"
                   "heads_limit\"}"),
            1);
  // Another host is not affected.
  FromSocket other("127.0.0.4", port_);
  EXPECT_EQ(Answer(other, "GET /v1/echo/o HTTP/1.1\r\nHost: x\r\n\r\n")["id"],
            "o");
}

TEST_F(FairnessTest, ConnectionCapPerAddressRefusesTheExcess) {
  ServerOptions options = TestOptions();
  options.max_connections_per_address = 2;
  StartServer(options);
  FromSocket a("127.0.0.5", port_), b("127.0.0.5", port_);
  Answer(a, "GET /v1/echo/a HTTP/1.1\r\nHost: x\r\n\r\n");
  Answer(b, "GET /v1/echo/b HTTP/1.1\r\nHost: x\r\n\r\n");
  FromSocket c("127.0.0.5", port_);
  std::string raw = c.ReadUntil("}");
  EXPECT_EQ(FirstStatus(raw), 503) << raw;
  EXPECT_EQ(
      Metric("iom_http_rejections_total{reason=\"address_connection_limit\"}"),
      1);
  FromSocket other("127.0.0.6", port_);
  Answer(other, "GET /v1/echo/o HTTP/1.1\r\nHost: x\r\n\r\n");
}

TEST_F(FairnessTest, ForwardedAddressIsTrustedOnlyFromTheProxy) {
  ServerOptions options = TestOptions();
  options.trusted_proxies = {"127.0.0.8"};
  options.max_connections_per_address = 1;
  StartServer(options);
  const std::string forwarded =
      "GET /v1/echo/f HTTP/1.1\r\nHost: x\r\n"
      "X-Forwarded-For: 10.9.9.9, 10.1.2.3\r\n\r\n";
  // From the proxy: the client is the rightmost forwarded address, and the
  // proxy's own connections are not capped at 1.
  FromSocket p1("127.0.0.8", port_), p2("127.0.0.8", port_);
  EXPECT_EQ(Answer(p1, forwarded)["remote"], "10.1.2.3");
  EXPECT_EQ(Answer(p2, "GET /v1/echo/r HTTP/1.1\r\nHost: x\r\n"
                       "X-Real-IP: 10.4.4.4\r\n\r\n")["remote"],
            "10.4.4.4");
  // From anyone else the header is ignored: the peer is the client, and
  // the cap of 1 applies to it.
  FromSocket u1("127.0.0.9", port_);
  EXPECT_EQ(Answer(u1, forwarded)["remote"], "127.0.0.9");
  FromSocket u2("127.0.0.9", port_);
  EXPECT_EQ(FirstStatus(u2.ReadUntil("}")), 503);
}

TEST_F(FairnessTest, ForwardedClientOverItsCapGetsA503) {
  ServerOptions options = TestOptions();
  options.trusted_proxies = {"127.0.0.8"};
  options.max_connections_per_address = 1;
  StartServer(options);
  const std::string block =
      "POST /v1/block HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n"
      "X-Forwarded-For: 10.7.7.7\r\n\r\n";
  FromSocket busy("127.0.0.8", port_);
  ASSERT_TRUE(busy.Send(block));
  routes_.entered.wait();  // 10.7.7.7 has one request in a worker
  FromSocket again("127.0.0.8", port_);
  ASSERT_TRUE(again.Send("GET /v1/echo/x HTTP/1.1\r\nHost: x\r\n"
                         "X-Forwarded-For: 10.7.7.7\r\n\r\n"));
  EXPECT_EQ(FirstStatus(again.ReadUntil("}")), 503);
  EXPECT_EQ(
      Metric("iom_http_rejections_total{reason=\"forwarded_address_limit\"}"),
      1);
  FromSocket someone("127.0.0.8", port_);
  EXPECT_EQ(Answer(someone, "GET /v1/echo/y HTTP/1.1\r\nHost: x\r\n"
                            "X-Forwarded-For: 10.7.7.8\r\n\r\n")["remote"],
            "10.7.7.8");
  ReleaseHandlers();
  EXPECT_EQ(FirstStatus(busy.ReadUntil("}")), 200);
}

}  // namespace
}  // namespace iom::http::testing
