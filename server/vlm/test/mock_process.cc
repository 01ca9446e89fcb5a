#include "server/vlm/test/mock_process.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

extern char** environ;

namespace iom::vlm::testing {
namespace {

constexpr int kStartTimeoutMs = 10000;

// Reads the child's stdout until "listening on N\n"; returns N or -1.
int ReadPort(int fd) {
  std::string out;
  const auto end = std::chrono::steady_clock::now() +
                   std::chrono::milliseconds(kStartTimeoutMs);
  while (std::chrono::steady_clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 100) <= 0) continue;
    char buf[256];
    const ssize_t n = read(fd, buf, sizeof(buf));
    if (n <= 0) return -1;
    out.append(buf, static_cast<size_t>(n));
    const size_t at = out.find("listening on ");
    const size_t nl = out.find('\n', at);
    if (at != std::string::npos && nl != std::string::npos) {
      return std::stoi(out.substr(at + 13, nl - at - 13));
    }
  }
  return -1;
}

httplib::Client MakeClient(int port) {
  httplib::Client c("127.0.0.1", port);
  c.set_tcp_nodelay(true);
  c.set_read_timeout(10, 0);
  c.set_connection_timeout(5, 0);
  return c;
}

}  // namespace

std::unique_ptr<MockVlmProcess> MockVlmProcess::Start(
    const std::vector<std::string>& args, std::string* error) {
  const std::string binary = std::string(IOM_BIN_DIR) + "/iom-mock-vlm";
  std::vector<std::string> argv_s = {binary, "--listen", "127.0.0.1:0"};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);

  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) {
    *error = "pipe failed";
    return nullptr;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, binary.c_str(), &actions, nullptr,
                             argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[1]);
  if (rc != 0) {
    close(pipe_fds[0]);
    *error = "cannot start " + binary;
    return nullptr;
  }
  const int port = ReadPort(pipe_fds[0]);
  close(pipe_fds[0]);  // the mock prints nothing else to stdout
  std::unique_ptr<MockVlmProcess> process(new MockVlmProcess(pid, port));
  if (port <= 0) {
    *error = binary + " did not report a port";
    return nullptr;  // the destructor stops the child
  }
  return process;
}

MockVlmProcess::~MockVlmProcess() {
  if (pid_ <= 0) return;
  kill(pid_, SIGTERM);
  for (int i = 0; i < 500; ++i) {
    if (waitpid(pid_, nullptr, WNOHANG) == pid_) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid_, SIGKILL);
  waitpid(pid_, nullptr, 0);
}

std::string MockVlmProcess::base_url() const {
  return "http://127.0.0.1:" + std::to_string(port_) + "/v1";
}

int MockVlmProcess::Get(const std::string& path, std::string* body) {
  auto client = MakeClient(port_);
  auto res = client.Get(path.c_str());
  if (!res) return -1;
  *body = res->body;
  return res->status;
}

int MockVlmProcess::Post(const std::string& path, const std::string& body,
                         std::string* response,
                         const std::string& authorization) {
  auto client = MakeClient(port_);
  httplib::Headers headers;
  if (!authorization.empty()) headers.emplace("Authorization", authorization);
  auto res = client.Post(path.c_str(), headers, body, "application/json");
  if (!res) return -1;
  *response = res->body;
  return res->status;
}

int MockVlmProcess::Configure(const nlohmann::json& patch) {
  std::string ignored;
  return Post("/_mock/config", patch.dump(), &ignored);
}

bool MockVlmProcess::Reset() {
  std::string ignored;
  return Post("/_mock/reset", "{}", &ignored) == 200;
}

nlohmann::json MockVlmProcess::Stats() {
  std::string body;
  if (Get("/_mock/stats", &body) != 200) return nlohmann::json::object();
  return nlohmann::json::parse(body, nullptr, false);
}

nlohmann::json MockVlmProcess::LastRequest() {
  std::string body;
  if (Get("/_mock/last_request", &body) != 200) return nullptr;
  return nlohmann::json::parse(body, nullptr, false);
}

int UnusedLoopbackPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  int port = -1;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    port = ntohs(addr.sin_port);
  }
  close(fd);
  return port;
}

}  // namespace iom::vlm::testing
