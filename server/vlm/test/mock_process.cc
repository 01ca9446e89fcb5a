#include "server/vlm/test/mock_process.h"

#include <httplib.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

namespace iom::vlm::testing {
namespace {

constexpr int kStartTimeoutMs = 10000;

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
  static int counter = 0;
  const std::string binary = std::string(IOM_BIN_DIR) + "/iom-mock-vlm";
  std::vector<std::string> argv = {binary, "--listen", "127.0.0.1:0"};
  argv.insert(argv.end(), args.begin(), args.end());
  const std::string log =
      (std::filesystem::temp_directory_path() /
       ("iom_mock_vlm_" + std::to_string(::getpid()) + "_" +
        std::to_string(counter++) + ".log"))
          .string();
  std::filesystem::remove(log);
  auto child = std::make_unique<iom::testing::ChildProcess>(
      argv, std::map<std::string, std::string>{}, log,
      "listening on ([0-9]+)");
  child->SetStartTimeout(std::chrono::milliseconds(kStartTimeoutMs));
  if (!child->Start()) {
    *error = binary + " did not report a port: " + child->Log();
    return nullptr;
  }
  return std::unique_ptr<MockVlmProcess>(new MockVlmProcess(std::move(child)));
}

MockVlmProcess::~MockVlmProcess() {
  const std::string log = process_->log_path();
  process_->Stop();
  std::filesystem::remove(log);
}

std::string MockVlmProcess::base_url() const {
  return "http://127.0.0.1:" + std::to_string(port()) + "/v1";
}

int MockVlmProcess::Get(const std::string& path, std::string* body) {
  auto client = MakeClient(port());
  auto res = client.Get(path.c_str());
  if (!res) return -1;
  *body = res->body;
  return res->status;
}

int MockVlmProcess::Post(const std::string& path, const std::string& body,
                         std::string* response,
                         const std::string& authorization) {
  auto client = MakeClient(port());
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

}  // namespace iom::vlm::testing
