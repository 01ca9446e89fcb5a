#include "client/test/iomd_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace iom::client::testing {
namespace {

using Clock = std::chrono::steady_clock;

std::vector<std::string> Environment(const EnvVars& extra) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, "IOM_", 4) != 0) env.emplace_back(*e);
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

// Starts argv with stdout and stderr sent to files; -1 on failure.
pid_t Spawn(std::vector<std::string> argv, const EnvVars& env,
            const std::string& out_path, const std::string& err_path) {
  std::vector<std::string> envs = Environment(env);
  std::vector<char*> argp = Pointers(argv);
  std::vector<char*> envp = Pointers(envs);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null",
                                   O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_path.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0600);
  pid_t pid = -1;
  const int rc =
      posix_spawn(&pid, argp[0], &actions, nullptr, argp.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// Waits for `pid` up to `timeout`, then kills it; its exit code or -1.
int WaitFor(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (Clock::now() >= deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int ParsePort(const std::string& log) {
  static constexpr char kLine[] = "iomd: listening on port ";
  const size_t at = log.find(kLine);
  if (at == std::string::npos) return 0;
  const size_t from = at + sizeof(kLine) - 1;
  const size_t nl = log.find('\n', from);
  if (nl == std::string::npos) return 0;
  return std::atoi(log.substr(from, nl - from).c_str());
}

}  // namespace

std::string BinDir() { return IOM_BIN_DIR; }

std::string MakeTempDir() {
  std::string path =
      (std::filesystem::temp_directory_path() / "iom-client-XXXXXX").string();
  if (mkdtemp(path.data()) == nullptr) return "";
  return path;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

bool WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
  return static_cast<bool>(out);
}

std::unique_ptr<IomdProcess> IomdProcess::Start(const EnvVars& env,
                                                std::string* error) {
  std::unique_ptr<IomdProcess> p(new IomdProcess());
  p->root_ = MakeTempDir();
  p->data_dir_ = p->root_ + "/data";
  const std::string log = p->root_ + "/iomd.log";
  p->pid_ = Spawn({BinDir() + "/iomd", "--listen", "127.0.0.1:0", "--data-dir",
                   p->data_dir_},
                  env, log, log);
  if (p->pid_ < 0) {
    *error = "cannot start " + BinDir() + "/iomd";
    return nullptr;
  }
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < deadline) {
    p->port_ = ParsePort(ReadFile(log));
    if (p->port_ > 0) return p;
    int status = 0;
    if (waitpid(p->pid_, &status, WNOHANG) == p->pid_) {
      p->pid_ = -1;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  *error = "iomd did not start; its log:\n" + ReadFile(log);
  return nullptr;
}

IomdProcess::~IomdProcess() {
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    WaitFor(pid_, std::chrono::seconds(10));
  }
  std::error_code ec;
  if (!root_.empty()) std::filesystem::remove_all(root_, ec);
}

std::string IomdProcess::url() const {
  return "http://127.0.0.1:" + std::to_string(port_);
}

std::string IomdProcess::log() const { return ReadFile(root_ + "/iomd.log"); }

ProcessResult RunProcess(const std::vector<std::string>& argv,
                         const EnvVars& env) {
  ProcessResult result;
  const std::string dir = MakeTempDir();
  const pid_t pid = Spawn(argv, env, dir + "/out", dir + "/err");
  if (pid > 0) {
    result.exit_code = WaitFor(pid, std::chrono::seconds(60));
    result.out = ReadFile(dir + "/out");
    result.err = ReadFile(dir + "/err");
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return result;
}

}  // namespace iom::client::testing
