// Starts iomd for a load run (when no --url is given): a fresh data dir,
// port 0, the extra flags of the run; its output goes to a log file. The
// process itself is tests/support's ChildProcess, the tests' launcher.
#ifndef IOM_BENCH_LOAD_LAUNCHER_H_
#define IOM_BENCH_LOAD_LAUNCHER_H_

#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

#include "tests/support/child_process.h"

namespace iom::load {

class Launched {
 public:
  // Returns false (with *error) when iomd did not come up within 60 s.
  bool Start(const std::string& binary, const std::string& data_dir,
             const std::vector<std::string>& extra_args, std::string* error);
  // SIGTERM and wait; the exit status (-1 if it had to be killed).
  int Stop();
  ~Launched();

  pid_t pid() const { return process_ ? process_->pid() : -1; }
  int port() const { return process_ ? process_->port() : 0; }
  const std::string& log_path() const { return log_path_; }

 private:
  std::unique_ptr<iom::testing::ChildProcess> process_;
  std::string log_path_;
};

// VmRSS and VmHWM of a process in KiB, from /proc/<pid>/status (0 when
// unreadable).
struct Memory {
  long rss_kib = 0;
  long hwm_kib = 0;
};
Memory ReadMemory(pid_t pid);

// CPU seconds (user + system, all threads) a process has used, from
// /proc/<pid>/stat; -1 when unreadable. What a run costs whatever else the
// machine was doing: a shared machine's wall-clock rates are a floor.
double ReadCpuSeconds(pid_t pid);

}  // namespace iom::load

#endif  // IOM_BENCH_LOAD_LAUNCHER_H_
