#include "server/distill/distiller.h"

#include <algorithm>

#include "server/vlm/client.h"
#include "server/vlm/prompt_builder.h"

namespace iom::distill {

StatusOr<VlmMode> ParseVlmMode(std::string_view name) {
  if (name == "never") return VlmMode::kNever;
  if (name == "fallback") return VlmMode::kFallback;
  if (name == "always") return VlmMode::kAlways;
  return InvalidArgument("vlm_distill: expected never, fallback or always");
}

std::string_view VlmModeName(VlmMode mode) {
  switch (mode) {
    case VlmMode::kNever:
      return "never";
    case VlmMode::kFallback:
      return "fallback";
    case VlmMode::kAlways:
      return "always";
  }
  return "never";
}

DistillPlan PlanDistillation(const Task& task,
                             const std::vector<ExecutedOp>& log,
                             const std::vector<WorldState>& start_candidates,
                             VlmMode mode, bool vlm_available) {
  DistillPlan plan;
  const bool has_outcomes = std::any_of(
      log.begin(), log.end(),
      [](const ExecutedOp& op) { return op.outcome != Outcome::kUnknown; });
  const bool vlm = vlm_available && mode != VlmMode::kNever;
  if (has_outcomes) {
    plan.rule = DistillOutcomes(task, log, start_candidates);
    plan.rule_ran = true;
  }
  if (vlm && mode == VlmMode::kAlways) {
    plan.action = DistillPlan::Action::kQueueVlm;
    plan.reason = "vlm_distill=always";
    return plan;
  }
  if (plan.rule_ran && plan.rule.revealed) {
    plan.action = DistillPlan::Action::kDone;
    plan.reason = "rule: " + plan.rule.reason;
    return plan;
  }
  if (vlm) {
    plan.action = DistillPlan::Action::kQueueVlm;
    plan.reason = plan.rule_ran ? "rule could not decide (" + plan.rule.reason +
                                      "); asking the VLM"
                                : "no outcomes reported; asking the VLM";
    return plan;
  }
  plan.action = DistillPlan::Action::kSkip;
  plan.reason = plan.rule_ran ? "not revealed: " + plan.rule.reason
                              : "no outcomes reported and no VLM configured";
  return plan;
}

StatusOr<VlmDistillation> VlmDistiller::Distill(const Task& task,
                                                const VlmEncounter& encounter,
                                                int64_t deadline_ms) const {
  vlm::DistillationInput input;
  input.instruction = task.instruction();
  input.candidates = task.procedures();
  input.hints = task.hints();
  input.frames = encounter.frames;
  input.actions = encounter.actions;
  for (const ExecutedOp& op : encounter.operations) {
    input.operations.push_back(
        {op.op, op.outcome == Outcome::kUnknown
                    ? ""
                    : std::string(OutcomeName(op.outcome))});
  }
  IOM_ASSIGN_OR_RETURN(vlm::ChoiceRequest request,
                       vlm::BuildDistillationRequest(input, {}));
  IOM_ASSIGN_OR_RETURN(vlm::Choice choice,
                       client_->Choose(request, deadline_ms));
  if (!choice.index || *choice.index < 0 ||
      *choice.index >= static_cast<int>(task.procedures().size())) {
    return Unavailable("vlm answered outside the candidate set");
  }
  return VlmDistillation{task.procedures()[*choice.index],
                         client_->config().model};
}

}  // namespace iom::distill
