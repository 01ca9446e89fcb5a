// A fixture owning a real iomd on loopback with a fresh data dir, and raw
// HTTP helpers (cpp-httplib), for the daemon's integration tests.
#ifndef IOM_TESTS_INTEGRATION_DAEMON_FIXTURE_H_
#define IOM_TESTS_INTEGRATION_DAEMON_FIXTURE_H_

#include <gtest/gtest.h>
#include <httplib.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "proto/base64.h"
#include "tests/support/daemon_process.h"
#include "tests/support/scenes.h"

namespace iom::testing {

class DaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("iom_it_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    daemon_.reset();
    std::filesystem::remove_all(dir_);
  }
  void StartDaemon(std::vector<std::string> args = {},
                   std::map<std::string, std::string> env = {}) {
    DaemonOptions options;
    options.data_dir = (dir_ / "data").string();
    options.args = std::move(args);
    options.env = std::move(env);
    options.log_path = (dir_ / "iomd.log").string();
    daemon_ = std::make_unique<DaemonProcess>(options);
    ASSERT_TRUE(daemon_->Start()) << daemon_->Log();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", daemon_->port());
    client_->set_tcp_nodelay(true);
    client_->set_read_timeout(30, 0);
  }
  void Restart() {
    ASSERT_EQ(daemon_->Stop(), 0) << daemon_->Log();
    ASSERT_TRUE(daemon_->Start()) << daemon_->Log();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", daemon_->port());
    client_->set_tcp_nodelay(true);
  }

  struct Reply {
    int status = 0;
    nlohmann::json body;
    std::string raw;
    httplib::Headers headers;
  };
  Reply Send(const std::string& method, const std::string& path,
             const std::string& body = "", httplib::Headers headers = {}) {
    httplib::Result res =
        method == "GET"      ? client_->Get(path.c_str(), headers)
        : method == "DELETE" ? client_->Delete(path.c_str(), headers)
        : method == "PUT"
            ? client_->Put(path.c_str(), headers, body, "application/json")
            : client_->Post(path.c_str(), headers, body, "application/json");
    Reply out;
    if (!res) return out;
    out.status = res->status;
    out.raw = res->body;
    out.headers = res->headers;
    out.body = nlohmann::json::parse(res->body, nullptr, false);
    return out;
  }
  Reply Post(const std::string& path, const nlohmann::json& body,
             httplib::Headers headers = {}) {
    return Send("POST", path, body.dump(), std::move(headers));
  }
  static nlohmann::json Image(const std::string& bytes) {
    return {{"data", Base64Encode(bytes)}};
  }
  static nlohmann::json Ops(
      std::initializer_list<std::pair<const char*, const char*>> steps) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& [op, outcome] : steps) {
      out.push_back({{"op", op}, {"outcome", outcome}});
    }
    return out;
  }

  std::filesystem::path dir_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<httplib::Client> client_;
};

}  // namespace iom::testing

#endif  // IOM_TESTS_INTEGRATION_DAEMON_FIXTURE_H_
