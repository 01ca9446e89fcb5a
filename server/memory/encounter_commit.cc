// The write half of EncounterFlow: one transaction, then the in-memory
// index and the job queue.
#include <spdlog/spdlog.h>

#include "server/memory/encounter_flow.h"
#include "server/memory/instance_state.h"

namespace iom::memory {

using json = nlohmann::json;

Status EncounterFlow::WriteInstanceAndKeys(store::WriteTxn& txn) {
  if (!instance_id_) {
    IOM_ASSIGN_OR_RETURN(instance_id_, txn.CreateInstance(req_.object_key));
    created_instance_ = true;
  }
  if (req_.object_key) {
    IOM_RETURN_IF_ERROR(
        txn.AddExplicitKey("object_key", *req_.object_key, *instance_id_)
            .WithContext("object_key"));
  }
  if (first_ && first_->qr_payload) {
    IOM_RETURN_IF_ERROR(
        txn.AddExplicitKey("qr", *first_->qr_payload, *instance_id_)
            .WithContext("qr code"));
  }
  return Status::Ok();
}

Status EncounterFlow::WriteProcedure(store::WriteTxn& txn) {
  if (distillation_ != store::DistillationState::kDone) return Status::Ok();
  const Task& task = *task_;
  DistilledProcedure d;
  d.procedure = plan_.rule.procedure;
  d.optimal = plan_.rule.optimal;
  d.source = store::ProcedureSource::kRule;
  d.reason = plan_.rule.reason;
  const WorldState& start = plan_.rule.consistent.front();
  d.state = EncodeInstanceState(
      task, {start, task.StateAfter(start, req_.operations)});
  IOM_ASSIGN_OR_RETURN(
      decision_, ApplyDistilled(txn, task.name(), *instance_id_, ran_, d,
                                d_.config->ambiguity_threshold, encounter_id_));
  return Status::Ok();
}

void EncounterFlow::PlanKeyViews() {
  if (!d_.config->add_key_views) return;
  int64_t index = 0;
  if (!req_.first_frame.empty()) {
    if (first_) {
      // A new instance is keyed on its first frame; a known one takes it
      // when it adds information. Deciding, writing and indexing one
      // instance's views run under its lock (held until the flow ends), so
      // concurrent encounters and jobs do not overshoot its cap.
      if (instance_id_) view_lock_ = d_.key_views->Lock(*instance_id_);
      const KeyViewDecision d =
          instance_id_ ? d_.key_views->Decide(*instance_id_, first_->key)
                       : KeyViewDecision{KeyViewDecision::kAdd, 0};
      add_first_view_ = d.action == KeyViewDecision::kAdd;
    } else {
      deferred_frames_.push_back(index);
    }
    ++index;
  }
  for (size_t i = 0; i < req_.frames.size(); ++i) {
    deferred_frames_.push_back(index++);
  }
  if (add_first_view_) {
    StatusOr<std::string> jpeg =
        d_.key_views->Jpeg(req_.first_frame, req_.first_frame_region);
    if (jpeg.ok()) first_view_jpeg_ = std::move(jpeg).value();
  }
}

Status EncounterFlow::WriteEncounter(store::WriteTxn& txn) {
  std::vector<std::string> frames;
  if (!req_.first_frame.empty()) frames.push_back(req_.first_frame);
  frames.insert(frames.end(), req_.frames.begin(), req_.frames.end());
  store::EncounterRecord record;
  record.idempotency_key = req_.idempotency_key;
  record.task = req_.task;
  record.robot_id = req_.robot_id;
  record.recall_id = req_.recall_id;
  record.instance_id = instance_id_;
  json body = EncounterBodyJson(req_);
  if (!deferred_frames_.empty()) body["key_view_frames"] = deferred_frames_;
  record.body = body.dump();
  record.distillation = distillation_;
  if (distillation_ == store::DistillationState::kDone) {
    record.procedure = plan_.rule.procedure;
  }
  record.detail = plan_.reason;
  IOM_ASSIGN_OR_RETURN(encounter_id_, txn.InsertEncounter(record, frames));
  return Status::Ok();
}

Status EncounterFlow::Commit() {
  const std::optional<int64_t> resolved = instance_id_;
  return d_.store->Write([&](store::WriteTxn& txn) -> Status {
    instance_id_ = resolved;  // the callback may run again after a rollback
    created_instance_ = false;
    decision_.reset();
    key_view_id_.reset();
    IOM_RETURN_IF_ERROR(WriteInstanceAndKeys(txn));
    IOM_RETURN_IF_ERROR(WriteEncounter(txn));
    if (add_first_view_) {
      IOM_ASSIGN_OR_RETURN(
          key_view_id_,
          txn.AddKeyView(*instance_id_, recog::EncodeKeyView(first_->key),
                         first_view_jpeg_, encounter_id_, /*frame_index=*/0));
    }
    IOM_RETURN_IF_ERROR(WriteProcedure(txn));
    if (distillation_ == store::DistillationState::kPending) {
      IOM_RETURN_IF_ERROR(
          txn.EnqueueJob("distill", encounter_id_, d_.clock->NowMs()).status());
    }
    if (!deferred_frames_.empty()) {
      IOM_RETURN_IF_ERROR(
          txn.EnqueueJob(kKeyViewsJob, encounter_id_, d_.clock->NowMs())
              .status());
    }
    return Status::Ok();
  });
}

void EncounterFlow::AfterCommit() {
  MemoryStats& stats = *d_.stats;
  ++stats.encounters;
  if (created_instance_) ++stats.instances_created;
  if (key_view_id_) {
    Status added =
        d_.recognizer->AddView(*instance_id_, *key_view_id_, first_->key);
    if (added.ok()) {
      ++stats.key_views_added;
    } else {
      spdlog::error("memory: instance={} key_view={} index_add_failed=\"{}\"",
                    *instance_id_, *key_view_id_, added.ToString());
    }
  }
  if (!deferred_frames_.empty()) {
    stats.key_view_frames_queued +=
        static_cast<int64_t>(deferred_frames_.size());
    FlowDeps::Notify(d_.key_view_notifier);
  }
  switch (distillation_) {
    case store::DistillationState::kDone:
      ++stats.distill_done;
      break;
    case store::DistillationState::kPending:
      ++stats.distill_pending;
      FlowDeps::Notify(d_.job_notifier);
      break;
    default:
      ++stats.distill_skipped;
      break;
  }
  if (decision_ && decision_->self_correction) ++stats.self_corrections;
  if (decision_ && decision_->marked_ambiguous) ++stats.ambiguous_marked;
  spdlog::info(
      "encounter: id={} task={} instance={} resolved_by={} created={} "
      "distillation={} decision=\"{}\"",
      encounter_id_, req_.task, *instance_id_, resolved_by_, created_instance_,
      store::ToString(distillation_), decision_ ? decision_->reason : "");
}

EncounterReply EncounterFlow::Reply() const {
  EncounterReply out;
  out.encounter_id = encounter_id_;
  out.instance_id = instance_id_;
  out.created_instance = created_instance_;
  out.resolved_by = resolved_by_;
  out.distillation = distillation_;
  if (distillation_ == store::DistillationState::kDone) {
    out.procedure = plan_.rule.procedure;
  }
  out.detail = plan_.reason;
  out.key_view_added = key_view_id_.has_value();
  out.key_views_pending = static_cast<int64_t>(deferred_frames_.size());
  out.ambiguous = decision_ && decision_->flags.ambiguous;
  if (decision_ && decision_->previous) {
    out.self_correction = SelfCorrectionReply{
        *decision_->previous, decision_->self_correction, decision_->reason};
  }
  return out;
}

}  // namespace iom::memory
