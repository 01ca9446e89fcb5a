// Inspection and administration of instances: list, show, image, history,
// manual override, delete.
#include <spdlog/spdlog.h>

#include "server/memory/instance_state.h"
#include "server/memory/memory_service.h"

namespace iom::memory {

StatusOr<InstanceList> MemoryService::ListInstances(
    const std::optional<std::string>& task, int limit,
    const std::optional<std::string>& cursor) {
  return SearchInstances(task, std::nullopt, limit, cursor);
}

StatusOr<InstanceList> MemoryService::SearchInstances(
    const std::optional<std::string>& task,
    const std::optional<std::string>& label, int limit,
    const std::optional<std::string>& cursor) {
  store::InstanceQuery query;
  query.task = task;
  query.label_contains = label;
  query.limit = limit;
  if (cursor) {
    char* end = nullptr;
    const long long after = std::strtoll(cursor->c_str(), &end, 10);
    if (cursor->empty() || *end != '\0' || after < 0) {
      return InvalidArgument("cursor: not a cursor this server issued");
    }
    query.after_id = after;
  }
  InstanceList out;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(store::InstancePage page, txn.ListInstances(query));
    for (store::InstanceRecord& inst : page.instances) {
      InstanceSummary row;
      IOM_ASSIGN_OR_RETURN(row.procedures, txn.ListProcedures(inst.id));
      IOM_ASSIGN_OR_RETURN(row.encounters, txn.CountEncounters(inst.id));
      row.instance = std::move(inst);
      out.data.push_back(std::move(row));
    }
    out.next_cursor = page.next_cursor;
    return Status::Ok();
  }));
  return out;
}

StatusOr<InstanceView> MemoryService::GetInstance(int64_t id) {
  InstanceView out;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(out.instance, txn.GetInstance(id));
    IOM_ASSIGN_OR_RETURN(std::vector<store::ProcedureRecord> procs,
                         txn.ListProcedures(id));
    IOM_ASSIGN_OR_RETURN(out.encounters, txn.CountEncounters(id));
    IOM_ASSIGN_OR_RETURN(out.explicit_keys, txn.ListExplicitKeys(id));
    IOM_ASSIGN_OR_RETURN(std::vector<store::KeyViewRecord> views,
                         txn.ListKeyViews(id));
    IOM_ASSIGN_OR_RETURN(std::vector<store::EncounterRecord> recent,
                         txn.ListEncounters(id, 10));
    for (store::ProcedureRecord& p : procs) {
      ProcedureView view;
      if (std::shared_ptr<const Task> task = catalog_->Find(p.task)) {
        view.recalled = ProcedureToRecall(*task, p);
      }
      view.record = std::move(p);
      out.procedures.push_back(std::move(view));
    }
    for (const auto& e : recent) out.recent_encounters.push_back(e.id);
    out.key_views = static_cast<int64_t>(views.size());
    return Status::Ok();
  }));
  return out;
}

StatusOr<std::string> MemoryService::GetInstanceImage(int64_t id) {
  std::string jpeg;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.GetInstance(id).status());
    IOM_ASSIGN_OR_RETURN(jpeg, txn.GetFirstKeyViewJpeg(id));
    return Status::Ok();
  }));
  return jpeg;
}

StatusOr<HistoryPage> MemoryService::GetHistory(
    int64_t id, const std::optional<std::string>& task) {
  HistoryPage out;
  out.instance_id = id;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.GetInstance(id).status());
    IOM_ASSIGN_OR_RETURN(out.data, txn.GetHistory(id, task));
    return Status::Ok();
  }));
  return out;
}

StatusOr<store::ProcedureRecord> MemoryService::OverrideProcedure(
    int64_t id, const std::string& task_name, const Procedure& procedure) {
  IOM_ASSIGN_OR_RETURN(std::shared_ptr<const Task> task, FindTask(task_name));
  IOM_RETURN_IF_ERROR(task->ValidateProcedure(procedure, "procedure"));
  const bool completes_somewhere =
      std::any_of(task->hidden_states().begin(), task->hidden_states().end(),
                  [&](const WorldState& s) {
                    return task->Execute(s, procedure).reached_goal;
                  });
  if (!completes_somewhere) {
    return Unprocessable("procedure: completes the task from no hidden state");
  }
  store::ProcedureRecord record;
  IOM_RETURN_IF_ERROR(store_->Write([&](store::WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.GetInstance(id).status());
    store::ProcedureChange change;
    change.task = task_name;
    change.procedure = procedure;
    change.source = store::ProcedureSource::kManual;
    change.reason = "manual override";
    IOM_ASSIGN_OR_RETURN(record, txn.SetProcedure(id, change));
    // An operator's decision settles an ambiguity.
    IOM_RETURN_IF_ERROR(
        txn.UpdateProcedureFlags(id, task_name, {0, false, ""}));
    record.contradictions = 0;
    record.ambiguous = false;
    record.state.clear();
    return Status::Ok();
  }));
  spdlog::info("memory: instance={} task={} manual_override version={}", id,
               task_name, record.version);
  return record;
}

Status MemoryService::DeleteInstance(int64_t id) {
  IOM_RETURN_IF_ERROR(store_->Write(
      [&](store::WriteTxn& txn) { return txn.DeleteInstance(id); }));
  recognizer_->RemoveInstance(id);
  spdlog::info("memory: instance={} deleted", id);
  return Status::Ok();
}

}  // namespace iom::memory
