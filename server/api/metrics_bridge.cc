#include "server/api/metrics_bridge.h"

namespace iom::api {

MetricsBridge::MetricsBridge(metrics::Registry* registry, store::Store* store,
                             memory::MemoryService* memory) {
  const memory::MemoryStats& s = memory->stats();
  auto& recalls = registry->AddCounter("iom_recalls_total", "Recalls by result",
                                       {"result"});
  counters_.emplace_back(&s.recall_hits, recalls.WithLabels({"hit"}));
  counters_.emplace_back(&s.recall_misses, recalls.WithLabels({"miss"}));
  auto& explicit_keys =
      registry->AddCounter("iom_recall_explicit_key_total",
                           "Recalls decided by an explicit key", {});
  counters_.emplace_back(&s.recall_explicit_key, explicit_keys.WithLabels({}));
  auto& fallbacks = registry->AddCounter(
      "iom_recall_vlm_fallbacks_total",
      "Recalls whose VLM verification failed and fell back to appearance", {});
  counters_.emplace_back(&s.recall_vlm_fallbacks, fallbacks.WithLabels({}));
  auto& encounters = registry->AddCounter("iom_encounters_total",
                                          "Encounters posted", {"kind"});
  counters_.emplace_back(&s.encounters, encounters.WithLabels({"new"}));
  counters_.emplace_back(&s.encounters_replayed,
                         encounters.WithLabels({"replayed"}));
  auto& distill = registry->AddCounter("iom_distillations_total",
                                       "Distillation outcomes", {"result"});
  counters_.emplace_back(&s.distill_done, distill.WithLabels({"done"}));
  counters_.emplace_back(&s.distill_pending, distill.WithLabels({"pending"}));
  counters_.emplace_back(&s.distill_skipped, distill.WithLabels({"skipped"}));
  counters_.emplace_back(&s.distill_failed, distill.WithLabels({"failed"}));
  auto& events = registry->AddCounter("iom_memory_events_total",
                                      "Memory events", {"event"});
  counters_.emplace_back(&s.instances_created,
                         events.WithLabels({"instance_created"}));
  counters_.emplace_back(&s.key_views_added,
                         events.WithLabels({"key_view_added"}));
  counters_.emplace_back(&s.key_views_replaced,
                         events.WithLabels({"key_view_replaced"}));
  counters_.emplace_back(&s.key_view_frames_queued,
                         events.WithLabels({"key_view_frame_queued"}));
  counters_.emplace_back(&s.key_view_frames_skipped,
                         events.WithLabels({"key_view_frame_skipped"}));
  counters_.emplace_back(&s.self_corrections,
                         events.WithLabels({"self_correction"}));
  counters_.emplace_back(&s.ambiguous_marked,
                         events.WithLabels({"ambiguous_marked"}));
  counters_.emplace_back(&s.vlm_rule_disagreements,
                         events.WithLabels({"vlm_rule_disagreement"}));
  registry->AddCallbackGauge(
      "iom_db_size_bytes", "SQLite database plus WAL size",
      [store] { return static_cast<double>(store->DatabaseSizeBytes()); });
  registry->AddCallbackGauge(
      "iom_jobs_queued",
      "Jobs queued (VLM distillations, encounter frames to key)", [store] {
        int64_t n = 0;
        (void)store->Read([&](store::ReadTxn& txn) {
          StatusOr<int64_t> c = txn.CountJobs(store::JobState::kQueued);
          if (c.ok()) n = *c;
          return Status::Ok();
        });
        return static_cast<double>(n);
      });
}

void MetricsBridge::Sync() {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& [source, counter] : counters_) {
    const double now = static_cast<double>(source->load());
    if (now > counter->Value()) counter->Inc(now - counter->Value());
  }
}

}  // namespace iom::api
