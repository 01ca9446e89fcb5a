#include "server/memory/encounter_flow.h"

#include <spdlog/spdlog.h>

#include "server/memory/frames.h"
#include "server/memory/instance_state.h"

namespace iom::memory {

StatusOr<EncounterReply> EncounterFlow::Run() {
  IOM_RETURN_IF_ERROR(Validate());
  IOM_ASSIGN_OR_RETURN(auto replay, Replay());
  if (replay) return *replay;
  IOM_RETURN_IF_ERROR(ResolveInstance());
  Distil();
  PlanKeyViews();
  Status committed = Commit();
  if (committed.code() == StatusCode::kConflict && req_.idempotency_key) {
    // Lost a race with the same post: answer what the winner stored.
    IOM_ASSIGN_OR_RETURN(replay, Replay());
    if (replay) return *replay;
  }
  IOM_RETURN_IF_ERROR(committed);
  AfterCommit();
  return Reply();
}

Status EncounterFlow::Validate() {
  IOM_ASSIGN_OR_RETURN(task_, d_.FindTask(req_.task));
  Procedure ops;
  for (const ExecutedOp& op : req_.operations) ops.push_back(op.op);
  IOM_RETURN_IF_ERROR(task_->ValidateProcedure(ops, "operations"));
  if (req_.conditioned_on) {
    IOM_RETURN_IF_ERROR(
        task_->ValidateProcedure(*req_.conditioned_on, "conditioned_on"));
  }
  // Every image is checked (magic bytes, header dimensions, the region
  // against the frame) before anything is stored: a bad frame rejects the
  // whole encounter.
  const recog::ImageLimits& limits = d_.recognizer->config().limits;
  if (!req_.first_frame.empty()) {
    IOM_RETURN_IF_ERROR(InspectFrame(FirstFrameRef(), limits).status());
  }
  for (size_t i = 0; i < req_.frames.size(); ++i) {
    IOM_RETURN_IF_ERROR(InspectFrame(FrameRefAt(i), limits).status());
  }
  return Status::Ok();
}

StatusOr<std::optional<EncounterReply>> EncounterFlow::Replay() {
  if (!req_.idempotency_key) return std::optional<EncounterReply>();
  std::optional<store::EncounterRecord> existing;
  IOM_RETURN_IF_ERROR(d_.store->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(
        existing, txn.FindEncounterByIdempotencyKey(*req_.idempotency_key));
    return Status::Ok();
  }));
  if (!existing) return std::optional<EncounterReply>();
  if (existing->task != req_.task) {
    return Conflict("idempotency_key: already used by encounter " +
                    std::to_string(existing->id) + " for another task");
  }
  ++d_.stats->encounters_replayed;
  EncounterReply reply;
  reply.encounter_id = existing->id;
  reply.instance_id = existing->instance_id;
  reply.distillation = existing->distillation;
  reply.procedure = existing->procedure;
  reply.detail = existing->detail;
  reply.replayed = true;
  return std::optional<EncounterReply>(std::move(reply));
}

FrameRef EncounterFlow::FirstFrameRef() const {
  return {req_.first_frame, &req_.first_frame_region, "first_frame", "region"};
}

FrameRef EncounterFlow::FrameRefAt(size_t i) const {
  static const std::optional<FrameRegion> kNone;
  const std::string at = "frames[" + std::to_string(i) + "]";
  return {req_.frames[i],
          i < req_.frame_regions.size() ? &req_.frame_regions[i] : &kNone, at,
          at + ".region"};
}

Status EncounterFlow::PrepareFirstFrame() {
  if (req_.first_frame.empty()) return Status::Ok();
  // Past --max-index-memory-mb: refused (507) before anything is stored.
  if (d_.config->add_key_views) {
    IOM_RETURN_IF_ERROR(d_.recognizer->CheckIndexBudget());
  }
  IOM_ASSIGN_OR_RETURN(first_, PrepareFrame(*d_.recognizer, FirstFrameRef(),
                                            req_.qr, /*key_view_jpeg=*/false));
  return Status::Ok();
}

