// The soft-bias sequencer: the procedure-conditioned policy logic shared by
// the simulator and the robot client (the paper's §III-D/E, realised with
// the task model instead of a learned network).
//
// It follows the given procedure K while feedback agrees: while the rest of
// K still reaches the goal from some start state the outcomes allow (so an
// uncovering probe's expected failures do not end it). Otherwise, after a
// failure, it updates its belief over hidden states (the start states
// consistent with the outcomes so far) and recovers by planning with the
// task model, so a wrong K costs retries, never the episode. A trusted K
// (recalled from memory, or the oracle's) earns one re-attempt of a failed op
// before the belief changes: under a correct memory a failure is most likely a
// slipped grasp, and the re-attempt keeps the memory from being "corrected" by
// noise.
//
// Thread-safety: none; one sequencer per encounter.
#ifndef IOM_POLICY_SEQUENCER_H_
#define IOM_POLICY_SEQUENCER_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "proto/task.h"

namespace iom::policy {

// Where K came from, which sets how much the sequencer trusts it.
enum class ProcedureOrigin { kRecalled, kOracle, kProbe, kRandom };

struct SequencerOptions {
  int max_ops = 12;  // the episode times out (fails) past this
  bool retry_trusted_failure = true;
  int planning_depth = 10;
};

class SoftBiasSequencer {
 public:
  // `task` must outlive the sequencer. `start_candidates` defaults to the
  // task's hidden states; a persisting task may pass a narrower set.
  SoftBiasSequencer(const Task& task, Procedure procedure,
                    ProcedureOrigin source, SequencerOptions options = {},
                    std::vector<WorldState> start_candidates = {});

  // The next op to run, or nullopt when the goal was reached or the op
  // budget is spent.
  std::optional<std::string> Next();
  // What running `op` did. `goal_observed` says whether the task is now
  // complete; when unknown it is inferred from the belief.
  void Report(const std::string& op, Outcome outcome,
              std::optional<bool> goal_observed = std::nullopt);

  bool done() const { return goal_reached_ || timed_out(); }
  bool goal_reached() const { return goal_reached_; }
  bool timed_out() const {
    return !goal_reached_ && static_cast<int>(log_.size()) >= options_.max_ops;
  }
  const std::vector<ExecutedOp>& log() const { return log_; }
  // Whether the sequencer left K (a failure contradicted it).
  bool deviated() const { return deviated_; }
  // Start states consistent with the log so far.
  std::vector<WorldState> Belief() const;

 private:
  using WeightedStates = std::vector<std::pair<WorldState, int>>;
  WeightedStates CurrentStates() const;
  bool RemainderCanReachGoal() const;
  std::string PlanNextOp() const;
  double ExpectedCost(const WeightedStates& belief, int depth) const;
  double CostOf(const WeightedStates& belief, int op, int depth,
                bool* useless) const;

  const Task& task_;
  Procedure procedure_;
  ProcedureOrigin source_;
  SequencerOptions options_;
  std::vector<WorldState> start_candidates_;
  std::vector<ExecutedOp> log_;
  size_t position_ = 0;  // next index into procedure_ while following it
  bool deviated_ = false;
  bool retried_ = false;
  bool goal_reached_ = false;
  mutable std::map<std::pair<WeightedStates, int>, double> memo_;
};

}  // namespace iom::policy

#endif  // IOM_POLICY_SEQUENCER_H_
