// HttpServer behaviour through real clients: routing, errors, request ids,
// auth, multipart, keep-alive, metrics, access log.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>

#include <sstream>

#include "nlohmann/json.hpp"
#include "server/http/test/server_fixture.h"

namespace iom::http::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::Not;

json ErrorOf(const httplib::Result& r) {
  return json::parse(r->body).at("error");
}

TEST_F(ServerTest, RoutesWithPathParamsAndQuery) {
  StartServer();
  auto res = Client()->Get("/v1/echo/abc-1?x=hello%20world");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
  json body = json::parse(res->body);
  EXPECT_EQ(body["id"], "abc-1");
  EXPECT_EQ(body["route"], "/v1/echo/{id}");
  EXPECT_EQ(body["x"], "hello world");
  EXPECT_EQ(body["scope"], "admin");  // auth off
  EXPECT_EQ(body["remote"], "127.0.0.1");
  EXPECT_THAT(res->get_header_value("X-Request-ID"),
              MatchesRegex("[0-9a-f]{32}"));
  EXPECT_EQ(body["request_id"], res->get_header_value("X-Request-ID"));
}

TEST_F(ServerTest, UnknownRouteIs404AndWrongMethodIs405) {
  StartServer();
  auto client = Client();
  auto res = client->Get("/v1/nope");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
  EXPECT_EQ(ErrorOf(res)["code"], "not_found");
  EXPECT_EQ(ErrorOf(res)["request_id"], res->get_header_value("X-Request-ID"));

  res = client->Put("/v1/echo/abc", "{}", "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 405);
  EXPECT_EQ(res->get_header_value("Allow"), "DELETE, GET, HEAD");
  EXPECT_THAT(ErrorOf(res)["message"].get<std::string>(), HasSubstr("PUT"));

  res = client->Get("/v1/echo/a..b/x");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
}

TEST_F(ServerTest, HeadIsServedByGetWithoutBody) {
  StartServer();
  auto res = Client()->Head("/v1/echo/abc");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_TRUE(res->body.empty());
}

TEST_F(ServerTest, EchoesSaneRequestIdsAndReplacesOthers) {
  StartServer();
  auto client = Client();
  auto res = client->Get("/v1/echo/a", {{"X-Request-ID", "robot-7.req_42"}});
  ASSERT_TRUE(res);
  EXPECT_EQ(res->get_header_value("X-Request-ID"), "robot-7.req_42");
  EXPECT_EQ(json::parse(res->body)["request_id"], "robot-7.req_42");

  res = client->Get("/v1/nope", {{"X-Request-ID", "bad id with spaces"}});
  ASSERT_TRUE(res);
  std::string id = res->get_header_value("X-Request-ID");
  EXPECT_THAT(id, MatchesRegex("[0-9a-f]{32}"));
  EXPECT_EQ(ErrorOf(res)["request_id"], id);
  EXPECT_EQ(res->get_header_value_count("X-Request-ID"), 1u);
}

TEST_F(ServerTest, HandlerExceptionIs500JsonAndConnectionSurvives) {
  StartServer();
  auto client = Client();
  auto res = client->Get("/v1/throw");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 500);
  EXPECT_EQ(ErrorOf(res)["code"], "internal");
  EXPECT_THAT(res->body, Not(HasSubstr("boom")));  // no internals leak
  res = client->Get("/v1/echo/after");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
}

TEST_F(ServerTest, HandlerErrorsGetRetryAfterAnd204HasNoBody) {
  StartServer();
  auto client = Client();
  auto res = client->Get("/v1/unavailable");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 503);
  EXPECT_EQ(res->get_header_value("Retry-After"), "2");
  EXPECT_EQ(ErrorOf(res)["code"], "unavailable");
  res = client->Delete("/v1/echo/x");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 204);
  EXPECT_TRUE(res->body.empty());
}

TEST_F(ServerTest, BodiesUpToTheRouteCap) {
  StartServer();
  auto client = Client();
  auto res = client->Post("/v1/upload", std::string(1024, 'b'), "text/plain");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(json::parse(res->body)["size"], 1024);
  res = client->Post("/v1/upload", std::string(1025, 'b'), "text/plain");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413);
  EXPECT_EQ(ErrorOf(res)["code"], "payload_too_large");
  EXPECT_EQ(res->get_header_value("Connection"), "close");
}

