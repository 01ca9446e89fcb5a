// HttpSkillExecutor: runs each op by POSTing to the robot's skill endpoint,
//   POST URL  {"op": "open-door", "task": "microwave", "robot_id": "r7",
//              "encounter": "<key>", "index": 0}
// and reading {"outcome": "succeeded"|"failed"|"unknown"} from a 2xx answer
// (optional: "goal_reached": bool, "detail": string).
//
// A refused or failed connection means the skill did not run (`ran` false).
// Past the op's timeout (options.TimeoutFor(op), the longest wait for the
// answer to start or for its next bytes) the request is abandoned (the
// connection closed; the endpoint may still be moving) and the outcome is
// unknown, as it is for a non-2xx answer or a body that is not that JSON.
//
// The only user of cpp-httplib in robot/ besides its tests; nothing it or
// the JSON library throws leaves Run. Connections are kept alive with
// TCP_NODELAY.
//
// Thread-safety: Run may be called from one thread at a time.
#ifndef IOM_ROBOT_HTTP_EXECUTOR_H_
#define IOM_ROBOT_HTTP_EXECUTOR_H_

#include <memory>
#include <string>

#include "robot/executor.h"

namespace iom::robot {

class HttpSkillExecutor final : public SkillExecutor {
 public:
  // `url` is http(s)://host[:port][/path]; kInvalidArgument otherwise.
  static StatusOr<std::unique_ptr<HttpSkillExecutor>> Create(
      const std::string& url, const ExecutorOptions& options);
  ~HttpSkillExecutor() override;

  SkillResult Run(const SkillRequest& request) override;
  std::string Describe() const override { return "http:" + url_; }

 private:
  struct Connection;
  HttpSkillExecutor(std::string url, std::string path,
                    std::unique_ptr<Connection> connection,
                    ExecutorOptions options);
  SkillResult Post(const SkillRequest& request);

  std::string url_;
  std::string path_;
  ExecutorOptions options_;
  std::unique_ptr<Connection> connection_;
};

// Reads a skill endpoint's answer body (exposed for tests).
SkillResult ParseSkillAnswer(int http_status, const std::string& body);

}  // namespace iom::robot

#endif  // IOM_ROBOT_HTTP_EXECUTOR_H_
