#include "server/memory/task_catalog.h"

#include <mutex>

namespace iom::memory {

void TaskCatalog::Put(Task task, Origin origin) {
  auto shared = std::make_shared<const Task>(std::move(task));
  std::unique_lock lock(mu_);
  tasks_[shared->name()] = Entry{shared, origin};
}

std::shared_ptr<const Task> TaskCatalog::Find(const std::string& name) const {
  std::shared_lock lock(mu_);
  auto it = tasks_.find(name);
  return it == tasks_.end() ? nullptr : it->second.task;
}

std::vector<TaskCatalog::Entry> TaskCatalog::List() const {
  std::shared_lock lock(mu_);
  std::vector<Entry> out;
  for (const auto& [name, entry] : tasks_) out.push_back(entry);
  return out;
}

size_t TaskCatalog::size() const {
  std::shared_lock lock(mu_);
  return tasks_.size();
}

std::string_view OriginName(TaskCatalog::Origin origin) {
  switch (origin) {
    case TaskCatalog::Origin::kBuiltin:
      return "builtin";
    case TaskCatalog::Origin::kDirectory:
      return "directory";
    case TaskCatalog::Origin::kRegistered:
      return "registered";
  }
  return "builtin";
}

}  // namespace iom::memory
