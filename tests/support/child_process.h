// ChildProcess: a program of ours started for a test (iomd, the mock VLM),
// its output appended to a log file, with the port it announces parsed from
// that log ("... port N" / "listening on N").
//
// Thread-safety: one controlling thread.
#ifndef IOM_TESTS_SUPPORT_CHILD_PROCESS_H_
#define IOM_TESTS_SUPPORT_CHILD_PROCESS_H_

#include <sys/types.h>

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

  // Starts and waits (up to 30 s) for the port line.
  bool Start();
  int Stop();   // SIGTERM and wait; the exit status, -1 if killed
  void Kill();  // SIGKILL and reap
  bool running() const { return pid_ > 0; }
  int port() const { return port_; }
  std::string Log() const;

 private:
  std::vector<std::string> argv_;
  std::map<std::string, std::string> env_;
  std::string log_path_;
  std::string port_pattern_;
  pid_t pid_ = -1;
  int port_ = 0;
};

}  // namespace iom::testing

#endif  // IOM_TESTS_SUPPORT_CHILD_PROCESS_H_
