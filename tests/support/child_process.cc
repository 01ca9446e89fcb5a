#include "tests/support/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

extern char** environ;

namespace iom::testing {
namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kPoll = std::chrono::milliseconds(10);

// The test's environment (less IOM_* if asked) with `extra` set on top.
std::vector<std::string> Environment(
    const std::map<std::string, std::string>& extra, bool clear_iom) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    const std::string name = entry.substr(0, entry.find('='));
    if (clear_iom && name.rfind("IOM_", 0) == 0) continue;
    if (extra.count(name)) continue;
    env.push_back(entry);
  }
  for (const auto& [name, value] : extra) env.push_back(name + "=" + value);
  return env;
}

std::vector<char*> Pointers(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (std::string& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

// Starts argv with stdin from /dev/null and stdout/stderr opened with
// `flags` on the given files; -1 on failure.
pid_t Spawn(std::vector<std::string> argv, std::vector<std::string> env,
            const std::string& out_path, const std::string& err_path,
            int flags) {
  std::vector<char*> argp = Pointers(argv);
  std::vector<char*> envp = Pointers(env);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null",
                                   O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path.c_str(),
                                   O_WRONLY | O_CREAT | flags, 0644);
  if (err_path == out_path) {
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  } else {
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO,
                                     err_path.c_str(),
                                     O_WRONLY | O_CREAT | flags, 0644);
  }
  pid_t pid = -1;
  const int rc =
      posix_spawn(&pid, argp[0], &actions, nullptr, argp.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// Waits for `pid` up to `timeout`: its exit code, -1 if a signal ended it,
// -2 if it is still running at the deadline.
int WaitUpTo(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (Clock::now() >= deadline) return -2;
    std::this_thread::sleep_for(kPoll);
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int KillAndReap(pid_t pid) {
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return -1;
}

}  // namespace

ChildProcess::ChildProcess(std::vector<std::string> argv,
                           std::map<std::string, std::string> env,
                           std::string log_path, std::string port_pattern)
    : argv_(std::move(argv)),
      env_(std::move(env)),
      log_path_(std::move(log_path)),
      port_pattern_(std::move(port_pattern)) {}

ChildProcess::~ChildProcess() {
  if (running()) Kill();
}

bool ChildProcess::Start() {
  const size_t seen = Log().size();
  pid_ = Spawn(argv_, Environment(env_, clear_iom_env_), log_path_, log_path_,
               O_APPEND);
  if (pid_ < 0) return false;
  // The log is appended across restarts: look only at what is new.
  const std::regex line(port_pattern_);
  const auto deadline = Clock::now() + start_timeout_;
  while (Clock::now() < deadline) {
    const std::string log = Log().substr(seen);
    std::smatch m;
    if (std::regex_search(log, m, line)) {
      port_ = std::stoi(m[1]);
      return true;
    }
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return false;
    }
    std::this_thread::sleep_for(kPoll);
  }
  Kill();
  return false;
}

int ChildProcess::Stop() {
  if (!running()) return -1;
  ::kill(pid_, SIGTERM);
  int code = WaitUpTo(pid_, std::chrono::seconds(30));
  if (code == -2) code = KillAndReap(pid_);
  pid_ = -1;
  return code;
}

void ChildProcess::Kill() {
  if (!running()) return;
  KillAndReap(pid_);
  pid_ = -1;
}

std::string ChildProcess::Log() const { return ReadWholeFile(log_path_); }

ProcessOutput RunProcess(const std::vector<std::string>& argv,
                         const RunOptions& options) {
  static std::atomic<int> counter{0};
  const std::string base =
      (std::filesystem::temp_directory_path() /
       ("iom_run_" + std::to_string(::getpid()) + "_" +
        std::to_string(counter++)))
          .string();
  ProcessOutput result;
  const pid_t pid =
      Spawn(argv, Environment(options.env, options.clear_iom_env),
            base + ".out", base + ".err", O_TRUNC);
  if (pid > 0) {
    result.exit_code = WaitUpTo(pid, options.timeout);
    if (result.exit_code == -2) result.exit_code = KillAndReap(pid);
    result.out = ReadWholeFile(base + ".out");
    result.err = ReadWholeFile(base + ".err");
  }
  std::error_code ec;
  std::filesystem::remove(base + ".out", ec);
  std::filesystem::remove(base + ".err", ec);
  return result;
}

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace iom::testing
