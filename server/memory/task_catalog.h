// TaskCatalog: the tasks the daemon knows, by name. Built-in tasks come from
// the binary, operator tasks from --tasks-dir, and tasks registered over the
// API (PUT /v1/tasks/{name}) from the store; later sources replace earlier
// ones of the same name.
//
// Thread-safety: all methods may be called concurrently; tasks are handed
// out as shared_ptr<const Task> so a replacement never invalidates a task in
// use by a running request.
#ifndef IOM_SERVER_MEMORY_TASK_CATALOG_H_
#define IOM_SERVER_MEMORY_TASK_CATALOG_H_

#include <map>
#include <memory>
#include <shared_mutex>
#include <string>
#include <vector>

#include "proto/task.h"

namespace iom::memory {

class TaskCatalog {
 public:
  enum class Origin { kBuiltin, kDirectory, kRegistered };

  void Put(Task task, Origin origin);
  std::shared_ptr<const Task> Find(const std::string& name) const;
  struct Entry {
    std::shared_ptr<const Task> task;
    Origin origin;
  };
  std::vector<Entry> List() const;  // by name
  size_t size() const;

 private:
  mutable std::shared_mutex mu_;
  std::map<std::string, Entry> tasks_;  // guarded by mu_
};

std::string_view OriginName(TaskCatalog::Origin origin);

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_TASK_CATALOG_H_
