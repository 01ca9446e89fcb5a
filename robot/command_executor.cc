#include "robot/command_executor.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

extern char** environ;

namespace iom::robot {
namespace {

// Polling a running skill: short pauses first (most ops end within
// milliseconds), capped at 20 ms so its end is seen promptly without
// spinning on waitpid.
constexpr std::chrono::milliseconds kMaxWaitPause{20};

using Clock = std::chrono::steady_clock;

void ReplaceAll(std::string& text, const std::string& from,
                const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos;
       at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
}

// The environment of the skill: ours plus the IOM_* variables (replacing
// any inherited ones), built before spawning.
std::vector<std::string> SkillEnvironment(const SkillRequest& request) {
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e) {
    if (std::strncmp(*e, "IOM_OP=", 7) == 0 ||
        std::strncmp(*e, "IOM_TASK=", 9) == 0 ||
        std::strncmp(*e, "IOM_ROBOT_ID=", 13) == 0 ||
        std::strncmp(*e, "IOM_ENCOUNTER=", 14) == 0 ||
        std::strncmp(*e, "IOM_TOKEN=", 10) == 0) {
      continue;  // the daemon's token is none of a skill's business
    }
    env.emplace_back(*e);
  }
  env.push_back("IOM_OP=" + request.op);
  env.push_back("IOM_TASK=" + request.task);
  env.push_back("IOM_ROBOT_ID=" + request.robot_id);
  env.push_back("IOM_ENCOUNTER=" + request.encounter_key);
  return env;
}

std::vector<char*> Pointers(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (std::string& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

SkillResult FromStatus(int status) {
  SkillResult result;
  if (WIFEXITED(status)) {
    const int code = WEXITSTATUS(status);
    result.detail = "exit " + std::to_string(code);
    if (code == 0) result.outcome = Outcome::kSucceeded;
    if (code == 1) result.outcome = Outcome::kFailed;
  } else if (WIFSIGNALED(status)) {
    result.detail = "killed by signal " + std::to_string(WTERMSIG(status));
  }
  return result;
}

}  // namespace

StatusOr<std::vector<std::string>> SplitCommandTemplate(
    const std::string& text) {
  std::vector<std::string> args;
  std::string current;
  bool in_arg = false;
  char quote = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quote == '\'') {
      if (c == '\'')
        quote = 0;
      else
        current += c;
    } else if (c == '\\' && i + 1 < text.size()) {
      current += text[++i];
      in_arg = true;
    } else if (quote == '"') {
      if (c == '"')
        quote = 0;
      else
        current += c;
    } else if (c == '\'' || c == '"') {
      quote = c;
      in_arg = true;
    } else if (c == ' ' || c == '\t' || c == '\n') {
      if (in_arg) args.push_back(std::move(current));
      current.clear();
      in_arg = false;
    } else {
      current += c;
      in_arg = true;
    }
  }
  if (quote) return InvalidArgument("exec: unterminated quote in command");
  if (in_arg) args.push_back(std::move(current));
  if (args.empty()) return InvalidArgument("exec: empty command");
  return args;
}

StatusOr<std::unique_ptr<CommandExecutor>> CommandExecutor::Create(
    const std::string& command_template, const ExecutorOptions& options) {
  IOM_ASSIGN_OR_RETURN(std::vector<std::string> argv,
                       SplitCommandTemplate(command_template));
  if (argv[0].find("{op}") != std::string::npos &&
      argv[0].find('/') == std::string::npos) {
    // A bare "{op}" would look the op up on PATH: any program could run.
    return InvalidArgument(
        "exec: a command named by {op} needs a directory, e.g. ./skills/{op}");
  }
  return std::unique_ptr<CommandExecutor>(
      new CommandExecutor(command_template, std::move(argv), options));
}

CommandExecutor::CommandExecutor(std::string command_template,
                                 std::vector<std::string> argv,
                                 ExecutorOptions options)
    : template_(std::move(command_template)),
      argv_template_(std::move(argv)),
      options_(options) {
  for (const std::string& arg : argv_template_) {
    if (arg.find("{op}") != std::string::npos) has_op_placeholder_ = true;
  }
}

std::vector<std::string> CommandExecutor::BuildArgv(
    const SkillRequest& request) const {
  std::vector<std::string> argv = argv_template_;
  for (std::string& arg : argv) {
    ReplaceAll(arg, "{op}", request.op);
    ReplaceAll(arg, "{task}", request.task);
    ReplaceAll(arg, "{robot_id}", request.robot_id);
    ReplaceAll(arg, "{encounter}", request.encounter_key);
  }
  if (!has_op_placeholder_) argv.push_back(request.op);
  return argv;
}

SkillResult CommandExecutor::Run(const SkillRequest& request) {
  if (!IsSafeSkillToken(request.op) || !IsSafeSkillToken(request.task)) {
    SkillResult refused;
    refused.ran = false;
    refused.detail = "refusing unsafe op or task name";
    return refused;
  }
  std::vector<std::string> argv = BuildArgv(request);
  std::vector<std::string> env = SkillEnvironment(request);
  std::vector<char*> argv_ptrs = Pointers(argv);
  std::vector<char*> env_ptrs = Pointers(env);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, 2, 1);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Its own process group, so a timeout also stops what the skill started.
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0].c_str(), &actions, &attr,
                              argv_ptrs.data(), env_ptrs.data());
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    SkillResult failed;
    failed.ran = false;
    failed.detail = "cannot start " + argv[0] + ": " + std::strerror(rc);
    return failed;
  }
  return Wait(pid, options_.TimeoutFor(request.op));
}

SkillResult CommandExecutor::Wait(int pid,
                                  std::chrono::milliseconds timeout) const {
  const auto deadline = Clock::now() + timeout;
  auto pause = std::chrono::milliseconds(1);
  int status = 0;
  while (true) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) return FromStatus(status);
    if (done < 0 && errno != EINTR) {
      SkillResult lost;
      lost.detail = std::string("waitpid: ") + std::strerror(errno);
      return lost;
    }
    if (Clock::now() >= deadline) break;
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, kMaxWaitPause);
  }
  spdlog::warn("robot: skill pid={} ran past {} ms; stopping it", pid,
               timeout.count());
  ::kill(-pid, SIGTERM);
  const auto grace_end = Clock::now() + options_.kill_grace;
  while (::waitpid(pid, &status, WNOHANG) == 0 && Clock::now() < grace_end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(-pid, SIGKILL);  // the whole group, even if the leader has exited
  ::waitpid(pid, &status, 0);
  SkillResult result;
  result.timed_out = true;
  result.detail = "timed out after " + std::to_string(timeout.count()) + " ms";
  return result;
}

}  // namespace iom::robot
