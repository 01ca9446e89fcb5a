// Inspection and administration of instances: list, show, image, history,
// manual override, delete.
#include <spdlog/spdlog.h>

#include "server/memory/instance_state.h"
#include "server/memory/memory_service.h"
#include "server/memory/views.h"

namespace iom::memory {

using json = nlohmann::json;

StatusOr<json> MemoryService::ListInstances(
    const std::optional<std::string>& task, int limit,
    const std::optional<std::string>& cursor) {
  return SearchInstances(task, std::nullopt, limit, cursor);
}

StatusOr<json> MemoryService::SearchInstances(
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
  json data = json::array();
  std::optional<int64_t> next;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(store::InstancePage page, txn.ListInstances(query));
    for (const store::InstanceRecord& inst : page.instances) {
      IOM_ASSIGN_OR_RETURN(std::vector<store::ProcedureRecord> procs,
                           txn.ListProcedures(inst.id));
      IOM_ASSIGN_OR_RETURN(int64_t encounters, txn.CountEncounters(inst.id));
      json procedures = json::object();
      json sources = json::object();
      bool ambiguous = false;
      for (const auto& p : procs) {
        procedures[p.task] = p.procedure;
        sources[p.task] = store::ToString(p.source);
        ambiguous = ambiguous || p.ambiguous;
      }
      data.push_back({{"instance_id", inst.id},
                      {"label", inst.label ? json(*inst.label) : json(nullptr)},
                      {"created_at", IsoTime(inst.created_at)},
                      {"updated_at", IsoTime(inst.updated_at)},
                      {"procedures", procedures},
                      {"sources", sources},
                      {"encounters", encounters},
                      {"ambiguous", ambiguous}});
    }
    next = page.next_cursor;
    return Status::Ok();
  }));
  return json{
      {"data", data},
      {"next_cursor", next ? json(std::to_string(*next)) : json(nullptr)}};
}

StatusOr<json> MemoryService::GetInstance(int64_t id) {
  json out;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(store::InstanceRecord inst, txn.GetInstance(id));
    IOM_ASSIGN_OR_RETURN(std::vector<store::ProcedureRecord> procs,
                         txn.ListProcedures(id));
    IOM_ASSIGN_OR_RETURN(int64_t encounters, txn.CountEncounters(id));
    IOM_ASSIGN_OR_RETURN(std::vector<store::ExplicitKeyRecord> keys,
                         txn.ListExplicitKeys(id));
    IOM_ASSIGN_OR_RETURN(std::vector<store::KeyViewRecord> views,
                         txn.ListKeyViews(id));
    IOM_ASSIGN_OR_RETURN(std::vector<store::EncounterRecord> recent,
                         txn.ListEncounters(id, 10));
    json procedures = json::object();
    bool ambiguous = false;
    for (const store::ProcedureRecord& p : procs) {
      json view = ProcedureJson(p);
      if (std::shared_ptr<const Task> task = catalog_->Find(p.task)) {
        view["recalled"] = ProcedureToRecall(*task, p);
      }
      procedures[p.task] = view;
      ambiguous = ambiguous || p.ambiguous;
    }
    json explicit_keys = json::array();
    for (const auto& k : keys) {
      explicit_keys.push_back({{"kind", k.kind}, {"value", k.value}});
    }
    json recent_ids = json::array();
    for (const auto& e : recent) recent_ids.push_back(e.id);
    out = {{"instance_id", inst.id},
           {"label", inst.label ? json(*inst.label) : json(nullptr)},
           {"created_at", IsoTime(inst.created_at)},
           {"updated_at", IsoTime(inst.updated_at)},
           {"procedures", procedures},
           {"encounters", encounters},
           {"recent_encounters", recent_ids},
           {"key_views", views.size()},
           {"explicit_keys", explicit_keys},
           {"ambiguous", ambiguous}};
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

StatusOr<json> MemoryService::GetHistory(
    int64_t id, const std::optional<std::string>& task) {
  json data = json::array();
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.GetInstance(id).status());
    IOM_ASSIGN_OR_RETURN(std::vector<store::HistoryRecord> rows,
                         txn.GetHistory(id, task));
    for (const auto& row : rows) data.push_back(HistoryJson(row));
    return Status::Ok();
  }));
  return json{{"instance_id", id}, {"data", data}};
}

StatusOr<json> MemoryService::OverrideProcedure(int64_t id,
                                                const std::string& task_name,
                                                const Procedure& procedure) {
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
  return ProcedureJson(record);
}

Status MemoryService::DeleteInstance(int64_t id) {
  IOM_RETURN_IF_ERROR(store_->Write(
      [&](store::WriteTxn& txn) { return txn.DeleteInstance(id); }));
  recognizer_->RemoveInstance(id);
  spdlog::info("memory: instance={} deleted", id);
  return Status::Ok();
}

}  // namespace iom::memory
