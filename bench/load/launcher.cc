#include "bench/load/launcher.h"

#include <chrono>
#include <filesystem>
#include <fstream>

namespace iom::load {

bool Launched::Start(const std::string& binary, const std::string& data_dir,
                     const std::vector<std::string>& extra_args,
                     std::string* error) {
  log_path_ = data_dir + ".iomd.log";
  std::error_code ec;
  std::filesystem::remove(log_path_, ec);  // one run's log, not appended
  std::vector<std::string> args = {binary,       "--listen", "127.0.0.1:0",
                                   "--data-dir", data_dir,   "--log-level",
                                   "warn"};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  process_ = std::make_unique<iom::testing::ChildProcess>(
      args, std::map<std::string, std::string>{}, log_path_,
      "iomd: listening on port ([0-9]+)");
  process_->SetStartTimeout(std::chrono::seconds(60));
  if (process_->Start()) return true;
  *error = "iomd did not come up within 60 s; its log:\n" + process_->Log();
  return false;
}

int Launched::Stop() { return process_ ? process_->Stop() : -1; }

Launched::~Launched() {
  if (process_ && process_->running()) process_->Stop();
}

Memory ReadMemory(pid_t pid) {
  Memory m;
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  long value = 0;
  std::string unit;
  while (in >> key) {
    if (key == "VmRSS:" && in >> value >> unit) m.rss_kib = value;
    if (key == "VmHWM:" && in >> value >> unit) m.hwm_kib = value;
  }
  return m;
}

}  // namespace iom::load
