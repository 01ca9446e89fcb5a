#include "robot/http_executor.h"

#include <httplib.h>

#include <nlohmann/json.hpp>
#include <regex>

namespace iom::robot {
namespace {
// A skill endpoint on the robot's own network accepts at once: a connect
// past 3 s means it is down, whatever the op's (long) timeout allows.
constexpr std::chrono::milliseconds kMaxConnect{3000};
}  // namespace

struct HttpSkillExecutor::Connection {
  explicit Connection(const std::string& origin) : client(origin) {}
  httplib::Client client;
};

StatusOr<std::unique_ptr<HttpSkillExecutor>> HttpSkillExecutor::Create(
    const std::string& url, const ExecutorOptions& options) {
  static const std::regex kUrl(R"(^(https?://[^/?#\s]+)(/[^\s#]*)?$)");
  std::smatch m;
  if (!std::regex_match(url, m, kUrl)) {
    return InvalidArgument(
        "http executor: expected http(s)://host[:port]/path,"
        " got '" +
        url + "'");
  }
  auto connection = std::make_unique<Connection>(m[1].str());
  if (!connection->client.is_valid()) {
    return InvalidArgument("http executor: unusable URL '" + url + "'");
  }
  httplib::Client& c = connection->client;
  c.set_tcp_nodelay(true);
  c.set_keep_alive(true);
  const auto timeout = options.op_timeout;
  const auto connect = std::min(timeout, kMaxConnect);
  c.set_connection_timeout(connect);
  c.set_read_timeout(timeout);
  c.set_write_timeout(connect);
  const std::string path = m[2].matched ? m[2].str() : "/";
  return std::unique_ptr<HttpSkillExecutor>(
      new HttpSkillExecutor(url, path, std::move(connection), options));
}

HttpSkillExecutor::HttpSkillExecutor(std::string url, std::string path,
                                     std::unique_ptr<Connection> connection,
                                     ExecutorOptions options)
    : url_(std::move(url)),
      path_(std::move(path)),
      options_(std::move(options)),
      connection_(std::move(connection)) {}

HttpSkillExecutor::~HttpSkillExecutor() = default;

SkillResult HttpSkillExecutor::Run(const SkillRequest& request) {
  try {
    return Post(request);
  } catch (const std::exception& e) {
    connection_->client.stop();
    SkillResult result;
    result.detail = std::string("skill endpoint: ") + e.what();
    return result;  // it may have been sent: unknown, not "did not run"
  }
}

SkillResult HttpSkillExecutor::Post(const SkillRequest& request) {
  const nlohmann::json body = {{"op", request.op},
                               {"task", request.task},
                               {"robot_id", request.robot_id},
                               {"encounter", request.encounter_key},
                               {"index", request.index}};
  connection_->client.set_read_timeout(options_.TimeoutFor(request.op));
  httplib::Result answer = connection_->client.Post(
      path_,
      body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
      "application/json");
  if (answer) return ParseSkillAnswer(answer->status, answer->body);
  SkillResult result;
  const httplib::Error error = answer.error();
  result.detail = "skill endpoint: " + httplib::to_string(error);
  if (error == httplib::Error::Connection ||
      error == httplib::Error::ConnectionTimeout ||
      error == httplib::Error::SSLConnection ||
      error == httplib::Error::SSLServerVerification) {
    result.ran = false;  // nothing reached the skill
  } else if (error == httplib::Error::Read) {
    result.timed_out = true;  // sent, no answer in time: abandoned
  }
  connection_->client.stop();  // never reuse a connection in an odd state
  return result;
}

SkillResult ParseSkillAnswer(int http_status, const std::string& body) {
  SkillResult result;
  if (http_status < 200 || http_status > 299) {
    result.detail =
        "skill endpoint answered HTTP " + std::to_string(http_status);
    return result;
  }
  const nlohmann::json json = nlohmann::json::parse(body, nullptr, false);
  const auto outcome = json.is_object() && json.contains("outcome") &&
                               json["outcome"].is_string()
                           ? ParseOutcome(json["outcome"].get<std::string>())
                           : std::nullopt;
  if (!outcome) {
    result.detail = "skill endpoint: answer without a valid \"outcome\"";
    return result;
  }
  result.outcome = *outcome;
  if (json.contains("goal_reached") && json["goal_reached"].is_boolean()) {
    result.goal_reached = json["goal_reached"].get<bool>();
  }
  if (json.contains("detail") && json["detail"].is_string()) {
    result.detail = json["detail"].get<std::string>().substr(0, 200);
  } else {
    result.detail = "HTTP " + std::to_string(http_status);
  }
  return result;
}

}  // namespace iom::robot
