// Distillation 𝒟: (ξ, g) → K̂ ∈ 𝒦 for one encounter, choosing between the
// rule distiller (outcomes reported) and the VLM (frames and actions only)
// by the configured mode, as docs/design.md#flows and docs/vlm.md describe:
//   never    – rule distiller only; encounters without outcomes are skipped
//   fallback – rule distiller when outcomes are given, the VLM otherwise or
//              when the outcomes do not reveal the state
//   always   – the VLM decides; the rule distiller, when it can, is kept for
//              comparison (disagreements are logged and counted)
//
// PlanDistillation() is synchronous and cheap (the rule distiller); the VLM
// runs later in a durable job through VlmDistiller::Distill.
//
// Thread-safety: VlmDistiller is safe to share (its VlmClient is).
#ifndef IOM_SERVER_DISTILL_DISTILLER_H_
#define IOM_SERVER_DISTILL_DISTILLER_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "proto/rule_distiller.h"
#include "proto/status.h"
#include "proto/task.h"

namespace iom::vlm {
class VlmClient;
}

namespace iom::distill {

enum class VlmMode { kNever, kFallback, kAlways };
StatusOr<VlmMode> ParseVlmMode(std::string_view name);
std::string_view VlmModeName(VlmMode mode);

struct DistillPlan {
  enum class Action { kDone, kSkip, kQueueVlm };
  Action action = Action::kSkip;
  RuleDistillation rule;  // what the rule distiller found (if it ran)
  bool rule_ran = false;
  std::string reason;
};

// Decides how to distil an encounter with `log`. `vlm_available` is false
// when no VLM is configured.
DistillPlan PlanDistillation(const Task& task,
                             const std::vector<ExecutedOp>& log,
                             const std::vector<WorldState>& start_candidates,
                             VlmMode mode, bool vlm_available);

struct VlmEncounter {
  std::vector<std::string> frames;  // encoded JPEG/PNG, time order
  std::vector<std::vector<double>> actions;
  std::vector<ExecutedOp> operations;  // op names, outcomes often unknown
};

struct VlmDistillation {
  Procedure procedure;
  std::string model;
};

// The paper's VLM distiller: prompts with the task prior g (vague
// instruction, candidates 𝒦, hints) and the encounter, and maps the
// constrained answer back to K̂ ∈ 𝒦.
class VlmDistiller {
 public:
  // `client` is borrowed and must outlive the distiller.
  explicit VlmDistiller(vlm::VlmClient* client) : client_(client) {}
  StatusOr<VlmDistillation> Distill(const Task& task,
                                    const VlmEncounter& encounter,
                                    int64_t deadline_ms) const;

 private:
  vlm::VlmClient* client_;
};

}  // namespace iom::distill

#endif  // IOM_SERVER_DISTILL_DISTILLER_H_
