// FakeSkillEndpoint: a tiny HTTP skill server for tests. A handler decides
// each answer from the op and how often it was asked for it; Stall() keeps
// an answer back (up to 3 s, or until the endpoint shuts down).
#ifndef IOM_ROBOT_TEST_SKILL_ENDPOINT_H_
#define IOM_ROBOT_TEST_SKILL_ENDPOINT_H_

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

namespace iom::robot::testing {

class FakeSkillEndpoint {
 public:
  // (op, call number from 1, the request body, response to fill)
  using Handler = std::function<void(
      const std::string&, int, const nlohmann::json&, httplib::Response&)>;

  explicit FakeSkillEndpoint(Handler handler) : handler_(std::move(handler)) {
    server_.Post(
        "/skill", [this](const httplib::Request& req, httplib::Response& res) {
          const auto body = nlohmann::json::parse(req.body, nullptr, false);
          const std::string op = body.is_object() ? body.value("op", "") : "";
          int call = 0;
          {
            std::lock_guard<std::mutex> lock(mu_);
            call = ++calls_[op];
          }
          handler_(op, call, body, res);
        });
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    while (!server_.is_running()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  ~FakeSkillEndpoint() {
    stopping_ = true;
    server_.stop();
    thread_.join();
  }

  std::string url() const {
    return "http://127.0.0.1:" + std::to_string(port_) + "/skill";
  }
  void Stall() const {
    for (int i = 0; i < 300 && !stopping_; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  static void Answer(httplib::Response& res, const std::string& outcome) {
    res.set_content(nlohmann::json{{"outcome", outcome}}.dump(),
                    "application/json");
  }

 private:
  Handler handler_;
  httplib::Server server_;
  int port_ = 0;
  std::atomic<bool> stopping_{false};
  std::mutex mu_;
  std::map<std::string, int> calls_;
  std::thread thread_;
};

}  // namespace iom::robot::testing

#endif  // IOM_ROBOT_TEST_SKILL_ENDPOINT_H_
