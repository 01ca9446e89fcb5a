// Where the robot gets a task model: the daemon (GET /v1/tasks/{name}) when
// it answers, else the copy cached on disk from an earlier answer, else the
// built-in catalog. The daemon's copy wins because tasks can be registered
// or changed there; the cache keeps a robot working through an outage.
//
// Thread-safety: reentrant; concurrent loads of one task both write a
// complete cache file.
#ifndef IOM_ROBOT_TASK_SOURCE_H_
#define IOM_ROBOT_TASK_SOURCE_H_

#include <iom/client.h>

#include <string>

#include "proto/status.h"
#include "proto/task.h"

namespace iom::robot {

struct LoadedTask {
  Task task;
  std::string origin;  // "daemon" | "cache" | "builtin"
};

// `client` may be null (offline), `cache_dir` empty (no cache). A task the
// daemon answers 404 or 422 for is kNotFound, without falling back: the
// daemon would refuse its encounters. A name that is not a safe file name
// is kInvalidArgument.
StatusOr<LoadedTask> LoadTask(client::Client* client, const std::string& name,
                              const std::string& cache_dir);

// The task model in a GET /v1/tasks/{name} body ("hidden_states", computed
// by the daemon, is dropped).
StatusOr<Task> TaskFromDaemonJson(const std::string& raw_json);

}  // namespace iom::robot

#endif  // IOM_ROBOT_TASK_SOURCE_H_
