#include "tests/support/daemon_process.h"

namespace iom::testing {

DaemonProcess::DaemonProcess(DaemonOptions o) {
  const std::string binary =
      o.binary.empty() ? std::string(IOM_BIN_DIR) + "/iomd" : o.binary;
  std::vector<std::string> argv = {binary, "--listen", "127.0.0.1:0",
                                   "--data-dir", o.data_dir};
  argv.insert(argv.end(), o.args.begin(), o.args.end());
  const std::string log =
      o.log_path.empty() ? o.data_dir + ".iomd.log" : o.log_path;
  process_ = std::make_unique<ChildProcess>(argv, o.env, log,
                                            "iomd: listening on port ([0-9]+)");
}

std::string DaemonProcess::url() const {
  return "http://127.0.0.1:" + std::to_string(port());
}

MockVlmProcess::MockVlmProcess(std::string log_path,
                               std::vector<std::string> args) {
  std::vector<std::string> argv = {std::string(IOM_BIN_DIR) + "/iom-mock-vlm",
                                   "--listen", "127.0.0.1:0"};
  argv.insert(argv.end(), args.begin(), args.end());
  process_ =
      std::make_unique<ChildProcess>(argv, std::map<std::string, std::string>{},
                                     log_path, "listening on ([0-9]+)");
}

std::string MockVlmProcess::base_url() const {
  return "http://127.0.0.1:" + std::to_string(port()) + "/v1";
}

}  // namespace iom::testing