Status EncounterFlow::ResolveByExplicitKeys() {
  std::vector<std::pair<std::string, std::string>> keys;
  if (req_.object_key) keys.emplace_back("object_key", *req_.object_key);
  if (first_ && first_->qr_payload)
    keys.emplace_back("qr", *first_->qr_payload);
  return d_.store->Read([&](store::ReadTxn& txn) -> Status {
    for (const auto& [kind, value] : keys) {
      if (instance_id_) break;
      IOM_ASSIGN_OR_RETURN(instance_id_,
                           txn.FindInstanceByExplicitKey(kind, value));
      if (instance_id_) resolved_by_ = kind;
    }
    return Status::Ok();
  });
}

Status EncounterFlow::ResolveByIds() {
  return d_.store->Read([&](store::ReadTxn& txn) -> Status {
    if (req_.instance_id) {
      StatusOr<store::InstanceRecord> inst = txn.GetInstance(*req_.instance_id);
      if (!inst.ok()) {
        return Unprocessable("instance_id: no instance " +
                             std::to_string(*req_.instance_id));
      }
      instance_id_ = inst->id;
      resolved_by_ = "instance_id";
    }
    if (req_.recall_id) {
      StatusOr<store::RecallRecord> recall = txn.GetRecall(*req_.recall_id);
      if (!recall.ok()) {
        return Unprocessable("recall_id: no recall " +
                             std::to_string(*req_.recall_id));
      }
      if (recall->task != req_.task) {
        return Unprocessable("recall_id: recall was for task " + recall->task);
      }
      if (!instance_id_ && recall->hit && recall->instance_id &&
          txn.GetInstance(*recall->instance_id).ok()) {
        instance_id_ = recall->instance_id;
        resolved_by_ = "recall";
      }
      recall_ = *std::move(recall);
    }
    return Status::Ok();
  });
}

// The instance named by an id, an explicit key, a QR code or the first
// frame's appearance, in that order. The first frame is keyed only when the
// ids did not name the instance: otherwise the answer does not need it and
// the key_views job keys it after the answer.
Status EncounterFlow::ResolveInstance() {
  IOM_RETURN_IF_ERROR(ResolveByIds());
  if (!instance_id_) IOM_RETURN_IF_ERROR(ResolveByExplicitKeys());
  if (!instance_id_) IOM_RETURN_IF_ERROR(PrepareFirstFrame());
  if (!instance_id_ && first_ && first_->qr_payload) {
    IOM_RETURN_IF_ERROR(ResolveByExplicitKeys());
  }
  if (!instance_id_ && first_ && !first_->qr_payload && !req_.object_key) {
    const recog::Recognition r = d_.recognizer->Recognize(first_->key);
    if (r.hit) {
      instance_id_ = r.instance_id;
      resolved_by_ = "appearance";
    }
  }
  return LoadCurrentProcedure();
}

Status EncounterFlow::LoadCurrentProcedure() {
  if (!instance_id_) return Status::Ok();
  return d_.store->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(current_, txn.GetProcedure(*instance_id_, req_.task));
    ran_ = ProcedureRan(recall_, instance_id_, req_.conditioned_on, current_);
    return Status::Ok();
  });
}

void EncounterFlow::Distil() {
  const Task& task = *task_;
  std::optional<WorldState> expected;
  if (current_ && task.any_variable_persists()) {
    expected = ExpectedStart(task, DecodeInstanceState(task, current_->state));
  }
  const bool vlm = d_.vlm_distiller != nullptr;
  if (expected) {
    plan_ = distill::PlanDistillation(task, req_.operations, {*expected},
                                      d_.config->vlm_distill, vlm);
  }
  // Without an expectation, or when the outcomes contradict it (someone
  // re-locked the cabinet), every hidden state is possible.
  if (!expected || (plan_.rule_ran && plan_.rule.consistent.empty())) {
    plan_ =
        distill::PlanDistillation(task, req_.operations, task.hidden_states(),
                                  d_.config->vlm_distill, vlm);
  }
  switch (plan_.action) {
    case distill::DistillPlan::Action::kDone:
      distillation_ = store::DistillationState::kDone;
      break;
    case distill::DistillPlan::Action::kQueueVlm:
      distillation_ = store::DistillationState::kPending;
      break;
    case distill::DistillPlan::Action::kSkip:
      distillation_ = store::DistillationState::kSkipped;
      break;
  }
}

}  // namespace iom::memory
