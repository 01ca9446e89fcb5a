// MockVlmProcess: runs build/bin/iom-mock-vlm as a real child process on a
// free loopback port for integration tests, and drives its /_mock routes.
//
// Ownership: the object owns the child (a tests/support ChildProcess, its
// output in a log file of its own); the destructor stops it (SIGTERM, then
// SIGKILL if it does not exit). Thread-safety: one test thread.
#ifndef IOM_SERVER_VLM_TEST_MOCK_PROCESS_H_
#define IOM_SERVER_VLM_TEST_MOCK_PROCESS_H_

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/child_process.h"
#include "tests/support/loopback.h"

namespace iom::vlm::testing {

class MockVlmProcess {
 public:
  // Starts the mock with `args` added after "--listen 127.0.0.1:0" and waits
  // until it prints its port. nullptr (and *error) on failure.
  static std::unique_ptr<MockVlmProcess> Start(
      const std::vector<std::string>& args, std::string* error);
  ~MockVlmProcess();
  MockVlmProcess(const MockVlmProcess&) = delete;
  MockVlmProcess& operator=(const MockVlmProcess&) = delete;

  int port() const { return process_->port(); }
  // "http://127.0.0.1:PORT/v1"
  std::string base_url() const;

  // POST /_mock/config; returns the HTTP status (200 on success).
  int Configure(const nlohmann::json& patch);
  // POST /_mock/reset.
  bool Reset();
  // GET /_mock/stats (empty object on error).
  nlohmann::json Stats();
  // GET /_mock/last_request (null on error).
  nlohmann::json LastRequest();
  // Any request on the mock: returns status and fills *body.
  int Get(const std::string& path, std::string* body);
  int Post(const std::string& path, const std::string& body,
           std::string* response, const std::string& authorization = "");

 private:
  explicit MockVlmProcess(std::unique_ptr<iom::testing::ChildProcess> process)
      : process_(std::move(process)) {}

  std::unique_ptr<iom::testing::ChildProcess> process_;
};

// A loopback port nothing listens on (bound, then released).
using iom::testing::UnusedLoopbackPort;

}  // namespace iom::vlm::testing

#endif  // IOM_SERVER_VLM_TEST_MOCK_PROCESS_H_