TEST_F(ServerTest, MultipartUploadIsParsedOnMultipartRoutesOnly) {
  StartServer();
  auto client = Client();
  httplib::MultipartFormDataItems items = {
      {"image", std::string("\xff\xd8\xff\r\n--x", 8), "mug.jpg", "image/jpeg"},
      {"task", "microwave", "", ""},
  };
  auto res = client->Post("/v1/recall", items);
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  json parts = json::parse(res->body)["parts"];
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0]["name"], "image");
  EXPECT_EQ(parts[0]["filename"], "mug.jpg");
  EXPECT_EQ(parts[0]["content_type"], "image/jpeg");
  EXPECT_EQ(parts[0]["size"], 8);
  EXPECT_EQ(parts[1]["name"], "task");

  res = client->Post("/v1/recall", "--b\r\nbroken",
                     "multipart/form-data; boundary=b");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_THAT(ErrorOf(res)["message"].get<std::string>(),
              HasSubstr("multipart"));

  res = Client()->Post("/v1/upload", items);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 415);
}

TEST_F(ServerTest, FiftyRequestsOnOneKeepAliveConnection) {
  StartServer();
  const double before = Metric("iom_http_connections_total");
  auto client = Client();
  client->set_keep_alive(true);
  for (int i = 0; i < 50; ++i) {
    auto res = client->Get("/v1/echo/k" + std::to_string(i));
    ASSERT_TRUE(res) << "request " << i;
    ASSERT_EQ(res->status, 200) << "request " << i;
    EXPECT_EQ(res->get_header_value("Connection"), "") << i;
  }
  EXPECT_EQ(Metric("iom_http_connections_total") - before, 1);
}

TEST_F(ServerTest, PipelinedRequestsAreAllAnswered) {
  StartServer();
  RawSocket s(port_);
  ASSERT_TRUE(
      s.Send("GET /v1/echo/one HTTP/1.1\r\nHost: x\r\n\r\n"
             "GET /v1/echo/two HTTP/1.1\r\nHost: x\r\n"
             "Connection: close\r\n\r\n"));
  bool eof = false;
  std::string raw = s.ReadUntilClose(std::chrono::seconds(10), &eof);
  EXPECT_TRUE(eof);
  EXPECT_EQ(CountResponses(raw), 2) << raw;
  EXPECT_THAT(raw, HasSubstr("\"one\""));
  EXPECT_THAT(raw, HasSubstr("\"two\""));
}

TEST_F(ServerTest, RecordsMetricsByRoutePattern) {
  StartServer();
  auto client = Client();
  ASSERT_TRUE(client->Get("/v1/echo/a"));
  ASSERT_TRUE(client->Get("/v1/echo/b"));
  ASSERT_TRUE(client->Get("/v1/missing/x"));
  // Finish() runs after the response is written; Stop() waits for it.
  server_->Stop(std::chrono::seconds(5));
  EXPECT_EQ(Metric("iom_http_requests_total{route=\"/v1/echo/{id}\","
                   "method=\"GET\",status=\"200\"}"),
            2);
  EXPECT_EQ(Metric("iom_http_requests_total{route=\"unmatched\","
                   "method=\"GET\",status=\"404\"}"),
            1);
  EXPECT_EQ(Metric("iom_http_request_duration_seconds_count{route=\"/v1/"
                   "echo/{id}\"}"),
            2);
  EXPECT_EQ(Metric("iom_http_rejections_total{reason=\"not_found\"}"), 1);
  EXPECT_EQ(Metric("iom_http_inflight"), 0);
  EXPECT_EQ(Metric("iom_http_queue_depth"), 0);
}

