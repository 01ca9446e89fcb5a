// The rule distiller 𝒟 for encounters that report op outcomes: keeps the
// start states consistent with every observed outcome and, when they all
// share κ, returns K̂ = κ(s). It never guesses: an encounter that does not
// reveal the state yields revealed = false.
//
// Execution noise: a failure later contradicted by the same op succeeding,
// with only failed ops in between (nothing changed the state), is a slipped
// grasp, not evidence, and is discounted.
#ifndef IOM_PROTO_RULE_DISTILLER_H_
#define IOM_PROTO_RULE_DISTILLER_H_

#include <string>
#include <vector>

#include "proto/task.h"

namespace iom {

struct RuleDistillation {
  bool revealed = false;
  Procedure procedure;                 // K̂ (first of `optimal`)
  std::vector<Procedure> optimal;      // κ shared by the consistent states
  std::vector<WorldState> consistent;  // start states the log allows
  std::vector<size_t> noise;           // log indices discounted as noise
  std::string reason;                  // why (not) revealed, for people
};

// Indices of failures in `log` that are execution noise (see above).
std::vector<size_t> NoiseFailures(const std::vector<ExecutedOp>& log);

// Whether `log` is what the task model predicts from `start`, ignoring the
// entries at `skip` and unknown outcomes.
bool ConsistentWith(const Task& task, const WorldState& start,
                    const std::vector<ExecutedOp>& log,
                    const std::vector<size_t>& skip);

// Distils from `log`. `start_candidates` are the start states to consider:
// task.hidden_states() for reset tasks, or the persisted state's variants.
RuleDistillation DistillOutcomes(
    const Task& task, const std::vector<ExecutedOp>& log,
    const std::vector<WorldState>& start_candidates);
inline RuleDistillation DistillOutcomes(const Task& task,
                                        const std::vector<ExecutedOp>& log) {
  return DistillOutcomes(task, log, task.hidden_states());
}

}  // namespace iom

#endif  // IOM_PROTO_RULE_DISTILLER_H_
