// Test support: runs build/bin/iomd (or any binary) as a real child process,
// over tests/support's ChildProcess and RunProcess.
//
// IomdProcess starts `iomd --listen 127.0.0.1:0 --data-dir <fresh temp dir>`
// with the IOM_* variables of the test's own environment removed (so a
// developer's IOM_TOKENS cannot leak in) and the given ones added, sends its
// output to a log file (a pipe nobody drains would block its logger), and
// reads the bound port from the line "iomd: listening on port N". The
// destructor sends SIGTERM, waits, SIGKILLs after 10 s, and removes the
// temporary directory.
//
// Thread-safety: an IomdProcess is used from one thread; RunProcess is
// reentrant.
#ifndef IOM_CLIENT_TEST_IOMD_PROCESS_H_
#define IOM_CLIENT_TEST_IOMD_PROCESS_H_

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tests/support/child_process.h"

namespace iom::client::testing {

using EnvVars = std::vector<std::pair<std::string, std::string>>;

// The token set the auth tests use (server/http/auth.h, IOM_TOKENS format).
inline constexpr char kTestTokens[] =
    "robot:write:plain-token-1,ops:admin:plain-token-2,"
    "viewer:read:plain-token-3";

class IomdProcess {
 public:
  // nullptr (and *error says why, with the daemon's log) when iomd did not
  // come up within 30 s.
  static std::unique_ptr<IomdProcess> Start(const EnvVars& env,
                                            std::string* error);
  ~IomdProcess();
  IomdProcess(const IomdProcess&) = delete;
  IomdProcess& operator=(const IomdProcess&) = delete;

  int port() const { return port_; }
  std::string url() const;  // "http://127.0.0.1:<port>"
  const std::string& data_dir() const { return data_dir_; }
  std::string log() const;  // what iomd printed so far

 private:
  IomdProcess() = default;
  std::unique_ptr<iom::testing::ChildProcess> process_;
  int port_ = 0;
  std::string root_;  // temp dir: data/ and iomd.log
  std::string data_dir_;
};

struct ProcessResult {
  int exit_code = -1;  // -1: did not start or was killed by a signal
  std::string out;
  std::string err;
};

// Runs argv[0] with argv, the test's environment minus IOM_* plus `env`,
// and waits for it (killed after 60 s).
ProcessResult RunProcess(const std::vector<std::string>& argv,
                         const EnvVars& env);

std::string BinDir();  // build/bin
std::string MakeTempDir();
std::string ReadFile(const std::string& path);
bool WriteFile(const std::string& path, const std::string& bytes);

}  // namespace iom::client::testing

#endif  // IOM_CLIENT_TEST_IOMD_PROCESS_H_