TEST_F(ServerTest, AccessLogLineHasKeysAndNoSecrets) {
  std::ostringstream log;
  auto previous = spdlog::default_logger();
  auto logger = std::make_shared<spdlog::logger>(
      "capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(log));
  spdlog::set_default_logger(logger);
  ServerOptions options = TestOptions();
  StartServer(options, /*auth=*/true);
  spdlog::set_level(spdlog::level::info);
  auto res = Client("write-token")
                 ->Post("/v1/upload", "secret-body-text", "text/plain");
  ASSERT_TRUE(res);
  server_->Stop(std::chrono::seconds(5));
  spdlog::set_default_logger(previous);
  const std::string text = log.str();
  EXPECT_THAT(text,
              HasSubstr("request_id=" + res->get_header_value("X-Request-ID") +
                        " method=POST route=/v1/upload status=200 "));
  EXPECT_THAT(text, HasSubstr("principal=w"));
  EXPECT_THAT(text, HasSubstr("bytes_in="));
  EXPECT_THAT(text, HasSubstr("latency_ms="));
  EXPECT_THAT(text, Not(HasSubstr("write-token")));
  EXPECT_THAT(text, Not(HasSubstr("secret-body-text")));
  EXPECT_THAT(text, Not(HasSubstr("Authorization")));
}

TEST_F(ServerTest, BearerTokensAndScopes) {
  StartServer(TestOptions(), /*auth=*/true);
  auto res = Client()->Get("/v1/echo/a");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 401);
  EXPECT_EQ(res->get_header_value("WWW-Authenticate"), "Bearer realm=\"iom\"");
  EXPECT_EQ(ErrorOf(res)["code"], "unauthenticated");

  res = Client("wrong-token")->Get("/v1/echo/a");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 401);
  EXPECT_THAT(res->get_header_value("WWW-Authenticate"),
              HasSubstr("invalid_token"));

  res = Client("read-token")->Post("/v1/upload", "x", "text/plain");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 403);
  EXPECT_EQ(ErrorOf(res)["code"], "permission_denied");

  res = Client("write-token")->Get("/v1/admin");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 403);

  res = Client("read-token")->Get("/v1/echo/a");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  json body = json::parse(res->body);
  EXPECT_EQ(body["principal"], "r");
  EXPECT_EQ(body["scope"], "read");
  EXPECT_EQ(body["has_authorization"], false);

  res = Client("admin-token")->Post("/v1/upload", "x", "text/plain");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);  // admin includes write

  res = Client()->Get("/healthz");  // probes need no token
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
}

TEST_F(ServerTest, FailedAuthRateLimitIs429UntilTheBudgetRefills) {
  ServerOptions options = TestOptions();
  options.auth_failures_per_minute = 3;
  StartServer(options, /*auth=*/true);
  for (int i = 0; i < 3; ++i) {
    auto res = Client("guess-" + std::to_string(i))->Get("/v1/echo/a");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 401) << i;
  }
  auto res = Client("guess-3")->Get("/v1/echo/a");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 429);
  EXPECT_EQ(ErrorOf(res)["code"], "resource_exhausted");
  int retry = std::stoi(res->get_header_value("Retry-After"));
  EXPECT_GE(retry, 1);
  // Even the right token is refused while limited: guessing must not pay.
  res = Client("read-token")->Get("/v1/echo/a");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 429);
  res = Client()->Get("/healthz");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);  // probes are not limited
  clock_.AdvanceMs(60'000);
  res = Client("read-token")->Get("/v1/echo/a");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
}

TEST_F(ServerTest, StartFailsCleanlyWhenThePortIsTaken) {
  StartServer();
  ServerOptions options = TestOptions();
  options.port = port_;
  HttpServer second(options, nullptr, nullptr, &clock_);
  auto port = second.Start();
  ASSERT_FALSE(port.ok());
  EXPECT_EQ(port.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(port.status().message(), HasSubstr(std::to_string(port_)));
}

TEST_F(ServerTest, RouteAfterStartOrBadPatternThrows) {
  StartServer();
  EXPECT_THROW(server_->Route("GET", "/late", {}, nullptr), std::logic_error);
  HttpServer other(TestOptions(), nullptr, nullptr, &clock_);
  EXPECT_THROW(other.Route("GET", "relative", {}, nullptr), std::logic_error);
}

}  // namespace
}  // namespace iom::http::testing
