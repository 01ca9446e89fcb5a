#include "bench/load/launcher.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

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

double ReadCpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (pid <= 0 || !std::getline(in, line)) return -1;
  // The command name (field 2) may hold spaces: count from its ')'.
  const size_t close = line.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream fields(line.substr(close + 2));
  std::string field;
  double ticks = 0;
  // Fields 3..: state, ppid, ..., utime is field 14 and stime field 15.
  for (int i = 3; i <= 15 && fields >> field; ++i) {
    if (i >= 14) ticks += std::stod(field);
  }
  return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

}  // namespace iom::load
