#include "robot/task_source.h"

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include "proto/catalog_lookup.h"
#include "robot/durable_file.h"
#include "robot/executor.h"

namespace iom::robot {
namespace {

StatusOr<Task> FromCache(const std::string& path) {
  IOM_ASSIGN_OR_RETURN(std::string text, ReadWholeFile(path));
  return Task::FromJsonText(text);
}

}  // namespace

StatusOr<Task> TaskFromDaemonJson(const std::string& raw_json) {
  nlohmann::ordered_json model =
      nlohmann::ordered_json::parse(raw_json, nullptr, false);
  if (!model.is_object()) {
    return InvalidArgument("task: the daemon's answer is not a JSON object");
  }
  model.erase("hidden_states");
  return Task::FromJson(model);
}

StatusOr<LoadedTask> LoadTask(client::Client* client, const std::string& name,
                              const std::string& cache_dir) {
  if (!IsSafeSkillToken(name)) {
    return InvalidArgument("task: '" + name + "' is not a task name");
  }
  const std::string cache_path =
      cache_dir.empty() ? "" : cache_dir + "/" + name + ".json";
  if (client) {
    client::Result<client::TaskDocument> doc = client->GetTask(name);
    if (doc.ok()) {
      StatusOr<Task> task = TaskFromDaemonJson(doc->raw_json);
      if (!task.ok()) return task.status().WithContext("task " + name);
      if (!cache_path.empty()) {
        Status cached = EnsureDirectory(cache_dir);
        if (cached.ok()) {
          cached = WriteFileDurably(cache_path, task->ToJson().dump(2) + "\n");
        }
        if (!cached.ok())
          spdlog::warn("robot: task cache: {}", cached.message());
      }
      return LoadedTask{std::move(task).value(), "daemon"};
    }
    const int status = doc.error().http_status;
    if (status == 404 || status == 422) {
      return NotFound("task " + name + ": the daemon does not know it (" +
                      doc.error().ToString() + ")");
    }
    spdlog::warn("robot: task {}: daemon unavailable ({}); using a local copy",
                 name, doc.error().ToString());
  }
  if (!cache_path.empty()) {
    StatusOr<Task> cached = FromCache(cache_path);
    if (cached.ok()) return LoadedTask{std::move(cached).value(), "cache"};
    if (cached.status().code() != StatusCode::kNotFound) {
      spdlog::warn("robot: task cache {}: {}", cache_path,
                   cached.status().message());
    }
  }
  StatusOr<Task> builtin = BuiltinTask(name);
  if (!builtin.ok()) {
    return NotFound(
        "task " + name +
        ": not built in, not cached, and the daemon is unreachable");
  }
  return LoadedTask{std::move(builtin).value(), "builtin"};
}

}  // namespace iom::robot
