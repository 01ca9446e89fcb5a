// The "distill" job: VLM distillation of an encounter posted without usable
// outcomes (the paper's training-free instantiation, §III-B).
#include <spdlog/spdlog.h>

#include "proto/rule_distiller.h"
#include "server/memory/memory_service.h"
#include "server/memory/procedure_decision.h"
#include "server/recog/image.h"
#include "server/vlm/client.h"

namespace iom::memory {

using json = nlohmann::json;

class DistillJobHandler : public jobs::JobHandler {
 public:
  explicit DistillJobHandler(MemoryService& service) : s_(service) {}
  Status Run(const store::JobRecord& job) override;
  void GiveUp(const store::JobRecord& job, const Status& last) override;

 private:
  struct Loaded {
    store::EncounterRecord encounter;
    distill::VlmEncounter input;
    std::optional<Procedure> ran;
  };
  StatusOr<Loaded> Load(int64_t encounter_id);
  void CompareWithRule(const Task& task, const Loaded& loaded,
                       const Procedure& vlm_answer);

  MemoryService& s_;
};

std::unique_ptr<jobs::JobHandler> MemoryService::MakeDistillJobHandler() {
  if (!vlm_distiller_) return nullptr;
  return std::make_unique<DistillJobHandler>(*this);
}

StatusOr<DistillJobHandler::Loaded> DistillJobHandler::Load(
    int64_t encounter_id) {
  Loaded out;
  std::vector<std::string> frames;
  std::optional<store::RecallRecord> recall;
  IOM_RETURN_IF_ERROR(s_.store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(out.encounter, txn.GetEncounter(encounter_id));
    IOM_ASSIGN_OR_RETURN(frames, txn.GetEncounterFrames(encounter_id));
    if (out.encounter.recall_id) {
      StatusOr<store::RecallRecord> r = txn.GetRecall(*out.encounter.recall_id);
      if (r.ok()) recall = *r;
    }
    return Status::Ok();
  }));
  const json body = json::parse(out.encounter.body, nullptr, false);
  if (!body.is_object()) return FailedPrecondition("stored body unreadable");
  for (const json& op : body.value("operations", json::array())) {
    out.input.operations.push_back(
        {op.value("op", ""), ParseOutcome(op.value("outcome", "unknown"))
                                 .value_or(Outcome::kUnknown)});
  }
  if (body.contains("actions")) {
    out.input.actions = body["actions"].get<std::vector<std::vector<double>>>();
  }
  const recog::ImageLimits& limits = s_.recognizer_->config().limits;
  for (const std::string& frame : frames) {
    // Small JPEGs keep the prompt within the model's and the wire's limits.
    StatusOr<std::string> jpeg = recog::NormalizeToJpeg(frame, 640, 85, limits);
    if (jpeg.ok()) out.input.frames.push_back(std::move(jpeg).value());
  }
  std::optional<Procedure> conditioned;
  if (body.contains("conditioned_on") && body["conditioned_on"].is_array()) {
    conditioned = body["conditioned_on"].get<Procedure>();
  }
  if (recall && recall->kind == store::RecallKind::kRecalled &&
      (!conditioned || *conditioned == recall->procedure)) {
    out.ran = recall->procedure;
  }
  return out;
}

void DistillJobHandler::CompareWithRule(const Task& task, const Loaded& loaded,
                                        const Procedure& vlm_answer) {
  const RuleDistillation rule = DistillOutcomes(task, loaded.input.operations);
  if (!rule.revealed || rule.procedure == vlm_answer) return;
  ++s_.stats_.vlm_rule_disagreements;
  spdlog::warn("distill: encounter={} vlm_rule_disagreement vlm={} rule={}",
               loaded.encounter.id, json(vlm_answer).dump(),
               json(rule.procedure).dump());
}

Status DistillJobHandler::Run(const store::JobRecord& job) {
  IOM_ASSIGN_OR_RETURN(Loaded loaded, Load(job.encounter_id));
  if (loaded.encounter.distillation == store::DistillationState::kDone) {
    return Status::Ok();  // a crash after the write; nothing left to do
  }
  std::shared_ptr<const Task> task = s_.catalog_->Find(loaded.encounter.task);
  if (!task) {
    return FailedPrecondition("task '" + loaded.encounter.task + "' is gone");
  }
  IOM_ASSIGN_OR_RETURN(
      distill::VlmDistillation answer,
      s_.vlm_distiller_->Distill(
          *task, loaded.input,
          s_.clock_->NowMs() + s_.config_.distill_vlm_deadline_ms));
  CompareWithRule(*task, loaded, answer.procedure);
  std::optional<ProcedureDecision> decision;
  IOM_RETURN_IF_ERROR(s_.store_->Write([&](store::WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.UpdateEncounterDistillation(
        loaded.encounter.id, store::DistillationState::kDone, answer.procedure,
        "vlm model=" + answer.model));
    if (!loaded.encounter.instance_id) return Status::Ok();  // deleted since
    DistilledProcedure d;
    d.procedure = answer.procedure;
    d.optimal = {answer.procedure};
    d.source = store::ProcedureSource::kVlm;
    d.model = answer.model;
    d.reason = "vlm " + answer.model;
    IOM_ASSIGN_OR_RETURN(
        decision,
        ApplyDistilled(txn, task->name(), *loaded.encounter.instance_id,
                       loaded.ran, d, s_.config_.ambiguity_threshold,
                       loaded.encounter.id));
    return Status::Ok();
  }));
  ++s_.stats_.distill_done;
  if (decision && decision->self_correction) ++s_.stats_.self_corrections;
  if (decision && decision->marked_ambiguous) ++s_.stats_.ambiguous_marked;
  spdlog::info("distill: encounter={} job={} vlm_procedure={} decision=\"{}\"",
               loaded.encounter.id, job.id, json(answer.procedure).dump(),
               decision ? decision->reason : "instance deleted");
  return Status::Ok();
}

void DistillJobHandler::GiveUp(const store::JobRecord& job,
                               const Status& last) {
  ++s_.stats_.distill_failed;
  Status marked = s_.store_->Write([&](store::WriteTxn& txn) {
    return txn.UpdateEncounterDistillation(
        job.encounter_id, store::DistillationState::kFailed, std::nullopt,
        "vlm gave up after " + std::to_string(job.attempts) +
            " attempts: " + last.ToString());
  });
  if (!marked.ok()) {
    spdlog::error("distill: encounter={} mark_failed_error=\"{}\"",
                  job.encounter_id, marked.ToString());
  }
}

}  // namespace iom::memory
