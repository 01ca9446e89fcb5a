// ChildProcess: a program of ours started for a test or a benchmark (iomd,
// the mock VLM), its output appended to a log file, with the port it
// announces parsed from that log ("... port N" / "listening on N").
// RunProcess: a program run to completion with its output captured
// (iom-robot, iomctl).
//
// Both start the child with posix_spawn (no code runs between fork and exec
// in a multi-threaded test), stdin from /dev/null, and the test's
// environment plus the given variables; ClearIomEnvironment() /
// RunOptions::clear_iom_env drop the test's own IOM_* variables first, so a
// developer's IOM_TOKENS cannot leak into a daemon under test.
//
// Thread-safety: a ChildProcess has one controlling thread; RunProcess is
// reentrant.
#ifndef IOM_TESTS_SUPPORT_CHILD_PROCESS_H_
#define IOM_TESTS_SUPPORT_CHILD_PROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace iom::testing {

class ChildProcess {
 public:
  // `port_pattern` is a regex whose first group is the port.
  ChildProcess(std::vector<std::string> argv,
               std::map<std::string, std::string> env, std::string log_path,
               std::string port_pattern);
  ~ChildProcess();  // SIGKILL if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Before Start(): how long to wait for the port line (default 30 s), and
  // whether the child inherits the test's IOM_* variables (default yes).
  void SetStartTimeout(std::chrono::milliseconds timeout) {
    start_timeout_ = timeout;
  }
  void ClearIomEnvironment() { clear_iom_env_ = true; }

  // Starts and waits for the port line. False if the child exited first
  // (running() is then false) or the timeout passed (it is killed).
  bool Start();
  int Stop();   // SIGTERM and wait (30 s, then SIGKILL); exit status, -1 if killed
  void Kill();  // SIGKILL and reap
  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  int port() const { return port_; }
  const std::string& log_path() const { return log_path_; }
  std::string Log() const;

 private:
  std::vector<std::string> argv_;
  std::map<std::string, std::string> env_;
  std::string log_path_;
  std::string port_pattern_;
  std::chrono::milliseconds start_timeout_{30000};
  bool clear_iom_env_ = false;
  pid_t pid_ = -1;
  int port_ = 0;
};

struct RunOptions {
  std::map<std::string, std::string> env;  // added to the environment
  bool clear_iom_env = false;              // drop the test's IOM_* first
  std::chrono::milliseconds timeout{60000};  // then SIGKILL
};

struct ProcessOutput {
  int exit_code = -1;  // -1: did not start, was killed or timed out
  std::string out;
  std::string err;
};

// Runs argv[0] (a path, no shell) with argv and waits for it.
ProcessOutput RunProcess(const std::vector<std::string>& argv,
                         const RunOptions& options = {});

// The whole file, or "" if it cannot be read.
std::string ReadWholeFile(const std::string& path);

}  // namespace iom::testing

#endif  // IOM_TESTS_SUPPORT_CHILD_PROCESS_H_
