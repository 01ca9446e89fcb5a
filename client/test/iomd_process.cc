#include "client/test/iomd_process.h"

#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace iom::client::testing {
namespace {

std::map<std::string, std::string> ToMap(const EnvVars& env) {
  return std::map<std::string, std::string>(env.begin(), env.end());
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
  return iom::testing::ReadWholeFile(path);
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
  p->process_ = std::make_unique<iom::testing::ChildProcess>(
      std::vector<std::string>{BinDir() + "/iomd", "--listen", "127.0.0.1:0",
                               "--data-dir", p->data_dir_},
      ToMap(env), p->root_ + "/iomd.log", "iomd: listening on port ([0-9]+)");
  p->process_->ClearIomEnvironment();
  if (!p->process_->Start()) {
    *error = "iomd did not start; its log:\n" + p->log();
    return nullptr;
  }
  p->port_ = p->process_->port();
  return p;
}

IomdProcess::~IomdProcess() {
  if (process_) process_->Stop();  // SIGTERM, SIGKILL after 30 s
  std::error_code ec;
  if (!root_.empty()) std::filesystem::remove_all(root_, ec);
}

std::string IomdProcess::url() const {
  return "http://127.0.0.1:" + std::to_string(port_);
}

std::string IomdProcess::log() const { return ReadFile(root_ + "/iomd.log"); }

ProcessResult RunProcess(const std::vector<std::string>& argv,
                         const EnvVars& env) {
  iom::testing::RunOptions options;
  options.env = ToMap(env);
  options.clear_iom_env = true;
  options.timeout = std::chrono::seconds(60);
  const iom::testing::ProcessOutput run = iom::testing::RunProcess(argv, options);
  return ProcessResult{run.exit_code, run.out, run.err};
}

}  // namespace iom::client::testing
