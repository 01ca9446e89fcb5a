// DaemonProcess: a real iomd started as a child process for integration and
// fault tests: a free loopback port (iomd --listen 127.0.0.1:0 prints the
// one it bound), a data dir of the test's, extra flags and environment.
//
// Thread-safety: one controlling thread.
#ifndef IOM_TESTS_SUPPORT_DAEMON_PROCESS_H_
#define IOM_TESTS_SUPPORT_DAEMON_PROCESS_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tests/support/child_process.h"

namespace iom::testing {

struct DaemonOptions {
  std::string binary;    // default: $IOM_BIN_DIR/iomd
  std::string data_dir;  // required
  std::vector<std::string> args;
  std::map<std::string, std::string> env;
  std::string log_path;  // default: <data_dir>.iomd.log
};

class DaemonProcess {
 public:
  explicit DaemonProcess(DaemonOptions options);

  bool Start() { return process_->Start(); }
  int Stop() { return process_->Stop(); }
  void Kill() { process_->Kill(); }
  bool running() const { return process_->running(); }
  int port() const { return process_->port(); }
  std::string url() const;
  std::string Log() const { return process_->Log(); }

 private:
  std::unique_ptr<ChildProcess> process_;
};

// The mock VLM (tests/mock_vlm) on a free port, with its start flags.
class MockVlmProcess {
 public:
  MockVlmProcess(std::string log_path, std::vector<std::string> args = {});
  bool Start() { return process_->Start(); }
  void Kill() { process_->Kill(); }
  int port() const { return process_->port(); }
  // The base URL for iomd's --vlm-base-url.
  std::string base_url() const;

 private:
  std::unique_ptr<ChildProcess> process_;
};

}  // namespace iom::testing

#endif  // IOM_TESTS_SUPPORT_DAEMON_PROCESS_H_
