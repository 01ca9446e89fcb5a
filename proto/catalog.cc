#include "proto/catalog.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <utility>

#include "proto/catalog_lookup.h"

namespace iom {

// Defined in the generated builtin_tasks.cc.
const std::vector<std::pair<std::string_view, std::string_view>>&
EmbeddedTaskFiles();

namespace {
void SortByName(std::vector<Task>& tasks) {
  std::sort(tasks.begin(), tasks.end(),
            [](const Task& a, const Task& b) { return a.name() < b.name(); });
}
}  // namespace

StatusOr<std::vector<Task>> BuiltinTasks() {
  std::vector<Task> tasks;
  for (const auto& [file, text] : EmbeddedTaskFiles()) {
    StatusOr<Task> task = Task::FromJsonText(text);
    if (!task.ok()) {
      return Internal("built-in task " + std::string(file) + ": " +
                      task.status().message());
    }
    tasks.push_back(std::move(task).value());
  }
  SortByName(tasks);
  return tasks;
}

StatusOr<std::vector<Task>> LoadTaskDir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::directory_iterator it(dir, ec);
  if (ec) return NotFound("task dir " + dir + ": " + ec.message());
  std::vector<Task> tasks;
  for (const auto& entry : it) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    StatusOr<Task> task = Task::FromJsonText(text.str());
    if (!task.ok()) {
      return task.status().WithContext(entry.path().filename().string());
    }
    tasks.push_back(std::move(task).value());
  }
  SortByName(tasks);
  return tasks;
}

StatusOr<Task> BuiltinTask(std::string_view name) {
  IOM_ASSIGN_OR_RETURN(std::vector<Task> tasks, BuiltinTasks());
  for (Task& task : tasks) {
    if (task.name() == name) return std::move(task);
  }
  return NotFound("no built-in task '" + std::string(name) + "'");
}

}  // namespace iom
