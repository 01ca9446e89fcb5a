// The operator's views of the memory (docs/ui.md): labels, key views and
// their images, the recall log, and an overview of the daemon's state.
#include <spdlog/spdlog.h>

#include <algorithm>

#include "server/memory/memory_service.h"
#include "server/vlm/client.h"

namespace iom::memory {

namespace {

VlmOverview VlmState(const vlm::VlmClient* client) {
  VlmOverview out;
  if (!client) return out;
  const vlm::ClientStats s = client->Stats();
  out.configured = true;
  out.model = client->config().model;
  out.breaker = vlm::BreakerStateName(s.breaker_state);
  out.breaker_opened = s.breaker_opened;
  out.calls = s.calls;
  out.successes = s.successes;
  out.attempts = s.attempts;
  out.retries = s.retries;
  out.in_flight = s.in_flight;
  out.waiting = s.waiting;
  for (size_t i = 0; i < vlm::kFailureKindCount; ++i) {
    out.failures[std::string(vlm::FailureKindName(
        static_cast<vlm::FailureKind>(i)))] = s.failures[i];
  }
  return out;
}

CounterSnapshot Counters(const MemoryStats& s) {
  CounterSnapshot out;
  out.recall_hits = s.recall_hits.load();
  out.recall_misses = s.recall_misses.load();
  out.recall_vlm_fallbacks = s.recall_vlm_fallbacks.load();
  out.encounters = s.encounters.load();
  out.instances_created = s.instances_created.load();
  out.key_views_added = s.key_views_added.load();
  out.distill_done = s.distill_done.load();
  out.distill_pending = s.distill_pending.load();
  out.distill_failed = s.distill_failed.load();
  out.self_corrections = s.self_corrections.load();
  out.ambiguous_marked = s.ambiguous_marked.load();
  return out;
}

}  // namespace

StatusOr<InstanceView> MemoryService::SetLabel(
    int64_t id, const std::optional<std::string>& label) {
  IOM_RETURN_IF_ERROR(store_->Write(
      [&](store::WriteTxn& txn) { return txn.SetInstanceLabel(id, label); }));
  spdlog::info("memory: instance={} label {}", id, label ? "set" : "cleared");
  return GetInstance(id);
}

StatusOr<KeyViewPage> MemoryService::ListKeyViews(int64_t id) {
  KeyViewPage out;
  out.instance_id = id;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.GetInstance(id).status());
    IOM_ASSIGN_OR_RETURN(out.data, txn.ListKeyViews(id));
    return Status::Ok();
  }));
  return out;
}

StatusOr<std::string> MemoryService::GetKeyViewImage(int64_t id,
                                                     int64_t view_id) {
  std::string jpeg;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(std::vector<store::KeyViewRecord> views,
                         txn.ListKeyViews(id));
    const bool owned = std::any_of(
        views.begin(), views.end(),
        [&](const store::KeyViewRecord& v) { return v.id == view_id; });
    if (!owned) return Status::Ok();
    IOM_ASSIGN_OR_RETURN(jpeg, txn.GetKeyViewJpeg(view_id));
    return Status::Ok();
  }));
  if (jpeg.empty()) {
    return NotFound("key view " + std::to_string(view_id) + " of instance " +
                    std::to_string(id) + ": no such view or no image");
  }
  return jpeg;
}

StatusOr<store::RecallPage> MemoryService::ListRecalls(
    std::optional<bool> hit, std::optional<int64_t> instance_id, int limit,
    const std::optional<std::string>& cursor) {
  store::RecallQuery query;
  query.limit = limit;
  query.hit = hit;
  query.instance_id = instance_id;
  if (cursor) {
    char* end = nullptr;
    const long long before = std::strtoll(cursor->c_str(), &end, 10);
    if (cursor->empty() || *end != '\0' || before <= 0) {
      return InvalidArgument("cursor: not a cursor this server issued");
    }
    query.before_id = before;
  }
  store::RecallPage out;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(out, txn.ListRecalls(query));
    return Status::Ok();
  }));
  return out;
}

StatusOr<store::RecallLogEntry> MemoryService::GetRecall(int64_t id) {
  store::RecallLogEntry out;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(out, txn.GetRecallLogEntry(id));
    return Status::Ok();
  }));
  return out;
}

StatusOr<DaemonOverview> MemoryService::Overview() {
  DaemonOverview out;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    for (store::JobState state :
         {store::JobState::kQueued, store::JobState::kRunning,
          store::JobState::kDone, store::JobState::kFailed}) {
      IOM_ASSIGN_OR_RETURN(int64_t n, txn.CountJobs(state));
      out.jobs[std::string(store::ToString(state))] = n;
    }
    return Status::Ok();
  }));
  out.store_bytes = store_->DatabaseSizeBytes();
  out.schema_version = store_->schema_version();
  out.instances_indexed = static_cast<int64_t>(recognizer_->instance_count());
  out.tasks = static_cast<int64_t>(catalog_->size());
  out.vlm = VlmState(vlm_);
  out.counters = Counters(stats_);
  return out;
}

}  // namespace iom::memory
