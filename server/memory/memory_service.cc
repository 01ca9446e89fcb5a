#include "server/memory/memory_service.h"

#include <spdlog/spdlog.h>

#include "server/memory/encounter_flow.h"
#include "server/memory/recall_flow.h"
#include "server/vlm/client.h"

namespace iom::memory {

StatusOr<RecallVerifier> ParseRecallVerifier(std::string_view name) {
  if (name == "none") return RecallVerifier::kNone;
  if (name == "vlm") return RecallVerifier::kVlm;
  return InvalidArgument("recall_verifier: expected none or vlm");
}

std::string_view RecallVerifierName(RecallVerifier verifier) {
  return verifier == RecallVerifier::kVlm ? "vlm" : "none";
}

MemoryService::MemoryService(store::Store* store, recog::Recognizer* recognizer,
                             TaskCatalog* catalog, const Clock* clock,
                             MemoryConfig config, vlm::VlmClient* vlm)
    : store_(store),
      recognizer_(recognizer),
      catalog_(catalog),
      clock_(clock),
      config_(config),
      vlm_(vlm),
      key_views_(recognizer) {
  if (vlm_) vlm_distiller_ = std::make_unique<distill::VlmDistiller>(vlm_);
}

FlowDeps MemoryService::deps() {
  return FlowDeps{.store = store_,
                  .recognizer = recognizer_,
                  .catalog = catalog_,
                  .clock = clock_,
                  .config = &config_,
                  .stats = &stats_,
                  .key_views = &key_views_,
                  .vlm = vlm_,
                  .vlm_distiller = vlm_distiller_.get(),
                  .job_notifier = &job_notifier_,
                  .key_view_notifier = &key_view_notifier_};
}

StatusOr<std::shared_ptr<const Task>> FlowDeps::FindTask(
    const std::string& name) const {
  std::shared_ptr<const Task> task = catalog->Find(name);
  if (!task) return Unprocessable("task: unknown task '" + name + "'");
  return task;
}

MemoryService::~MemoryService() = default;

Status MemoryService::Load() {
  size_t tasks = 0, views = 0, stale = 0;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(std::vector<store::TaskRecord> records,
                         txn.ListTasks());
    for (const store::TaskRecord& r : records) {
      StatusOr<Task> task = Task::FromJsonText(r.json);
      if (!task.ok()) {
        spdlog::error("memory: stored task={} invalid=\"{}\"", r.name,
                      task.status().ToString());
        continue;
      }
      catalog_->Put(std::move(task).value(), TaskCatalog::Origin::kRegistered);
      ++tasks;
    }
    return txn.ForEachKeyView(
        [&](int64_t instance, int64_t view, std::string_view blob) -> Status {
          // Unchanged since the saved index: nothing to decode (issue 18).
          if (recognizer_->HoldsStoredView(instance, view,
                                           recog::KeyViewBlobCrc(blob))) {
            ++views;
            return Status::Ok();
          }
          StatusOr<recog::KeyView> key = recog::DecodeKeyView(blob);
          Status added = key.ok() ? recognizer_->AddView(instance, view, *key)
                                  : key.status();
          // A key from another key format stays in the store (its JPEG can be
          // re-keyed) but cannot be searched.
          added.ok() ? ++views : ++stale;
          return Status::Ok();
        });
  }));
  spdlog::info(
      "memory: loaded registered_tasks={} key_views={} stale_keys={} "
      "instances={}",
      tasks, views, stale, recognizer_->instance_count());
  return Status::Ok();
}

StatusOr<std::shared_ptr<const Task>> MemoryService::FindTask(
    const std::string& name) const {
  FlowDeps d;
  d.catalog = catalog_;
  return d.FindTask(name);
}

StatusOr<RecallReply> MemoryService::Recall(const RecallRequest& request) {
  return RecallFlow(deps()).Run(request);
}

StatusOr<MemoryService::EncounterReply> MemoryService::PostEncounter(
    const EncounterRequest& request) {
  return EncounterFlow(deps(), request).Run();
}

StatusOr<EncounterView> MemoryService::GetEncounter(int64_t id) {
  EncounterView view;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(view.record, txn.GetEncounter(id));
    IOM_ASSIGN_OR_RETURN(view.distill_job,
                         txn.FindJobForEncounter(id, "distill"));
    IOM_ASSIGN_OR_RETURN(view.key_view_job,
                         txn.FindJobForEncounter(id, kKeyViewsJob));
    return Status::Ok();
  }));
  return view;
}

TaskList MemoryService::ListTasks() const { return catalog_->List(); }

StatusOr<std::shared_ptr<const Task>> MemoryService::GetTask(
    const std::string& name) const {
  std::shared_ptr<const Task> task = catalog_->Find(name);
  if (!task) return NotFound("no task '" + name + "'");
  return task;
}

StatusOr<std::shared_ptr<const Task>> MemoryService::PutTask(
    const std::string& name, Task task) {
  if (task.name() != name) {
    return Unprocessable("name: body names '" + task.name() +
                         "' but the path names '" + name + "'");
  }
  // The task's definition is stored as proto's canonical JSON text, the
  // opaque document Load() parses back (Task::FromJsonText).
  const std::string canonical = task.ToJson().dump();
  IOM_RETURN_IF_ERROR(store_->Write(
      [&](store::WriteTxn& txn) { return txn.UpsertTask(name, canonical); }));
  catalog_->Put(std::move(task), TaskCatalog::Origin::kRegistered);
  spdlog::info("memory: task={} registered", name);
  return GetTask(name);
}

}  // namespace iom::memory
