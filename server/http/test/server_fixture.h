// A gtest fixture running a real HttpServer on a loopback port.
#ifndef IOM_SERVER_HTTP_TEST_SERVER_FIXTURE_H_
#define IOM_SERVER_HTTP_TEST_SERVER_FIXTURE_H_

#include <gtest/gtest.h>
#include <httplib.h>
#include <spdlog/spdlog.h>

#include <memory>

#include "server/http/test/test_client.h"

namespace iom::http::testing {

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override { spdlog::set_level(spdlog::level::warn); }

  void TearDown() override {
    ReleaseHandlers();
    if (server_) server_->Stop(std::chrono::seconds(5));
    spdlog::set_level(spdlog::level::info);
  }

  static ServerOptions TestOptions() {
    ServerOptions o;
    o.host = "127.0.0.1";
    o.port = 0;
    o.worker_threads = 4;
    return o;
  }

  void StartServer(ServerOptions options = TestOptions(), bool auth = false) {
    if (auth) tokens_ = TestTokens();
    server_ = std::make_unique<HttpServer>(options, &registry_,
                                           auth ? &tokens_ : nullptr, &clock_);
    AddTestRoutes(server_.get(), &routes_);
    auto port = server_->Start();
    ASSERT_TRUE(port.ok()) << port.status().ToString();
    port_ = *port;
  }

  std::unique_ptr<httplib::Client> Client(const std::string& token = "") {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port_);
    c->set_connection_timeout(5);
    c->set_read_timeout(10);
    c->set_write_timeout(10);
    if (!token.empty()) c->set_bearer_token_auth(token);
    return c;
  }

  void ReleaseHandlers() {
    if (!released_) {
      released_ = true;
      routes_.gate.count_down();
    }
  }

  double Metric(const std::string& series) {
    return MetricValue(registry_.Render(), series);
  }

  metrics::Registry registry_;
  TokenStore tokens_;
  FakeClock clock_;
  TestRoutes routes_;
  std::unique_ptr<HttpServer> server_;
  int port_ = 0;
  bool released_ = false;
};

}  // namespace iom::http::testing

#endif  // IOM_SERVER_HTTP_TEST_SERVER_FIXTURE_H_
