// CommandExecutor: runs each op as an external command, e.g. the template
// `./skills/{op}.sh --task {task}`. The template is the operator's and is
// split into arguments once (whitespace separates; '...' and "..." group;
// a backslash escapes the next character outside single quotes). The
// placeholders {op}, {task}, {robot_id} and {encounter} are then replaced
// inside single arguments; no shell ever sees the text, and op and task
// names must pass IsSafeSkillToken. Without an {op} placeholder the op name
// is appended as the last argument. The command also gets IOM_OP, IOM_TASK,
// IOM_ROBOT_ID and IOM_ENCOUNTER in its environment, stdin from /dev/null,
// and stdout redirected to stderr (iom-robot's stdout is its JSON report).
//
// Exit status: 0 succeeded, 1 failed, anything else (or a signal) unknown.
// Past its timeout (options.TimeoutFor(op)) the command's process group gets
// SIGTERM, then SIGKILL after kill_grace, and the outcome is unknown
// (timed_out).
//
// Thread-safety: Run may be called from one thread at a time.
#ifndef IOM_ROBOT_COMMAND_EXECUTOR_H_
#define IOM_ROBOT_COMMAND_EXECUTOR_H_

#include <string>
#include <vector>

#include "robot/executor.h"

namespace iom::robot {

// Splits a command template into arguments (see above); kInvalidArgument
// for an unterminated quote or an empty command.
StatusOr<std::vector<std::string>> SplitCommandTemplate(
    const std::string& text);

class CommandExecutor final : public SkillExecutor {
 public:
  static StatusOr<std::unique_ptr<CommandExecutor>> Create(
      const std::string& command_template, const ExecutorOptions& options);

  SkillResult Run(const SkillRequest& request) override;
  std::string Describe() const override { return "exec:" + template_; }

 private:
  CommandExecutor(std::string command_template, std::vector<std::string> argv,
                  ExecutorOptions options);
  std::vector<std::string> BuildArgv(const SkillRequest& request) const;
  // Waits for `pid` up to `timeout`; kills its group past it.
  SkillResult Wait(int pid, std::chrono::milliseconds timeout) const;

  std::string template_;
  std::vector<std::string> argv_template_;
  bool has_op_placeholder_ = false;
  ExecutorOptions options_;
};

}  // namespace iom::robot

#endif  // IOM_ROBOT_COMMAND_EXECUTOR_H_
