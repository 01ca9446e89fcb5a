// HttpServer limits, driven with raw sockets where a well-behaved client
// cannot misbehave enough: pre-body rejections and connection close,
// Expect: 100-continue, header limits, slowloris, overload, connection
// limit, graceful stop.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <optional>
#include <thread>

#include "nlohmann/json.hpp"
#include "server/http/test/server_fixture.h"

namespace iom::http::testing {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr auto kGenerous = seconds(10);

// Sends `request`, reads until the server closes; fails the test if it
// does not close.
std::string RoundTripExpectingClose(int port, const std::string& request) {
  RawSocket s(port);
  EXPECT_TRUE(s.connected());
  EXPECT_TRUE(s.Send(request));
  bool eof = false;
  std::string raw = s.ReadUntilClose(kGenerous, &eof);
  EXPECT_TRUE(eof) << "connection left open after: " << raw;
  return raw;
}

std::string JsonBodyOf(const std::string& raw) {
  size_t start = raw.find("\r\n\r\n");
  return start == std::string::npos ? "" : raw.substr(start + 4);
}

TEST_F(ServerTest, DeclaredOversizeIs413BeforeTheBodyAndCloses) {
  StartServer();
  // No body is sent: the answer must not wait for it.
  std::string raw = RoundTripExpectingClose(
      port_,
      "POST /v1/upload HTTP/1.1\r\nHost: x\r\nContent-Length: 100000000\r\n"
      "Content-Type: text/plain\r\n\r\n");
  EXPECT_EQ(FirstStatus(raw), 413) << raw;
  EXPECT_TRUE(HasHeader(raw, "Connection", "close")) << raw;
  EXPECT_FALSE(HasHeader(raw, "Keep-Alive")) << raw;
  EXPECT_TRUE(HasHeader(raw, "X-Request-ID")) << raw;
  auto body = nlohmann::json::parse(JsonBodyOf(raw));
  EXPECT_EQ(body["error"]["code"], "payload_too_large");
}

TEST_F(ServerTest, UnreadBodyIsNeverParsedAsTheNextRequest) {
  StartServer();
  std::string smuggled = "GET /v1/echo/smuggled HTTP/1.1\r\nHost: x\r\n\r\n";
  std::string body = smuggled + std::string(2000 - smuggled.size(), ' ');
  std::string raw = RoundTripExpectingClose(
      port_,
      "POST /v1/upload HTTP/1.1\r\nHost: x\r\nContent-Length: 2000\r\n"
      "\r\n" +
          body);
  EXPECT_EQ(FirstStatus(raw), 413);
  EXPECT_EQ(CountResponses(raw), 1) << raw;
  EXPECT_THAT(raw, Not(HasSubstr("smuggled")));
}

TEST_F(ServerTest, ChunkedIs411AndCompressedIs415) {
  StartServer();
  std::string raw = RoundTripExpectingClose(
      port_,
      "POST /v1/upload HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n"
      "\r\n5\r\nhello\r\n0\r\n\r\n");
  EXPECT_EQ(FirstStatus(raw), 411) << raw;
  EXPECT_EQ(CountResponses(raw), 1);
  EXPECT_EQ(nlohmann::json::parse(JsonBodyOf(raw))["error"]["code"],
            "length_required");

  raw = RoundTripExpectingClose(
      port_,
      "POST /v1/upload HTTP/1.1\r\nHost: x\r\nContent-Encoding: gzip\r\n"
      "Content-Length: 4\r\n\r\nabcd");
  EXPECT_EQ(FirstStatus(raw), 415) << raw;

  raw = RoundTripExpectingClose(
      port_, "POST /v1/upload HTTP/1.1\r\nHost: x\r\n\r\n");  // no length
  EXPECT_EQ(FirstStatus(raw), 411) << raw;

  for (const char* bad :
       {"Content-Length: abc\r\n", "Content-Length: 1\r\nContent-Length: 2\r\n",
        "Content-Length: -1\r\n"}) {
    raw = RoundTripExpectingClose(
        port_,
        std::string("POST /v1/upload HTTP/1.1\r\nHost: x\r\n") + bad + "\r\nx");
    EXPECT_EQ(FirstStatus(raw), 400) << bad << raw;
  }
}

TEST_F(ServerTest, PreBodyAuthRejectionsClose) {
  StartServer(TestOptions(), /*auth=*/true);
  std::string raw = RoundTripExpectingClose(
      port_,
      "POST /v1/upload HTTP/1.1\r\nHost: x\r\nContent-Length: 10\r\n"
      "\r\n");
  EXPECT_EQ(FirstStatus(raw), 401);
  EXPECT_TRUE(HasHeader(raw, "WWW-Authenticate", "Bearer"));
  raw = RoundTripExpectingClose(
      port_,
      "POST /v1/upload HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer "
      "read-token\r\nContent-Length: 10\r\n\r\n");
  EXPECT_EQ(FirstStatus(raw), 403);
}

TEST_F(ServerTest, ExpectContinueGetsTheRejectionInsteadOf100) {
  StartServer();
  std::string raw = RoundTripExpectingClose(
      port_,
      "POST /v1/upload HTTP/1.1\r\nHost: x\r\nContent-Length: 50000000\r\n"
      "Expect: 100-continue\r\n\r\n");
  EXPECT_EQ(FirstStatus(raw), 413) << raw;
  EXPECT_THAT(raw, Not(HasSubstr("100 Continue")));
  EXPECT_TRUE(HasHeader(raw, "X-Request-ID"));
  EXPECT_TRUE(HasHeader(raw, "Content-Length"));
  EXPECT_EQ(nlohmann::json::parse(JsonBodyOf(raw))["error"]["code"],
            "payload_too_large");
}

TEST_F(ServerTest, ExpectContinueAcceptedGets100ThenTheAnswer) {
  StartServer();
  RawSocket s(port_);
  ASSERT_TRUE(
      s.Send("POST /v1/upload HTTP/1.1\r\nHost: x\r\n"
             "Content-Length: 5\r\nExpect: 100-continue\r\n\r\n"));
  std::string interim = s.ReadUntil("\r\n\r\n", kGenerous);
  EXPECT_EQ(FirstStatus(interim), 100) << interim;
  ASSERT_TRUE(s.Send("hello"));
  std::string raw = s.ReadUntil("\"hello\"", kGenerous);
  EXPECT_EQ(FirstStatus(raw), 200) << raw;
}

TEST_F(ServerTest, TooManyOrTooLargeHeadersAre431) {
  StartServer();
  std::string many = "GET /v1/echo/a HTTP/1.1\r\nHost: x\r\n";
  for (int i = 0; i < 150; ++i) many += "X-H" + std::to_string(i) + ": v\r\n";
  std::string raw = RoundTripExpectingClose(port_, many + "\r\n");
  EXPECT_EQ(FirstStatus(raw), 431) << raw;
  EXPECT_TRUE(HasHeader(raw, "X-Request-ID"));

  std::string big = "GET /v1/echo/a HTTP/1.1\r\nHost: x\r\n";
  for (int i = 0; i < 4; ++i) {
    big += "X-Big" + std::to_string(i) + ": " + std::string(5000, 'v') + "\r\n";
  }
  raw = RoundTripExpectingClose(port_, big + "\r\n");
  EXPECT_EQ(FirstStatus(raw), 431) << raw;
}

TEST_F(ServerTest, SlowHeadersAreCutOffWhileOthersAreServed) {
  ServerOptions options = TestOptions();
  options.header_timeout = seconds(1);
  options.worker_threads = 2;
  StartServer(options);
  RawSocket slow(port_);
  ASSERT_TRUE(slow.Send("GET /v1/echo/a HTTP/1.1\r\nHost: x\r\nX-Slow: "));
  // Another client is served while the slow one holds its worker.
  auto res = Client()->Get("/v1/echo/b");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  bool disconnected = false;
  std::string answer;
  for (int i = 0; i < 40 && !disconnected; ++i) {  // 12 s of trickling, max
    if (!slow.Send("v")) {
      disconnected = true;
      break;
    }
    if (slow.WaitReadable(milliseconds(300))) {
      char buf[4096];
      ssize_t n = ::recv(slow.fd(), buf, sizeof(buf), 0);
      if (n <= 0) disconnected = true;
      if (n > 0) answer.append(buf, size_t(n));
    }
  }
  EXPECT_TRUE(disconnected);
  if (!answer.empty()) {
    EXPECT_EQ(FirstStatus(answer), 408) << answer;
  }
}

TEST_F(ServerTest, SlowBodyIs408AndCloses) {
  ServerOptions options = TestOptions();
  options.body_timeout = seconds(1);
  StartServer(options);
  RawSocket s(port_);
  ASSERT_TRUE(
      s.Send("POST /v1/upload HTTP/1.1\r\nHost: x\r\n"
             "Content-Length: 10\r\n\r\nab"));
  bool eof = false;
  std::string raw = s.ReadUntilClose(kGenerous, &eof);
  EXPECT_TRUE(eof);
  EXPECT_EQ(FirstStatus(raw), 408) << raw;
  EXPECT_EQ(nlohmann::json::parse(JsonBodyOf(raw))["error"]["code"],
            "deadline_exceeded");
}

TEST_F(ServerTest, OverlongTargetIs414Json) {
  StartServer();
  std::string raw =
      RoundTripExpectingClose(port_, "GET /v1/echo/" + std::string(9000, 'a') +
                                         " HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(FirstStatus(raw), 414) << raw.substr(0, 200);
  EXPECT_EQ(nlohmann::json::parse(JsonBodyOf(raw))["error"]["code"],
            "payload_too_large");
}

TEST_F(ServerTest, IdleKeepAliveConnectionYieldsItsWorker) {
  ServerOptions options = TestOptions();
  options.worker_threads = 1;
  options.keep_alive_timeout = seconds(60);  // longer than the client waits
  StartServer(options);
  auto idle = Client();
  idle->set_keep_alive(true);
  auto res = idle->Get("/v1/echo/first");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  // The only worker now waits on the idle connection; a second client is
  // served only if that wait gives the worker up.
  res = Client()->Get("/v1/echo/second");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
}

TEST_F(ServerTest, OverloadedHeavyRequestGets503WithRetryAfter) {
  ServerOptions options = TestOptions();
  options.max_inflight = 1;
  options.max_queued = 0;
  StartServer(options);
  std::optional<httplib::Result> first;
  std::thread blocked(
      [&] { first.emplace(Client()->Post("/v1/block", "", "x/y")); });
  routes_.entered.wait();
  auto res = Client()->Post("/v1/block", "", "x/y");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 503);
  EXPECT_EQ(res->get_header_value("Retry-After"), "2");
  EXPECT_EQ(nlohmann::json::parse(res->body)["error"]["code"],
            "resource_exhausted");
  // Light routes are not limited.
  res = Client()->Get("/v1/echo/light");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(Metric("iom_http_inflight"), 1);
  ReleaseHandlers();
  blocked.join();
  ASSERT_TRUE(first && *first);
  EXPECT_EQ((*first)->status, 200);
  EXPECT_EQ(Metric("iom_http_rejections_total{reason=\"overloaded\"}"), 1);
}

TEST_F(ServerTest, ConnectionsOverTheLimitGetACanned503) {
  ServerOptions options = TestOptions();
  options.max_connections = 2;
  options.worker_threads = 2;
  StartServer(options);
  auto a = std::make_unique<RawSocket>(port_);
  auto b = std::make_unique<RawSocket>(port_);
  ASSERT_TRUE(a->connected() && b->connected());
  // Both must be admitted before the third arrives.
  for (int i = 0; i < 1000 && Metric("iom_http_connections") < 2; ++i) {
    std::this_thread::sleep_for(milliseconds(5));
  }
  ASSERT_EQ(Metric("iom_http_connections"), 2);
  std::string raw = RoundTripExpectingClose(
      port_, "GET /v1/echo/c HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(FirstStatus(raw), 503) << raw;
  EXPECT_TRUE(HasHeader(raw, "Retry-After", "2"));
  EXPECT_TRUE(HasHeader(raw, "Connection", "close"));
  EXPECT_EQ(nlohmann::json::parse(JsonBodyOf(raw))["error"]["code"],
            "unavailable");
  a.reset();
  b.reset();
  int status = 0;
  for (int i = 0; i < 100 && status != 200; ++i) {
    auto res = Client()->Get("/v1/echo/d");
    status = res ? res->status : 0;
    if (status != 200) std::this_thread::sleep_for(milliseconds(50));
  }
  EXPECT_EQ(status, 200);
}

TEST_F(ServerTest, GracefulStopLetsTheInFlightRequestFinish) {
  StartServer();
  std::optional<httplib::Result> result;
  std::thread client(
      [&] { result.emplace(Client()->Post("/v1/block", "", "x/y")); });
  routes_.entered.wait();
  auto idle = Client();
  ASSERT_TRUE(idle->Get("/v1/echo/idle"));  // an idle keep-alive connection
  std::thread stopper([&] { server_->Stop(seconds(30)); });
  // Once the listener is closed, Stop() is under way.
  for (int i = 0; i < 1000; ++i) {
    RawSocket probe(port_);
    if (!probe.connected()) break;
    std::this_thread::sleep_for(milliseconds(5));
  }
  EXPECT_FALSE(RawSocket(port_).connected());
  ReleaseHandlers();
  client.join();
  stopper.join();
  ASSERT_TRUE(result && *result);
  EXPECT_EQ((*result)->status, 200);
  EXPECT_EQ((*result)->get_header_value("Connection"), "close");
}

}  // namespace
}  // namespace iom::http::testing
