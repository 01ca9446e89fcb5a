// The commands of the iom-robot binary, separated from argument parsing
// (main.cc) so that the parsing stays readable. Exit codes:
//   0  the encounter was delivered and the goal reached / the spool is empty
//   1  the encounter was delivered but the goal was not reached
//   2  usage or setup error (bad flag, camera, executor, task); nothing ran
//   3  kept in the spool: the daemon did not acknowledge (down, busy, token)
//   4  the daemon rejected an encounter for good (moved to spool/rejected)
//   5  not delivered and not kept: the spool could not be written
#ifndef IOM_ROBOT_CLI_H_
#define IOM_ROBOT_CLI_H_

#include <string>
#include <vector>

namespace iom::robot::cli {

inline constexpr int kOk = 0;
inline constexpr int kGoalNotReached = 1;
inline constexpr int kUsage = 2;
inline constexpr int kSpooled = 3;
inline constexpr int kRejected = 4;
inline constexpr int kLost = 5;

struct ServerArgs {
  std::string server = "http://127.0.0.1:8080";
  std::string token;
  std::string token_file;
  int timeout_ms = 30000;
  int retries = 3;
};

struct RunArgs {
  ServerArgs server;
  std::string task;
  std::string camera;
  std::string executor;
  std::string spool = "./iom-spool";
  std::string task_cache;  // default <spool>/tasks
  std::string robot_id;    // default: the host name
  std::string object_key;
  int op_timeout_ms = 30000;
  std::vector<std::string> op_timeouts;  // "OP=MS", over op_timeout_ms
  int max_frames = 8;
  int max_ops = 12;
  int recall_timeout_ms = 2000;
  int first_frame_side = 640;
  int frame_side = 320;
  int flush_interval_ms = 5000;
  bool dry_run = false;
};

struct FlushArgs {
  ServerArgs server;
  std::string spool = "./iom-spool";
};

int Run(const RunArgs& args);
int Flush(const FlushArgs& args);

}  // namespace iom::robot::cli

#endif  // IOM_ROBOT_CLI_H_
